//! Postures, FACS action units and emotions, as data.
//!
//! Contract: a [`Posture`] is a set of named control values, written with side-less names
//! for symmetric pairs ("zygomatic_major" means both sides) and resolved against a rig into a
//! [`Pose`]: values summed, then clamped to each control's range. The FACS table
//! (`assets/expressions/facs.toml`) defines action units as postures; AU strings such as
//! `"6:0.8 12 L14:0.5"` (code, optional L/R side, optional intensity) combine them; emotions
//! (`assets/expressions/emotions.toml`) are AU strings plus optional extra muscles, scaled by
//! an intensity 0..1. User files add or override entries by name. Nothing here renders.

use crate::error::Error;
use crate::pose::Pose;
use crate::rig::Rig;
use oris_face::curve::{side_stem, twin_name};
use serde::Deserialize;
use std::collections::BTreeMap;

/// The embedded FACS table (`assets/expressions/facs.toml`): action units as muscle
/// activations of the default rig at AU intensity 1 (FACS level E), and the `unpaired`
/// controls. Read by [`Expressions::embedded`].
pub const FACS: &str = include_str!("../assets/expressions/facs.toml");
/// The embedded emotions (`assets/expressions/emotions.toml`): Ekman & Friesen's EMFACS
/// prototypes as AU strings at full intensity, plus optional direct `muscles`. Read by
/// [`Expressions::embedded`] after [`FACS`].
pub const EMOTIONS: &str = include_str!("../assets/expressions/emotions.toml");

/// Named control values (side-less names mean both sides).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Posture {
    /// Control name (or side-less stem) to activation, in the control's own units (a
    /// muscle contraction, jaw opening or lid value; the rig's range applies only when
    /// resolved by [`Posture::to_pose`]). A name missing here is 0.
    pub values: BTreeMap<String, f32>,
}

/// Why a FACS, emotion or viseme file could not be read: a TOML syntax error, or an
/// entry that is invalid (both name the source).
pub use crate::datafile::DataFileError as PostureError;

impl Posture {
    /// Add `value` to the entry `name` (created at 0 when absent); entries are summed,
    /// never replaced.
    pub fn add(&mut self, name: &str, value: f32) {
        *self.values.entry(name.to_string()).or_insert(0.0) += value;
    }

    /// Every value multiplied by `k` (an intensity, a weight, a glide fraction).
    pub fn scaled(&self, k: f32) -> Posture {
        Posture {
            values: self
                .values
                .iter()
                .map(|(n, v)| (n.clone(), v * k))
                .collect(),
        }
    }

    /// Add every entry of `other`, name by name (side-less and sided names are kept as
    /// written, not expanded).
    pub fn add_posture(&mut self, other: &Posture) {
        for (n, v) in &other.values {
            self.add(n, *v);
        }
    }

    /// The value for one control name: its own entry plus, for a `_left`/`_right` control,
    /// the entry of its side-less stem (0 when neither is present).
    pub fn value_for(&self, control: &str) -> f32 {
        let mut v = self.values.get(control).copied().unwrap_or(0.0);
        if let Some((stem, _)) = side_stem(control) {
            v += self.values.get(stem).copied().unwrap_or(0.0);
        }
        v
    }

    /// One value per control of the rig, by index (side-less entries expanded, not clamped).
    pub fn dense(&self, rig: &Rig) -> Vec<f32> {
        rig.controls
            .iter()
            .map(|c| self.value_for(&c.name))
            .collect()
    }

    /// Check every name against the rig (a name must be a control, or the side-less stem of
    /// a left/right pair).
    pub fn check(&self, rig: &Rig) -> Result<(), Error> {
        for name in self.values.keys() {
            let known = rig.control(name).is_some()
                || (rig.control(&format!("{name}_left")).is_some()
                    && rig.control(&format!("{name}_right")).is_some());
            if !known {
                return Err(Error::UnknownControl(name.clone()));
            }
        }
        Ok(())
    }

    /// Resolve into a pose: summed values clamped to each control's range.
    pub fn to_pose(&self, rig: &Rig) -> Pose {
        let mut pose = Pose::neutral(rig);
        for (i, c) in rig.controls.iter().enumerate() {
            pose.values[i] = self.value_for(&c.name).clamp(c.min, c.max);
        }
        pose
    }
}

