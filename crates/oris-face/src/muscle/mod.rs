//! Geometric muscle functions (Waters 1987, extended by Edge & Maddock 2001).
//!
//! Contract: each function maps a rest vertex position and a contraction (already clamped)
//! to a displacement, computed from the rest pose only, so the displacements of several
//! muscles are simply summed (Edge & Maddock 2.1.3). Every displacement is linear in the
//! contraction, which lets [`crate::pose`] precompute one field per muscle. Which vertices a
//! function may touch (skin, lip side) is decided by the caller through [`LipSide`].

pub mod linear;
pub mod margin;
pub mod ring;
pub mod sphincter;

pub use linear::LinearMuscle;
pub use margin::LipMargin;
pub use ring::RingMuscle;
pub use sphincter::Sphincter;

use serde::Deserialize;

/// Which side of the lip-boundary trimming surface a linear muscle acts on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LipSide {
    /// Only vertices above the lip line (the upper lip and everything over it).
    Upper,
    /// Only vertices below the lip line.
    Lower,
    /// Both sides: muscles that act on the mouth corners or far from the lips.
    Both,
}

impl LipSide {
    /// Whether a vertex at signed rest height `s` above the lip line may be moved.
    pub fn admits(self, s: f32) -> bool {
        match self {
            LipSide::Upper => s > 0.0,
            LipSide::Lower => s < 0.0,
            LipSide::Both => true,
        }
    }
    /// The name rig files use: "upper", "lower" or "both".
    pub fn name(self) -> &'static str {
        match self {
            LipSide::Upper => "upper",
            LipSide::Lower => "lower",
            LipSide::Both => "both",
        }
    }
}

pub(crate) use crate::curve::smoothstep_between as smoothstep;
