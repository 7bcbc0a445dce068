//! `oris evaluate`: the perceptual evaluation of Edge & Maddock section 3.
//!
//! - `stimuli`: the silence-viseme-silence utterance of each Table 2 class (coarticulated,
//!   neutral), as videos (or PNG frames without ffmpeg) in a seeded random order, with the
//!   answer key and a response sheet to fill in with test subjects;
//! - `score`: the confusion matrix (percent, rows = shown class) from the key and filled-in
//!   responses, as CSV and as an SVG like the paper's figure 3 (circle area = share, a cross
//!   on the correct cell);
//! - `model`: the same matrix from a model observer instead of people: the measured mouth
//!   (lip opening, width, protrusion, visible teeth, tongue tip) at each stimulus' centre,
//!   observed with Gaussian noise and classified to the nearest class; a repeatable check of
//!   how distinct the classes are.

use crate::face_args::FaceArgs;
use crate::input_error;
use crate::measure_cmd::measure_pose;
use crate::posture_args::LibraryArgs;
use anyhow::Result;
use clap::{Args, Subcommand};
use oris_speech::phoneme::Inventory;
use oris_speech::speech::Phone;
use oris_speech::timeline::{
    animate, animate_at, AnimationOptions, Coarticulation, EyeOptions, Library, Mode,
};
use oris_speech::viseme::BlendMode;
use oris_face::PoseField;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

pub const TABLE2: &str = include_str!("../../oris/assets/evaluation/table2.toml");

#[derive(Deserialize)]
struct Class {
    phonemes: Vec<String>,
    example: String,
    stimulus: String,
}

#[derive(Deserialize)]
struct Table2 {
    class: BTreeMap<String, Class>,
}

#[derive(Args)]
pub struct EvaluateArgs {
    #[command(subcommand)]
    pub what: What,
}

#[derive(Subcommand)]
pub enum What {
    /// Render the test utterances, the answer key and a response sheet into a directory.
    Stimuli {
        #[arg(short, long, default_value = "stimuli")]
        output: PathBuf,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Repetitions of each class.
        #[arg(long, default_value_t = 2)]
        repeats: usize,
        #[arg(long, default_value = "640x480", value_parser = crate::face_args::parse_size)]
        size: (u32, u32),
        #[command(flatten)]
        face: FaceArgs,
    },
    /// Confusion matrix from the key and the filled-in responses (CSV: subject,stimulus,answer).
    Score {
        #[arg(long)]
        key: PathBuf,
        #[arg(long)]
        responses: PathBuf,
        /// Output stem: writes STEM.csv and STEM.svg.
        #[arg(short, long, default_value = "confusion")]
        output: PathBuf,
    },
    /// Confusion matrix of a model observer (measured mouth + Gaussian noise, nearest class).
    Model {
        /// Observation noise, in standard deviations of each feature across the classes.
        #[arg(long, default_value_t = 0.5)]
        noise: f64,
        #[arg(long, default_value_t = 400)]
        trials: usize,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        #[arg(short, long, default_value = "confusion-model")]
        output: PathBuf,
        #[command(flatten)]
        library: LibraryArgs,
        #[command(flatten)]
        face: FaceArgs,
    },
}

fn table2() -> Table2 {
    toml::from_str(TABLE2).expect("embedded Table 2")
}

/// Neutral, eyes still, coarticulated: the test's animation options.
fn test_options(duration: f64, seed: u64) -> AnimationOptions {
    let eyes = EyeOptions {
        blinks: false,
        saccades: false,
        ..EyeOptions::default()
    };
    AnimationOptions {
        fps: 30.0,
        duration,
        mode: Mode::Coarticulated,
        blend: BlendMode::SpeechAware,
        eyes,
        seed,
    }
}

