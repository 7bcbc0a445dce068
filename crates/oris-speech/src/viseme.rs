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

/// The embedded viseme table (`assets/visemes/dectalk.toml`): one `[viseme.<code>]` per
/// DECtalk phoneme (silence, the 55 phonemes, pause). Read by [`Visemes::embedded`].
pub const VISEMES: &str = include_str!("../assets/visemes/dectalk.toml");
/// The embedded keep rules of the speech-aware blend (`assets/visemes/blend.toml`): one
/// `[keep.<class>]` per keep class. Read by [`BlendRules::embedded`].
pub const BLEND_RULES: &str = include_str!("../assets/visemes/blend.toml");

/// The visible mouth posture of one phoneme: steady, or a glide from `start` to `end`.
#[derive(Clone, Debug, PartialEq)]
pub struct Viseme {
    /// The DECtalk phoneme code it belongs to (the `<code>` of `[viseme.<code>]`: "iy",
    /// "_", "pause").
    pub code: String,
    /// The keep class, i.e. the articulation a speech-aware blend protects against an
    /// emotion (`keep`: "closure", "labiodental", "dental", "rounding", "open"; a key of the
    /// blend rules). `None`: the viseme blends as in the paper.
    pub keep: Option<String>,
    /// The posture (`muscles` in the file), or a diphthong's posture where the glide starts
    /// (`start`). Speech-function values, side-less names meaning both sides.
    pub start: Posture,
    /// For diphthongs: where the glide ends (`end` in the file; a glide must give both
    /// `start` and `end`, a steady viseme only `muscles`).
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
    /// True for a diphthong's viseme (one with an `end` posture).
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
    /// The visemes in file order, one per code (a later file replaces an entry in place and
    /// appends new codes).
    pub list: Vec<Viseme>,
}

impl Visemes {
    /// The embedded DECtalk table ([`VISEMES`]).
    pub fn embedded() -> Visemes {
        let mut v = Visemes { list: Vec::new() };
        v.add(VISEMES, "<embedded dectalk.toml>")
            .expect("embedded visemes");
        v
    }

    /// The viseme of a phoneme code (exact code; aliases are not resolved here).
    pub fn get(&self, code: &str) -> Option<&Viseme> {
        self.list.iter().find(|v| v.code == code)
    }

    /// Add or replace visemes from a file of the format of [`VISEMES`]; `source` names it
    /// in errors. Each entry gives either `muscles` or both `start` and `end`, and an
    /// optional `keep`; names are checked against a rig later ([`Visemes::check`]).
    pub fn add(&mut self, text: &str, source: &str) -> Result<(), PostureError> {
        let f: VisemeFile = toml::from_str(text).map_err(|e| PostureError::Syntax {
            source_name: source.into(),
            message: crate::datafile::toml_message(text, &e),
        })?;
        crate::datafile::check_numbers(text, source)?;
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
        self.bind(rig, &KeepRules::compile(rules, rig)).map(|_| ())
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

/// One keep class of the blend rules (`[keep.<class>]` in `blend.toml`): which controls the
/// viseme's articulation protects from an emotion, and how. Control names without a side
/// cover both sides; a control listed nowhere blends as in the paper ([`Treatment::Add`]).
/// When a control is listed more than once, hold wins over scale, scale over floor.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KeepRule {
    /// Controls whose viseme value wins (`hold`): `w_v * viseme + w_e * emotion * (1 - w_v)`,
    /// at full viseme weight the viseme's value alone ([`Treatment::Hold`]).
    #[serde(default)]
    pub hold: Vec<String>,
    /// Controls whose emotion contribution is scaled (`scale`, control -> `s`, 0..1): the
    /// emotion is multiplied by `1 - w_v * (1 - s)`, so by `s` at full viseme weight
    /// ([`Treatment::Scale`]; rounding resists spreading).
    #[serde(default)]
    pub scale: BTreeMap<String, f32>,
    /// Controls where the larger of the weighted viseme and emotion values wins (`floor`):
    /// the articulation is a floor the emotion may exceed ([`Treatment::Floor`]; an open
    /// vowel still opens, no wider).
    #[serde(default)]
    pub floor: Vec<String>,
}

/// The speech-aware blend's rules as read from `blend.toml`, by name; [`KeepRules::compile`]
/// turns them into per-control treatments for one rig.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BlendRules {
    /// The keep classes by name (`[keep.closure]`, `[keep.rounding]`, ...); a viseme's `keep`
    /// must name one of them.
    pub keep: BTreeMap<String, KeepRule>,
}

impl BlendRules {
    /// The embedded rules ([`BLEND_RULES`]).
    pub fn embedded() -> BlendRules {
        toml::from_str(BLEND_RULES).expect("embedded blend rules")
    }
}

/// How an emotion and a viseme combine, per control. Parsed from "weighted" or
/// "speech-aware" (also "speech").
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
