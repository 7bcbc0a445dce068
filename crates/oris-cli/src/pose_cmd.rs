//! `oris pose`: one posed face to a PNG.

use crate::character_args::{parse_size, parse_view, FaceArgs, LibraryArgs};
use crate::posture_args::PostureArgs;
use anyhow::Result;
use clap::Args;
use oris::render::{render, RenderOptions};
use std::path::PathBuf;

#[derive(Args)]
pub struct PoseArgs {
    #[command(flatten)]
    pub posture: PostureArgs,
    #[command(flatten)]
    pub library: LibraryArgs,
    /// front, three-quarter or profile.
    #[arg(long, default_value = "front")]
    pub view: String,
    /// Image size, WIDTHxHEIGHT.
    #[arg(long, default_value = "768x768", value_parser = parse_size)]
    pub size: (u32, u32),
    /// face or mouth (a close-up of the lips).
    #[arg(long, default_value = "face")]
    pub frame: String,
    /// Output PNG.
    #[arg(short, long, default_value = "pose.png")]
    pub output: PathBuf,
    #[command(flatten)]
    pub face: FaceArgs,
}

pub fn run(a: PoseArgs) -> Result<()> {
    let view = parse_view(&a.view)?;
    let framing: oris::Framing = a.frame.parse()?;
    let character = crate::character_args::load(&a.face, &a.library)?;
    let pose = a.posture.pose(&character)?;
    let positions = character.field.evaluate(&character.rig, &pose);
    let opts = RenderOptions::new(a.size.0, a.size.1);
    let camera = character.camera(view, opts.aspect(), framing);
    let img = render(&character.face.mesh, &positions, &camera, &opts);
    oris::write_png(&img, &a.output)?;
    outln!("{}", a.output.display());
    Ok(())
}