/// Silence, the phoneme for 300 ms, silence.
fn utterance(code: &str) -> (Vec<Phone>, f64) {
    let p = |s: f64, e: f64, c: &str| Phone {
        start: s,
        end: e,
        code: c.into(),
    };
    (
        vec![p(0.0, 0.5, "_"), p(0.5, 0.8, code), p(0.8, 1.3, "_")],
        1.3,
    )
}

pub fn run(a: EvaluateArgs) -> Result<()> {
    match a.what {
        What::Stimuli {
            output,
            seed,
            repeats,
            size,
            face,
        } => stimuli(output, seed, repeats, size, face),
        What::Score {
            key,
            responses,
            output,
        } => score(&key, &responses, &output),
        What::Model {
            noise,
            trials,
            seed,
            output,
            library,
            face,
        } => model(noise, trials, seed, &output, library, face),
    }
}

fn stimuli(
    output: PathBuf,
    seed: u64,
    repeats: usize,
    size: (u32, u32),
    face_args: FaceArgs,
) -> Result<()> {
    let (face, rig) = face_args.load()?;
    let lib = LibraryArgs::default().load(&rig)?;
    let co = Coarticulation::embedded();
    let tl = Library {
        visemes: &lib.visemes,
        rules: &lib.rules,
        inventory: Inventory::dectalk(),
        coarticulation: &co,
    };
    let t2 = table2();
    let mut order: Vec<String> = t2
        .class
        .keys()
        .flat_map(|k| std::iter::repeat_n(k.clone(), repeats.max(1)))
        .collect();
    let mut rng = oris_speech::timeline::rng::Rng::new(seed);
    for i in (1..order.len()).rev() {
        let j = (rng.uniform() * (i + 1) as f64) as usize;
        order.swap(i, j.min(i));
    }
    std::fs::create_dir_all(&output)
        .map_err(|e| input_error(format!("{}: cannot create: {e}", output.display())))?;
    let field = PoseField::new(&face, &rig);
    let camera = crate::pose_cmd::framed_camera(
        &face,
        oris_render::View::Front,
        size.0 as f32 / size.1 as f32,
        "face",
    )?;
    let ropts = oris_render::RenderOptions::new(size.0, size.1);
    let mut key = String::from("stimulus,class,phoneme,example\n");
    let job = crate::video::Job {
        face: &face,
        rig: &rig,
        field: &field,
        camera: &camera,
        ropts: &ropts,
        audio: None,
        audio_path: None,
        quiet: true,
        quality: crate::video::Quality::default(),
    };
    for (n, class) in order.iter().enumerate() {
        let c = &t2.class[class];
        let (phones, d) = utterance(&c.stimulus);
        let opts = test_options(d, seed);
        let anim = animate(&rig, &tl, &phones, &[], &opts).map_err(input_error)?;
        let name = format!("stimulus_{:02}.mp4", n + 1);
        crate::video::write(&output.join(&name), &anim, &job)?;
        key += &format!("{name},{class},{},{}\n", c.stimulus, c.example);
    }
    crate::curves::write_atomic(&output.join("key.csv"), &key)?;
    let mut sheet = String::from("subject,stimulus,answer\n");
    for n in 0..order.len() {
        sheet += &format!("S1,stimulus_{:02}.mp4,\n", n + 1);
    }
    crate::curves::write_atomic(&output.join("responses.csv"), &sheet)?;
    let classes: Vec<String> = t2
        .class
        .iter()
        .map(|(k, c)| format!("{k}) /{}/ as in '{}'", c.phonemes.join(","), c.example))
        .collect();
    println!("{} stimuli in {}; answer with a class letter:\n  {}\nfill in responses.csv (one row per subject and stimulus), then: oris evaluate score --key {}/key.csv --responses {}/responses.csv", order.len(), output.display(), classes.join("\n  "), output.display(), output.display());
    Ok(())
}

fn read(path: &Path) -> Result<String> {
    std::fs::read_to_string(path)
        .map_err(|e| input_error(format!("{}: cannot read: {e}", path.display())))
}

