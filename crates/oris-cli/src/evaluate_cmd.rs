//! `oris evaluate`: the perceptual evaluation of Edge & Maddock section 3 (see
//! `oris::evaluate`): stimuli for people, scoring their answers, or a model observer.

use crate::character_args::{FaceArgs, LibraryArgs};
use anyhow::Result;
use clap::{Args, Subcommand};
use oris::{Confusion, VideoSettings};
use std::path::PathBuf;

#[derive(Args)]
pub struct EvaluateArgs {
    #[command(subcommand)]
    pub what: What,
}

#[derive(Subcommand)]
pub enum What {
    /// Render the test's stimuli, the answer key and a response sheet into a directory:
    /// the paper's viseme test (videos), or an emotion recognition test (stills).
    Stimuli {
        #[arg(short, long, default_value = "stimuli")]
        output: PathBuf,
        /// visemes (the paper's Table 2 classes, as videos) or emotions (every emotion as a
        /// still, optionally beside a photograph).
        #[arg(long, default_value = "visemes", value_parser = ["visemes", "emotions"])]
        test: String,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Repetitions of each class (per view for emotions).
        #[arg(long, default_value_t = 2)]
        repeats: usize,
        #[arg(long, default_value = "640x480", value_parser = crate::character_args::parse_size)]
        size: (u32, u32),
        /// Emotions: their intensity, 0..1 [default: 1].
        #[arg(long)]
        intensity: Option<f32>,
        /// Emotions: the views, comma-separated (front, three-quarter, profile) [default:
        /// front].
        #[arg(long)]
        views: Option<String>,
        /// Emotions: a folder of photographs named after the emotions (happiness.jpg, ...);
        /// each still of an emotion with one is shown beside a photograph, matching on even
        /// repeats and another emotion's on odd ones.
        #[arg(long, value_name = "DIR")]
        photos: Option<PathBuf>,
        #[command(flatten)]
        library: LibraryArgs,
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

pub fn run(a: EvaluateArgs) -> Result<()> {
    match a.what {
        What::Stimuli {
            output,
            test,
            seed,
            repeats,
            size,
            intensity,
            views,
            photos,
            library,
            face,
        } => {
            let character = crate::character_args::load(&face, &library)?;
            if test != "emotions" && (intensity.is_some() || views.is_some() || photos.is_some()) {
                return Err(crate::input_error(
                    "--intensity, --views and --photos are for --test emotions",
                ));
            }
            if test == "emotions" {
                let intensity = intensity.unwrap_or(1.0);
                let views = views
                    .as_deref()
                    .unwrap_or("front")
                    .split(',')
                    .map(|v| crate::character_args::parse_view(v.trim()))
                    .collect::<Result<Vec<_>>>()?;
                let t = oris::evaluate_emotions::EmotionTest {
                    intensity,
                    views,
                    repeats,
                    seed,
                    size,
                    photos,
                };
                let (count, classes) =
                    oris::evaluate_emotions::emotion_stimuli(&character, &output, &t)?;
                let d = output.display();
                outln!("{count} stills in {d}; answer with one of: {}\nsee {d}/instructions.txt, fill in responses.csv, then: oris evaluate score --key {d}/key.csv --responses {d}/responses.csv", classes.join(", "));
                return Ok(());
            }
            let settings = VideoSettings {
                width: size.0,
                height: size.1,
                ..VideoSettings::default()
            };
            let s = oris::evaluate::stimuli(
                &character,
                &output,
                seed,
                repeats,
                &settings,
                Some(&crate::INTERRUPTED),
            )?;
            let d = s.folder.display();
            outln!("{} stimuli in {d}; answer with a class letter:\n  {}\nfill in responses.csv (one row per subject and stimulus), then: oris evaluate score --key {d}/key.csv --responses {d}/responses.csv", s.count, s.classes.join("\n  "));
            Ok(())
        }
        What::Score {
            key,
            responses,
            output,
        } => report(oris::evaluate::score(&key, &responses)?, &output),
        What::Model {
            noise,
            trials,
            seed,
            output,
            library,
            face,
        } => {
            let character = crate::character_args::load(&face, &library)?;
            report(
                oris::evaluate::model_observer(&character, noise, trials, seed)?,
                &output,
            )
        }
    }
}

fn report(m: Confusion, stem: &std::path::Path) -> Result<()> {
    m.write(stem)?;
    outln!("{}", m.csv_and_svg().0);
    let stem = stem.display();
    outln!(
        "recognised: {}  (wrote {stem}.csv, {stem}.svg)",
        m.recognised()
    );
    for line in m.same_answers() {
        outln!("{line}");
    }
    Ok(())
}
