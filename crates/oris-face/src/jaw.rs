//! Jaw rotation (Edge & Maddock 2.1.4).
//!
//! The mandible turns about the axis through the two jaw joints. Each vertex turns about it
//! by its own fraction `w` of the jaw angle, `p' = pivot + R(axis, w * theta) (p - pivot)`,
//! so the open mouth is smoothly curved: the lower teeth and tongue turn rigidly (`w = 1`),
//! skin below the lip line turns with a weight that is largest at the centre of the lower
//! lip and falls smoothly toward the cheeks, skin above it stays (`w = 0`) except in a band
//! beyond the mouth corners where the cheek stretches. The jaw's displacement is taken from
//! the rest pose and summed with the muscles' like any other muscle (2.1.3). It is not
//! linear in the angle, so it is evaluated exactly every pose.
//!
//! Contract: takes a prepared face (parts, lip sides, lip line, followers) and gives every
//! vertex's jaw weight, and a vertex's displacement for a weight and an angle. It knows no
//! rig file, pose or control name.

use crate::face::{Face, JawFollow, Part};
use crate::muscle::smoothstep;
use glam::{Quat, Vec3};

/// The jaw: the mandible's rotation about the axis through the jaw joints.
#[derive(Clone, Debug, PartialEq)]
pub struct Jaw {
    /// A point of the joint axis.
    pub pivot: Vec3,
    /// Unit rotation axis; a positive angle opens the mouth.
    pub axis: Vec3,
    /// Angle at full opening, radians.
    pub max_angle: f32,
    /// Half-height of the smooth band beyond the mouth corners (face units).
    pub cheek_band: f32,
    /// Jaw weight of lateral skin relative to the centre of the lower lip.
    pub lateral_weight: f32,
    /// Distance from the midline at which `lateral_weight` is reached (face units).
    pub lateral_falloff: f32,
    /// Height of the chin's lowest point (the `chin` landmark).
    pub chin_y: f32,
    /// The mandible's reach: skin turns with it fully down to the chin and back to this far
    /// behind the joint axis, and not at all one more reach below the chin or behind
    /// (a full head's throat, neck and nape stay; face units).
    pub reach: f32,
}

impl Jaw {
    /// The fraction of the jaw angle each vertex of the face turns by.
    pub fn weights(&self, face: &Face) -> Vec<f32> {
        let p = &face.mesh.positions;
        let cx = face.lip_line.centre_x();
        let hw = face.lip_line.half_width();
        let lateral = |x: f32| {
            1.0 - (1.0 - self.lateral_weight)
                * smoothstep(0.0, self.lateral_falloff, (x - cx).abs())
        };
        let skin = |i: usize| {
            let x = (p[i].x - cx).abs();
            let s = face.lip_side[i];
            let h = self.cheek_band * smoothstep(0.6 * hw, 1.5 * hw, x);
            let side = if h < 1e-6 {
                if s < 0.0 {
                    1.0
                } else if s > 0.0 {
                    0.0
                } else {
                    0.5
                }
            } else {
                smoothstep(h, -h, s)
            };
            side * lateral(p[i].x) * self.confined(p[i])
        };
        let mut w: Vec<f32> = (0..p.len())
            .map(|i| match face.parts[i] {
                Part::Skin => skin(i),
                Part::LowerTeeth | Part::Tongue => 1.0,
                _ => 0.0,
            })
            .collect();
        for f in &face.followers {
            w[f.vertex as usize] = match f.jaw {
                JawFollow::Parent => w[f.parent as usize],
                JawFollow::Fixed(v) => v,
            };
        }
        w
    }

    /// 1 on the mandible's skin, falling smoothly to 0 over [`Jaw::reach`] below the chin
    /// and over the second reach behind the joint axis.
    pub fn confined(&self, p: Vec3) -> f32 {
        if self.reach <= 0.0 {
            return 1.0;
        }
        let back = self.pivot.z - self.reach;
        smoothstep(self.chin_y - self.reach, self.chin_y, p.y)
            * smoothstep(back - self.reach, back, p.z)
    }

    /// Displacement of rest vertex `p` with weight `w` at jaw angle `theta` (radians).
    pub fn displacement(&self, p: Vec3, w: f32, theta: f32) -> Vec3 {
        if w == 0.0 || theta == 0.0 {
            return Vec3::ZERO;
        }
        let rel = p - self.pivot;
        Quat::from_axis_angle(self.axis, w * theta) * rel - rel
    }
}
