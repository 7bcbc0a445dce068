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
    /// Measure the brows, eyes, cheeks and lips of every emotion and action unit instead
    /// (percent of the face height; eye aperture and each lip's red as shares of rest).
    #[arg(long)]
    pub expressions: bool,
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
    if a.expressions {
        let rows = oris::measure::expression_table(&character);
        if rows.is_empty() {
            return Err(crate::input_error(
                "this face's description lacks the brow, lid or cheek landmarks --expressions needs",
            ));
        }
        let header = oris::measure::EXPRESSION_HEADER;
        match a.format.as_str() {
            "csv" => {
                outln!("{}", header.join(","));
                for r in &rows {
                    outln!("{}", r.join(","));
                }
            }
            "table" => {
                outln!("Changes from rest in percent of the face height ({:.2} units); eye_aperture is the opening over its rest opening, red_upper and red_lower each lip's visible red at its centre over its rest height.", character.face.height);
                outln!(
                    "{}",
                    header
                        .iter()
                        .map(|h| format!("{h:>18}"))
                        .collect::<String>()
                );
                for r in &rows {
                    outln!(
                        "{}",
                        r.iter().map(|c| format!("{c:>18}")).collect::<String>()
                    );
                }
            }
            other => {
                return Err(crate::input_error(format!(
                    "--expressions: unknown --format '{other}': table or csv"
                )))
            }
        }
        return Ok(());
    }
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
