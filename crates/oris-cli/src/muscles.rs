//! `oris muscles`: the rig's controls and what each does.

use crate::character_args::{FaceArgs, LibraryArgs};
use anyhow::Result;
use clap::Args;
use oris::face::rig::ControlKind;

#[derive(Args)]
pub struct MusclesArgs {
    #[command(flatten)]
    pub face: FaceArgs,
}

pub fn run(a: MusclesArgs) -> Result<()> {
    let character = crate::character_args::load(&a.face, &LibraryArgs::default())?;
    let rig = &character.rig;
    let paper_linear = rig.linear.iter().filter(|m| !m.beyond_paper).count();
    let names = |keep: &dyn Fn(ControlKind) -> bool| -> Vec<&str> {
        rig.controls
            .iter()
            .filter(|c| keep(c.kind))
            .map(|c| c.name.as_str())
            .collect()
    };
    let beyond = names(&|k| matches!(k, ControlKind::Linear(i) if rig.linear[i].beyond_paper));
    let rings = names(&|k| matches!(k, ControlKind::Ring(_)));
    let margins = names(&|k| matches!(k, ControlKind::LipMargin(_)));
    let listed = |v: Vec<&str>, kind: &str| {
        if v.is_empty() {
            String::new()
        } else {
            format!("{} ({kind}), ", v.join(", "))
        }
    };
    outln!(
        "{} muscles ({} linear, 1 sphincter) plus jaw rotation; beyond the paper: {}{}{}eyelids, gaze and tongue.\n",
        rig.muscle_count(),
        paper_linear,
        listed(beyond, "linear*"),
        listed(rings, "ring*"),
        listed(margins, "lip margin*")
    );
    for b in &rig.bones {
        outln!("bone (beyond the paper): {}: {}\n", b.name, b.does);
    }
    if rig.skin_thickness > 0.0 {
        let flat: Vec<&str> = rig
            .controls
            .iter()
            .filter(|c| match c.kind {
                ControlKind::Linear(i) => rig.linear[i].bunching == 0.0,
                ControlKind::Ring(i) => rig.rings[i].bunching == 0.0,
                _ => false,
            })
            .map(|c| c.name.as_str())
            .collect();
        outln!(
            "skin (beyond the paper): {} cm of tissue bunches outward where a muscle squeezes it{}\n",
            rig.skin_thickness,
            if flat.is_empty() { String::new() } else { format!(" (not under {})", flat.join(", ")) }
        );
    }
    for f in &rig.folds {
        let run = match f.run {
            oris::face::folds::FoldRun::Parallel { .. } => "parallel",
            oris::face::folds::FoldRun::Radial { .. } => "fanning out",
        };
        outln!(
            "folds (beyond the paper, drawn): {}: {run}, creases {:.2} apart (face units): {}",
            f.name,
            f.spacing,
            f.does
        );
    }
    if !rig.folds.is_empty() {
        outln!();
    }
    outln!(
        "{:<46} {:<10} {:<6} {:>6} {:>5}  does",
        "control",
        "kind",
        "lips",
        "range",
        "clamp"
    );
    for c in &rig.controls {
        let (kind, lips) = match c.kind {
            ControlKind::Linear(i) if rig.linear[i].beyond_paper => {
                ("linear*", rig.linear[i].lips.name())
            }
            ControlKind::Linear(i) => ("linear", rig.linear[i].lips.name()),
            ControlKind::Sphincter => ("sphincter", "both"),
            ControlKind::Ring(_) => ("ring*", "-"),
            ControlKind::LipMargin(i) if rig.lip_margins[i].upper => ("margin*", "upper"),
            ControlKind::LipMargin(_) => ("margin*", "lower"),
            ControlKind::Jaw => ("jaw", "-"),
            ControlKind::Eyelid(_) => ("eyelid", "-"),
            ControlKind::Tongue(_) => ("tongue", "-"),
            ControlKind::GazeYaw | ControlKind::GazePitch => ("gaze", "-"),
        };
        outln!(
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

#[derive(Args)]
pub struct ExpressionsArgs {
    #[command(flatten)]
    pub library: LibraryArgs,
    #[command(flatten)]
    pub face: FaceArgs,
}

pub fn run_expressions(a: ExpressionsArgs) -> Result<()> {
    let lib = crate::character_args::load(&a.face, &a.library)?;
    outln!("Emotions (--emotion NAME[:intensity]):");
    for e in lib.expressions.emotions.values() {
        outln!(
            "  {:<12} AUs {}",
            e.name,
            if e.aus.is_empty() { "-" } else { &e.aus }
        );
    }
    outln!("\nAction units (--au CODE[:intensity], L/R prefix for one side):");
    for au in lib.expressions.aus.values() {
        let muscles: Vec<String> = au
            .posture
            .values
            .iter()
            .map(|(n, v)| format!("{n} {v}"))
            .collect();
        outln!("  AU{:<3} {:<22} {}", au.code, au.name, muscles.join(", "));
    }
    outln!("\nVisemes (--viseme CODE[:t]); glides have a start and an end:");
    for v in &lib.visemes.list {
        outln!(
            "  {:<6} {:<12} {}",
            v.code,
            v.keep.as_deref().unwrap_or("-"),
            if v.is_glide() { "glide" } else { "" }
        );
    }
    Ok(())
}
