//! Rig files: where the muscles, the jaw, the eyelids and the eyeballs sit on a face.
//!
//! Contract: a rig is a TOML file that places every control by landmark names (never vertex
//! numbers) and holds its parameters; [`RigSpec::parse`] reads and checks it, naming the file,
//! line and reason on error, and [`RigSpec::bind`] resolves it against a prepared [`Face`]
//! into a [`Rig`] of concrete muscle functions. A `symmetric = true` entry written for the
//! subject's left side also makes its mirror (`_left` -> `_right` in names and landmarks,
//! x offsets negated). Lengths are reference centimetres (see [`crate::description`]).
//! The default face's rig is embedded; a user file replaces it.

use crate::eye::{Eyelid, Lid};
use crate::face::Face;
use crate::jaw::Jaw;
use crate::muscle::{LinearMuscle, LipSide, Sphincter};
use crate::tongue::{TongueAction, TongueControl};
use glam::Vec3;
use serde::Deserialize;

pub const DEFAULT_RIG: &str = include_str!("../assets/rigs/default.toml");

/// A point on the face: a landmark, the mean of several, plus an offset.
#[derive(Clone, Debug, Deserialize)]
#[serde(untagged)]
pub enum PointSpec {
    Landmark(String),
    Full {
        #[serde(default)]
        at: Option<String>,
        #[serde(default)]
        between: Vec<String>,
        #[serde(default)]
        offset: [f32; 3],
    },
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinearSpec {
    pub name: String,
    #[serde(default)]
    pub symmetric: bool,
    pub attachment: PointSpec,
    pub insertion: PointSpec,
    pub zone_deg: f32,
    /// Rs and Rf as multiples of the muscle's length.
    #[serde(default = "one")]
    pub falloff_start: f32,
    pub falloff_end: f32,
    pub max_displacement: f32,
    #[serde(default = "one")]
    pub clamp: f32,
    pub lips: LipSide,
    pub does: String,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SphincterSpec {
    pub name: String,
    pub centre: PointSpec,
    pub semi_axes: [f32; 3],
    pub shield_ramp: f32,
    pub max_displacement: f32,
    pub max_protrusion: f32,
    #[serde(default = "one")]
    pub clamp: f32,
    pub does: String,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JawSpec {
    pub name: String,
    pub pivot: PointSpec,
    pub max_angle_deg: f32,
    #[serde(default = "one")]
    pub clamp: f32,
    pub cheek_band: f32,
    pub lateral_weight: f32,
    pub lateral_falloff: f32,
    pub does: String,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EyelidSpec {
    pub name: String,
    #[serde(default)]
    pub symmetric: bool,
    /// "left" or "right" (the subject's).
    pub eye: String,
    pub lid: String,
    pub band_deg: f32,
    #[serde(default)]
    pub max_raise_deg: f32,
    #[serde(default)]
    pub raise_fraction: f32,
    pub does: String,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TongueSpec {
    pub name: String,
    pub action: TongueAction,
    /// Travel at value 1 (reference cm).
    pub max: f32,
    pub does: String,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GazeSpec {
    pub max_yaw_deg: f32,
    pub max_pitch_deg: f32,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RigSpec {
    pub linear: Vec<LinearSpec>,
    pub sphincter: SphincterSpec,
    pub jaw: JawSpec,
    #[serde(default)]
    pub eyelid: Vec<EyelidSpec>,
    pub gaze: GazeSpec,
    #[serde(default)]
    pub tongue: Vec<TongueSpec>,
}

fn one() -> f32 {
    1.0
}

pub use crate::datafile::{toml_message, DataFileError as RigError};

/// What kind of function a control drives, with its index in the rig's lists.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ControlKind {
    Linear(usize),
    Sphincter,
    Jaw,
    Eyelid(usize),
    Tongue(usize),
    GazeYaw,
    GazePitch,
}

/// One named value of a pose: its admissible range, its clamp and what it does.
#[derive(Clone, Debug, PartialEq)]
pub struct Control {
    pub name: String,
    pub kind: ControlKind,
    pub min: f32,
    pub max: f32,
    /// Contractions beyond this are clamped (2.1.3); equal to `max` when none is set.
    pub clamp: f32,
    pub does: String,
}

/// A linear muscle placed on a face.
#[derive(Clone, Debug, PartialEq)]
pub struct BoundLinear {
    pub muscle: LinearMuscle,
    pub lips: LipSide,
}

/// A rig resolved against one face.
#[derive(Clone, Debug)]
pub struct Rig {
    pub controls: Vec<Control>,
    pub linear: Vec<BoundLinear>,
    pub sphincter: Sphincter,
    pub jaw: Jaw,
    pub eyelids: Vec<Eyelid>,
    pub tongue: Vec<TongueControl>,
    pub max_yaw: f32,
    pub max_pitch: f32,
}

impl Rig {
    /// The embedded default rig on a face.
    pub fn default_for(face: &Face) -> Rig {
        RigSpec::parse(DEFAULT_RIG, "<embedded default rig>")
            .and_then(|s| s.bind(face, "<embedded default rig>"))
            .expect("embedded rig binds to the canonical face")
    }

    pub fn control(&self, name: &str) -> Option<usize> {
        self.controls.iter().position(|c| c.name == name)
    }

    /// Number of muscles (linear and sphincter), the paper's 25.
    pub fn muscle_count(&self) -> usize {
        self.linear.len() + 1
    }
}

fn mirror_name(s: &str) -> String {
    s.replace("_left", "_right")
}

impl PointSpec {
    fn mirrored(&self) -> PointSpec {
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

    fn resolve(&self, face: &Face) -> Result<Vec3, String> {
        let get = |n: &str| {
            face.landmark_position(n)
                .ok_or_else(|| format!("unknown landmark '{n}'"))
        };
        match self {
            PointSpec::Landmark(n) => get(n),
            PointSpec::Full {
                at,
                between,
                offset,
            } => {
                let mut names: Vec<&str> = between.iter().map(|s| s.as_str()).collect();
                if let Some(a) = at {
                    names.push(a);
                }
                if names.is_empty() {
                    return Err("a point needs `at` or `between`".into());
                }
                let mut sum = Vec3::ZERO;
                for n in &names {
                    sum += get(n)?;
                }
                Ok(sum / names.len() as f32 + Vec3::from(*offset) * face.scale)
            }
        }
    }
}

impl RigSpec {
    pub fn parse(text: &str, source_name: &str) -> Result<RigSpec, RigError> {
        let spec: RigSpec = toml::from_str(text).map_err(|e| RigError::Syntax {
            source_name: source_name.to_string(),
            message: toml_message(text, &e),
        })?;
        Ok(spec)
    }

    /// Resolve landmarks and check every parameter.
    pub fn bind(&self, face: &Face, source_name: &str) -> Result<Rig, RigError> {
        let invalid = |what: &str, reason: String| RigError::Invalid {
            source_name: source_name.to_string(),
            what: what.to_string(),
            reason,
        };
        let positive = |what: &str, field: &str, v: f32| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(invalid(
                    what,
                    format!("{field} must be a positive number, found {v}"),
                ))
            }
        };
        let mut controls: Vec<Control> = Vec::new();
        let mut linear = Vec::new();
        let push = |controls: &mut Vec<Control>, c: Control| -> Result<(), RigError> {
            if controls.iter().any(|o| o.name == c.name) {
                return Err(invalid(&c.name, "defined twice".into()));
            }
            controls.push(c);
            Ok(())
        };
        for spec in &self.linear {
            let mut sides = vec![(
                spec.name.clone(),
                spec.attachment.clone(),
                spec.insertion.clone(),
            )];
            if spec.symmetric {
                if !spec.name.ends_with("_left") {
                    return Err(invalid(&spec.name, "a symmetric muscle is written for the left side: its name must end in _left".into()));
                }
                sides.push((
                    mirror_name(&spec.name),
                    spec.attachment.mirrored(),
                    spec.insertion.mirrored(),
                ));
            }
            for (name, att, ins) in sides {
                positive(&name, "zone_deg", spec.zone_deg)?;
                positive(&name, "max_displacement", spec.max_displacement)?;
                positive(&name, "clamp", spec.clamp)?;
                if spec.zone_deg >= 180.0 {
                    return Err(invalid(&name, "zone_deg must be below 180".into()));
                }
                if !(spec.falloff_start > 0.0 && spec.falloff_end > spec.falloff_start) {
                    return Err(invalid(
                        &name,
                        format!(
                            "need 0 < falloff_start < falloff_end, found {} and {}",
                            spec.falloff_start, spec.falloff_end
                        ),
                    ));
                }
                if spec.clamp > 1.0 {
                    return Err(invalid(
                        &name,
                        format!(
                            "clamp must be at most 1 (the full contraction), found {}",
                            spec.clamp
                        ),
                    ));
                }
                let attachment = att
                    .resolve(face)
                    .map_err(|r| invalid(&name, format!("attachment: {r}")))?;
                let insertion = ins
                    .resolve(face)
                    .map_err(|r| invalid(&name, format!("insertion: {r}")))?;
                let len = (insertion - attachment).length();
                if len < 1e-4 * face.scale {
                    return Err(invalid(&name, "attachment and insertion coincide".into()));
                }
                linear.push(BoundLinear {
                    muscle: LinearMuscle {
                        attachment,
                        insertion,
                        zone: spec.zone_deg.to_radians(),
                        rs: spec.falloff_start * len,
                        rf: spec.falloff_end * len,
                        max_displacement: spec.max_displacement * face.scale,
                    },
                    lips: spec.lips,
                });
                push(
                    &mut controls,
                    Control {
                        name,
                        kind: ControlKind::Linear(linear.len() - 1),
                        min: 0.0,
                        max: 1.0,
                        clamp: spec.clamp,
                        does: spec.does.clone(),
                    },
                )?;
            }
        }
        let s = &self.sphincter;
        for (f, v) in [
            (
                "semi_axes",
                s.semi_axes[0].min(s.semi_axes[1]).min(s.semi_axes[2]),
            ),
            ("clamp", s.clamp),
        ] {
            positive(&s.name, f, v)?;
        }
        if s.clamp > 1.0
            || s.shield_ramp < 0.0
            || s.max_displacement < 0.0
            || s.max_protrusion < 0.0
        {
            return Err(invalid(&s.name, "clamp must be in (0, 1]; shield_ramp, max_displacement and max_protrusion must not be negative".into()));
        }
        let sphincter = Sphincter {
            centre: s
                .centre
                .resolve(face)
                .map_err(|r| invalid(&s.name, format!("centre: {r}")))?,
            semi_axes: Vec3::from(s.semi_axes) * face.scale,
            shield_ramp: s.shield_ramp,
            max_displacement: s.max_displacement * face.scale,
            max_protrusion: s.max_protrusion * face.scale,
            forward: Vec3::Z,
        };
        push(
            &mut controls,
            Control {
                name: s.name.clone(),
                kind: ControlKind::Sphincter,
                min: 0.0,
                max: 1.0,
                clamp: s.clamp,
                does: s.does.clone(),
            },
        )?;

        let j = &self.jaw;
        positive(&j.name, "max_angle_deg", j.max_angle_deg)?;
        positive(&j.name, "clamp", j.clamp)?;
        if j.clamp > 1.0 || j.max_angle_deg > 45.0 || !(0.0..=1.0).contains(&j.lateral_weight) {
            return Err(invalid(
                &j.name,
                "need clamp <= 1, max_angle_deg <= 45 and lateral_weight in 0..1".into(),
            ));
        }
        let jaw = Jaw {
            pivot: j
                .pivot
                .resolve(face)
                .map_err(|r| invalid(&j.name, format!("pivot: {r}")))?,
            axis: Vec3::X,
            max_angle: j.max_angle_deg.to_radians(),
            cheek_band: j.cheek_band * face.scale,
            lateral_weight: j.lateral_weight,
            lateral_falloff: j.lateral_falloff * face.scale,
        };
        push(
            &mut controls,
            Control {
                name: j.name.clone(),
                kind: ControlKind::Jaw,
                min: 0.0,
                max: 1.0,
                clamp: j.clamp,
                does: j.does.clone(),
            },
        )?;

        let mut eyelids = Vec::new();
        for spec in &self.eyelid {
            let mut sides = vec![(spec.name.clone(), spec.eye.clone())];
            if spec.symmetric {
                if !spec.name.ends_with("_left") || spec.eye != "left" {
                    return Err(invalid(&spec.name, "a symmetric eyelid is written for the left eye (name ending in _left, eye = \"left\")".into()));
                }
                sides.push((mirror_name(&spec.name), "right".into()));
            }
            for (name, eye) in sides {
                let eye = match eye.as_str() {
                    "left" => 0,
                    "right" => 1,
                    other => {
                        return Err(invalid(
                            &name,
                            format!("eye must be \"left\" or \"right\", found \"{other}\""),
                        ))
                    }
                };
                let lid = match spec.lid.as_str() {
                    "upper" => Lid::Upper,
                    "lower" => Lid::Lower,
                    other => {
                        return Err(invalid(
                            &name,
                            format!("lid must be \"upper\" or \"lower\", found \"{other}\""),
                        ))
                    }
                };
                positive(&name, "band_deg", spec.band_deg)?;
                eyelids.push(Eyelid {
                    eye,
                    lid,
                    band: spec.band_deg.to_radians(),
                    max_raise: spec.max_raise_deg.to_radians(),
                    raise_fraction: spec.raise_fraction.clamp(0.0, 1.0),
                });
                let min = if lid == Lid::Upper { -1.0 } else { 0.0 };
                push(
                    &mut controls,
                    Control {
                        name,
                        kind: ControlKind::Eyelid(eyelids.len() - 1),
                        min,
                        max: 1.0,
                        clamp: 1.0,
                        does: spec.does.clone(),
                    },
                )?;
            }
        }
        let mut tongue = Vec::new();
        for spec in &self.tongue {
            positive(&spec.name, "max", spec.max)?;
            let control = TongueControl {
                action: spec.action,
                max: spec.max * face.scale,
            };
            let (min, max) = control.range();
            tongue.push(control);
            push(
                &mut controls,
                Control {
                    name: spec.name.clone(),
                    kind: ControlKind::Tongue(tongue.len() - 1),
                    min,
                    max,
                    clamp: max,
                    does: spec.does.clone(),
                },
            )?;
        }
        positive("gaze", "max_yaw_deg", self.gaze.max_yaw_deg)?;
        positive("gaze", "max_pitch_deg", self.gaze.max_pitch_deg)?;
        push(
            &mut controls,
            Control {
                name: "gaze_yaw".into(),
                kind: ControlKind::GazeYaw,
                min: -1.0,
                max: 1.0,
                clamp: 1.0,
                does: "turns both eyes toward the subject's left (+) or right (-)".into(),
            },
        )?;
        push(
            &mut controls,
            Control {
                name: "gaze_pitch".into(),
                kind: ControlKind::GazePitch,
                min: -1.0,
                max: 1.0,
                clamp: 1.0,
                does: "turns both eyes up (+) or down (-)".into(),
            },
        )?;
        Ok(Rig {
            controls,
            linear,
            sphincter,
            jaw,
            eyelids,
            tongue,
            max_yaw: self.gaze.max_yaw_deg.to_radians(),
            max_pitch: self.gaze.max_pitch_deg.to_radians(),
        })
    }
}
