//! `oris measure`: lip opening, width, protrusion, jaw angle, visible teeth and tongue tip of
//! a posture (or of every viseme), in face-relative units (see `oris::measure`).

use crate::character_args::{FaceArgs, LibraryArgs};
use crate::posture_args::PostureArgs;
use anyhow::Result;
use clap::Args;
use oris::measure::{format_rows, measure_pose, viseme_poses, Row};

#[derive(Args)]
pub struct MeasureArgs {
    #[command(flatten)]
    pub posture: PostureArgs,
    /// Measure every viseme of the table instead (diphthongs at the start and end of the glide).
    #[arg(long)]
    pub all_visemes: bool,
    /// table, csv or json.
    #[arg(long, default_value = "table")]
    pub format: String,
    #[command(flatten)]
    pub library: LibraryArgs,
    #[command(flatten)]
    pub face: FaceArgs,
}

pub fn run(a: MeasureArgs) -> Result<()> {
    let character = crate::character_args::load(&a.face, &a.library)?;
    let poses = if a.all_visemes {
        viseme_poses(&character.rig, &character.visemes)
    } else {
        vec![("posture".to_string(), a.posture.pose(&character)?)]
    };
    let rows: Vec<(String, Row)> = poses
        .iter()
        .map(|(n, p)| (n.clone(), measure_pose(&character, p)))
        .collect();
    out!("{}", format_rows(&rows, &a.format, character.face.height)?);
    Ok(())
}
