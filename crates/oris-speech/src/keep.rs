//! The speech-aware blend's keep rules (`assets/visemes/blend.toml`), compiled once against
//! a rig into one typed rule set that the posture blend and the timeline both use.
//!
//! Contract: a keep class (closure, labiodental, dental, rounding, open) says, per control,
//! how the articulation that makes a viseme visible meets an emotion: [`Treatment::Hold`]
//! (the viseme's value alone), [`Treatment::Scale`] (the emotion scaled down),
//! [`Treatment::Floor`] (the larger of the two) or [`Treatment::Add`] (the paper's sum).
//! Names are matched once, at compile time (a side-less name covers both sides; hold wins
//! over scale, scale over floor); afterwards everything is by control index.

use crate::viseme::BlendRules;
use oris_face::curve::{names_control, side_stem};
use oris_face::Rig;

/// How one control of one keep class combines an emotion value `e` with a viseme value `v`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Treatment {
    /// `v + e`: the paper's weighted blend.
    Add,
    /// The viseme's value: the articulation must be reached.
    Hold,
    /// `v + e * s`: the emotion, scaled down by `s`, rides on the articulation.
    Scale(f32),
    /// `max(v, e)`: the articulation is a floor the emotion may exceed.
    Floor,
}

impl Treatment {
    /// Blend with the viseme at weight `w_v` (0..1): at `w_v` = 0 every treatment adds.
    pub fn blend(self, e: f32, v: f32, w_v: f32) -> f32 {
        match self {
            Treatment::Hold => v + e * (1.0 - w_v),
            Treatment::Scale(s) => v + e * (1.0 - w_v * (1.0 - s)),
            Treatment::Floor => v.max(e),
            Treatment::Add => v + e,
        }
    }

    /// Blend with the viseme at full weight, as the timeline does (the same as
    /// [`Treatment::blend`] at `w_v` = 1, written in its simplest arithmetic).
    pub fn at_full_weight(self, e: f32, v: f32) -> f32 {
        match self {
            Treatment::Hold => v,
            Treatment::Scale(s) => v + e * s,
            Treatment::Floor => v.max(e),
            Treatment::Add => e + v,
        }
    }
}

/// Every keep class's treatment of every control of one rig.
#[derive(Clone, Debug, PartialEq)]
pub struct KeepRules {
    classes: Vec<String>,
    /// `treatment[class][control]`.
    treatment: Vec<Vec<Treatment>>,
}

impl KeepRules {
    /// Compile the rules against the rig's controls.
    pub fn compile(rules: &BlendRules, rig: &Rig) -> KeepRules {
        let classes: Vec<String> = rules.keep.keys().cloned().collect();
        let treatment = classes
            .iter()
            .map(|k| {
                let r = &rules.keep[k];
                rig.controls
                    .iter()
                    .map(|c| {
                        let n = c.name.as_str();
                        let scale = r
                            .scale
                            .get(n)
                            .or_else(|| side_stem(n).and_then(|(stem, _)| r.scale.get(stem)));
                        if r.hold.iter().any(|h| names_control(h, n)) {
                            Treatment::Hold
                        } else if let Some(s) = scale {
                            Treatment::Scale(*s)
                        } else if r.floor.iter().any(|f| names_control(f, n)) {
                            Treatment::Floor
                        } else {
                            Treatment::Add
                        }
                    })
                    .collect()
            })
            .collect();
        KeepRules { classes, treatment }
    }

    /// The keep classes, in order (their indices are class numbers).
    pub fn classes(&self) -> &[String] {
        &self.classes
    }

    /// The number of a keep class.
    pub fn class(&self, name: &str) -> Option<usize> {
        self.classes.iter().position(|c| c == name)
    }

    /// A class's treatment of every control, by control index.
    pub fn treatments(&self, class: usize) -> &[Treatment] {
        &self.treatment[class]
    }

    /// The treatments of a class by name (None for no class or an unknown one).
    pub fn of(&self, class: Option<&str>) -> Option<&[Treatment]> {
        class
            .and_then(|c| self.class(c))
            .map(|k| self.treatments(k))
    }
}
