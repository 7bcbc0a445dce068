//! oris-core: a face moved only by geometric muscle functions.
//!
//! Data flows one way through this crate: a triangle mesh ([`mesh`]) with named
//! landmarks ([`landmarks`]) is prepared into a speaking face ([`face`]); a rig
//! file ([`rig`]) places the muscles ([`muscle`]), the jaw ([`jaw`]) and the
//! eyelids and eyeballs ([`eye`]) by landmark name; a [`pose`] (one contraction
//! per control) is evaluated into deformed vertex positions. Nothing here knows
//! about images, files on disk or the command line.

pub mod mesh;
