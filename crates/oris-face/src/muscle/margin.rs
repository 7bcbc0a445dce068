//! The lip margin (beyond the paper): the marginal part of the orbicularis oris (pars
//! marginalis), the bundle under the red of each lip that curls the vermilion in toward the
//! teeth and presses the lips together. The visible red narrows while the line where the
//! lips meet stays put (lip tightener and pressor, AU23/AU24; lip suck, AU28; ARKit's
//! `mouthRollUpper`/`Lower`, `mouthPressLeft`/`Right`). Neither the sphincter, which draws
//! the whole lips toward its centre and pushes them out, nor a linear muscle, which pulls
//! toward one point, can do it.
//!
//! One function per lip and half of the mouth. For a vertex `p` on its lip (its rest height
//! above the lip line has the lip's sign), with `h` its distance from the lip line, `hv` the
//! vermilion's height there (the lip border's distance from the line at the same x, at
//! least `min_height`), `u` its distance from the midline toward this half's corner and `z`
//! its depth behind the lips' line:
//!
//! ```text
//! t = h / hv                                   0 on the lip line, 1 on the vermilion border
//! P = hv * min(t, 1) * (1 - smoothstep(1, 1 + band, t))   the red, then the skin beyond it
//! L = smoothstep(-b, b, u) * (1 - smoothstep((1 - fade) * X, X, |u|))   this half, not the corner
//! D = smoothstep(-depth, -depth / 2, z)        nothing deep behind the lips
//! p' = p + k * L * D * P * (c * toward + r * back)
//! ```
//!
//! `toward` is straight toward the lip line (down for the upper lip), `back` into the head
//! (-z); neither has a part across the face. Within the red every point moves
//! toward the line by the share `c` of its distance from it (the compression), so the red
//! keeps its order, never crosses the line (`c < 1`) and the line itself does not move: the
//! lips cannot pass through each other. The border's travel carries the skin beyond it for
//! `band` vermilion heights, fading. `r` turns the red inward about the lip line (the roll):
//! each point goes back by `r` times its distance from the line, so the border tilts away
//! from the viewer while the contact stays. Left and right halves hand over across the
//! midline (`L` of the two halves sums to 1), and the mouth corner (`|u| = X`) stays. The
//! displacement is linear in `k`, so it sums with every other muscle.
//!
//! Contract: takes a lip margin placed in face units (its lip line, border and depth
//! profiles), a rest vertex with its rest height above the lip line,
//! and a contraction; gives the displacement. It knows no face, landmark or rig file.

use super::smoothstep;
use crate::face::openings::{LipLine, Profile};
use glam::Vec3;

/// A lip margin muscle placed on a face (face units).
#[derive(Clone, Debug, PartialEq)]
pub struct LipMargin {
    /// The upper lip (true) or the lower one.
    pub upper: bool,
    /// The lip line (where the closed lips meet).
    pub line: LipLine,
    /// The vermilion's height over x: its border's distance from the lip line.
    pub border: Profile,
    /// The lips' line's depth over x.
    pub front: Profile,
    /// The midline's x.
    pub midline: f32,
    /// +1 when this half is toward +x (the subject's left), -1 toward -x.
    pub side: f32,
    /// Distance from the midline to this half's mouth corner, `X`.
    pub reach: f32,
    /// Share of `X`, at the corner's end, over which the effect fades to none.
    pub corner_fade: f32,
    /// Half-width of the hand-over between the two halves at the midline, `b`.
    pub midline_blend: f32,
    /// Share of its distance from the lip line each red point travels toward it, `c`.
    pub compression: f32,
    /// Travel into the head per distance from the lip line, `r` (the roll).
    pub roll: f32,
    /// How far beyond the border the skin follows, in vermilion heights.
    pub skin_band: f32,
    /// How deep behind the lips' line it still acts.
    pub depth: f32,
    /// The smallest vermilion height used (near the corners the red thins to nothing).
    pub min_height: f32,
}

impl LipMargin {
    /// The weight `L * D * P` at `p` (face units: the travel at `c = 1`, full contraction),
    /// for a vertex whose rest height above the lip line is `lip_side`.
    pub fn weight(&self, p: Vec3, lip_side: f32) -> f32 {
        let sign = if self.upper { 1.0 } else { -1.0 };
        if lip_side * sign <= 0.0 {
            return 0.0;
        }
        let h = sign * (p.y - self.line.y_at(p.x));
        if h <= 0.0 {
            return 0.0;
        }
        let u = (p.x - self.midline) * self.side;
        let lateral = smoothstep(-self.midline_blend, self.midline_blend, u)
            * (1.0 - smoothstep((1.0 - self.corner_fade) * self.reach, self.reach, u.abs()));
        if lateral == 0.0 {
            return 0.0;
        }
        let hv = self.border.at(p.x).max(self.min_height);
        let t = h / hv;
        let band = 1.0 - smoothstep(1.0, 1.0 + self.skin_band, t);
        if band == 0.0 {
            return 0.0;
        }
        let deep = smoothstep(-self.depth, -0.5 * self.depth, p.z - self.front.at(p.x));
        lateral * deep * hv * t.min(1.0) * band
    }

