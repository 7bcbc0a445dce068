//! The rig file as written: its TOML entries, before they meet a face.
//!
//! Contract: takes the text of a rig file and gives a [`RigSpec`] (one entry per control or
//! symmetric pair, points as landmark names with offsets in reference centimetres), or a
//! [`RigError`] naming the file, the line and the reason. It checks syntax and field types
//! only: values are checked when the spec is bound. It also mirrors a symmetric entry's names
//! and points to the right side, by name. It must not know faces, vertices or meshes:
//! landmarks stay names here.

use super::RigError;
use crate::curve::{side_stem, twin_name, Side};
use crate::datafile::toml_message;
use crate::muscle::LipSide;
use crate::tongue::TongueAction;
use serde::Deserialize;

/// A point on the face: a landmark, the mean of several, plus an offset.
#[derive(Clone, Debug, Deserialize)]
#[serde(untagged)]
pub enum PointSpec {
    /// Exactly at the landmark of this name.
    Landmark(String),
    /// The mean of the named landmarks (`between`, then `at`), plus an offset.
    Full {
        /// A landmark, averaged with those of `between`.
        #[serde(default)]
        at: Option<String>,
        /// Landmarks whose mean is the point (with `at`, if given).
        #[serde(default)]
        between: Vec<String>,
        /// Offset from that mean, reference cm (+x the subject's left, +y up, +z out of the
        /// face).
        #[serde(default)]
        offset: [f32; 3],
    },
}

/// A linear muscle (`[[linear]]`, Edge & Maddock equation 1): pulls the skin around its
/// insertion toward its attachment to bone.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinearSpec {
    /// The control's name; a symmetric entry's ends in `_left`.
    pub name: String,
    /// Written for the subject's left side; the right-side mirror is made too.
    #[serde(default)]
    pub symmetric: bool,
    /// Where the muscle attaches to bone (`v1`).
    pub attachment: PointSpec,
    /// Where it inserts into the skin (`v2`), the point that moves most.
    pub insertion: PointSpec,
    /// Half-angle of the cone of effect at the attachment, degrees (below 180).
    pub zone_deg: f32,
    /// Rs and Rf as multiples of the muscle's length: start of the radial fall-off (1 by
    /// default, the insertion)...
    #[serde(default = "one")]
    pub falloff_start: f32,
    /// ...and its end, where the effect reaches zero.
    pub falloff_end: f32,
    /// Travel of the insertion at full contraction, reference cm.
    pub max_displacement: f32,
    /// Largest contraction, in (0, 1], when postures are summed (1 by default).
    #[serde(default = "one")]
    pub clamp: f32,
    /// Which side of the lip line the muscle moves.
    pub lips: LipSide,
    /// A muscle beyond the paper's 25 (not counted among them).
    #[serde(default)]
    pub beyond_paper: bool,
    /// How much the skin this muscle squeezes bunches, a factor on `[skin]`'s thickness (1
    /// by default; 0 for none).
    #[serde(default = "one")]
    pub bunching: f32,
    /// What the muscle does, in words.
    pub does: String,
}

/// The sphincter (`[sphincter]`, Edge & Maddock equation 2): the orbicularis oris, a ring
/// that draws the lips toward its centre and pushes them forward.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SphincterSpec {
    /// The control's name.
    pub name: String,
    /// Centre of the ellipsoid of effect.
    pub centre: PointSpec,
    /// Semi-axes of the ellipsoid (across, up, depth), reference cm; the up one bounds the
    /// shielded centre.
    pub semi_axes: [f32; 3],
    /// Width of the smooth ramp beyond the shielded centre, as a fraction of the up semi-axis.
    pub shield_ramp: f32,
    /// Peak pull toward the centre at full contraction, reference cm.
    pub max_displacement: f32,
    /// Forward travel at the centre at full contraction, reference cm.
    pub max_protrusion: f32,
    /// Largest contraction, in (0, 1], when postures are summed (1 by default).
    #[serde(default = "one")]
    pub clamp: f32,
    /// What the muscle does, in words.
    pub does: String,
}

