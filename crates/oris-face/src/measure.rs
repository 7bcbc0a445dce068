//! Measurements of a posed face, in face-relative units (fractions of the face's
//! chin-to-forehead height), for tests, tables and tuning.
//!
//! Contract: from a prepared face, its rig and deformed positions, compute the inner-lip
//! opening (largest vertical gap between the inner lips over the middle 60% of the current
//! mouth width; 0 when they touch or press), the lip width (outer corners), protrusion (mean
//! forward travel of the outer lip centres from rest), the jaw angle (of the lower teeth about
//! the jaw axis, degrees), the tongue tip and the lower lip's edge relative to the upper
//! incisors' edge. Visible teeth areas need a renderer and are measured by the caller:
//! this module knows no images, phonemes or poses, only positions.

use crate::face::openings::Profile;
use crate::face::{Face, Part};
use crate::rig::Rig;
use glam::Vec3;

/// What [`measure`] reads from a posed face (lengths face-relative).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Measurements {
    /// Largest vertical gap between the inner lips over the middle 60% of the mouth's width.
    pub lip_opening: f32,
    /// Distance between the outer mouth corners.
    pub lip_width: f32,
    /// Mean forward travel of the outer lip centres from rest.
    pub protrusion: f32,
    /// Jaw angle, degrees, from the turn of the lower teeth about the jaw's pivot.
    pub jaw_deg: f32,
    /// Tongue tip minus upper incisor edge (x, y, z), face-relative.
    pub tongue_tip: Vec3,
    /// Lower lip's inner edge (midline) minus the upper incisor edge, face-relative.
    pub lower_lip_to_upper_teeth: Vec3,
}

/// A landmark every face description has (`description::REQUIRED_LANDMARKS`).
fn at(face: &Face, p: &[Vec3], name: &str) -> Vec3 {
    p[face.landmark(name).expect("a required landmark") as usize]
}

/// Measure the face posed at positions `p` (one per vertex of `face`).
pub fn measure(face: &Face, rig: &Rig, p: &[Vec3]) -> Measurements {
    let h = face.height;
    let upper = Profile::of(p, &face.mouth.upper, |q| q.y);
    let lower = Profile::of(p, &face.mouth.lower, |q| q.y);
    let (x0, x1) = upper.x_range();
    let (cx, hw) = (0.5 * (x0 + x1), 0.5 * (x1 - x0));
    let lip_opening = (0..=24)
        .map(|k| cx + hw * 0.6 * (k as f32 / 12.0 - 1.0))
        .map(|x| (upper.at(x) - lower.at(x)).max(0.0))
        .fold(0.0, f32::max);
    let rest = &face.mesh.positions;
    let width = (at(face, p, "mouth_corner_left") - at(face, p, "mouth_corner_right")).length();
    let fwd = |q: &[Vec3]| {
        0.5 * (at(face, q, "upper_lip_outer_centre").z + at(face, q, "lower_lip_outer_centre").z)
    };
    // the jaw angle from the lower teeth: the turn of their front-most vertex about the pivot
    let teeth = (0..rest.len())
        .filter(|&i| face.parts[i] == Part::LowerTeeth)
        .max_by(|&a, &b| rest[a].z.total_cmp(&rest[b].z));
    let jaw_deg = teeth
        .map(|i| {
            let (r0, r1) = (rest[i] - rig.jaw.pivot, p[i] - rig.jaw.pivot);
            let (a0, a1) = (r0.y.atan2(r0.z), r1.y.atan2(r1.z));
            (a0 - a1).to_degrees()
        })
        .unwrap_or(0.0);
    let edge = face.upper_incisor_edge;
    Measurements {
        lip_opening: lip_opening / h,
        lip_width: width / h,
        protrusion: (fwd(p) - fwd(rest)) / h,
        jaw_deg,
        tongue_tip: (p[face.tongue_tip as usize] - edge) / h,
        lower_lip_to_upper_teeth: (at(face, p, "lower_lip_inner_centre") - edge) / h,
    }
}

