//! Rig files: where the muscles, the jaw, the eyelids and the eyeballs sit on a face.
//!
//! Contract: a rig is a TOML file that places every control by landmark names (never vertex
//! numbers) and holds its parameters; [`RigSpec::parse`] reads and checks it, naming the file,
//! line and reason on error, and [`RigSpec::bind`] resolves it against a prepared [`Face`]
//! into a [`Rig`] of concrete muscle functions. A `symmetric = true` entry written for the
//! subject's left side also makes its mirror (`_left` -> `_right` in names and landmarks,
//! x offsets negated). Lengths are reference centimetres (see [`crate::description`]).
//! The default face's rig is embedded; a user file replaces it. The file as written lives in
//! `spec.rs` (it knows no face), the rig bound to a face in `bound.rs`; neither reads files
//! from disk nor knows phonemes.
//!
//! [`Face`]: crate::face::Face

mod bound;
mod margin;
mod ring;
pub(crate) mod spec;

pub use crate::datafile::{toml_message, DataFileError as RigError};
pub use bound::{BoundLinear, Control, ControlKind, Rig};
pub use ring::BoundRing;
pub use spec::{
    BoneSpec, EyelidSpec, FoldPattern, FoldRadius, FoldSpec, GazeSpec, JawSpec, LinearSpec,
    LipMarginSpec, PointSpec, RigSpec, RingSpec, SphincterSpec, TongueSpec,
};

/// The default face's rig file (`assets/rigs/default.toml`), embedded.
pub const DEFAULT_RIG: &str = include_str!("../../assets/rigs/default.toml");