/// A ring muscle (`[[ring]]`, beyond the paper): a sheet of circular fibres around an
/// opening that draws the skin toward its centre and squeezes it around it (the orbital
/// orbicularis oculi; see `crate::muscle::ring`).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RingSpec {
    /// The control's name; a symmetric entry's ends in `_left`.
    pub name: String,
    /// Written for the subject's left side; the right-side mirror is made too.
    #[serde(default)]
    pub symmetric: bool,
    /// The centre the fibres circle.
    pub centre: PointSpec,
    /// Semi-axes of the ellipsoid of effect (across, up, depth), reference cm.
    pub semi_axes: [f32; 3],
    /// Semi-axes of the opening that does not move (across, up), reference cm.
    pub shield_axes: [f32; 2],
    /// Width of the smooth ramp beyond the shield, as a fraction of its size.
    pub shield_ramp: f32,
    /// Pull toward the centre at full contraction, reference cm.
    pub max_displacement: f32,
    /// The pull above the centre relative to below it, 0..1 (1 when absent).
    #[serde(default = "one")]
    pub upper_weight: f32,
    /// Largest contraction, in (0, 1], when postures are summed (1 by default).
    #[serde(default = "one")]
    pub clamp: f32,
    /// How much the skin it squeezes bunches, a factor on `[skin]`'s thickness (1 by
    /// default; 0 for none).
    #[serde(default = "one")]
    pub bunching: f32,
    /// What the muscle does, in words.
    pub does: String,
}

/// A lip margin (`[[lip_margin]]`, beyond the paper): the marginal part of the orbicularis
/// oris under one lip's red, for one half of the mouth; it curls the vermilion in toward the
/// teeth so the visible red narrows while the lip line stays (see `crate::muscle::margin`).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LipMarginSpec {
    /// The control's name; a symmetric entry's ends in `_left`.
    pub name: String,
    /// Written for the subject's left half; the right half's mirror is made too.
    #[serde(default)]
    pub symmetric: bool,
    /// Which lip: `upper` or `lower`.
    pub lip: LipSide,
    /// A point on the midline, where the two halves hand over (its x is used).
    pub midline: PointSpec,
    /// This half's mouth corner, which does not move (its x is used).
    pub corner: PointSpec,
    /// Share of its distance from the lip line each point of the red travels toward it at
    /// full contraction, in (0, 0.9].
    pub compression: f32,
    /// Travel into the head per distance from the lip line at full contraction, 0..1 (the
    /// red turned in; 0 when absent).
    #[serde(default)]
    pub roll: f32,
    /// How far beyond the vermilion border the skin follows, in vermilion heights.
    pub skin_band: f32,
    /// Share of the midline-to-corner distance, at the corner's end, over which it fades.
    pub corner_fade: f32,
    /// Half-width of the hand-over between the halves at the midline, reference cm.
    pub midline_blend: f32,
    /// How deep behind the lips it still acts, reference cm (2 when absent).
    #[serde(default = "margin_depth")]
    pub depth: f32,
    /// Largest contraction, in (0, 1], when postures are summed (1 by default).
    #[serde(default = "one")]
    pub clamp: f32,
    /// What the muscle does, in words.
    pub does: String,
}

/// The jaw (`[jaw]`, Edge & Maddock 2.1.4): the mandible turning about the axis through the
/// jaw joints.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JawSpec {
    /// The control's name.
    pub name: String,
    /// A point of the joint axis (the axis runs along x).
    pub pivot: PointSpec,
    /// Opening angle at full value, degrees (at most 45).
    pub max_angle_deg: f32,
    /// Largest value, in (0, 1], when postures are summed (1 by default).
    #[serde(default = "one")]
    pub clamp: f32,
    /// Half-height of the smooth band beyond the mouth corners where the cheek stretches,
    /// reference cm.
    pub cheek_band: f32,
    /// Jaw weight of lateral skin relative to the lower lip's centre, 0..1.
    pub lateral_weight: f32,
    /// Distance from the midline at which `lateral_weight` is reached, reference cm.
    pub lateral_falloff: f32,
    /// How far below the chin and behind the joint axis the jaw's pull fades to nothing,
    /// reference cm (2.5 by default; 0 turns all skin below the lips, as on a face mask).
    #[serde(default = "jaw_reach")]
    pub reach: f32,
    /// What the jaw does, in words.
    pub does: String,
}

