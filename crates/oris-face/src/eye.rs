//! Eyelids and eyeballs (beyond the paper: needed for surprise, fear, anger and blinks).
//!
//! An eyelid turns about the horizontal axis through its eyeball's centre, so it slides over
//! the eyeball. Each lid vertex has a weight (1 on the lid margin, falling smoothly over a
//! band of elevation angle that ends below the brow, and toward the eye corners) and a
//! closure angle (how far its margin must turn to meet the other lid at the same x). An
//! upper lid value `a` in -1..1 turns the lid by `a * w * closure` when closing (-1 = shut)
//! and `a * w * max_raise` when raising; a lower lid value in 0..1 raises the lower lid by
//! `a * w * raise_fraction * closure`. The eyeball turns rigidly about its centre for gaze (yaw: toward the subject's
//! left, pitch: up). All are rotations from the rest pose, summed with the muscles.
//!
//! Contract: takes a prepared face (its eyes' centres and lid margins, its skin) and gives
//! each lid's sparse per-vertex weights and closure angles, and the rotations for a lid value
//! or a gaze. It knows no rig file, pose or control name.

use crate::face::openings::Profile;
use crate::face::Face;
use crate::muscle::smoothstep;
use glam::{Quat, Vec3};
use oris_mesh::Material;

/// Which lid of an eye.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Lid {
    /// The upper lid: raises (+) or closes (-).
    Upper,
    /// The lower lid: raises (+) toward the upper.
    Lower,
}

/// One eyelid: a rotation of the lid's skin about its eyeball's centre.
#[derive(Clone, Debug, PartialEq)]
pub struct Eyelid {
    /// 0 = the subject's left eye, 1 = right.
    pub eye: usize,
    /// Upper or lower.
    pub lid: Lid,
    /// Elevation band (radians) over which the weight falls from the margin.
    pub band: f32,
    /// Upper lid: raise angle at +1 (radians). Lower lid: unused.
    pub max_raise: f32,
    /// Lower lid: fraction of the opening closed at +1.
    pub raise_fraction: f32,
}

/// How much of the room between the lid margin and the brow's lower edge the upper lid's
/// band may take.
const BROW_ROOM: f32 = 0.8;

/// The lowest elevation of the brow above an eye, across x in bins: the upper lid's band
/// ends below it, so that a blink or a raised lid does not drag the brow.
struct BrowFloor {
    x0: f32,
    width: f32,
    bins: Vec<f32>,
}

impl BrowFloor {
    const BINS: usize = 16;

    /// The brow vertices (of [`Material::Brow`] triangles) above the eye `eye` of `face`
    /// within `range` of x; `None` in [`BrowFloor::floor`] when the face has no brows there.
    fn of(
        face: &Face,
        eye: usize,
        elevation: impl Fn(Vec3) -> f32,
        range: (f32, f32),
    ) -> BrowFloor {
        let pos = &face.mesh.positions;
        let centre = face.eyes[eye].centre;
        let width = (range.1 - range.0) / Self::BINS as f32;
        let mut bins = vec![f32::INFINITY; Self::BINS];
        for (t, m) in face.mesh.triangles.iter().zip(&face.mesh.materials) {
            if *m != Material::Brow {
                continue;
            }
            for &i in t {
                let p = pos[i as usize];
                let b = ((p.x - range.0) / width).floor();
                if p.y > centre.y && b >= 0.0 && (b as usize) < Self::BINS {
                    let b = b as usize;
                    bins[b] = bins[b].min(elevation(p));
                }
            }
        }
        BrowFloor {
            x0: range.0,
            width,
            bins,
        }
    }

    /// The brow's lowest elevation near `x` (its bin and the two beside it).
    fn floor(&self, x: f32) -> Option<f32> {
        let b = ((x - self.x0) / self.width).floor();
        if !(b >= 0.0 && (b as usize) < Self::BINS) {
            return None;
        }
        let b = b as usize;
        let f = self.bins[b.saturating_sub(1)..(b + 2).min(Self::BINS)]
            .iter()
            .copied()
            .fold(f32::INFINITY, f32::min);
        f.is_finite().then_some(f)
    }
}