    /// Displacement of rest vertex `p` (rest height `lip_side` above the lip line) at
    /// contraction `k`.
    pub fn displacement(&self, p: Vec3, lip_side: f32, k: f32) -> Vec3 {
        let w = self.weight(p, lip_side);
        if w == 0.0 {
            return Vec3::ZERO;
        }
        // straight toward the line, not along the skin: the red's normals turn around the
        // midline's tubercle, and a pull made tangent there gathered the red into a dimple
        let along = if self.upper { -Vec3::Y } else { Vec3::Y };
        (along * self.compression - Vec3::Z * self.roll) * (k * w)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn flat(y: f32) -> Profile {
        Profile {
            xs: vec![-3.0, 3.0],
            ys: vec![y, y],
        }
    }

    /// A flat upper lip: the line at y = 0, the border 1 above it, its left half.
    fn margin() -> LipMargin {
        LipMargin {
            upper: true,
            line: LipLine {
                upper: flat(0.0),
                lower: flat(0.0),
            },
            border: flat(1.0),
            front: flat(0.0),
            midline: 0.0,
            side: 1.0,
            reach: 2.0,
            corner_fade: 0.5,
            midline_blend: 0.2,
            compression: 0.4,
            roll: 0.2,
            skin_band: 1.0,
            depth: 1.0,
            min_height: 0.05,
        }
    }

    #[test]
    fn the_red_narrows_toward_the_line_which_stays() {
        let m = margin();
        let at = |y: f32| m.displacement(Vec3::new(0.5, y, 0.0), y, 1.0);
        // the border comes down by c of its height and back by r
        let b = at(1.0);
        assert!((b.y + 0.4).abs() < 1e-6 && (b.z + 0.2).abs() < 1e-6, "{b}");
        // halfway up the red: half of that (a uniform squeeze of the red)
        let mid = at(0.5);
        assert!((mid.y + 0.2).abs() < 1e-6, "{mid}");
        // the line does not move; the lower lip's side is not this muscle's
        assert_eq!(at(0.0), Vec3::ZERO);
        assert_eq!(
            m.displacement(Vec3::new(0.5, -0.3, 0.0), -0.3, 1.0),
            Vec3::ZERO
        );
        // the skin beyond the border follows, fading out at two vermilion heights
        assert!(at(1.5).y < 0.0 && at(1.5).y > b.y);
        assert_eq!(at(2.01), Vec3::ZERO);
        // no point passes another or the line: y + dy keeps its order
        let mut last = f32::NEG_INFINITY;
        for i in 0..=200 {
            let y = i as f32 * 0.01;
            let moved = y + at(y).y;
            assert!(moved >= last && moved >= 0.0, "{y}: {moved}");
            last = moved;
        }
    }

    #[test]
    fn halves_hand_over_at_the_midline_and_the_corner_stays() {
        let m = margin();
        let mut right = margin();
        right.side = -1.0;
        for x in [-0.9, -0.1, 0.0, 0.05, 0.3, 0.95] {
            let p = Vec3::new(x, 1.0, 0.0);
            let sum = m.weight(p, 1.0) + right.weight(p, 1.0);
            assert!((sum - 1.0).abs() < 1e-5, "{x}: {sum}");
        }
        assert_eq!(m.weight(Vec3::new(2.0, 1.0, 0.0), 1.0), 0.0);
        assert_eq!(m.weight(Vec3::new(-0.3, 1.0, 0.0), 1.0), 0.0);
        // nothing deep behind the lips
        assert_eq!(m.weight(Vec3::new(0.5, 1.0, -1.0), 1.0), 0.0);
        // linear in the contraction
        let p = Vec3::new(0.5, 0.7, 0.0);
        let (a, b) = (m.displacement(p, 0.7, 0.5), m.displacement(p, 0.7, 1.0));
        assert!((a * 2.0 - b).length() < 1e-6);
    }

    #[test]
    fn the_lower_lip_rises_and_nothing_moves_across() {
        let mut m = margin();
        m.upper = false;
        let d = m.displacement(Vec3::new(0.5, -1.0, 0.0), -1.0, 1.0);
        assert!(
            (d.y - 0.4).abs() < 1e-6 && (d.z + 0.2).abs() < 1e-6 && d.x == 0.0,
            "{d}"
        );
        assert_eq!(
            m.displacement(Vec3::new(0.5, 0.5, 0.0), 0.5, 1.0),
            Vec3::ZERO
        );
    }
}
