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
    /// Render the test utterances, the answer key and a response sheet into a directory.
    Stimuli {
        #[arg(short, long, default_value = "stimuli")]
        output: PathBuf,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Repetitions of each class.
        #[arg(long, default_value_t = 2)]
        repeats: usize,
        #[arg(long, default_value = "640x480", value_parser = crate::character_args::parse_size)]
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

pub fn run(a: EvaluateArgs) -> Result<()> {
    match a.what {
        What::Stimuli {
            output,
            seed,
            repeats,
            size,
            face,
        } => {
            let character = crate::character_args::load(&face, &LibraryArgs::default())?;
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
    Ok(())
}
