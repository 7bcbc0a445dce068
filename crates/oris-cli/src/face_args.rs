//! Loading the face and rig a command works on: the embedded defaults, or user files.

use crate::input_error;
use anyhow::{Context, Result};
use clap::Args;
use oris_face::description::FaceDescription;
use oris_face::rig::RigSpec;
use oris_face::{Face, Rig};
use oris_mesh::TriMesh;
use std::path::PathBuf;

#[derive(Args, Clone, Debug, Default)]
pub struct FaceArgs {
    /// A face mesh (Wavefront OBJ) instead of the embedded MediaPipe canonical face; needs --description.
    #[arg(long, requires = "description")]
    pub face: Option<PathBuf>,
    /// The face description (landmarks, openings, preparation) for --face.
    #[arg(long)]
    pub description: Option<PathBuf>,
    /// A rig file (TOML) instead of the embedded default rig.
    #[arg(long)]
    pub rig: Option<PathBuf>,
}

fn read(path: &PathBuf) -> Result<String> {
    std::fs::read_to_string(path)
        .map_err(|e| input_error(format!("{}: cannot read: {e}", path.display())))
}

impl FaceArgs {
    pub fn load(&self) -> Result<(Face, Rig)> {
        let face = match (&self.face, &self.description) {
            (Some(obj), Some(desc)) => {
                let mesh = TriMesh::from_obj(&read(obj)?, &obj.display().to_string())
                    .map_err(|e| input_error(e.to_string()))?;
                let d = FaceDescription::parse(
                    &read(desc)?,
                    &desc.display().to_string(),
                    mesh.positions.len(),
                )
                .map_err(|e| input_error(e.to_string()))?;
                Face::prepare(mesh, &d)
                    .map_err(|e| input_error(format!("{}: {e}", obj.display())))?
            }
            (None, Some(_)) => return Err(input_error("--description needs --face")),
            _ => Face::canonical(),
        };
        let rig = match &self.rig {
            Some(path) => {
                let name = path.display().to_string();
                RigSpec::parse(&read(path)?, &name)
                    .and_then(|s| s.bind(&face, &name))
                    .map_err(|e| input_error(e.to_string()))?
            }
            // the embedded rig names landmarks a user's face description may lack
            None => RigSpec::parse(oris_face::rig::DEFAULT_RIG, "<embedded default rig>")
                .and_then(|s| s.bind(&face, "the embedded default rig"))
                .map_err(|e| {
                    let desc = self
                        .description
                        .as_ref()
                        .map(|d| d.display().to_string())
                        .unwrap_or_default();
                    input_error(format!(
                        "{e} (the face description {desc} must name it, or give --rig)"
                    ))
                })?,
        };
        Ok((face, rig))
    }
}

/// Parse `WIDTHxHEIGHT`.
pub fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("'{s}' is not WIDTHxHEIGHT"))?;
    let w: u32 = w
        .trim()
        .parse()
        .map_err(|_| format!("bad width in '{s}'"))?;
    let h: u32 = h
        .trim()
        .parse()
        .map_err(|_| format!("bad height in '{s}'"))?;
    if !(16..=8192).contains(&w) || !(16..=8192).contains(&h) {
        return Err(format!(
            "size '{s}' must be between 16 and 8192 pixels on each side"
        ));
    }
    Ok((w, h))
}

/// Write a PNG without leaving a partial file, naming the path on failure.
pub fn write_png(img: &image::RgbImage, path: &std::path::Path) -> Result<()> {
    oris_render::write_png_atomic(img, path)
        .with_context(|| format!("{}: cannot write", path.display()))
}
