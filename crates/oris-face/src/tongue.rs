//! Tongue controls (beyond the paper, whose evaluation found open-mouth visemes poorly
//! recognised for lack of a tongue).
//!
//! Each control moves tongue vertices by a displacement linear in its value, defined in the
//! jaw's frame from the tongue's rest shape: with `u` = distance behind the tip / length
//! (0 at the tip, 1 at the root) and `front = max(0, 1 - u/0.45)^2`:
//! - `tip_raise`: up by `m * front`, curling slightly back (alveolar /t d n l/);
//! - `tip_forward`: forward by `m * sqrt(front)`, a little up (dental /th dh/ between the teeth);
//! - `body_back`: back by `m * (0.4 + 0.6 u)` (back vowels);
//! - `body_up`: up by `m * exp(-((u - 0.6)/0.3)^2)`, the dorsum (velars, front vowels);
//! - `width`: sideways by `m * (x - midline)/half_width` (-1 narrows, +1 widens).
//!
//! The jaw then carries the displaced tongue rigidly.
//!
//! Contract: takes the tongue's rest shape, a rest vertex and a control value, and gives the
//! vertex's displacement (linear in the value) and the value's range. It knows no rig file,
//! jaw angle or pose.

use crate::face::mouth::TongueShape;
use glam::Vec3;
use serde::Deserialize;

/// The movements of the tongue (`snake_case` in rig files).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TongueAction {
    /// The tip up, curling slightly back (alveolars).
    TipRaise,
    /// The tip forward, a little up (dentals).
    TipForward,
    /// The body back (back vowels).
    BodyBack,
    /// The dorsum up (velars, high vowels).
    BodyUp,
    /// Narrower (-) or wider (+).
    Width,
}

/// One tongue control: a movement and its travel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TongueControl {
    /// Which movement.
    pub action: TongueAction,
    /// Travel at value 1 (face units).
    pub max: f32,
}

impl TongueControl {
    /// Displacement of rest tongue vertex `p` at control value `value`.
    pub fn displacement(&self, shape: &TongueShape, p: Vec3, value: f32) -> Vec3 {
        let u = ((shape.tip.z - p.z) / shape.length).clamp(0.0, 1.0);
        let front = (1.0 - u / 0.45).max(0.0).powi(2);
        let m = self.max * value;
        match self.action {
            TongueAction::TipRaise => Vec3::new(0.0, m * front, -0.25 * m * front),
            TongueAction::TipForward => Vec3::new(0.0, 0.15 * m * front, m * front.sqrt()),
            TongueAction::BodyBack => Vec3::new(0.0, 0.0, -m * (0.4 + 0.6 * u)),
            TongueAction::BodyUp => Vec3::new(0.0, m * (-((u - 0.6) / 0.3).powi(2)).exp(), 0.0),
            TongueAction::Width => Vec3::new(m * (p.x - shape.tip.x) / shape.half_width, 0.0, 0.0),
        }
    }

    /// The admissible range of the control's value.
    pub fn range(&self) -> (f32, f32) {
        match self.action {
            TongueAction::Width => (-1.0, 1.0),
            _ => (0.0, 1.0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shape() -> TongueShape {
        TongueShape {
            tip: Vec3::new(0.0, 0.0, 5.0),
            length: 4.0,
            half_width: 2.0,
        }
    }

    #[test]
    fn tip_controls_move_the_tip_and_spare_the_root() {
        let s = shape();
        let raise = TongueControl {
            action: TongueAction::TipRaise,
            max: 1.0,
        };
        assert!((raise.displacement(&s, s.tip, 1.0).y - 1.0).abs() < 1e-6);
        assert_eq!(
            raise.displacement(&s, Vec3::new(0.0, 0.0, 1.0), 1.0),
            Vec3::ZERO
        );
        let fwd = TongueControl {
            action: TongueAction::TipForward,
            max: 0.8,
        };
        assert!((fwd.displacement(&s, s.tip, 0.5).z - 0.4).abs() < 1e-6);
        let back = TongueControl {
            action: TongueAction::BodyBack,
            max: 0.5,
        };
        assert!(
            back.displacement(&s, Vec3::new(0.0, 0.0, 1.0), 1.0).z
                < back.displacement(&s, s.tip, 1.0).z
        );
        let width = TongueControl {
            action: TongueAction::Width,
            max: 0.3,
        };
        assert!((width.displacement(&s, Vec3::new(2.0, 0.0, 4.0), -1.0).x + 0.3).abs() < 1e-6);
    }
}
