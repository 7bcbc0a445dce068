//! The linear muscle (Edge & Maddock equation 1, after Waters 1987).
//!
//! A muscle runs from its attachment to bone `v1` to its insertion into the skin `v2`. For a
//! vertex `p`, with `D = |p - v1|` and `alpha` the angle at `v1` between `v2 - v1` and
//! `p - v1`, the vertex is inside the area of effect when `alpha <= zone` and `D <= Rf`, and
//! moves toward the attachment:
//!
//! ```text
//! p' = p + k * m * A * R * (v1 - p) / |v1 - p|
//! A  = cos(alpha / zone * pi/2)                      angular fall-off: 1 on the axis, 0 at the zone edge
//! R  = cos((1 - D/Rs) * pi/2)        for D <= Rs     rises from the bone to the insertion
//!      cos((D - Rs)/(Rf - Rs) * pi/2) for Rs < D <= Rf  falls to 0 at the end radius
//! ```
//!
//! `k` is the contraction (0..clamp) and `m` the displacement at full contraction. The
//! printed equation lost the `pi/2` factors and the `D/Rs` (see muscle-models.md); we use
//! the 1987 form above because it is the one that is continuous and peaks where the paper
//! says, at the insertion (`Rs` = the muscle's length, so `R = 1` exactly there). For the
//! angular factor the paper prints `a = cos(alpha)`, which is not zero at the zone edge
//! unless the zone is 90 degrees; scaling the angle by `pi/2 / zone` keeps its shape and
//! makes the edge of the zone the edge of the effect, as section 2.1.1 describes.
//!
//! Contract: takes a muscle placed in face units, a rest vertex and a contraction, and gives
//! the vertex's weight and displacement. It knows no face, landmark, lip side or rig file.

use glam::Vec3;
use std::f32::consts::FRAC_PI_2;

/// A linear muscle placed on a face (face units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinearMuscle {
    /// Where the muscle attaches to bone, `v1`: vertices move toward it.
    pub attachment: Vec3,
    /// Where it inserts into the skin, `v2`: the vertex there moves most.
    pub insertion: Vec3,
    /// Half-angle of the cone of effect at the attachment, radians.
    pub zone: f32,
    /// Start of the radial fall-off (distance from the attachment); the muscle's length.
    pub rs: f32,
    /// End of the radial fall-off.
    pub rf: f32,
    /// Displacement of the insertion at full contraction.
    pub max_displacement: f32,
}

impl LinearMuscle {
    /// Distance from the attachment to the insertion.
    pub fn length(&self) -> f32 {
        (self.insertion - self.attachment).length()
    }

    /// The weight `A * R` in 0..1 at `p` (zero outside the area of effect).
    pub fn weight(&self, p: Vec3) -> f32 {
        let axis = self.insertion - self.attachment;
        let v = p - self.attachment;
        let d = v.length();
        if d <= 1e-9 || d > self.rf {
            return 0.0;
        }
        let cos_a = (axis.dot(v) / (axis.length() * d)).clamp(-1.0, 1.0);
        let alpha = cos_a.acos();
        if alpha > self.zone {
            return 0.0;
        }
        let a = (alpha / self.zone * FRAC_PI_2).cos();
        let r = if d <= self.rs {
            ((1.0 - d / self.rs) * FRAC_PI_2).cos()
        } else {
            ((d - self.rs) / (self.rf - self.rs) * FRAC_PI_2).cos()
        };
        (a * r).max(0.0)
    }

    /// Displacement of rest vertex `p` at contraction `k`.
    pub fn displacement(&self, p: Vec3, k: f32) -> Vec3 {
        let w = self.weight(p);
        if w == 0.0 {
            return Vec3::ZERO;
        }
        let to_bone = (self.attachment - p).normalize_or_zero();
        to_bone * (k * self.max_displacement * w)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn muscle() -> LinearMuscle {
        // attachment at the origin, insertion 4 units along +x
        LinearMuscle {
            attachment: Vec3::ZERO,
            insertion: Vec3::new(4.0, 0.0, 0.0),
            zone: 30f32.to_radians(),
            rs: 4.0,
            rf: 6.0,
            max_displacement: 0.5,
        }
    }

    #[test]
    fn insertion_moves_most_toward_the_attachment() {
        let m = muscle();
        let d = m.displacement(m.insertion, 1.0);
        assert!((d - Vec3::new(-0.5, 0.0, 0.0)).length() < 1e-6, "{d}");
        // every other point of a grid moves less
        for i in 0..60 {
            for j in -20..20 {
                let p = Vec3::new(i as f32 * 0.1, j as f32 * 0.1, 0.0);
                assert!(m.displacement(p, 1.0).length() <= 0.5 + 1e-6);
            }
        }
        // halfway between insertion and end radius: R = cos(pi/4)
        let p = Vec3::new(5.0, 0.0, 0.0);
        assert!((m.displacement(p, 1.0).length() - 0.5 * (FRAC_PI_2 * 0.5).cos()).abs() < 1e-6);
        // halfway along the muscle: R = cos(pi/4) too
        assert!((m.weight(Vec3::new(2.0, 0.0, 0.0)) - (FRAC_PI_2 * 0.5).cos()).abs() < 1e-6);
    }

    #[test]
    fn nothing_moves_outside_the_zone_or_beyond_the_radius() {
        let m = muscle();
        assert_eq!(m.displacement(Vec3::new(6.01, 0.0, 0.0), 1.0), Vec3::ZERO);
        assert_eq!(m.displacement(Vec3::new(-1.0, 0.0, 0.0), 1.0), Vec3::ZERO);
        // 31 degrees off the axis at the insertion's distance
        let a = 31f32.to_radians();
        assert_eq!(
            m.displacement(Vec3::new(a.cos(), a.sin(), 0.0) * 4.0, 1.0),
            Vec3::ZERO
        );
        // 15 degrees: A = cos(pi/4)
        let a = 15f32.to_radians();
        let w = m.weight(Vec3::new(a.cos(), a.sin(), 0.0) * 4.0);
        assert!((w - (FRAC_PI_2 * 0.5).cos()).abs() < 1e-5, "{w}");
        // zero at the zone edge and at the attachment itself
        let a = 30f32.to_radians() - 1e-4;
        assert!(m.weight(Vec3::new(a.cos(), a.sin(), 0.0) * 4.0) < 1e-3);
        assert_eq!(m.weight(Vec3::ZERO), 0.0);
    }

    #[test]
    fn displacement_is_linear_in_contraction() {
        let m = muscle();
        let p = Vec3::new(3.5, 0.4, 0.2);
        let (a, b) = (m.displacement(p, 0.3), m.displacement(p, 0.9));
        assert!((a * 3.0 - b).length() < 1e-6);
    }
}