/// Sparse per-vertex rotation data: (vertex, weight, closure angle).
pub type LidWeights = Vec<(u32, f32, f32)>;

fn elevation(centre: Vec3, p: Vec3) -> f32 {
    (p.y - centre.y).atan2(p.z - centre.z)
}

impl Eyelid {
    /// Each lid vertex of `face` (skin, then the skirt vertices that follow it) with its
    /// weight and closure angle.
    pub fn weights(&self, face: &Face) -> LidWeights {
        let eye = &face.eyes[self.eye];
        let c = eye.centre;
        let pos = &face.mesh.positions;
        let upper = Profile::of(pos, &eye.opening.upper, |p| elevation(c, p));
        let lower = Profile::of(pos, &eye.opening.lower, |p| elevation(c, p));
        let (x0, x1) = upper.x_range();
        let half = 0.5 * (x1 - x0);
        let mid = 0.5 * (x0 + x1);
        let reach = 2.6 * eye.radius;
        // only the upper lid's band ends below the brow
        let brow = (self.lid == Lid::Upper)
            .then(|| BrowFloor::of(face, self.eye, |p| elevation(c, p), (x0 - half, x1 + half)));
        let mut out = Vec::new();
        let lower_chain: std::collections::HashSet<u32> =
            eye.opening.lower.iter().copied().collect();
        let upper_chain: std::collections::HashSet<u32> =
            eye.opening.upper.iter().copied().collect();
        for (i, part) in face.parts.iter().enumerate() {
            if *part != crate::face::Part::Skin {
                continue;
            }
            let p = pos[i];
            if (p - c).length() > reach || p.z < c.z {
                continue;
            }
            let lateral = 1.0 - smoothstep(0.8, 1.3, (p.x - mid).abs() / half);
            let phi = elevation(c, p);
            let (m_up, m_low) = (upper.at(p.x), lower.at(p.x));
            let closure = (m_up - m_low).max(0.0);
            let v = i as u32;
            let (beyond, own, band) = match self.lid {
                Lid::Upper => {
                    // the band ends below the brow: the lid's skin turns, the brow stays (a
                    // brow no higher than the margin here is not above this part of the lid)
                    let room = brow
                        .as_ref()
                        .and_then(|b| b.floor(p.x))
                        .filter(|f| *f > m_up)
                        .map_or(self.band, |f| BROW_ROOM * (f - m_up));
                    (phi - m_up, !lower_chain.contains(&v), self.band.min(room))
                }
                Lid::Lower => (m_low - phi, !upper_chain.contains(&v), self.band),
            };
            let w = (1.0 - smoothstep(0.0, band, beyond.max(0.0))) * lateral;
            if own && beyond > -0.02 && w > 0.0 {
                out.push((v, w, closure));
            }
        }
        // skirt vertices turn with their margin vertex
        let by_vertex: std::collections::HashMap<u32, (f32, f32)> =
            out.iter().map(|&(v, w, c)| (v, (w, c))).collect();
        for f in &face.followers {
            if f.eyelid {
                if let Some(&(w, cl)) = by_vertex.get(&f.parent) {
                    out.push((f.vertex, w, cl));
                }
            }
        }
        out
    }

    /// Elevation change (radians, positive = up) of a vertex with weight `w` and closure
    /// `closure` at lid value `a`.
    pub fn elevation_change(&self, a: f32, w: f32, closure: f32) -> f32 {
        match self.lid {
            Lid::Upper if a < 0.0 => a * w * closure,
            Lid::Upper => a * w * self.max_raise,
            Lid::Lower => a.max(0.0) * w * self.raise_fraction * closure,
        }
    }
}

/// Rotation that changes elevation by `delta` (up positive) about the x axis.
pub fn elevation_rotation(delta: f32) -> Quat {
    Quat::from_rotation_x(-delta)
}

/// Gaze rotation of an eyeball: yaw toward +x (the subject's left), pitch up.
pub fn gaze_rotation(yaw: f32, pitch: f32) -> Quat {
    Quat::from_rotation_y(yaw) * Quat::from_rotation_x(-pitch)
}
