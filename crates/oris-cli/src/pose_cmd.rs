//! `oris pose`: one posed face to a PNG.

use crate::face_args::{parse_size, write_png, FaceArgs};
use crate::input_error;
use crate::posture_args::{LibraryArgs, PostureArgs};
use anyhow::Result;
use clap::Args;
use oris_face::{Face, PoseField};
use oris_render::{render, Camera, RenderOptions, View};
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

pub fn parse_view(s: &str) -> Result<View> {
    s.parse::<View>().map_err(|e| input_error(e.to_string()))
}

/// The camera every render of a face uses for a view: framed on the rest skin.
pub fn camera_for(face: &Face, view: View, aspect: f32) -> Camera {
    Camera::preset(view, face.skin_bounds, aspect)
}

/// What a render is framed on: the whole face, or the mouth (for visemes).
pub fn framed_camera(face: &Face, view: View, aspect: f32, frame: &str) -> Result<Camera> {
    match frame {
        "face" => Ok(camera_for(face, view, aspect)),
        "mouth" => {
            let p = &face.mesh.positions;
            let lips: Vec<glam::Vec3> = face
                .mesh
                .triangles
                .iter()
                .zip(&face.mesh.materials)
                .filter(|(_, m)| **m == oris_mesh::Material::Lips)
                .flat_map(|(t, _)| t.iter().map(|&i| p[i as usize]))
                .collect();
            let (lo, hi) = oris_mesh::bounds_of(&lips);
            let grow = glam::Vec3::new(0.35, 0.9, 0.2) * (hi - lo).x;
            Ok(Camera::preset(view, (lo - grow, hi + grow), aspect))
        }
        other => Err(input_error(format!(
            "unknown --frame '{other}': choose face or mouth"
        ))),
    }
}

pub fn run(a: PoseArgs) -> Result<()> {
    let view = parse_view(&a.view)?;
    let (face, rig) = a.face.load()?;
    let lib = a.library.load(&rig)?;
    let pose = a.posture.pose(&rig, &lib)?;
    let field = PoseField::new(&face, &rig);
    let positions = field.evaluate(&rig, &pose);
    let opts = RenderOptions::new(a.size.0, a.size.1);
    let img = render(
        &face.mesh,
        &positions,
        &framed_camera(&face, view, opts.aspect(), &a.frame)?,
        &opts,
    );
    write_png(&img, &a.output)?;
    println!("{}", a.output.display());
    Ok(())
}
