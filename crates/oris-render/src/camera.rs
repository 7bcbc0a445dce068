//! Pinhole cameras and the three standard views of a face.
//!
//! Contract: a [`Camera`] is eye, target, up vector and vertical field of view
//! in world units; [`Camera::preset`] frames a given box from a [`View`]. This
//! module only places the camera: projection and clipping are the renderer's.
//!
//! Conventions (oris-wide): centimetres; the face looks down +z toward the
//! viewer, y is up, x is to the viewer's right (the subject's left).

use glam::Vec3;
use std::fmt;
use std::str::FromStr;

/// A standard view of the face.
///
/// * `Front`: the camera sits on +z and looks back along -z; image x grows with
///   world x.
/// * `ThreeQuarter`: the camera is yawed [`View::THREE_QUARTER_YAW_DEG`] degrees
///   about the vertical axis toward +x, i.e. toward the subject's left, so the
///   viewer sees more of the face's +x side (the subject's left cheek).
/// * `Profile`: yawed 90 degrees toward +x: the subject's left side, nose
///   pointing to the image's left.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum View {
    /// Straight on, from +z ("front").
    Front,
    /// Yawed 35 degrees toward the subject's left ("three-quarter").
    ThreeQuarter,
    /// Yawed 90 degrees: the subject's left side ("profile").
    Profile,
}

impl View {
    /// Every view: front, three-quarter, profile.
    pub const ALL: [View; 3] = [View::Front, View::ThreeQuarter, View::Profile];
    /// Yaw of the three-quarter view, toward +x (the subject's left).
    pub const THREE_QUARTER_YAW_DEG: f32 = 35.0;

    /// The name accepted by [`FromStr`] and printed by [`fmt::Display`].
    pub fn name(self) -> &'static str {
        match self {
            View::Front => "front",
            View::ThreeQuarter => "three-quarter",
            View::Profile => "profile",
        }
    }

    /// Yaw of the camera about +y, in degrees, toward +x.
    pub fn yaw_deg(self) -> f32 {
        match self {
            View::Front => 0.0,
            View::ThreeQuarter => Self::THREE_QUARTER_YAW_DEG,
            View::Profile => 90.0,
        }
    }
}

impl fmt::Display for View {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A view name that is not one of [`View::ALL`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ParseViewError {
    /// The text given, untrimmed.
    pub given: String,
}

impl fmt::Display for ParseViewError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "unknown view '{}'; choices are: ", self.given)?;
        for (i, v) in View::ALL.iter().enumerate() {
            if i > 0 {
                f.write_str(", ")?;
            }
            f.write_str(v.name())?;
        }
        Ok(())
    }
}

impl std::error::Error for ParseViewError {}

impl FromStr for View {
    type Err = ParseViewError;

    /// Case-insensitive; surrounding whitespace is ignored.
    fn from_str(s: &str) -> Result<View, ParseViewError> {
        let t = s.trim();
        View::ALL
            .into_iter()
            .find(|v| v.name().eq_ignore_ascii_case(t))
            .ok_or_else(|| ParseViewError {
                given: s.to_string(),
            })
    }
}

/// A perspective pinhole camera. The image's vertical field of view is
/// `fov_y_deg`; pixels are square, so the horizontal one follows from the
/// image aspect ratio.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Centre of projection, world coordinates (cm).
    pub eye: Vec3,
    /// The point the camera looks at (cm); it projects to the image centre.
    pub target: Vec3,
    /// Approximate up direction; only its component orthogonal to the view axis
    /// counts (it need not be unit length). Parallel to the view axis, +y or +z
    /// is used instead.
    pub up: Vec3,
    /// Vertical field of view in degrees, clamped to 1..=170 when rendering.
    pub fov_y_deg: f32,
}

/// Orthonormal camera frame: `right` is image +x, `up` image +y (up on the
/// screen), and the camera looks along `-back`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Basis {
    pub right: Vec3,
    pub up: Vec3,
    pub back: Vec3,
}

impl Camera {
    /// Geometry closer to the eye than this (cm, along the view axis) is
    /// clipped away by the renderer's near plane.
    pub const NEAR_CM: f32 = 0.1;
    /// Field of view used by [`Camera::preset`]: a mild portrait lens.
    pub const PRESET_FOV_Y_DEG: f32 = 24.0;
    /// Fraction of the image left free around the framed box on its tighter axis.
    pub const PRESET_MARGIN: f32 = 0.06;

