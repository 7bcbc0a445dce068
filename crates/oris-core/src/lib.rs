//! oris-core: a face moved only by geometric muscle functions.
//!
//! Data flows one way through this crate: a triangle mesh ([`mesh`]) with a face description
//! ([`description`]: named landmarks, openings) is prepared into a speaking face ([`face`]);
//! a rig file ([`rig`]) places the muscles ([`muscle`]), the jaw ([`jaw`]) and the eyelids and
//! eyeballs ([`eye`]) by landmark name; a [`pose`] (one value per control) is evaluated into
//! deformed vertex positions. Nothing here knows about images, files on disk or the command
//! line.

pub mod datafile;
pub mod description;
pub mod expression;
pub mod eye;
pub mod face;
pub mod jaw;
pub mod measure;
pub mod mesh;
pub mod muscle;
pub mod phoneme;
pub mod pose;
pub mod rig;
pub mod speech;
pub mod subdivide;
pub mod timeline;
pub mod tongue;
pub mod viseme;

pub use face::Face;
pub use mesh::{Material, TriMesh};
pub use pose::{Pose, PoseField};
pub use rig::Rig;
