//! Visemes and the blending of expressions with speech postures (Edge & Maddock 2.2).
//!
//! Contract: the viseme table (`assets/visemes/dectalk.toml`) gives one posture per DECtalk
//! phoneme code (plus pause), in file order; a diphthong has a `start` and an `end` posture
//! and [`Viseme::at`] glides between them. [`blend`] combines an emotion posture with a
//! viseme posture, either by the paper's weighted parameter blending (`w_e * e + w_v * v`,
//! clamped per control) or, by default, speech-aware: the viseme's `keep` class
//! (`assets/visemes/blend.toml`) protects the articulation that makes it visible while the
//! emotion shapes everything else. User files add or override visemes by code.

use crate::error::Error;
use crate::expression::{Posture, PostureError};
use crate::keep::{KeepRules, Treatment};
use crate::pose::Pose;
use crate::rig::Rig;
use serde::Deserialize;
use std::collections::BTreeMap;

pub const VISEMES: &str = include_str!("../assets/visemes/dectalk.toml");
pub const BLEND_RULES: &str = include_str!("../assets/visemes/blend.toml");

#[derive(Clone, Debug, PartialEq)]
pub struct Viseme {
    pub code: String,
    /// The articulation a speech-aware blend protects (a key of the blend rules).
    pub keep: Option<String>,
    pub start: Posture,
    /// For diphthongs: where the glide ends.
    pub end: Option<Posture>,
}

