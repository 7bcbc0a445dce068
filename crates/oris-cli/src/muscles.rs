//! `oris muscles`: the rig's controls and what each does.

use crate::face_args::FaceArgs;
use anyhow::Result;
use clap::Args;
use oris_core::rig::ControlKind;

#[derive(Args)]
pub struct MusclesArgs {
    #[command(flatten)]
    pub face: FaceArgs,
}

pub fn run(a: MusclesArgs) -> Result<()> {
    let (_face, rig) = a.face.load()?;
    println!("{} muscles ({} linear, 1 sphincter) plus jaw rotation; eyelids and gaze beyond the paper.\n", rig.muscle_count(), rig.linear.len());
    println!(
        "{:<46} {:<10} {:<6} {:>6} {:>5}  does",
        "control", "kind", "lips", "range", "clamp"
    );
    for c in &rig.controls {
        let (kind, lips) = match c.kind {
            ControlKind::Linear(i) => ("linear", rig.linear[i].lips.name()),
            ControlKind::Sphincter => ("sphincter", "both"),
            ControlKind::Jaw => ("jaw", "-"),
            ControlKind::Eyelid(_) => ("eyelid", "-"),
            ControlKind::GazeYaw | ControlKind::GazePitch => ("gaze", "-"),
        };
        println!(
            "{:<46} {:<10} {:<6} {:>6} {:>5}  {}",
            c.name,
            kind,
            lips,
            format!("{}..{}", c.min, c.max),
            c.clamp,
            c.does
        );
    }
    Ok(())
}
