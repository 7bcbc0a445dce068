//! The perceptual evaluation of Edge & Maddock section 3.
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

use crate::character::Character;
use crate::error::{write_atomic, Error, Result};
use crate::measure::measure_pose;
use crate::video::{VideoJob, VideoSettings};
use oris_speech::speech::Phone;
use oris_speech::timeline::{animate, animate_at, AnimationOptions, EyeOptions, Mode};
use oris_speech::viseme::BlendMode;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The most trials per class of the model observer (a million take about a minute).
pub const MAX_TRIALS: usize = 1_000_000;

/// The classes of the paper's Table 2 (embedded): phonemes, an example word, the stimulus.
pub const TABLE2: &str = include_str!("../assets/evaluation/table2.toml");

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

/// What [`stimuli`] wrote.
pub struct Stimuli {
    /// The folder.
    pub folder: PathBuf,
    /// Stimuli written (classes times repeats).
    pub count: usize,
    /// Each class as people are asked to answer it: "a) /p,b,m/ as in 'pat'".
    pub classes: Vec<String>,
}

/// Render the test utterances (`stimulus_NN.mp4`, a seeded random order, `repeats` of each
/// class), the answer key (`key.csv`) and a response sheet (`responses.csv`) into `folder`.
pub fn stimuli(
    character: &Character,
    folder: &Path,
    seed: u64,
    repeats: usize,
    settings: &VideoSettings,
    cancel: Option<&std::sync::atomic::AtomicBool>,
) -> Result<Stimuli> {
    all_or_nothing(folder, |written| {
        write_stimuli(character, folder, seed, repeats, settings, cancel, written)
    })
}

/// Run `write` (which lists every file it writes) into `folder`: on an error what it wrote
/// goes, and the folder too if this made it. The folder is created first.
pub(crate) fn all_or_nothing<T>(
    folder: &Path,
    write: impl FnOnce(&mut Vec<PathBuf>) -> Result<T>,
) -> Result<T> {
    let existed = folder.exists();
    let mut written: Vec<PathBuf> = Vec::new();
    let result = std::fs::create_dir_all(folder)
        .map_err(|e| Error::input(format!("{}: cannot create: {e}", folder.display())))
        .and_then(|_| write(&mut written));
    if result.is_err() {
        // all or nothing: what this run wrote goes, and the folder if it made it
        for p in &written {
            if p.is_dir() {
                let _ = std::fs::remove_dir_all(p);
            } else {
                let _ = std::fs::remove_file(p);
            }
        }
        if !existed {
            let _ = std::fs::remove_dir(folder);
        }
    }
    result
}

fn write_stimuli(
    character: &Character,
    folder: &Path,
    seed: u64,
    repeats: usize,
    settings: &VideoSettings,
    cancel: Option<&std::sync::atomic::AtomicBool>,
    written: &mut Vec<PathBuf>,
) -> Result<Stimuli> {
    let (rig, tl) = (&character.rig, character.timeline_library());
    let t2 = table2();
    let mut order: Vec<String> = t2
        .class
        .keys()
        .flat_map(|k| std::iter::repeat(k.clone()).take(repeats.max(1)))
        .collect();
    let mut rng = oris_speech::timeline::rng::Rng::new(seed);
    for i in (1..order.len()).rev() {
        let j = (rng.uniform() * (i + 1) as f64) as usize;
        order.swap(i, j.min(i));
    }
    let mut key = String::from("stimulus,class,phoneme,example\n");
    let mut job = VideoJob::new(character, settings);
    if let Some(flag) = cancel {
        job = job.cancel_on(flag);
    }
    for (n, class) in order.iter().enumerate() {
        let c = &t2.class[class];
        let (phones, d) = utterance(&c.stimulus);
        let opts = test_options(d, seed);
        let anim = animate(rig, &tl, &phones, &[], &opts)?;
        let name = format!("stimulus_{:02}.mp4", n + 1);
        let report = job.write(&folder.join(&name), &anim, None, &mut |_| {})?;
        written.push(report.output);
        key += &format!("{name},{class},{},{}\n", c.stimulus, c.example);
    }
    write_atomic(&folder.join("key.csv"), key.as_bytes())?;
    written.push(folder.join("key.csv"));
    let mut sheet = String::from("subject,stimulus,answer\n");
    for n in 0..order.len() {
        sheet += &format!("S1,stimulus_{:02}.mp4,\n", n + 1);
    }
    write_atomic(&folder.join("responses.csv"), sheet.as_bytes())?;
    written.push(folder.join("responses.csv"));
    let classes: Vec<String> = t2
        .class
        .iter()
        .map(|(k, c)| format!("{k}) /{}/ as in '{}'", c.phonemes.join(","), c.example))
        .collect();
    Ok(Stimuli {
        folder: folder.to_path_buf(),
        count: order.len(),
        classes,
    })
}

use crate::character::read;

