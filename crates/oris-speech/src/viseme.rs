//! Visemes and the blending of expressions with speech postures (Edge & Maddock 2.2).
//!
//! Contract: the viseme table (`assets/visemes/dectalk.toml`) gives one posture per DECtalk
//! phoneme code (plus pause), in file order; a diphthong has a `start` and an `end` posture
//! and [`Viseme::at`] glides between them. [`blend`] combines an emotion posture with a
//! viseme posture, either by the paper's weighted parameter blending (`w_e * e + w_v * v`,
//! clamped per control) or, by default, speech-aware: the viseme's `keep` class
//! (`assets/visemes/blend.toml`) protects the articulation that makes it visible while the
//! emotion shapes everything else. User files add or override visemes by code.

use crate::expression::{Posture, PostureError};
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
    pub fn check(&self, rig: &Rig, rules: &BlendRules) -> Result<(), String> {
        for v in &self.list {
            for p in std::iter::once(&v.start).chain(&v.end) {
                p.check(rig)
                    .map_err(|e| format!("viseme '{}': {e}", v.code))?;
            }
            if let Some(k) = &v.keep {
                if !rules.keep.contains_key(k) {
                    return Err(format!("viseme '{}': unknown keep class '{k}'", v.code));
                }
            }
        }
        Ok(())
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
    type Err = String;
    fn from_str(s: &str) -> Result<BlendMode, String> {
        match s {
            "weighted" => Ok(BlendMode::Weighted),
            "speech-aware" | "speech" => Ok(BlendMode::SpeechAware),
            other => Err(format!(
                "unknown blend '{other}': choose speech-aware or weighted"
            )),
        }
    }
}

fn listed(list: &[String], control: &str) -> bool {
    let stem = control
        .strip_suffix("_left")
        .or_else(|| control.strip_suffix("_right"));
    list.iter()
        .any(|n| n == control || Some(n.as_str()) == stem)
}

fn scale_of(map: &BTreeMap<String, f32>, control: &str) -> Option<f32> {
    let stem = control
        .strip_suffix("_left")
        .or_else(|| control.strip_suffix("_right"));
    map.get(control)
        .or_else(|| stem.and_then(|s| map.get(s)))
        .copied()
}

/// Blend an emotion (weight `w_e`) with a viseme posture (weight `w_v`) into a pose.
pub fn blend(
    rig: &Rig,
    emotion: &Posture,
    w_e: f32,
    viseme: &Posture,
    w_v: f32,
    keep: Option<&KeepRule>,
    mode: BlendMode,
) -> Pose {
    let mut pose = Pose::neutral(rig);
    for (i, c) in rig.controls.iter().enumerate() {
        let (e, v) = (
            emotion.value_for(&c.name) * w_e,
            viseme.value_for(&c.name) * w_v,
        );
        let value = match (mode, keep) {
            (BlendMode::SpeechAware, Some(rule)) if listed(&rule.hold, &c.name) => {
                v + e * (1.0 - w_v)
            }
            (BlendMode::SpeechAware, Some(rule)) if scale_of(&rule.scale, &c.name).is_some() => {
                let s = scale_of(&rule.scale, &c.name).unwrap();
                v + e * (1.0 - w_v * (1.0 - s))
            }
            (BlendMode::SpeechAware, Some(rule)) if listed(&rule.floor, &c.name) => v.max(e),
            _ => v + e,
        };
        pose.values[i] = value.clamp(c.min, c.max);
    }
    pose
}
