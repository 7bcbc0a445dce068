//! `oris sheet`: labelled contact sheets. `muscles`: every muscle and the jaw at full
//! contraction, and neutral; `controls`: also eyelids, tongue and gaze; `emotions`: the
//! emotions at full intensity (the paper's figure 4); `visemes`: every viseme (figure 5;
//! glides at both ends); `blend EMOTION VISEME`: the emotion, the viseme, and their weighted
//! and speech-aware blends (figure 6).

use crate::face_args::{write_png, FaceArgs};
use crate::input_error;
use crate::measure_cmd::viseme_poses;
use crate::pose_cmd::{framed_camera, parse_view};
use crate::posture_args::LibraryArgs;
use anyhow::Result;
use clap::Args;
use oris_face::rig::ControlKind;
use oris_speech::viseme::{blend, BlendMode};
use oris_face::{Pose, PoseField};
use oris_render::{contact_sheet, render, RenderOptions};
use std::path::PathBuf;

#[derive(Args)]
pub struct SheetArgs {
    /// muscles, controls, emotions, visemes, or blend (then EMOTION VISEME).
    pub what: String,
    /// For `blend`: the emotion and the viseme.
    pub args: Vec<String>,
    #[arg(long, default_value = "front")]
    pub view: String,
    /// Tile size in pixels (square).
    #[arg(long, default_value_t = 320)]
    pub tile: u32,
    /// face or mouth (a close-up of the lips).
    #[arg(long, default_value = "face")]
    pub frame: String,
    /// Tiles per row.
    #[arg(long, default_value_t = 6)]
    pub columns: u32,
    #[arg(short, long, default_value = "sheet.png")]
    pub output: PathBuf,
    #[command(flatten)]
    pub library: LibraryArgs,
    #[command(flatten)]
    pub face: FaceArgs,
}

pub fn run(a: SheetArgs) -> Result<()> {
    let view = parse_view(&a.view)?;
    if !(64..=2048).contains(&a.tile) || !(1..=20).contains(&a.columns) {
        return Err(input_error("--tile must be 64..2048 and --columns 1..20"));
    }
    let (face, rig) = a.face.load()?;
    let lib = a.library.load(&rig)?;
    let neutral = Pose::neutral(&rig);
    // the tongue is only seen with the mouth open: its tiles open the jaw halfway
    let jaw = rig.control("jaw");
    let with = |i: usize, v: f32| {
        let mut p = neutral.clone();
        p.values[i] = v;
        if let (ControlKind::Tongue(_), Some(j)) = (rig.controls[i].kind, jaw) {
            p.values[j] = 0.5;
        }
        p
    };
    let mut poses: Vec<(String, Pose)> = vec![];
    let title;
    match a.what.as_str() {
        "muscles" | "controls" => {
            let all = a.what == "controls";
            poses.push(("neutral".into(), neutral.clone()));
            for (i, c) in rig.controls.iter().enumerate() {
                let muscle = matches!(
                    c.kind,
                    ControlKind::Linear(_) | ControlKind::Sphincter | ControlKind::Jaw
                );
                if !muscle && !all {
                    continue;
                }
                if c.min < 0.0 {
                    poses.push((format!("{} {}", c.name, c.min), with(i, c.min)));
                    poses.push((format!("{} +{}", c.name, c.max), with(i, c.max)));
                } else {
                    poses.push((c.name.clone(), with(i, c.max)));
                }
            }
            title = format!(
                "oris: {} at full contraction",
                if all {
                    "every control"
                } else {
                    "the 25 muscles and the jaw"
                }
            );
        }
        "emotions" => {
            for e in lib.expressions.emotions.values() {
                poses.push((e.name.clone(), e.posture.to_pose(&rig)));
            }
            title = "oris: emotions at full intensity (Edge & Maddock fig. 4)".into();
        }
        "visemes" => {
            poses = viseme_poses(&rig, &lib);
            title =
                "oris: visemes, DECtalk codes; CODE> is the end of a diphthong's glide (fig. 5)"
                    .into();
        }
        "blend" => {
            let [emotion, code] = a.args.as_slice() else {
                return Err(input_error(
                    "usage: oris sheet blend EMOTION VISEME (e.g. happiness aa)",
                ));
            };
            let e = lib.expressions.emotion(emotion, 1.0).map_err(input_error)?;
            let v = lib
                .visemes
                .get(code)
                .ok_or_else(|| input_error(format!("unknown viseme '{code}'")))?;
            let keep = v.keep.as_ref().and_then(|k| lib.rules.keep.get(k));
            poses.push((emotion.clone(), e.to_pose(&rig)));
            poses.push((format!("/{code}/"), v.at(0.0).to_pose(&rig)));
            for w in [0.5, 1.0] {
                poses.push((
                    format!("weighted {w}+1"),
                    blend(&rig, &e, w, &v.at(0.0), 1.0, keep, BlendMode::Weighted),
                ));
                poses.push((
                    format!("speech-aware {w}+1"),
                    blend(&rig, &e, w, &v.at(0.0), 1.0, keep, BlendMode::SpeechAware),
                ));
            }
            title =
                format!("oris: {emotion} with /{code}/, weighted and speech-aware blends (fig. 6)");
        }
        other => {
            return Err(input_error(format!(
                "unknown sheet '{other}': choose muscles, controls, emotions, visemes or blend"
            )))
        }
    }
    let field = PoseField::new(&face, &rig);
    let opts = RenderOptions::new(a.tile, a.tile);
    let camera = framed_camera(&face, view, 1.0, &a.frame)?;
    let tiles: Vec<_> = poses
        .iter()
        .map(|(label, p)| {
            (
                render(&face.mesh, &field.evaluate(&rig, p), &camera, &opts),
                label.clone(),
            )
        })
        .collect();
    let sheet = contact_sheet(
        &tiles,
        a.columns,
        Some(&format!("{title} ({} view)", view.name())),
    );
    write_png(&sheet, &a.output)?;
    println!("{}", a.output.display());
    Ok(())
}