/// Mirror a pose of a rig: exchange every `_left` control with its `_right` twin.
pub fn mirror_pose(rig: &Rig, pose: &Pose) -> Pose {
    let mut out = pose.clone();
    for (i, c) in rig.controls.iter().enumerate() {
        let twin = twin_name(&c.name).and_then(|t| rig.control(&t));
        if let Some(j) = twin {
            out.values[i] = pose.values[j];
        }
        if c.name == "gaze_yaw" {
            out.values[i] = -pose.values[i];
        }
    }
    out
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct AuSpec {
    name: String,
    muscles: BTreeMap<String, f32>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FacsFile {
    #[serde(default)]
    unpaired: Vec<String>,
    au: BTreeMap<String, AuSpec>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct EmotionSpec {
    #[serde(default)]
    aus: String,
    #[serde(default)]
    muscles: BTreeMap<String, f32>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct EmotionFile {
    emotion: BTreeMap<String, EmotionSpec>,
}

/// One FACS action unit, as a posture of the rig's controls.
#[derive(Clone, Debug, PartialEq)]
pub struct ActionUnit {
    /// The FACS number (the `N` of `[au.N]` in the FACS file: 12 is the lip corner puller).
    pub code: u32,
    /// The FACS name (`name`: "lip corner puller").
    pub name: String,
    /// The activations at AU intensity 1, FACS level E (`muscles`; side-less names mean
    /// both sides). An AU at intensity `i` scales them by `i`.
    pub posture: Posture,
}

/// One emotion: an AU combination (plus direct activations) at full intensity.
#[derive(Clone, Debug, PartialEq)]
pub struct Emotion {
    /// The emotion's name (the `N` of `[emotion.N]`: "happiness", "contempt").
    pub name: String,
    /// The AU string it was written with (empty when none).
    pub aus: String,
    /// The file's direct `muscles`, added on top of the AUs.
    pub muscles: Posture,
    /// The posture at intensity 1: the AU string resolved against the FACS table, plus
    /// `muscles`. [`Expressions::emotion`] scales it by the intensity.
    pub posture: Posture,
}

/// The FACS table and the emotions built on it.
#[derive(Clone, Debug, PartialEq)]
pub struct Expressions {
    /// The action units by FACS number.
    pub aus: BTreeMap<u32, ActionUnit>,
    /// The emotions by name; their postures are resolved against [`Expressions::aus`] (again
    /// whenever action units are added or replaced, so a replaced AU 6 changes happiness).
    pub emotions: BTreeMap<String, Emotion>,
    /// Side-less control names that are not left/right pairs (a one-sided AU gives them half).
    pub unpaired: Vec<String>,
}

fn syntax(source: &str, text: &str, e: toml::de::Error) -> PostureError {
    PostureError::Syntax {
        source_name: source.to_string(),
        message: crate::datafile::toml_message(text, &e),
    }
}

impl Expressions {
    /// The embedded FACS table and emotions.
    pub fn embedded() -> Expressions {
        let mut x = Expressions {
            aus: BTreeMap::new(),
            emotions: BTreeMap::new(),
            unpaired: Vec::new(),
        };
        x.add_facs(FACS, "<embedded facs.toml>")
            .expect("embedded FACS table");
        x.add_emotions(EMOTIONS, "<embedded emotions.toml>")
            .expect("embedded emotions");
        x
    }

    /// Add or replace action units from a FACS file.
    pub fn add_facs(&mut self, text: &str, source: &str) -> Result<(), PostureError> {
        let f: FacsFile = toml::from_str(text).map_err(|e| syntax(source, text, e))?;
        crate::datafile::check_numbers(text, source)?;
        for u in f.unpaired {
            if !self.unpaired.contains(&u) {
                self.unpaired.push(u);
            }
        }
        for (code, spec) in f.au {
            let n: u32 = code.parse().map_err(|_| PostureError::Invalid {
                source_name: source.into(),
                what: format!("au.{code}"),
                reason: "an action unit is named by its FACS number".into(),
            })?;
            let mut posture = Posture::default();
            for (m, v) in spec.muscles {
                posture.add(&m, v);
            }
            self.aus.insert(
                n,
                ActionUnit {
                    code: n,
                    name: spec.name,
                    posture,
                },
            );
        }
        // the emotions already read are built on the table: resolve them again
        let mut emotions = std::mem::take(&mut self.emotions);
        for e in emotions.values_mut() {
            e.posture = self.emotion_posture(&e.aus, &e.muscles).map_err(|reason| {
                PostureError::Invalid {
                    source_name: source.into(),
                    what: format!("emotion.{} (built on these action units)", e.name),
                    reason: reason.to_string(),
                }
            })?;
        }
        self.emotions = emotions;
        Ok(())
    }

    /// An emotion's posture: its AU string resolved against the current table, plus its
    /// direct muscles.
    fn emotion_posture(&self, aus: &str, muscles: &Posture) -> Result<Posture, Error> {
        let mut posture = self.parse_aus(aus)?;
        posture.add_posture(muscles);
        Ok(posture)
    }

    /// Add or replace emotions; their AU strings are resolved against the current table.
    pub fn add_emotions(&mut self, text: &str, source: &str) -> Result<(), PostureError> {
        let f: EmotionFile = toml::from_str(text).map_err(|e| syntax(source, text, e))?;
        crate::datafile::check_numbers(text, source)?;
        for (name, spec) in f.emotion {
            let mut muscles = Posture::default();
            for (m, v) in spec.muscles {
                muscles.add(&m, v);
            }
            let posture = self
                .emotion_posture(&spec.aus, &muscles)
                .map_err(|reason| PostureError::Invalid {
                    source_name: source.into(),
                    what: format!("emotion.{name}"),
                    reason: reason.to_string(),
                })?;
            self.emotions.insert(
                name.clone(),
                Emotion {
                    name,
                    aus: spec.aus,
                    muscles,
                    posture,
                },
            );
        }
        Ok(())
    }

    /// Parse an AU string: items "12", "12:0.6", "L14:0.8", "R12", separated by spaces,
    /// commas or '+'; "AU" prefixes are allowed ("AU12:0.5"). The intensity (default 1)
    /// must be 0..=1 and scales the unit's activations; the postures of all items are
    /// summed. An `L`/`R` item moves only that side of each left/right pair, and gives a
    /// control listed as `unpaired` (jaw, orbicularis oris, ...) half its value.
    pub fn parse_aus(&self, text: &str) -> Result<Posture, Error> {
        let mut out = Posture::default();
        for item in text
            .split(|c: char| c.is_whitespace() || c == ',' || c == '+')
            .filter(|s| !s.is_empty())
        {
            let (code, intensity) = match item.split_once(':') {
                Some((c, v)) => (
                    c,
                    v.parse::<f32>().map_err(|_| {
                        Error::ActionUnits(format!("AU '{item}': '{v}' is not a number"))
                    })?,
                ),
                None => (item, 1.0),
            };
            if !(0.0..=1.0).contains(&intensity) {
                return Err(Error::ActionUnits(format!(
                    "AU '{item}': intensity must be 0 to 1"
                )));
            }
            let code = code.trim_start_matches("AU").trim_start_matches("au");
            let (side, num) = match code.chars().next() {
                Some('L') | Some('l') => (Some("_left"), &code[1..]),
                Some('R') | Some('r') => (Some("_right"), &code[1..]),
                _ => (None, code),
            };
            let n: u32 = num.parse().map_err(|_| {
                Error::ActionUnits(format!(
                    "'{item}' is not an action unit (write e.g. 12, 12:0.5 or L14)"
                ))
            })?;
            let au = self.aus.get(&n).ok_or_else(|| {
                Error::ActionUnits(format!(
                    "AU {n} is not defined (defined: {})",
                    self.aus
                        .keys()
                        .map(|k| k.to_string())
                        .collect::<Vec<_>>()
                        .join(" ")
                ))
            })?;
            for (m, v) in &au.posture.values {
                match side {
                    None => out.add(m, v * intensity),
                    // a one-sided AU moves that side of each pair; a side-less control at half
                    Some(s) if side_stem(m).is_some() => {
                        if m.ends_with(s) {
                            out.add(m, v * intensity)
                        }
                    }
                    Some(s) => {
                        if !self.unpaired.iter().any(|u| u == m) {
                            out.add(&format!("{m}{s}"), v * intensity)
                        } else {
                            out.add(m, 0.5 * v * intensity)
                        }
                    }
                }
            }
        }
        Ok(out)
    }

    /// An emotion at an intensity (0..1).
    pub fn emotion(&self, name: &str, intensity: f32) -> Result<Posture, Error> {
        let e = self
            .emotions
            .get(name)
            .ok_or_else(|| Error::UnknownEmotion {
                name: name.to_string(),
                known: self.emotions.keys().cloned().collect::<Vec<_>>().join(", "),
            })?;
        if !(0.0..=1.0).contains(&intensity) || !intensity.is_finite() {
            return Err(Error::Intensity {
                name: name.to_string(),
                value: intensity,
            });
        }
        Ok(e.posture.scaled(intensity))
    }
}
