//! `oris sheet muscles`: one labelled tile per muscle at full contraction, plus neutral.

use crate::face_args::{write_png, FaceArgs};
use crate::input_error;
use crate::pose_cmd::{camera_for, parse_view};
use anyhow::Result;
use clap::Args;
use oris_core::rig::ControlKind;
use oris_core::{Pose, PoseField};
use oris_render::{contact_sheet, render, RenderOptions};
use std::path::PathBuf;

#[derive(Args)]
pub struct SheetArgs {
    /// What to show: `muscles` (every muscle and the jaw at full contraction), or `controls`
    /// (also the eyelids and gaze).
    pub what: String,
    #[arg(long, default_value = "front")]
    pub view: String,
    /// Tile size in pixels (square).
    #[arg(long, default_value_t = 320)]
    pub tile: u32,
    #[arg(short, long, default_value = "sheet.png")]
    pub output: PathBuf,
    #[command(flatten)]
    pub face: FaceArgs,
}

pub fn run(a: SheetArgs) -> Result<()> {
    let view = parse_view(&a.view)?;
    if !(64..=2048).contains(&a.tile) {
        return Err(input_error(format!(
            "--tile {} must be between 64 and 2048",
            a.tile
        )));
    }
    let with_eyes = match a.what.as_str() {
        "muscles" => false,
        "controls" => true,
        other => {
            return Err(input_error(format!(
                "unknown sheet '{other}': choose muscles or controls"
            )))
        }
    };
    let (face, rig) = a.face.load()?;
    let field = PoseField::new(&face, &rig);
    let opts = RenderOptions::new(a.tile, a.tile);
    let camera = camera_for(&face, view, 1.0);
    let mut tiles = Vec::new();
    let neutral = Pose::neutral(&rig);
    tiles.push((
        render(&face.mesh, &field.evaluate(&rig, &neutral), &camera, &opts),
        "neutral".to_string(),
    ));
    for (i, c) in rig.controls.iter().enumerate() {
        let is_muscle = matches!(
            c.kind,
            ControlKind::Linear(_) | ControlKind::Sphincter | ControlKind::Jaw
        );
        if !is_muscle && !with_eyes {
            continue;
        }
        let values: Vec<(f32, String)> = if c.min < 0.0 {
            vec![
                (c.min, format!("{} {}", c.name, c.min)),
                (c.max, format!("{} {}", c.name, c.max)),
            ]
        } else {
            vec![(c.max, c.name.clone())]
        };
        for (v, label) in values {
            let mut pose = neutral.clone();
            pose.values[i] = v;
            tiles.push((
                render(&face.mesh, &field.evaluate(&rig, &pose), &camera, &opts),
                label,
            ));
        }
    }
    let title = format!(
        "oris: {} at full contraction ({} view)",
        if with_eyes {
            "every control"
        } else {
            "25 muscles and the jaw"
        },
        view.name()
    );
    let sheet = contact_sheet(&tiles, 6, Some(&title));
    write_png(&sheet, &a.output)?;
    println!("{}", a.output.display());
    Ok(())
}