/// What [`measure_expression`] reads from a posed face: the brows, eyes, cheeks and mouth,
/// each as its change from the rest face, face-relative (+ is up, wider, forward), or a
/// share of its rest size.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ExpressionMeasurements {
    /// Rise of the inner brow heads (mean of both sides).
    pub brow_inner: f32,
    /// Rise of the brows' middle (the arch).
    pub brow_mid: f32,
    /// Rise of the brows' tails.
    pub brow_outer: f32,
    /// Change of the distance between the brow heads (- is drawn together).
    pub brow_gap: f32,
    /// Rise of the upper lid's centre.
    pub upper_lid: f32,
    /// Rise of the lower lid's centre.
    pub lower_lid: f32,
    /// The eye's opening (upper to lower lid centre) over its rest opening (1 at rest).
    pub eye_aperture: f32,
    /// Rise of the cheek below the eye (infraorbital).
    pub cheek: f32,
    /// Deepening of the nasolabial fold: how much further forward the cheek beside the fold
    /// stands than the upper lip inside it, against rest.
    pub nasolabial: f32,
    /// Lowering of the mouth corners (mean of both; + is down).
    pub mouth_corner_down: f32,
    /// The upper lip's visible red at its centre, seen from the front (vermilion border
    /// down to its inner edge), over its rest height (1 at rest).
    pub red_upper: f32,
    /// The lower lip's, likewise (inner edge down to the border).
    pub red_lower: f32,
}

/// The landmarks [`measure_expression`] needs (face descriptions may omit them).
pub const EXPRESSION_LANDMARKS: [&str; 8] = [
    "brow_inner",
    "brow_mid",
    "brow_outer",
    "upper_lid_centre",
    "lower_lid_centre",
    "infraorbital",
    "cheek",
    "upper_lip_lateral",
];

/// Measure the brows, eyes, cheeks and lips of the face posed at `p`; `None` when the face's
/// description lacks one of [`EXPRESSION_LANDMARKS`] (on either side).
pub fn measure_expression(face: &Face, p: &[Vec3]) -> Option<ExpressionMeasurements> {
    let h = face.height;
    let rest = &face.mesh.positions;
    let id = |name: &str| face.landmark(name).map(|v| v as usize);
    let pair = |stem: &str| -> Option<[usize; 2]> {
        Some([id(&format!("{stem}_left"))?, id(&format!("{stem}_right"))?])
    };
    let rise = |stem: &str| -> Option<f32> {
        let [l, r] = pair(stem)?;
        Some(0.5 * ((p[l].y - rest[l].y) + (p[r].y - rest[r].y)) / h)
    };
    let [bl, br] = pair("brow_inner")?;
    let gap = |q: &[Vec3]| (q[bl] - q[br]).length();
    let [ul, ur] = pair("upper_lid_centre")?;
    let [ll, lr] = pair("lower_lid_centre")?;
    let aperture = |q: &[Vec3]| 0.5 * ((q[ul].y - q[ll].y) + (q[ur].y - q[lr].y));
    let [cl, cr] = pair("cheek")?;
    let [fl, fr] = pair("upper_lip_lateral")?;
    let fold = |q: &[Vec3]| 0.5 * ((q[cl].z - q[fl].z) + (q[cr].z - q[fr].z));
    let [ml, mr] = [id("mouth_corner_left")?, id("mouth_corner_right")?];
    let rest_aperture = aperture(rest);
    let share = |now: f32, then: f32| if then.abs() > 1e-9 { now / then } else { 1.0 };
    let red = |q: &[Vec3]| {
        let y = |n: &str| at(face, q, n).y;
        (
            y("upper_lip_outer_centre") - y("upper_lip_inner_centre"),
            y("lower_lip_inner_centre") - y("lower_lip_outer_centre"),
        )
    };
    let ((ru, rl), (ru0, rl0)) = (red(p), red(rest));
    Some(ExpressionMeasurements {
        brow_inner: rise("brow_inner")?,
        brow_mid: rise("brow_mid")?,
        brow_outer: rise("brow_outer")?,
        brow_gap: (gap(p) - gap(rest)) / h,
        upper_lid: rise("upper_lid_centre")?,
        lower_lid: rise("lower_lid_centre")?,
        eye_aperture: if rest_aperture.abs() > 1e-9 {
            aperture(p) / rest_aperture
        } else {
            1.0
        },
        cheek: rise("infraorbital")?,
        nasolabial: (fold(p) - fold(rest)) / h,
        mouth_corner_down: -0.5 * ((p[ml].y - rest[ml].y) + (p[mr].y - rest[mr].y)) / h,
        red_upper: share(ru, ru0),
        red_lower: share(rl, rl0),
    })
}