/// An eyelid (`[[eyelid]]`): a lid turning about its eyeball's centre.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EyelidSpec {
    /// The control's name; a symmetric entry's ends in `_left`.
    pub name: String,
    /// Written for the left eye; the right eye's lid is made too.
    #[serde(default)]
    pub symmetric: bool,
    /// "left" or "right" (the subject's).
    pub eye: String,
    /// "upper" or "lower".
    pub lid: String,
    /// Elevation band over which the lid's weight falls from the margin, degrees.
    pub band_deg: f32,
    /// Upper lid: raise angle at +1, degrees.
    #[serde(default)]
    pub max_raise_deg: f32,
    /// Lower lid: fraction of the opening closed at +1 (clamped to 0..1).
    #[serde(default)]
    pub raise_fraction: f32,
    /// What the lid does, in words.
    pub does: String,
}

/// A tongue control (`[[tongue]]`): one movement of the tongue, which the jaw carries.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TongueSpec {
    /// The control's name.
    pub name: String,
    /// Which movement.
    pub action: TongueAction,
    /// Travel at value 1 (reference cm).
    pub max: f32,
    /// What the movement does, in words.
    pub does: String,
}

/// Gaze (`[gaze]`): how far both eyeballs turn.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GazeSpec {
    /// Turn toward the subject's left at `gaze_yaw` = 1, degrees.
    pub max_yaw_deg: f32,
    /// Turn up at `gaze_pitch` = 1, degrees.
    pub max_pitch_deg: f32,
}

/// A bone under the skin (`[[bone]]`): the skin within its reach slides over it instead of
/// being pulled into the head.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoneSpec {
    /// The bone's name.
    pub name: String,
    /// The points it runs along, in order (at least one).
    pub along: Vec<PointSpec>,
    /// Distance from that line within which the skin slides fully, reference cm; the effect
    /// fades to nothing at twice this.
    pub reach: f32,
    /// What the bone is, in words.
    pub does: String,
}

/// The skin itself (`[skin]`), beyond the paper.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SkinSpec {
    /// The soft tissue's thickness, reference cm: skin a muscle squeezes bunches outward by
    /// this times the share of area it loses (`crate::bulge`); 0 or absent: it stays flat.
    #[serde(default)]
    pub thickness: f32,
}

/// A whole rig file as written: every control placed by landmark names.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RigSpec {
    /// The linear muscles, in file order.
    pub linear: Vec<LinearSpec>,
    /// The orbicularis oris.
    pub sphincter: SphincterSpec,
    /// The ring muscles (none when absent).
    #[serde(default)]
    pub ring: Vec<RingSpec>,
    /// The lip margins (none when absent); their controls come after every other.
    #[serde(default)]
    pub lip_margin: Vec<LipMarginSpec>,
    /// The jaw.
    pub jaw: JawSpec,
    /// The eyelids (none when absent).
    #[serde(default)]
    pub eyelid: Vec<EyelidSpec>,
    /// The eyeballs' gaze.
    pub gaze: GazeSpec,
    /// The tongue controls (none when absent).
    #[serde(default)]
    pub tongue: Vec<TongueSpec>,
    /// The bones under the skin (none when absent).
    #[serde(default)]
    pub bone: Vec<BoneSpec>,
    /// The skin's own properties (flat skin when absent).
    #[serde(default)]
    pub skin: SkinSpec,
    /// Where squeezed skin folds into fine wrinkles (nowhere when absent).
    #[serde(default)]
    pub fold: Vec<FoldSpec>,
}

/// A region where squeezed skin folds into fine wrinkles (`[[fold]]`), beyond the paper:
/// forehead lines, the frown's furrows, crow's feet. The folds are drawn (see
/// `crate::folds`); they do not move the skin.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FoldSpec {
    /// The region's name.
    pub name: String,
    /// Written for the subject's left side (name ending in `_left`) and mirrored.
    #[serde(default)]
    pub symmetric: bool,
    /// Its centre.
    pub at: PointSpec,
    /// Reference cm: full weight within half of it, fading to none at it; a number (a
    /// sphere) or `[x, y, z]` (an ellipsoid, e.g. a forehead wider than it is tall).
    pub radius: FoldRadius,
    /// `parallel` (straight folds across `across`) or `radial` (folds fanning out from
    /// `at` toward `toward`, the skin squeezed around it).
    pub pattern: FoldPattern,
    /// The direction the skin is squeezed in to fold, for `parallel` (+x the subject's left,
    /// +y up, +z out of the face).
    #[serde(default)]
    pub across: Option<[f32; 3]>,
    /// The middle of the fan, for `radial`.
    #[serde(default)]
    pub toward: Option<[f32; 3]>,
    /// Half the fan's angle, degrees, for `radial` (0..180).
    #[serde(default)]
    pub fan_deg: Option<f32>,
    /// Reference cm between neighbouring creases (for `radial`, at half the radius).
    pub spacing: f32,
    /// Where the creases lie, in creases: 0 puts one through `at`, 0.5 puts `at` halfway
    /// between two (0 when absent).
    #[serde(default)]
    pub phase: f32,
    /// How deep they fold, 0..1 (1 when absent).
    #[serde(default = "one")]
    pub depth: f32,
    /// What the folds are, in words.
    pub does: String,
}