    /// A camera for `view` that frames the axis-aligned box `frame` (min, max)
    /// in an image of width/height `aspect`.
    ///
    /// It aims at the box centre from the view's direction and backs off just
    /// far enough for all eight corners to fit inside the image minus
    /// [`Camera::PRESET_MARGIN`]. The result depends only on the box, so pass
    /// the rest-pose bounds to frame every frame of an animation identically.
    pub fn preset(view: View, frame: (Vec3, Vec3), aspect: f32) -> Camera {
        let (lo, hi) = (frame.0.min(frame.1), frame.0.max(frame.1));
        let target = (lo + hi) * 0.5;
        let yaw = view.yaw_deg().to_radians();
        let back = Vec3::new(yaw.sin(), 0.0, yaw.cos());
        let up = Vec3::Y;
        let right = up.cross(back).normalize();
        let fov_y = Self::PRESET_FOV_Y_DEG;
        let aspect = if aspect.is_finite() && aspect > 0.0 {
            aspect
        } else {
            1.0
        };
        let ty = (fov_y.to_radians() * 0.5).tan() * (1.0 - Self::PRESET_MARGIN);
        let tx = ty * aspect;
        // A corner c (relative to the target) at distance d projects to
        // x/(d - z): it fits when d >= z + |x| / tx, and likewise for y.
        let mut dist: f32 = 0.0;
        for i in 0..8 {
            let corner = Vec3::new(
                if i & 1 == 0 { lo.x } else { hi.x },
                if i & 2 == 0 { lo.y } else { hi.y },
                if i & 4 == 0 { lo.z } else { hi.z },
            ) - target;
            let (x, y, z) = (corner.dot(right), corner.dot(up), corner.dot(back));
            dist = dist.max(z + x.abs() / tx).max(z + y.abs() / ty);
        }
        let half_diag = (hi - lo).length() * 0.5;
        // A point-like or flat box still gets a sane distance.
        let dist = dist.max(half_diag + 2.0 * Self::NEAR_CM).max(1.0);
        Camera {
            eye: target + back * dist,
            target,
            up,
            fov_y_deg: fov_y,
        }
    }

    /// The camera frame; degenerate inputs fall back to looking down -z with
    /// +y up (or the nearest usable up vector).
    pub(crate) fn basis(&self) -> Basis {
        let back = (self.eye - self.target).try_normalize().unwrap_or(Vec3::Z);
        let mut right = self.up.cross(back);
        if right.length_squared() < 1e-12 {
            let alt = if back.y.abs() < 0.9 { Vec3::Y } else { Vec3::Z };
            right = alt.cross(back);
        }
        let right = right.normalize();
        let up = back.cross(right);
        Basis { right, up, back }
    }

    /// Focal length in units of the image's half height.
    pub(crate) fn focal(&self) -> f32 {
        let fov = self.fov_y_deg.clamp(1.0, 170.0).to_radians();
        1.0 / (fov * 0.5).tan()
    }

    /// Where `p` lands on a `width` x `height` image (pixels from the top left, as the
    /// renderer projects it), or `None` behind the near plane.
    pub fn project(&self, p: Vec3, width: u32, height: u32) -> Option<glam::Vec2> {
        let b = self.basis();
        let q = p - self.eye;
        let (x, y, z) = (q.dot(b.right), q.dot(b.up), q.dot(b.back));
        if z > -Camera::NEAR_CM {
            return None;
        }
        let f = self.focal() * height as f32 * 0.5;
        let iz = 1.0 / -z;
        Some(glam::Vec2::new(
            width as f32 * 0.5 + x * iz * f,
            height as f32 * 0.5 - y * iz * f,
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_names_and_lists_choices() {
        assert_eq!("front".parse::<View>().unwrap(), View::Front);
        assert_eq!(
            " Three-Quarter ".parse::<View>().unwrap(),
            View::ThreeQuarter
        );
        assert_eq!("profile".parse::<View>().unwrap(), View::Profile);
        let e = "side".parse::<View>().unwrap_err();
        assert_eq!(
            e.to_string(),
            "unknown view 'side'; choices are: front, three-quarter, profile"
        );
        for v in View::ALL {
            assert_eq!(v.to_string().parse::<View>().unwrap(), v);
        }
    }

    #[test]
    fn preset_front_looks_down_minus_z_and_fits_box() {
        let b = (Vec3::new(-7.0, -9.4, -2.4), Vec3::new(7.0, 8.3, 7.6));
        let c = Camera::preset(View::Front, b, 1.0);
        let basis = c.basis();
        assert!((basis.back - Vec3::Z).length() < 1e-6);
        assert!((basis.right - Vec3::X).length() < 1e-6);
        assert!(c.eye.z > 7.6);
        let p = Camera::preset(View::Profile, b, 1.0).basis();
        assert!((p.back - Vec3::X).length() < 1e-6);
        assert!(
            (p.right + Vec3::Z).length() < 1e-6,
            "nose (+z) to image left"
        );
        let q = Camera::preset(View::ThreeQuarter, b, 1.0).basis();
        assert!(q.back.x > 0.5 && q.back.z > 0.5);
    }

    #[test]
    fn degenerate_camera_has_orthonormal_basis() {
        let c = Camera {
            eye: Vec3::new(0.0, 5.0, 0.0),
            target: Vec3::ZERO,
            up: Vec3::Y,
            fov_y_deg: 30.0,
        };
        let b = c.basis();
        assert!((b.right.length() - 1.0).abs() < 1e-5);
        assert!(b.right.dot(b.up).abs() < 1e-5);
        assert!(b.back.dot(b.up).abs() < 1e-5);
    }
}
