//! Shared helpers for the integration tests.
#![allow(dead_code)]

use glam::Vec3;
use oris_mesh::{Material, TriMesh};
use std::path::PathBuf;

/// The MediaPipe canonical face as published, from the repository's data/mediapipe.
pub fn canonical_face() -> TriMesh {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../data/mediapipe/canonical_face_model.obj");
    let text = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("cannot read {} ({e})", path.display()));
    TriMesh::from_obj(&text, &path.display().to_string()).expect("canonical face parses")
}

/// A mesh of separate triangles, one material each.
pub fn triangles(tris: &[([Vec3; 3], Material)]) -> TriMesh {
    let mut m = TriMesh::default();
    for (i, (p, mat)) in tris.iter().enumerate() {
        m.positions.extend_from_slice(p);
        let b = 3 * i as u32;
        m.triangles.push([b, b + 1, b + 2]);
        m.materials.push(*mat);
    }
    m
}

/// Pixels that differ from `bg`.
pub fn covered(img: &image::RgbImage, bg: [u8; 3]) -> impl Iterator<Item = (u32, u32)> + '_ {
    img.enumerate_pixels()
        .filter(move |(_, _, p)| p.0 != bg)
        .map(|(x, y, _)| (x, y))
}

pub fn close(a: [u8; 3], b: [u8; 3], tol: u8) -> bool {
    (0..3).all(|k| a[k].abs_diff(b[k]) <= tol)
}
