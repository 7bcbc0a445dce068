//! The options every command shares: the face, rig and library files (embedded defaults
//! otherwise), and picture sizes.

use anyhow::Result;
use clap::Args;
use oris::{Character, CharacterFiles};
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

#[derive(Args, Clone, Debug, Default)]
pub struct LibraryArgs {
    /// Extra or replacement action units (TOML like assets/expressions/facs.toml).
    #[arg(long = "facs", value_name = "FILE")]
    pub facs_file: Option<PathBuf>,
    /// Extra or replacement emotions (TOML like assets/expressions/emotions.toml).
    #[arg(long = "emotions", value_name = "FILE")]
    pub emotions_file: Option<PathBuf>,
    /// Extra or replacement visemes (TOML like assets/visemes/dectalk.toml).
    #[arg(long = "visemes", value_name = "FILE")]
    pub visemes_file: Option<PathBuf>,
}

/// The character from the command's face and library options.
pub fn load(face: &FaceArgs, library: &LibraryArgs) -> Result<Character> {
    if face.description.is_some() && face.face.is_none() {
        return Err(crate::input_error("--description needs --face"));
    }
    let character = Character::load(&CharacterFiles {
        face: face.face.clone(),
        description: face.description.clone(),
        rig: face.rig.clone(),
        facs: library.facs_file.clone(),
        emotions: library.emotions_file.clone(),
        visemes: library.visemes_file.clone(),
    })?;
    if let Some(obj) = &face.face {
        for w in &character.face.warnings {
            eprintln!("oris: warning: {}: {w}", obj.display());
        }
    }
    Ok(character)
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

/// Parse a view name (front, three-quarter, profile).
pub fn parse_view(s: &str) -> Result<oris::render::View> {
    s.parse()
        .map_err(|e: oris::render::ParseViewError| crate::input_error(e.to_string()))
}

/// Refuse an output that would overwrite an input, or two outputs that are one file.
pub fn check_outputs(inputs: &[&std::path::Path], outputs: &[&std::path::Path]) -> Result<()> {
    Ok(oris::check_outputs(inputs, outputs)?)
}

impl FaceArgs {
    /// The files these options read.
    pub fn inputs(&self) -> Vec<&std::path::Path> {
        [&self.face, &self.description, &self.rig]
            .into_iter()
            .flatten()
            .map(|p| p.as_path())
            .collect()
    }
}

impl LibraryArgs {
    /// The files these options read.
    pub fn inputs(&self) -> Vec<&std::path::Path> {
        [&self.facs_file, &self.emotions_file, &self.visemes_file]
            .into_iter()
            .flatten()
            .map(|p| p.as_path())
            .collect()
    }
}
