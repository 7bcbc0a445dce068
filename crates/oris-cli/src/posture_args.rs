//! Building a pose from the command line: emotions, action units, a viseme, the blend, and
//! direct control values; plus the expression and viseme libraries (embedded or user files).

use crate::input_error;
use anyhow::Result;
use clap::Args;
use oris_speech::expression::{Expressions, Posture};
use oris_speech::viseme::{blend, BlendMode, BlendRules, Visemes};
use oris_face::{Pose, Rig};
use std::path::PathBuf;

#[derive(Args, Clone, Debug, Default)]
pub struct LibraryArgs {
    /// Extra or replacement action units (TOML like assets/expressions/facs.toml).
    #[arg(long = "facs", value_name = "FILE")]
    pub facs_file: Option<PathBuf>,
    /// Extra or replacement emotions (TOML like assets/expressions/emotions.toml).
    #[arg(long = "emotions", value_name = "FILE")]
    pub emotions_file: Option<PathBuf>,
    /// Extra or replacement visemes (TOML like assets/visemes/dectalk.toml).
    #[arg(long = "visemes", value_name = "FILE")]
    pub visemes_file: Option<PathBuf>,
}

pub struct Library {
    pub expressions: Expressions,
    pub visemes: Visemes,
    pub rules: BlendRules,
}

fn read(path: &PathBuf) -> Result<String> {
    std::fs::read_to_string(path)
        .map_err(|e| input_error(format!("{}: cannot read: {e}", path.display())))
}

impl LibraryArgs {
    pub fn load(&self, rig: &Rig) -> Result<Library> {
        let mut expressions = Expressions::embedded();
        if let Some(p) = &self.facs_file {
            expressions
                .add_facs(&read(p)?, &p.display().to_string())
                .map_err(|e| input_error(e.to_string()))?;
        }
        if let Some(p) = &self.emotions_file {
            expressions
                .add_emotions(&read(p)?, &p.display().to_string())
                .map_err(|e| input_error(e.to_string()))?;
        }
        let mut visemes = Visemes::embedded();
        if let Some(p) = &self.visemes_file {
            visemes
                .add(&read(p)?, &p.display().to_string())
                .map_err(|e| input_error(e.to_string()))?;
        }
        let rules = BlendRules::embedded();
        let source = |p: &Option<PathBuf>, d: &str| {
            p.as_ref()
                .map(|p| p.display().to_string())
                .unwrap_or(d.to_string())
        };
        for e in expressions.emotions.values() {
            e.posture.check(rig).map_err(|r| {
                input_error(format!(
                    "{}: emotion '{}': {r}",
                    source(&self.emotions_file, "embedded emotions"),
                    e.name
                ))
            })?;
        }
        for au in expressions.aus.values() {
            au.posture.check(rig).map_err(|r| {
                input_error(format!(
                    "{}: AU {}: {r}",
                    source(&self.facs_file, "embedded FACS"),
                    au.code
                ))
            })?;
        }
        visemes.check(rig, &rules).map_err(|r| {
            input_error(format!(
                "{}: {r}",
                source(&self.visemes_file, "embedded visemes")
            ))
        })?;
        Ok(Library {
            expressions,
            visemes,
            rules,
        })
    }
}

#[derive(Args, Clone, Debug, Default)]
pub struct PostureArgs {
    /// An emotion and its intensity, NAME[:0..1] (repeatable), e.g. happiness:0.8.
    #[arg(long = "emotion", short = 'e', value_name = "NAME[:I]")]
    pub emotions: Vec<String>,
    /// FACS action units, e.g. "12:0.6" or "6+12" or "L14:0.8" (repeatable).
    #[arg(long = "au", value_name = "AUS")]
    pub aus: Vec<String>,
    /// A viseme by DECtalk code, CODE[:T] (T: where along a diphthong's glide, 0..1).
    #[arg(long, value_name = "CODE[:T]")]
    pub viseme: Option<String>,
    /// speech-aware (default: the viseme's articulation keeps priority) or weighted (the paper's).
    #[arg(long, default_value = "speech-aware")]
    pub blend: String,
    /// Blend weights W_EMOTION,W_VISEME.
    #[arg(long, default_value = "1,1", value_name = "WE,WV")]
    pub weights: String,
    /// A control and its value, NAME=VALUE (repeatable); set after everything else.
    #[arg(long = "muscle", short = 'm', value_name = "NAME=VALUE")]
    pub muscles: Vec<String>,
}

fn split_value(item: &str, sep: char, default: f32, what: &str) -> Result<(String, f32)> {
    match item.split_once(sep) {
        Some((n, v)) => {
            let v: f32 = v
                .trim()
                .parse()
                .map_err(|_| input_error(format!("{what} '{item}': '{v}' is not a number")))?;
            Ok((n.trim().to_string(), v))
        }
        None => Ok((item.trim().to_string(), default)),
    }
}

impl PostureArgs {
    /// The emotion side of the blend: every --emotion and --au summed.
    pub fn emotion_posture(&self, lib: &Library) -> Result<Posture> {
        let mut p = Posture::default();
        for e in &self.emotions {
            let (name, i) = split_value(e, ':', 1.0, "--emotion")?;
            p.add_posture(&lib.expressions.emotion(&name, i).map_err(input_error)?);
        }
        for a in &self.aus {
            p.add_posture(
                &lib.expressions
                    .parse_aus(a)
                    .map_err(|e| input_error(format!("--au '{a}': {e}")))?,
            );
        }
        Ok(p)
    }

    pub fn pose(&self, rig: &Rig, lib: &Library) -> Result<Pose> {
        let emotion = self.emotion_posture(lib)?;
        let mode: BlendMode = self.blend.parse().map_err(input_error)?;
        let (we, wv) = self
            .weights
            .split_once(',')
            .and_then(|(a, b)| Some((a.trim().parse::<f32>().ok()?, b.trim().parse::<f32>().ok()?)))
            .filter(|(a, b)| (0.0..=1.0).contains(a) && (0.0..=1.0).contains(b))
            .ok_or_else(|| {
                input_error(format!(
                    "--weights '{}': expected two numbers 0..1, e.g. 0.6,1",
                    self.weights
                ))
            })?;
        let mut pose = match &self.viseme {
            Some(v) => {
                let (code, t) = split_value(v, ':', 0.0, "--viseme")?;
                let vis = lib.visemes.get(&code).ok_or_else(|| {
                    input_error(format!("unknown viseme '{code}' (see `oris visemes`)"))
                })?;
                let keep = vis.keep.as_ref().and_then(|k| lib.rules.keep.get(k));
                blend(rig, &emotion, we, &vis.at(t), wv, keep, mode)
            }
            None => emotion.scaled(we).to_pose(rig),
        };
        for item in &self.muscles {
            let (name, value) = item
                .split_once('=')
                .ok_or_else(|| input_error(format!("--muscle '{item}': expected NAME=VALUE")))?;
            let value: f32 = value.trim().parse().map_err(|_| {
                input_error(format!("--muscle '{item}': '{value}' is not a number"))
            })?;
            pose.set(rig, name.trim(), value)
                .map_err(|e| input_error(e.to_string()))?;
        }
        Ok(pose)
    }
}
