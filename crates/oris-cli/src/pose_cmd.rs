//! `oris pose`: one posed face to a PNG.

use crate::face_args::{parse_size, write_png, FaceArgs};
use crate::input_error;
use anyhow::Result;
use clap::Args;
use oris_core::{Face, Pose, PoseField, Rig};
use oris_render::{render, Camera, RenderOptions, View};
use std::path::PathBuf;

#[derive(Args)]
pub struct PoseArgs {
    /// A control and its value, NAME=VALUE (repeatable), e.g. zygomatic_major_left=0.8, jaw=0.5.
    #[arg(long = "muscle", short = 'm', value_name = "NAME=VALUE")]
    pub muscles: Vec<String>,
    /// front, three-quarter or profile.
    #[arg(long, default_value = "front")]
    pub view: String,
    /// Image size, WIDTHxHEIGHT.
    #[arg(long, default_value = "768x768", value_parser = parse_size)]
    pub size: (u32, u32),
    /// Output PNG.
    #[arg(short, long, default_value = "pose.png")]
    pub output: PathBuf,
    #[command(flatten)]
    pub face: FaceArgs,
}

/// Parse NAME=VALUE assignments into a pose.
pub fn parse_pose(rig: &Rig, items: &[String]) -> Result<Pose> {
    let mut pose = Pose::neutral(rig);
    for item in items {
        let (name, value) = item
            .split_once('=')
            .ok_or_else(|| input_error(format!("--muscle '{item}': expected NAME=VALUE")))?;
        let value: f32 = value
            .trim()
            .parse()
            .map_err(|_| input_error(format!("--muscle '{item}': '{value}' is not a number")))?;
        pose.set(rig, name.trim(), value)
            .map_err(|e| input_error(e.to_string()))?;
    }
    Ok(pose)
}

pub fn parse_view(s: &str) -> Result<View> {
    s.parse::<View>().map_err(|e| input_error(e.to_string()))
}

/// The camera every render of a face uses for a view: framed on the rest skin.
pub fn camera_for(face: &Face, view: View, aspect: f32) -> Camera {
    Camera::preset(view, face.skin_bounds, aspect)
}

pub fn run(a: PoseArgs) -> Result<()> {
    let view = parse_view(&a.view)?;
    let (face, rig) = a.face.load()?;
    let pose = parse_pose(&rig, &a.muscles)?;
    let field = PoseField::new(&face, &rig);
    let positions = field.evaluate(&rig, &pose);
    let opts = RenderOptions::new(a.size.0, a.size.1);
    let img = render(
        &face.mesh,
        &positions,
        &camera_for(&face, view, opts.aspect()),
        &opts,
    );
    write_png(&img, &a.output)?;
    println!("{}", a.output.display());
    Ok(())
}
