//! The ring muscle (beyond the paper): a flat sheet of circular fibres around an opening,
//! for the orbital part of the orbicularis oculi, the sheet muscle the paper leaves to
//! future work (Edge & Maddock, section 5).
//!
//! Its fibres run around the eye, so when they shorten every ring of skin around the eye
//! gets shorter: the skin is drawn toward the centre, and squeezed along the fibres (around
//! the eye, which is up and down beside the outer corner). That squeeze is what folds the
//! skin into crow's feet, and the lower ring's pull is what raises the cheek into the lower
//! lid (the cheek raiser, AU6). A linear muscle cannot do it: it pulls every vertex toward
//! one point, squeezing along its line, not around a centre.
//!
//! For a vertex `p` relative to the centre `c`, with `(x, y, z)` its offsets across, up and
//! in depth, the outer ellipsoid's semi-axes `(lx, ly, lz)` and the shield's `(sx, sy)`:
//!
//! ```text
//! f = 1 - sqrt((x/lx)^2 + (y/ly)^2 + (z/lz)^2)    1 at the centre, 0 on the ellipsoid
//! s = sqrt((x/sx)^2 + (y/sy)^2)                   1 on the shield's rim
//! S = smoothstep(1, 1 + shield_ramp, s)           the lids inside the shield do not move
//! A = lerp(1, upper_weight, smoothstep(-0.5, 0.5, y / r))     less pull above the centre
//! d = m * S * smoothstep(0, 0.3, f) * A
//! p' = p + k * d * t                              t: toward the centre across the face,
//!                                                 made tangent to the skin at p
//! ```
//!
//! The pull is the same across the band between the shield and the fade at the rim, so the
//! skin there loses length around the eye by `d / r` and none along the radius: the fibres'
//! own squeeze. The shield keeps the palpebral part still (the lids have their own
//! controls), as the orbicularis oris's shield keeps the lips from collecting at its centre.
//! The pull is made tangent to the skin's rest surface so the sheet slides over the orbit's
//! rim and the cheekbone instead of pulling the temple into the head.
//!
//! Contract: takes a ring placed in face units, a rest vertex with its rest normal and a
//! contraction, and gives the displacement, linear in the contraction. It knows no face,
//! landmark or rig file.

use super::smoothstep;
use glam::Vec3;

/// A ring muscle placed on a face (face units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RingMuscle {
    /// The centre the fibres circle, `c`: the skin is drawn toward it.
    pub centre: Vec3,
    /// Semi-axes of the ellipsoid of effect (across, up, depth).
    pub semi_axes: Vec3,
    /// Semi-axes of the shielded opening in the face's plane (across, up).
    pub shield_axes: [f32; 2],
    /// Width of the ramp beyond the shield, as a fraction of its size.
    pub shield_ramp: f32,
    /// Pull toward the centre at full contraction, `m`.
    pub max_displacement: f32,
    /// The pull above the centre relative to below it, 0..1.
    pub upper_weight: f32,
}

impl RingMuscle {
    /// The pull's coefficient at `p`, 0..1 (the displacement over `m` at full contraction).
    pub fn coefficient(&self, p: Vec3) -> f32 {
        let q = p - self.centre;
        let l = self.semi_axes;
        let f = 1.0 - ((q.x / l.x).powi(2) + (q.y / l.y).powi(2) + (q.z / l.z).powi(2)).sqrt();
        if f <= 0.0 {
            return 0.0;
        }
        let [sx, sy] = self.shield_axes;
        let s = ((q.x / sx).powi(2) + (q.y / sy).powi(2)).sqrt();
        let shield = smoothstep(1.0, 1.0 + self.shield_ramp, s);
        if shield == 0.0 {
            return 0.0;
        }
        let r = (q.x * q.x + q.y * q.y).sqrt();
        let up = if r > 0.0 {
            smoothstep(-0.5, 0.5, q.y / r)
        } else {
            0.0
        };
        let above = 1.0 + (self.upper_weight - 1.0) * up;
        shield * smoothstep(0.0, 0.3, f) * above
    }

