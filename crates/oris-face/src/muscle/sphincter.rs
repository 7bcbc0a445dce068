//! The sphincter muscle (Edge & Maddock equation 2, after Waters/Parke), for the
//! orbicularis oris: a ring that draws the lips toward its centre and pushes them forward.
//!
//! For a vertex `p` relative to the centre `c` (frontal-plane distance `r`), inside the
//! ellipsoid with semi-axes `lx` (across), `ly` (up, the semi-minor axis) and `lz` (depth):
//!
//! ```text
//! f = 1 - sqrt((x/lx)^2 + (y/ly)^2 + (z/lz)^2)      1 at the centre, 0 on the ellipsoid
//! g = r / lx
//! d = f * g * S(r)  with S = 0 for r <= ly           the shielded centre does not move
//! p' = p + k * m * (d / 0.25) * (c - p)/|c - p|      pull toward the centre
//!        + k * q * (1 - 0.6 * d / 0.25) * T(f) * forward   protrusion
//! ```
//!
//! `S` rises smoothly from 0 at `r = ly` to 1 at `r = ly * (1 + shield_ramp)`: the printed
//! function jumps from 0 to `f*g` at `r = ly`, which tears the mesh; the ramp keeps the
//! paper's shielded centre and removes the crease. `d/0.25` normalises the pull so `m` is its
//! peak (f*g <= 1/4). Protrusion uses the inverse of the coefficient as the paper says: it is
//! largest where `d` is smallest, at the centre (the shielded lips still pucker), and `T(f)`
//! (a smoothstep over the outer 30% of `f`) takes it to zero on the ellipsoid's surface.
//!
//! Contract: takes a sphincter placed in face units, a rest vertex and a contraction, and
//! gives the vertex's coefficients and displacement. It knows no face, landmark or rig file.

use super::smoothstep;
use glam::Vec3;

/// A sphincter muscle placed on a face (face units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sphincter {
    /// Centre of the ring's ellipsoid, `c`: the lips are drawn toward it.
    pub centre: Vec3,
    /// Semi-axes (lx across, ly up, lz depth).
    pub semi_axes: Vec3,
    /// Width of the ramp beyond the shielded centre, as a fraction of `ly`.
    pub shield_ramp: f32,
    /// Peak pull toward the centre at full contraction, `m`.
    pub max_displacement: f32,
    /// Forward travel at the centre at full contraction, `q`.
    pub max_protrusion: f32,
    /// Unit direction of protrusion (out of the face).
    pub forward: Vec3,
}

impl Sphincter {
    /// (pull coefficient d/0.25 in 0..1, protrusion weight in 0..1) at `p`.
    pub fn coefficients(&self, p: Vec3) -> (f32, f32) {
        let q = p - self.centre;
        let l = self.semi_axes;
        let f = 1.0 - ((q.x / l.x).powi(2) + (q.y / l.y).powi(2) + (q.z / l.z).powi(2)).sqrt();
        if f <= 0.0 {
            return (0.0, 0.0);
        }
        let r = (q.x * q.x + q.y * q.y).sqrt();
        let g = r / l.x;
        let shield = if r <= l.y {
            0.0
        } else {
            smoothstep(l.y, l.y * (1.0 + self.shield_ramp), r)
        };
        let d = (f * g * shield / 0.25).min(1.0);
        let protrusion = (1.0 - 0.6 * d) * smoothstep(0.0, 0.3, f);
        (d, protrusion)
    }

    /// Displacement of rest vertex `p` at contraction `k`.
    pub fn displacement(&self, p: Vec3, k: f32) -> Vec3 {
        let (d, q) = self.coefficients(p);
        if d == 0.0 && q == 0.0 {
            return Vec3::ZERO;
        }
        let to_centre = (self.centre - p).normalize_or_zero();
        to_centre * (k * self.max_displacement * d) + self.forward * (k * self.max_protrusion * q)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ring() -> Sphincter {
        Sphincter {
            centre: Vec3::ZERO,
            semi_axes: Vec3::new(3.0, 1.0, 2.0),
            shield_ramp: 0.5,
            max_displacement: 0.6,
            max_protrusion: 0.4,
            forward: Vec3::Z,
        }
    }

    #[test]
    fn shielded_centre_only_protrudes() {
        let s = ring();
        for p in [
            Vec3::ZERO,
            Vec3::new(0.9, 0.0, 0.0),
            Vec3::new(0.3, 0.6, 0.0),
            Vec3::new(0.0, -0.99, 0.0),
        ] {
            let d = s.displacement(p, 1.0);
            assert!(d.x.abs() < 1e-7 && d.y.abs() < 1e-7, "{p}: {d}");
            assert!(d.z > 0.0);
        }
        // protrusion is strongest at the centre and falls toward the rim
        let z0 = s.displacement(Vec3::ZERO, 1.0).z;
        let z1 = s.displacement(Vec3::new(1.5, 0.0, 0.0), 1.0).z;
        let z2 = s.displacement(Vec3::new(2.7, 0.0, 0.0), 1.0).z;
        assert!(
            (z0 - 0.4).abs() < 1e-6 && z0 > z1 && z1 > z2,
            "{z0} {z1} {z2}"
        );
    }

    #[test]
    fn pulls_toward_the_centre_and_stops_at_the_ellipsoid() {
        let s = ring();
        // at x = 1.5 (g = 0.5, f = 0.5), d = f g / 0.25 = 1: the full pull
        let d = s.displacement(Vec3::new(1.5, 0.0, 0.0), 1.0);
        assert!((d.x + 0.6).abs() < 1e-5, "{d}");
        assert_eq!(s.displacement(Vec3::new(3.01, 0.0, 0.0), 1.0), Vec3::ZERO);
        assert_eq!(s.displacement(Vec3::new(0.0, 0.0, 2.1), 1.0), Vec3::ZERO);
        // continuous across the shield edge (no tear)
        let a = s.displacement(Vec3::new(1.0 + 1e-4, 0.0, 0.0), 1.0);
        assert!(a.x.abs() < 1e-3);
    }
}
