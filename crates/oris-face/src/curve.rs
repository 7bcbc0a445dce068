//! The smooth ramps every stage shares, written once so that each computes the same bits,
//! and the spelling of left/right control names.
//!
//! Contract: takes numbers (or control names) and gives smoothsteps in a fixed order of
//! operations (or a name's side-less stem, side and twin). It knows no face, muscle or pose.

use std::ops::{Mul, Sub};

/// Hermite smoothstep of `x` already in 0..1: `x^2 (3 - 2x)` (0 and 1 with zero slope at
/// both ends). Works in the caller's precision (f32 or f64), in this order of operations.
pub fn smoothstep<T>(x: T) -> T
where
    T: Copy + Mul<Output = T> + Sub<Output = T> + From<f32>,
{
    x * x * (T::from(3.0) - T::from(2.0) * x)
}

/// Smoothstep of `x` clamped to 0..1 first.
pub fn smoothstep_clamped(x: f64) -> f64 {
    smoothstep(x.clamp(0.0, 1.0))
}

/// Smoothstep between two edges: 0 at or below `e0`, 1 at or beyond `e1` (a step at `e0`
/// when they are equal).
pub fn smoothstep_between(e0: f32, e1: f32, x: f32) -> f32 {
    if e0 == e1 {
        return if x < e0 { 0.0 } else { 1.0 };
    }
    smoothstep(((x - e0) / (e1 - e0)).clamp(0.0, 1.0))
}

/// The two sides of a symmetric control pair.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    /// The face's left (the viewer's right).
    Left,
    /// The face's right.
    Right,
}

/// A control name split into its side-less stem and side: `zygomatic_major_left` ->
/// (`zygomatic_major`, Left); names without a side give None. The one place that knows how
/// sides are spelled.
pub fn side_stem(name: &str) -> Option<(&str, Side)> {
    if let Some(stem) = name.strip_suffix("_left") {
        Some((stem, Side::Left))
    } else {
        name.strip_suffix("_right").map(|stem| (stem, Side::Right))
    }
}

/// The name of the same control on the other side (`x_left` <-> `x_right`), if it has one.
pub fn twin_name(name: &str) -> Option<String> {
    side_stem(name).map(|(stem, side)| match side {
        Side::Left => format!("{stem}_right"),
        Side::Right => format!("{stem}_left"),
    })
}

/// `name` names `control`: the same name, or the side-less stem of a left/right control.
pub fn names_control(name: &str, control: &str) -> bool {
    name == control || side_stem(control).is_some_and(|(stem, _)| stem == name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sides_and_ramps() {
        assert_eq!(side_stem("a_b_left"), Some(("a_b", Side::Left)));
        assert_eq!(side_stem("jaw"), None);
        assert_eq!(twin_name("x_right").as_deref(), Some("x_left"));
        assert!(names_control("zyg", "zyg_left") && names_control("jaw", "jaw"));
        assert!(!names_control("zyg_l", "zyg_left"));
        assert_eq!(smoothstep(0.5f64), 0.5);
        assert_eq!(smoothstep_clamped(2.0), 1.0);
        assert_eq!(smoothstep_between(1.0, 1.0, 0.5), 0.0);
        assert!((smoothstep_between(0.0, 2.0, 1.5) - 0.84375).abs() < 1e-6);
    }
}
