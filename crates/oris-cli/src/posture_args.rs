//! Building a pose from the command line: emotions, action units, a viseme, the blend, and
//! direct control values.

use crate::input_error;
use anyhow::Result;
use clap::Args;
use oris::face::Pose;
use oris::speech::expression::Posture;
use oris::speech::viseme::{blend, BlendMode};
use oris::Character;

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
                .ok()
                .filter(|x: &f32| x.is_finite())
                .ok_or_else(|| input_error(format!("{what} '{item}': '{v}' is not a number")))?;
            Ok((n.trim().to_string(), v))
        }
        None => Ok((item.trim().to_string(), default)),
    }
}

impl PostureArgs {
    /// The emotion side of the blend: every --emotion and --au summed.
    pub fn emotion_posture(&self, lib: &Character) -> Result<Posture> {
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

    pub fn pose(&self, lib: &Character) -> Result<Pose> {
        let rig = &lib.rig;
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
                if !(0.0..=1.0).contains(&t) {
                    return Err(input_error(format!(
                        "--viseme '{v}': the glide position must be 0 to 1"
                    )));
                }
                let vis = lib.visemes.get(&code).ok_or_else(|| {
                    input_error(format!("unknown viseme '{code}' (see `oris visemes`)"))
                })?;
                let keep = lib.keep.of(vis.keep.as_deref());
                blend(rig, &emotion, we, &vis.at(t), wv, keep, mode)
            }
            None => emotion.scaled(we).to_pose(rig),
        };
        for item in &self.muscles {
            let (name, value) = item
                .split_once('=')
                .ok_or_else(|| input_error(format!("--muscle '{item}': expected NAME=VALUE")))?;
            let value: f32 = value
                .trim()
                .parse()
                .ok()
                .filter(|x: &f32| x.is_finite())
                .ok_or_else(|| {
                    input_error(format!("--muscle '{item}': '{value}' is not a number"))
                })?;
            pose.set(rig, name.trim(), value)
                .map_err(|e| input_error(e.to_string()))?;
        }
        Ok(pose)
    }
}
