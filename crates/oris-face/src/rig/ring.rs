//! Binding the ring muscles (`[[ring]]`, beyond the paper) to a face.
//!
//! Contract: takes the ring entries of a rig file and gives each side's [`RingMuscle`]
//! placed in face units with its control, or a [`RigError`] naming the file, the entry and
//! the reason. A symmetric entry makes its right-side mirror after it. It must not know how
//! a pose is evaluated.

use super::bound::{Binder, Control, ControlKind};
use super::spec::{mirror_name, RingSpec};
use super::RigError;
use crate::muscle::RingMuscle;
use glam::Vec3;

/// A ring muscle placed on a face.
#[derive(Clone, Debug, PartialEq)]
pub struct BoundRing {
    /// The muscle function, in face units.
    pub muscle: RingMuscle,
    /// How much the skin it squeezes bunches, a factor on [`super::Rig::skin_thickness`].
    pub bunching: f32,
}

impl Binder<'_> {
    /// Binds the ring muscles, each symmetric one followed by its right-side mirror.
    pub(super) fn rings(&mut self, specs: &[RingSpec]) -> Result<Vec<BoundRing>, RigError> {
        let mut rings = Vec::new();
        for spec in specs {
            self.check_ring(spec)?;
            let mut sides = vec![(spec.name.clone(), spec.centre.clone())];
            if spec.symmetric {
                self.written_for_the_left(&spec.name)?;
                sides.push((mirror_name(&spec.name), spec.centre.mirrored()));
            }
            for (name, centre) in sides {
                let scale = self.face.scale;
                let muscle = RingMuscle {
                    centre: self.point(&name, "centre", &centre)?,
                    semi_axes: Vec3::from(spec.semi_axes) * scale,
                    shield_axes: spec.shield_axes.map(|a| a * scale),
                    shield_ramp: spec.shield_ramp,
                    max_displacement: spec.max_displacement * scale,
                    upper_weight: spec.upper_weight,
                };
                rings.push(BoundRing {
                    muscle,
                    bunching: spec.bunching,
                });
                self.push(Control {
                    name,
                    kind: ControlKind::Ring(rings.len() - 1),
                    min: 0.0,
                    max: 1.0,
                    clamp: spec.clamp,
                    does: spec.does.clone(),
                })?;
            }
        }
        Ok(rings)
    }

    /// Checks a ring's sizes, travel, weights and clamp.
    fn check_ring(&self, s: &RingSpec) -> Result<(), RigError> {
        let n = &s.name;
        let smallest = |a: &[f32]| a.iter().copied().fold(f32::INFINITY, f32::min);
        self.positive(n, "semi_axes", smallest(&s.semi_axes))?;
        self.positive(n, "shield_axes", smallest(&s.shield_axes))?;
        self.positive(n, "max_displacement", s.max_displacement)?;
        self.positive(n, "clamp", s.clamp)?;
        let checks = [
            (
                s.clamp <= 1.0,
                "clamp must be at most 1 (the full contraction)",
            ),
            (
                s.shield_ramp.is_finite() && s.shield_ramp >= 0.0,
                "shield_ramp must be 0 or a positive number",
            ),
            (
                (0.0..=1.0).contains(&s.upper_weight),
                "upper_weight must be in 0..1",
            ),
            (
                s.bunching.is_finite() && s.bunching >= 0.0,
                "bunching must be 0 or a positive number",
            ),
            (
                s.shield_axes[0] < s.semi_axes[0] && s.shield_axes[1] < s.semi_axes[1],
                "the shield must be smaller than semi_axes across and up",
            ),
        ];
        match checks.iter().find(|(ok, _)| !ok) {
            Some((_, reason)) => Err(self.invalid(n, (*reason).to_string())),
            None => Ok(()),
        }
    }
}