fn score(key: &Path, responses: &Path, output: &Path) -> Result<()> {
    let t2 = table2();
    let classes: Vec<String> = t2.class.keys().cloned().collect();
    let mut truth: BTreeMap<String, String> = BTreeMap::new();
    for (i, line) in read(key)?.lines().enumerate().skip(1) {
        let f: Vec<&str> = line.split(',').map(str::trim).collect();
        if f.len() < 2 || !classes.iter().any(|c| c == f[1]) {
            return Err(input_error(format!(
                "{}:{}: expected stimulus,class with a class a..h",
                key.display(),
                i + 1
            )));
        }
        truth.insert(f[0].to_string(), f[1].to_string());
    }
    let mut counts = vec![vec![0usize; classes.len()]; classes.len()];
    for (i, line) in read(responses)?.lines().enumerate().skip(1) {
        let f: Vec<&str> = line.split(',').map(str::trim).collect();
        if f.len() < 3 || f[2].is_empty() {
            continue; // not answered
        }
        let shown = truth.get(f[1]).ok_or_else(|| {
            input_error(format!(
                "{}:{}: stimulus '{}' is not in the key",
                responses.display(),
                i + 1,
                f[1]
            ))
        })?;
        let answer = f[2].trim_end_matches(')').to_ascii_lowercase();
        let col = classes.iter().position(|c| *c == answer).ok_or_else(|| {
            input_error(format!(
                "{}:{}: answer '{}' is not a class a..h",
                responses.display(),
                i + 1,
                f[2]
            ))
        })?;
        let row = classes.iter().position(|c| c == shown).unwrap();
        counts[row][col] += 1;
    }
    write_matrix(&classes, &counts, output, "perceptual test")
}

fn model(
    noise: f64,
    trials: usize,
    seed: u64,
    output: &Path,
    library: LibraryArgs,
    face_args: FaceArgs,
) -> Result<()> {
    if !(noise.is_finite() && noise >= 0.0) || trials == 0 {
        return Err(input_error("--noise must be >= 0 and --trials at least 1"));
    }
    let (face, rig) = face_args.load()?;
    let lib = library.load(&rig)?;
    let co = Coarticulation::embedded();
    let tl = Library {
        visemes: &lib.visemes,
        rules: &lib.rules,
        inventory: Inventory::dectalk(),
        coarticulation: &co,
    };
    let field = PoseField::new(&face, &rig);
    let t2 = table2();
    let classes: Vec<String> = t2.class.keys().cloned().collect();
    // features of every class member at the centre of its utterance
    let mut members: Vec<(usize, Vec<f64>)> = Vec::new();
    for (ci, c) in t2.class.values().enumerate() {
        for code in &c.phonemes {
            let (phones, d) = utterance(code);
            let opts = test_options(d, seed);
            let pose = animate_at(&rig, &tl, &phones, &[], &opts, vec![0.65])
                .map_err(input_error)?
                .poses
                .remove(0);
            let r = measure_pose(&face, &rig, &field, &pose);
            let m = r.m;
            members.push((
                ci,
                vec![
                    m.lip_opening as f64,
                    m.lip_width as f64,
                    m.protrusion as f64,
                    r.upper_teeth as f64,
                    r.lower_teeth as f64,
                    m.tongue_tip.y as f64,
                    m.tongue_tip.z as f64,
                ],
            ));
        }
    }
    let dims = members[0].1.len();
    let sd: Vec<f64> = (0..dims)
        .map(|k| {
            let mean = members.iter().map(|m| m.1[k]).sum::<f64>() / members.len() as f64;
            (members.iter().map(|m| (m.1[k] - mean).powi(2)).sum::<f64>() / members.len() as f64)
                .sqrt()
                .max(1e-9)
        })
        .collect();
    let norm: Vec<(usize, Vec<f64>)> = members
        .iter()
        .map(|(c, f)| (*c, f.iter().zip(&sd).map(|(v, s)| v / s).collect()))
        .collect();
    let mut rng = oris_speech::timeline::rng::Rng::new(seed);
    let mut counts = vec![vec![0usize; classes.len()]; classes.len()];
    for (ci, _) in classes.iter().enumerate() {
        let own: Vec<&Vec<f64>> = norm.iter().filter(|m| m.0 == ci).map(|m| &m.1).collect();
        for t in 0..trials {
            let shown = own[t % own.len()];
            let seen: Vec<f64> = shown.iter().map(|v| v + noise * rng.normal()).collect();
            let best = norm
                .iter()
                .min_by(|a, b| {
                    let d = |m: &Vec<f64>| {
                        m.iter()
                            .zip(&seen)
                            .map(|(x, y)| (x - y).powi(2))
                            .sum::<f64>()
                    };
                    d(&a.1).total_cmp(&d(&b.1))
                })
                .unwrap();
            counts[ci][best.0] += 1;
        }
    }
    write_matrix(
        &classes,
        &counts,
        output,
        &format!("model observer, noise {noise} sd"),
    )
}