/// The confusion matrix of people's answers: `key` (stimulus,class...) and `responses`
/// (subject,stimulus,answer[,same]; unanswered rows are skipped). The classes are those of
/// `classes.txt` beside the key when there is one (the emotion test,
/// [`crate::evaluate_emotions`]), else the paper's Table 2 (a..h). Where the key names a
/// photograph (its fifth column) and the subject answered `same` (yes or no), the answers
/// are tallied per emotion shown, for matching and for different photographs.
pub fn score(key: &Path, responses: &Path) -> Result<Confusion> {
    let listed = key.with_file_name("classes.txt");
    let (classes, what, expected): (Vec<String>, String, String) = if listed.is_file() {
        let classes: Vec<String> = read(&listed)?
            .lines()
            .map(str::trim)
            .filter(|l| !l.is_empty())
            .map(str::to_string)
            .collect();
        if classes.len() < 2 {
            return Err(Error::input(format!(
                "{}: needs at least two classes, one a line",
                listed.display()
            )));
        }
        let expected = format!("one of {} (from {})", classes.join(", "), listed.display());
        (classes, "emotion test".into(), expected)
    } else {
        let classes: Vec<String> = table2().class.keys().cloned().collect();
        (classes, "perceptual test".into(), "a class a..h".into())
    };
    let mut truth: BTreeMap<String, (String, Option<String>)> = BTreeMap::new();
    for (i, line) in read(key)?.lines().enumerate().skip(1) {
        let f: Vec<&str> = line.split(',').map(str::trim).collect();
        if f.len() < 2 || !classes.iter().any(|c| c == f[1]) {
            return Err(Error::input(format!(
                "{}:{}: expected stimulus,class with {expected}",
                key.display(),
                i + 1
            )));
        }
        let photo = f.get(4).filter(|p| !p.is_empty()).map(|p| p.to_string());
        if let Some(p) = &photo {
            if !classes.contains(p) {
                return Err(Error::input(format!(
                    "{}:{}: the photograph's class '{p}' is not {expected}",
                    key.display(),
                    i + 1
                )));
            }
        }
        truth.insert(f[0].to_string(), (f[1].to_string(), photo));
    }
    let mut counts = vec![vec![0usize; classes.len()]; classes.len()];
    let mut same = vec![SameAnswers::default(); classes.len()];
    for (i, line) in read(responses)?.lines().enumerate().skip(1) {
        let f: Vec<&str> = line.split(',').map(str::trim).collect();
        let at = |what: &str| format!("{}:{}: {what}", responses.display(), i + 1);
        let Some((shown, photo)) = f.get(1).and_then(|s| truth.get(*s)) else {
            if f.iter().skip(2).any(|a| !a.is_empty()) {
                return Err(Error::input(at(&format!(
                    "stimulus '{}' is not in the key",
                    f[1]
                ))));
            }
            continue;
        };
        let row = classes.iter().position(|c| c == shown).unwrap();
        if let Some(answer) = f.get(2).filter(|a| !a.is_empty()) {
            let answer = answer.trim_end_matches(')').to_ascii_lowercase();
            let col = classes
                .iter()
                .position(|c| *c == answer)
                .ok_or_else(|| Error::input(at(&format!("answer '{}' is not {expected}", f[2]))))?;
            counts[row][col] += 1;
        }
        if let Some(said) = f.get(3).filter(|a| !a.is_empty()) {
            let Some(photo) = photo else {
                return Err(Error::input(at(&format!(
                    "'same' answered for {}, which has no photograph",
                    f[1]
                ))));
            };
            let yes = match said.to_ascii_lowercase().as_str() {
                "yes" | "y" => true,
                "no" | "n" => false,
                other => {
                    return Err(Error::input(at(&format!(
                        "same must be yes or no, found '{other}'"
                    ))))
                }
            };
            let tally = &mut same[row];
            if photo == shown {
                tally.matching += 1;
                tally.matching_yes += yes as usize;
            } else {
                tally.different += 1;
                tally.different_yes += yes as usize;
            }
        }
    }
    Ok(Confusion {
        classes,
        counts,
        what,
        same,
    })
}

/// How often people said a photograph showed the same expression as the render, for one
/// emotion shown: with the photograph of that emotion, and with another's.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SameAnswers {
    /// Answers beside the matching photograph...
    pub matching: usize,
    /// ...of which "yes".
    pub matching_yes: usize,
    /// Answers beside another emotion's photograph...
    pub different: usize,
    /// ...of which "yes".
    pub different_yes: usize,
}