impl Viseme {
    /// The posture at glide fraction `t` (0 = start, 1 = end; monophthongs ignore t).
    pub fn at(&self, t: f32) -> Posture {
        match &self.end {
            None => self.start.clone(),
            Some(end) => {
                let t = t.clamp(0.0, 1.0);
                let mut p = self.start.scaled(1.0 - t);
                p.add_posture(&end.scaled(t));
                p
            }
        }
    }
    pub fn is_glide(&self) -> bool {
        self.end.is_some()
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct VisemeSpec {
    #[serde(default)]
    keep: Option<String>,
    #[serde(default)]
    muscles: Option<BTreeMap<String, f32>>,
    #[serde(default)]
    start: Option<BTreeMap<String, f32>>,
    #[serde(default)]
    end: Option<BTreeMap<String, f32>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct VisemeFile {
    viseme: toml::Table,
}

fn posture(m: BTreeMap<String, f32>) -> Posture {
    Posture { values: m }
}

/// The viseme table, in file order.
#[derive(Clone, Debug, PartialEq)]
pub struct Visemes {
    pub list: Vec<Viseme>,
}

impl Visemes {
    pub fn embedded() -> Visemes {
        let mut v = Visemes { list: Vec::new() };
        v.add(VISEMES, "<embedded dectalk.toml>")
            .expect("embedded visemes");
        v
    }

    pub fn get(&self, code: &str) -> Option<&Viseme> {
        self.list.iter().find(|v| v.code == code)
    }

    /// Add or replace visemes from a file.
    pub fn add(&mut self, text: &str, source: &str) -> Result<(), PostureError> {
        let f: VisemeFile = toml::from_str(text).map_err(|e| PostureError::Syntax {
            source_name: source.into(),
            message: crate::datafile::toml_message(text, &e),
        })?;
        for (code, value) in f.viseme {
            let invalid = |reason: String| PostureError::Invalid {
                source_name: source.into(),
                what: format!("viseme.{code}"),
                reason,
            };
            let spec: VisemeSpec = value
                .try_into()
                .map_err(|e: toml::de::Error| invalid(e.message().to_string()))?;
            let (start, end) = match (spec.muscles, spec.start, spec.end) {
                (Some(m), None, None) => (posture(m), None),
                (None, Some(s), Some(e)) => (posture(s), Some(posture(e))),
                _ => return Err(invalid(
                    "give either `muscles` (a steady posture) or both `start` and `end` (a glide)"
                        .into(),
                )),
            };
            let v = Viseme {
                code: code.clone(),
                keep: spec.keep,
                start,
                end,
            };
            match self.list.iter_mut().find(|o| o.code == code) {
                Some(slot) => *slot = v,
                None => self.list.push(v),
            }
        }
        Ok(())
    }

    /// Check every viseme's names against a rig and its keep class against the rules.
    pub fn check(&self, rig: &Rig, rules: &BlendRules) -> Result<(), Error> {
        for v in &self.list {
            let err = |reason| Error::Viseme {
                code: v.code.clone(),
                reason: Box::new(reason),
            };
            for p in std::iter::once(&v.start).chain(&v.end) {
                p.check(rig).map_err(err)?;
            }
            if let Some(k) = &v.keep {
                if !rules.keep.contains_key(k) {
                    return Err(err(Error::UnknownKeepClass(k.clone())));
                }
            }
        }
        Ok(())
    }

    /// Resolve every viseme against a rig once: control values by index, the keep class by
    /// number. Checks as [`Visemes::check`] does.
    pub fn bind(&self, rig: &Rig, keep: &KeepRules) -> Result<BoundVisemes, Error> {
        let mut list = Vec::with_capacity(self.list.len());
        for v in &self.list {
            let err = |reason| Error::Viseme {
                code: v.code.clone(),
                reason: Box::new(reason),
            };
            for p in std::iter::once(&v.start).chain(&v.end) {
                p.check(rig).map_err(err)?;
            }
            let class = match &v.keep {
                Some(k) => Some(
                    keep.class(k)
                        .ok_or_else(|| err(Error::UnknownKeepClass(k.clone())))?,
                ),
                None => None,
            };
            list.push(BoundViseme {
                code: v.code.clone(),
                class,
                start: v.start.dense(rig),
                end: v.end.as_ref().map(|e| e.dense(rig)),
            });
        }
        Ok(BoundVisemes { list })
    }
}

/// A viseme resolved against a rig: values by control index.
#[derive(Clone, Debug, PartialEq)]
pub struct BoundViseme {
    /// The DECtalk code.
    pub code: String,
    /// The keep class's number in the compiled [`KeepRules`].
    pub class: Option<usize>,
    /// The posture (a diphthong's start), one value per control.
    pub start: Vec<f32>,
    /// A diphthong's end, one value per control.
    pub end: Option<Vec<f32>>,
}

/// The viseme table resolved against a rig.
#[derive(Clone, Debug, PartialEq)]
pub struct BoundVisemes {
    /// In table order.
    pub list: Vec<BoundViseme>,
}

impl BoundVisemes {
    /// The viseme of a phoneme code.
    pub fn get(&self, code: &str) -> Option<&BoundViseme> {
        self.list.iter().find(|v| v.code == code)
    }
}

#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KeepRule {
    #[serde(default)]
    pub hold: Vec<String>,
    #[serde(default)]
    pub scale: BTreeMap<String, f32>,
    #[serde(default)]
    pub floor: Vec<String>,
}

#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BlendRules {
    pub keep: BTreeMap<String, KeepRule>,
}

impl BlendRules {
    pub fn embedded() -> BlendRules {
        toml::from_str(BLEND_RULES).expect("embedded blend rules")
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum BlendMode {
    /// Edge & Maddock's weighted parameter blending.
    Weighted,
    /// The viseme's articulation keeps priority (default).
    #[default]
    SpeechAware,
}

impl std::str::FromStr for BlendMode {
    type Err = Error;
    fn from_str(s: &str) -> Result<BlendMode, Error> {
        match s {
            "weighted" => Ok(BlendMode::Weighted),
            "speech-aware" | "speech" => Ok(BlendMode::SpeechAware),
            other => Err(Error::UnknownBlend(other.to_string())),
        }
    }
}

/// Blend an emotion (weight `w_e`) with a viseme posture (weight `w_v`) into a pose; `keep`
/// is the viseme's keep class compiled for this rig ([`KeepRules::of`]), used when `mode`
/// is speech-aware.
pub fn blend(
    rig: &Rig,
    emotion: &Posture,
    w_e: f32,
    viseme: &Posture,
    w_v: f32,
    keep: Option<&[Treatment]>,
    mode: BlendMode,
) -> Pose {
    let mut pose = Pose::neutral(rig);
    for (i, c) in rig.controls.iter().enumerate() {
        let (e, v) = (
            emotion.value_for(&c.name) * w_e,
            viseme.value_for(&c.name) * w_v,
        );
        let treatment = match (mode, keep) {
            (BlendMode::SpeechAware, Some(t)) => t[i],
            _ => Treatment::Add,
        };
        pose.values[i] = treatment.blend(e, v, w_v).clamp(c.min, c.max);
    }
    pose
}
