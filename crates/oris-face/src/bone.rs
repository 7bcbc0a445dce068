//! Bone under the skin (beyond the paper): the skin over the brow ridge slides over it.
//!
//! Waters' linear muscle pulls every vertex in its zone straight toward the attachment, which
//! lies under the skin: where the surface curves away (the brow ridge, the forehead above
//! it), that chord runs into the head, and raised brows sank the skin under them by up to
//! 6.6 mm, folding it. A bone is a polyline of landmarks with a reach: a skin vertex within
//! the reach of it (fully; fading out over a second reach) keeps each muscle's push along its
//! rest normal but loses that muscle's pull into the head, so it slides over the bone.
//! Because the projection is taken per muscle at unit contraction, a muscle stays linear in
//! its contraction and any sum of contractions stays outside too (a sum of vectors that do
//! not point inward does not point inward).
//!
//! Contract: takes a prepared face and its bound bones and gives each vertex's bone weight
//! and rest normal, and the slid displacement of one muscle at a vertex. It knows no rig file,
//! control name or pose.

use crate::face::{Face, Part};
use crate::muscle::smoothstep;
use glam::Vec3;

/// A bone under the skin, placed on a face.
#[derive(Clone, Debug, PartialEq)]
pub struct Bone {
    /// Its name in the rig.
    pub name: String,
    /// The polyline it runs along (face units).
    pub along: Vec<Vec3>,
    /// Distance from the polyline within which the skin slides fully; the effect fades to
    /// nothing at twice this (face units).
    pub reach: f32,
    /// What the bone is, in words.
    pub does: String,
}

impl Bone {
    /// The distance from `p` to the bone's polyline.
    pub fn distance(&self, p: Vec3) -> f32 {
        if self.along.len() == 1 {
            return p.distance(self.along[0]);
        }
        self.along
            .windows(2)
            .map(|s| {
                let (a, b) = (s[0], s[1]);
                let t = ((p - a).dot(b - a) / (b - a).length_squared().max(1e-12)).clamp(0.0, 1.0);
                p.distance(a + (b - a) * t)
            })
            .fold(f32::INFINITY, f32::min)
    }
}

/// Every skin vertex's bone weight (0 where no bone is near) and rest normal.
#[derive(Clone, Debug, Default)]
pub struct Slide {
    weights: Vec<f32>,
    normals: Vec<Vec3>,
}

impl Slide {
    /// The slide of `bones` on `face`'s skin.
    pub fn of(face: &Face, bones: &[Bone]) -> Slide {
        if bones.is_empty() {
            return Slide::default();
        }
        let pos = &face.mesh.positions;
        let normals = face.mesh.vertex_normals(pos);
        let weights = pos
            .iter()
            .enumerate()
            .map(|(i, &p)| {
                if face.parts[i] != Part::Skin {
                    return 0.0;
                }
                bones
                    .iter()
                    .map(|b| 1.0 - smoothstep(b.reach, 2.0 * b.reach, b.distance(p)))
                    .fold(0.0, f32::max)
            })
            .collect();
        Slide { weights, normals }
    }

    /// The bone weight of vertex `i`, 0..1.
    pub fn weight(&self, i: usize) -> f32 {
        self.weights.get(i).copied().unwrap_or(0.0)
    }

    /// One muscle's displacement `d` of vertex `i`, without the share of its pull into the
    /// head that the bone there takes.
    pub fn apply(&self, i: usize, d: Vec3) -> Vec3 {
        let w = self.weight(i);
        if w == 0.0 {
            return d;
        }
        let n = self.normals[i];
        let inward = d.dot(n);
        if inward < 0.0 {
            d - n * (w * inward)
        } else {
            d
        }
    }
}