    /// Displacement of rest vertex `p` (rest unit normal `normal`) at contraction `k`.
    pub fn displacement(&self, p: Vec3, normal: Vec3, k: f32) -> Vec3 {
        let c = self.coefficient(p);
        if c == 0.0 {
            return Vec3::ZERO;
        }
        let q = self.centre - p;
        let across = Vec3::new(q.x, q.y, 0.0);
        let tangent = (across - normal * across.dot(normal)).normalize_or_zero();
        tangent * (k * self.max_displacement * c)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ring() -> RingMuscle {
        RingMuscle {
            centre: Vec3::ZERO,
            semi_axes: Vec3::new(4.0, 3.0, 3.0),
            shield_axes: [1.0, 0.5],
            shield_ramp: 0.5,
            max_displacement: 0.4,
            upper_weight: 0.25,
        }
    }

    #[test]
    fn the_shielded_opening_does_not_move_and_the_rim_stops_it() {
        let r = ring();
        for p in [
            Vec3::ZERO,
            Vec3::new(0.99, 0.0, 0.0),
            Vec3::new(0.0, -0.49, 0.0),
        ] {
            assert_eq!(r.displacement(p, Vec3::Z, 1.0), Vec3::ZERO, "{p}");
        }
        assert_eq!(
            r.displacement(Vec3::new(4.01, 0.0, 0.0), Vec3::Z, 1.0),
            Vec3::ZERO
        );
        assert_eq!(
            r.displacement(Vec3::new(2.0, 0.0, 2.9), Vec3::Z, 1.0),
            Vec3::ZERO
        );
        // continuous across the shield's rim (no tear)
        let d = r.displacement(Vec3::new(1.0 + 1e-4, 0.0, 0.0), Vec3::Z, 1.0);
        assert!(d.length() < 1e-3, "{d}");
    }

    #[test]
    fn pulls_toward_the_centre_less_above_it_and_squeezes_around() {
        let r = ring();
        // beside the centre, in the band: the full pull toward it
        let d = r.displacement(Vec3::new(2.0, 0.0, 0.0), Vec3::Z, 1.0);
        // at y = 0 the weight is halfway to `upper_weight`: 0.4 * (1 + (0.25 - 1) / 2)
        assert!((d.x + 0.25).abs() < 1e-5 && d.y.abs() < 1e-6, "{d}");
        let below = r.displacement(Vec3::new(0.0, -1.5, 0.0), Vec3::Z, 1.0);
        let above = r.displacement(Vec3::new(0.0, 1.5, 0.0), Vec3::Z, 1.0);
        assert!((below.y - 0.4).abs() < 1e-5, "{below}");
        assert!((above.y + 0.1).abs() < 1e-5, "{above}");
        // two points on one ring beside the centre come closer: squeezed around it
        let (a, b) = (Vec3::new(2.0, -0.1, 0.0), Vec3::new(2.0, -0.3, 0.0));
        let (da, db) = (
            r.displacement(a, Vec3::Z, 1.0),
            r.displacement(b, Vec3::Z, 1.0),
        );
        let gap = ((a + da) - (b + db)).length();
        assert!(gap < 0.2 * 0.9, "{gap}");
        // linear in the contraction
        let half = r.displacement(b, Vec3::Z, 0.5);
        assert!((half * 2.0 - db).length() < 1e-6);
    }

    #[test]
    fn the_pull_stays_in_the_skin() {
        let r = ring();
        // skin facing sideways (the temple): the pull across the face is taken out of the
        // normal, so it slides along the skin instead of into the head
        let n = Vec3::new(1.0, 0.0, 1.0).normalize();
        let d = r.displacement(Vec3::new(2.0, -1.5, 0.0), n, 1.0);
        assert!(d.dot(n).abs() < 1e-6, "{d}");
        assert!(d.length() > 0.1);
    }
}