fn write_matrix(
    classes: &[String],
    counts: &[Vec<usize>],
    output: &std::path::Path,
    what: &str,
) -> Result<()> {
    let pct: Vec<Vec<f64>> = counts
        .iter()
        .map(|row| {
            let n = row.iter().sum::<usize>().max(1) as f64;
            row.iter().map(|&c| 100.0 * c as f64 / n).collect()
        })
        .collect();
    let mut csv = format!("shown\\answered,{}\n", classes.join(","));
    for (c, row) in classes.iter().zip(&pct) {
        csv += &format!(
            "{c},{}\n",
            row.iter()
                .map(|v| format!("{v:.1}"))
                .collect::<Vec<_>>()
                .join(",")
        );
    }
    let cell = 56.0;
    let size = cell * (classes.len() as f64 + 1.5);
    let mut svg = format!("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{size}\" height=\"{}\" font-family=\"sans-serif\" font-size=\"14\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n<text x=\"8\" y=\"18\">Confusion matrix ({what}): rows shown, columns answered; circle area = share</text>\n", size + 20.0);
    for (i, c) in classes.iter().enumerate() {
        let x = cell * (i as f64 + 1.5);
        svg += &format!("<text x=\"{x:.0}\" y=\"{:.0}\" text-anchor=\"middle\">{c}</text>\n<text x=\"{:.0}\" y=\"{:.0}\" text-anchor=\"middle\">{c}</text>\n", cell * 0.9, cell * 0.6, x + 5.0);
    }
    for (r, row) in pct.iter().enumerate() {
        for (c, v) in row.iter().enumerate() {
            let (x, y) = (cell * (c as f64 + 1.5), cell * (r as f64 + 1.5));
            let radius = (v / 100.0).sqrt() * cell * 0.45;
            if *v > 0.0 {
                svg += &format!("<circle cx=\"{x:.1}\" cy=\"{y:.1}\" r=\"{radius:.1}\" fill=\"#8aa9d6\" stroke=\"#2c5aa0\"/>\n");
            }
            if r == c {
                svg += &format!("<path d=\"M{:.1},{:.1}l10,10m0,-10l-10,10\" stroke=\"black\" stroke-width=\"2\"/>\n", x - 5.0, y - 5.0);
            }
        }
    }
    svg += "</svg>\n";
    let stem = output.display().to_string();
    crate::curves::write_atomic(&PathBuf::from(format!("{stem}.csv")), &csv)?;
    crate::curves::write_atomic(&PathBuf::from(format!("{stem}.svg")), &svg)?;
    println!("{csv}");
    let correct: Vec<String> = classes
        .iter()
        .zip(&pct)
        .enumerate()
        .map(|(i, (c, row))| format!("{c} {:.0}%", row[i]))
        .collect();
    println!(
        "recognised: {}  (wrote {stem}.csv, {stem}.svg)",
        correct.join(", ")
    );
    Ok(())
}