/// The confusion matrix of a model observer: the measured mouth (lip opening, width,
/// protrusion, visible teeth, tongue tip) at the centre of each class member's utterance,
/// observed `trials` times per class with Gaussian noise (`noise` standard deviations of
/// each feature across the members) and classified to the nearest member.
pub fn model_observer(
    character: &Character,
    noise: f64,
    trials: usize,
    seed: u64,
) -> Result<Confusion> {
    if !(noise.is_finite() && noise >= 0.0) || trials == 0 || trials > MAX_TRIALS {
        return Err(Error::input(format!(
            "--noise must be >= 0 and --trials 1 to {MAX_TRIALS}"
        )));
    }
    let (rig, tl) = (&character.rig, character.timeline_library());
    let t2 = table2();
    let classes: Vec<String> = t2.class.keys().cloned().collect();
    // features of every class member at the centre of its utterance
    let mut members: Vec<(usize, Vec<f64>)> = Vec::new();
    for (ci, c) in t2.class.values().enumerate() {
        for code in &c.phonemes {
            let (phones, d) = utterance(code);
            let opts = test_options(d, seed);
            let pose = animate_at(rig, &tl, &phones, &[], &opts, vec![0.65])?
                .poses
                .remove(0);
            let r = measure_pose(character, &pose);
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
    let classes_len = classes.len();
    Ok(Confusion {
        classes,
        counts,
        what: format!("model observer, noise {noise} sd"),
        same: vec![SameAnswers::default(); classes_len],
    })
}

/// A confusion matrix: rows the class shown, columns the class answered.
#[derive(Clone, Debug, PartialEq)]
pub struct Confusion {
    /// Class letters (a..h).
    pub classes: Vec<String>,
    /// Answers per (shown, answered) pair.
    pub counts: Vec<Vec<usize>>,
    /// Whose answers (for the plot's title).
    pub what: String,
    /// Per class shown, the "same expression?" answers beside photographs (all zero when
    /// none were asked).
    pub same: Vec<SameAnswers>,
}

impl Confusion {
    /// Row percentages.
    pub fn percent(&self) -> Vec<Vec<f64>> {
        self.counts
            .iter()
            .map(|row| {
                let n = row.iter().sum::<usize>().max(1) as f64;
                row.iter().map(|&c| 100.0 * c as f64 / n).collect()
            })
            .collect()
    }

    /// The matrix as CSV (percent, one decimal) and as an SVG like the paper's figure 3
    /// (circle area = share, a cross on the correct cell).
    pub fn csv_and_svg(&self) -> (String, String) {
        let (classes, what) = (&self.classes, &self.what);
        let pct = self.percent();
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
        // Room for the labels: a cell for letters (the viseme test's a..h); for names (the
        // emotion test's) as much as the longest needs, the column names slanted.
        let longest = classes.iter().map(|c| c.chars().count()).max().unwrap_or(1) as f64;
        let named = longest > 2.0;
        let (left, top) = if named {
            (7.5 * longest + 16.0, 5.5 * longest + 40.0)
        } else {
            (cell, cell)
        };
        let n = classes.len() as f64;
        let (width, height) = (left + cell * (n + 0.5), top + cell * (n + 0.5));
        let mut svg = format!("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{:.0}\" height=\"{:.0}\" font-family=\"sans-serif\" font-size=\"14\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n<text x=\"8\" y=\"18\">Confusion matrix ({what}): rows shown, columns answered; circle area = share</text>\n", width.max(560.0), height + 20.0);
        let centre = |i: usize| {
            (
                left + cell * (i as f64 + 0.5),
                top + cell * (i as f64 + 0.5),
            )
        };
        for (i, c) in classes.iter().enumerate() {
            let (x, y) = centre(i);
            svg += &if named {
                format!("<text x=\"{x:.0}\" y=\"{:.0}\" transform=\"rotate(-45 {x:.0} {:.0})\">{c}</text>\n<text x=\"{:.0}\" y=\"{:.0}\" text-anchor=\"end\">{c}</text>\n", top - 8.0, top - 8.0, left - 10.0, y + 5.0)
            } else {
                format!("<text x=\"{x:.0}\" y=\"{:.0}\" text-anchor=\"middle\">{c}</text>\n<text x=\"{:.0}\" y=\"{:.0}\" text-anchor=\"middle\">{c}</text>\n", cell * 0.9, cell * 0.6, y + 5.0)
            };
        }
        for (r, row) in pct.iter().enumerate() {
            for (c, v) in row.iter().enumerate() {
                let (x, y) = (centre(c).0, centre(r).1);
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
        (csv, svg)
    }

    /// Write STEM.csv and STEM.svg.
    pub fn write(&self, stem: &Path) -> Result<()> {
        let (csv, svg) = self.csv_and_svg();
        let stem = stem.display().to_string();
        write_atomic(&PathBuf::from(format!("{stem}.csv")), csv.as_bytes())?;
        write_atomic(&PathBuf::from(format!("{stem}.svg")), svg.as_bytes())
    }

    /// The share recognised per class: "a 100%, b 95%, ...".
    pub fn recognised(&self) -> String {
        let (classes, pct) = (&self.classes, self.percent());
        let correct: Vec<String> = classes
            .iter()
            .zip(&pct)
            .enumerate()
            .map(|(i, (c, row))| format!("{c} {:.0}%", row[i]))
            .collect();
        correct.join(", ")
    }

    /// The "same expression?" answers per class shown, where any were given: "happiness:
    /// same for 9 of 10 matching photographs, 1 of 10 different".
    pub fn same_answers(&self) -> Vec<String> {
        self.classes
            .iter()
            .zip(&self.same)
            .filter(|(_, s)| s.matching + s.different > 0)
            .map(|(c, s)| {
                format!(
                    "{c}: same for {} of {} matching photographs, {} of {} different",
                    s.matching_yes, s.matching, s.different_yes, s.different
                )
            })
            .collect()
    }
}