/// A fold region's size: one radius, or one per axis.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(
    untagged,
    expecting = "radius must be a number or [x, y, z] (reference cm)"
)]
pub enum FoldRadius {
    /// A sphere.
    Sphere(f32),
    /// An ellipsoid's semi-axes along x, y and z.
    Axes([f32; 3]),
}

impl FoldRadius {
    /// The semi-axes.
    pub fn axes(self) -> [f32; 3] {
        match self {
            FoldRadius::Sphere(r) => [r; 3],
            FoldRadius::Axes(a) => a,
        }
    }
}

/// How the folds of a [`FoldSpec`] run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FoldPattern {
    /// Straight and parallel.
    Parallel,
    /// Fanning out from the centre.
    Radial,
}

fn jaw_reach() -> f32 {
    2.5
}

fn margin_depth() -> f32 {
    2.0
}

fn one() -> f32 {
    1.0
}

impl RigSpec {
    /// Read a rig file's text; a syntax or type error names `source_name`, the line and the
    /// reason.
    pub fn parse(text: &str, source_name: &str) -> Result<RigSpec, RigError> {
        let spec: RigSpec = toml::from_str(text).map_err(|e| RigError::Syntax {
            source_name: source_name.to_string(),
            message: toml_message(text, &e),
        })?;
        if let Some((path, line, x)) = crate::datafile::bad_number(text) {
            return Err(RigError::Syntax {
                source_name: source_name.to_string(),
                message: format!(
                    "line {line}: {path} = {x} is not a usable number (finite, at most {} in size)",
                    crate::datafile::MAX_MAGNITUDE
                ),
            });
        }
        Ok(spec)
    }
}

/// Whether `name` is written for the subject's left side (ends in `_left`).
pub(crate) fn is_left(name: &str) -> bool {
    matches!(side_stem(name), Some((_, Side::Left)))
}

/// The right-side twin of a name in a symmetric entry (`x_left` -> `x_right`); names
/// without a left side (midline landmarks such as `nasion`, or `_right` ones) are kept.
///
/// This was `s.replace("_left", "_right")`, which rewrites every occurrence. The two agree
/// on every name in `assets/rigs/default.toml` and the default face description (all end in
/// their side, at most once); they differ only for a name with `_left` inside it
/// (`a_left_b`), which `replace` rewrote and this keeps.
pub(crate) fn mirror_name(s: &str) -> String {
    match side_stem(s) {
        Some((_, Side::Left)) => twin_name(s).expect("a left name has a twin"),
        _ => s.to_string(),
    }
}

impl PointSpec {
    /// The same point on the other side: landmark names mirrored, the x offset negated.
    pub(crate) fn mirrored(&self) -> PointSpec {
        match self {
            PointSpec::Landmark(n) => PointSpec::Landmark(mirror_name(n)),
            PointSpec::Full {
                at,
                between,
                offset,
            } => PointSpec::Full {
                at: at.as_deref().map(mirror_name),
                between: between.iter().map(|n| mirror_name(n)).collect(),
                offset: [-offset[0], offset[1], offset[2]],
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mirrors_left_names_only() {
        assert_eq!(mirror_name("zygoma_left"), "zygoma_right");
        assert_eq!(mirror_name("nasion"), "nasion");
        assert_eq!(mirror_name("ear_right"), "ear_right");
        assert!(is_left("upper_lid_left") && !is_left("jaw") && !is_left("x_right"));
        // every name of the default rig mirrors as `replace` did
        let names = crate::rig::DEFAULT_RIG
            .split('"')
            .skip(1)
            .step_by(2)
            .filter(|n| !n.contains(' '));
        let description = crate::description::FaceDescription::canonical();
        for n in names.chain(description.landmarks.keys().map(|n| n.as_str())) {
            assert_eq!(mirror_name(n), n.replace("_left", "_right"), "{n}");
        }
    }
}
