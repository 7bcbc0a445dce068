//! The timeline: phones and emotion tracks in, one pose per frame out (Edge & Maddock 2.3,
//! with the coarticulation, eyes and tongue the paper lists as missing).
//!
//! Contract: from phones with times ([`crate::speech`]), the viseme table, blend rules and
//! coarticulation table, emotion tracks with envelopes, and options (fps, duration, mode,
//! seed), compute a [`Pose`] for every frame: the speech track (see [`coarticulation`]) is
//! blended with the emotions frame by frame (speech-aware by default: each keep class weighs
//! in by its phones' share of dominance), then blinks and saccades drive the eyelids and
//! eyes. Same inputs and seed, same poses. Nothing here renders or reads files.

pub mod coarticulation;
pub mod eyes;
pub mod rng;

use crate::expression::Posture;
use crate::phoneme::{Dominance, Inventory};
use crate::pose::Pose;
use crate::rig::{ControlKind, Rig};
use crate::speech::Phone;
use crate::viseme::{BlendMode, BlendRules, Visemes};
pub use coarticulation::Coarticulation;
pub use eyes::{EyeOptions, EyeTrack};

#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Mode {
    Linear,
    #[default]
    Coarticulated,
    Dynamic,
}

impl std::str::FromStr for Mode {
    type Err = String;
    fn from_str(s: &str) -> Result<Mode, String> {
        match s {
            "linear" => Ok(Mode::Linear),
            "coarticulated" => Ok(Mode::Coarticulated),
            "dynamic" => Ok(Mode::Dynamic),
            o => Err(format!(
                "unknown mode '{o}': choose linear, coarticulated or dynamic"
            )),
        }
    }
}

/// An emotion over time: its posture at full weight, scaled by `weight`, ramping in over
/// `onset` seconds from `start` and out over `offset` seconds before `end`.
#[derive(Clone, Debug, PartialEq)]
pub struct EmotionTrack {
    pub posture: Posture,
    pub weight: f32,
    pub start: f64,
    pub end: f64,
    pub onset: f64,
    pub offset: f64,
}

impl EmotionTrack {
    pub fn envelope(&self, t: f64) -> f32 {
        if t < self.start || t > self.end {
            return 0.0;
        }
        let s = |x: f64| {
            let x = x.clamp(0.0, 1.0);
            x * x * (3.0 - 2.0 * x)
        };
        let up = if self.onset > 0.0 {
            s((t - self.start) / self.onset)
        } else {
            1.0
        };
        let down = if self.offset > 0.0 {
            s((self.end - t) / self.offset)
        } else {
            1.0
        };
        self.weight * (up.min(down)) as f32
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct AnimationOptions {
    pub fps: f64,
    /// Seconds; frames cover `0..duration` (round(duration * fps) frames).
    pub duration: f64,
    pub mode: Mode,
    pub blend: BlendMode,
    pub eyes: EyeOptions,
    pub seed: u64,
}

/// What the timeline needs from the data files.
pub struct Library<'a> {
    pub visemes: &'a Visemes,
    pub rules: &'a BlendRules,
    pub inventory: &'a Inventory,
    pub coarticulation: &'a Coarticulation,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Animation {
    pub fps: f64,
    pub times: Vec<f64>,
    pub poses: Vec<Pose>,
    pub eyes: EyeTrack,
}

/// A phone ready for the speech track: its viseme targets as dense control vectors.
#[derive(Clone, Debug)]
pub(crate) struct Segment {
    pub start: f64,
    pub end: f64,
    pub centre: f64,
    pub duration: f64,
    pub alpha: f64,
    pub lip_scale: f64,
    pub keep: Option<String>,
    /// Controls the keep class holds (indices), when it has any.
    pub held: Option<Vec<usize>>,
    pub start_target: Vec<f32>,
    pub end_target: Option<Vec<f32>>,
}

impl Segment {
    pub fn target_at(&self, t: f64) -> std::borrow::Cow<'_, [f32]> {
        match &self.end_target {
            None => std::borrow::Cow::Borrowed(&self.start_target),
            Some(end) => {
                let x = (((t - self.start) / self.duration.max(1e-6) - 0.2) / 0.65).clamp(0.0, 1.0);
                let a = (x * x * (3.0 - 2.0 * x)) as f32;
                std::borrow::Cow::Owned(
                    self.start_target
                        .iter()
                        .zip(end)
                        .map(|(s, e)| s + (e - s) * a)
                        .collect(),
                )
            }
        }
    }
    /// Key postures for linear interpolation.
    pub fn keys(&self) -> Vec<(f64, &[f32])> {
        match &self.end_target {
            None => vec![(self.centre, &self.start_target)],
            Some(end) => vec![
                (self.start + 0.3 * self.duration, &self.start_target),
                (self.start + 0.8 * self.duration, end),
            ],
        }
    }
}

fn matches(list: &[String], control: &str) -> bool {
    let stem = control
        .strip_suffix("_left")
        .or_else(|| control.strip_suffix("_right"));
    list.iter()
        .any(|n| n == control || Some(n.as_str()) == stem)
}

fn segments(rig: &Rig, lib: &Library, phones: &[Phone]) -> Result<Vec<Segment>, String> {
    let names: Vec<&str> = rig.controls.iter().map(|c| c.name.as_str()).collect();
    let dense = |p: &Posture| names.iter().map(|n| p.value_for(n)).collect::<Vec<f32>>();
    let co = lib.coarticulation;
    phones
        .iter()
        .map(|ph| {
            let v = lib
                .visemes
                .get(&ph.code)
                .ok_or_else(|| format!("no viseme for phoneme /{}/", ph.code))?;
            let dominance = lib
                .inventory
                .get(&ph.code)
                .map(|p| p.dominance)
                .unwrap_or(Dominance::Medium);
            let alpha = co.dominance.get(dominance.as_str()).copied().unwrap_or(0.6);
            let lip_scale = if co.tongue_only.phonemes.iter().any(|c| c == &ph.code) {
                co.tongue_only.lip_scale
            } else {
                1.0
            };
            let held = v
                .keep
                .as_ref()
                .and_then(|k| lib.rules.keep.get(k))
                .map(|rule| {
                    (0..names.len())
                        .filter(|&c| matches(&rule.hold, names[c]))
                        .collect::<Vec<usize>>()
                });
            Ok(Segment {
                start: ph.start,
                end: ph.end,
                centre: ph.centre(),
                duration: ph.duration(),
                alpha,
                lip_scale,
                keep: v.keep.clone(),
                held,
                start_target: dense(&v.start),
                end_target: v.end.as_ref().map(dense),
            })
        })
        .collect()
}

/// Animate phones and emotions into one pose per frame (`round(duration * fps)` frames).
pub fn animate(
    rig: &Rig,
    lib: &Library,
    phones: &[Phone],
    emotions: &[EmotionTrack],
    opts: &AnimationOptions,
) -> Result<Animation, String> {
    if !(opts.fps.is_finite() && opts.fps > 0.0 && opts.fps <= 1000.0) {
        return Err(format!(
            "frame rate {} must be between 0 and 1000",
            opts.fps
        ));
    }
    if !(opts.duration.is_finite() && opts.duration >= 0.0 && opts.duration <= 24.0 * 3600.0) {
        return Err(format!(
            "duration {} must be 0 to 24 hours in seconds",
            opts.duration
        ));
    }
    let frames = (opts.duration * opts.fps).round() as usize;
    let times: Vec<f64> = (0..frames).map(|f| f as f64 / opts.fps).collect();
    animate_at(rig, lib, phones, emotions, opts, times)
}

/// The same at chosen times (sorted ascending), e.g. exactly at phone centres.
pub fn animate_at(
    rig: &Rig,
    lib: &Library,
    phones: &[Phone],
    emotions: &[EmotionTrack],
    opts: &AnimationOptions,
    times: Vec<f64>,
) -> Result<Animation, String> {
    let frames = times.len();
    let names: Vec<String> = rig.controls.iter().map(|c| c.name.clone()).collect();
    let co = lib.coarticulation;
    let groups = co.groups_of(&names);
    let segs = segments(rig, lib, phones)?;
    let speech = coarticulation::speech_track(co, &segs, &groups, &times, opts.mode);

    // per keep class, its rule applied to each control: 0 add, 1 hold, 2 scale(s), 3 floor
    let classes: Vec<&String> = lib.rules.keep.keys().collect();
    let rule_of: Vec<Vec<(u8, f32)>> = classes
        .iter()
        .map(|k| {
            let r = &lib.rules.keep[*k];
            names
                .iter()
                .map(|n| {
                    if matches(&r.hold, n) {
                        (1, 0.0)
                    } else if let Some(s) = r.scale.get(n).or_else(|| {
                        n.strip_suffix("_left")
                            .or(n.strip_suffix("_right"))
                            .and_then(|b| r.scale.get(b))
                    }) {
                        (2, *s)
                    } else if matches(&r.floor, n) {
                        (3, 0.0)
                    } else {
                        (0, 0.0)
                    }
                })
                .collect()
        })
        .collect();
    let emotion_dense: Vec<Vec<f32>> = emotions
        .iter()
        .map(|e| names.iter().map(|n| e.posture.value_for(n)).collect())
        .collect();
    let eye_track = eyes::eye_track(opts.duration, &opts.eyes, opts.seed);
    let lips_group = co
        .group
        .iter()
        .find(|g| g.name == "lips")
        .unwrap_or(&co.group[co.group.len() - 1]);
    let mut poses = Vec::with_capacity(frames);
    for (f, &t) in times.iter().enumerate() {
        // the emotion at t
        let mut e = vec![0.0f32; names.len()];
        for (track, dense) in emotions.iter().zip(&emotion_dense) {
            let w = track.envelope(t);
            if w > 0.0 {
                for c in 0..names.len() {
                    e[c] += w * dense[c];
                }
            }
        }
        // each keep class's share of the speech at t
        let mut share = vec![0.0f64; classes.len()];
        let mut total = 0.0;
        let mut forced: Vec<(usize, f64)> = Vec::new();
        let near_lo = segs.partition_point(|s| s.end < t - 1.5);
        for s in segs[near_lo..].iter().take_while(|s| s.start <= t + 1.5) {
            let d = coarticulation::dominance(co, s, lips_group, t);
            total += d;
            if let Some(k) = classes.iter().position(|k| Some(*k) == s.keep.as_ref()) {
                share[k] += d;
                if opts.mode == Mode::Coarticulated
                    && co.constraints.classes.iter().any(|c| c == classes[k])
                {
                    forced.push((k, coarticulation::constraint_weight(co, s, t)));
                }
            }
        }
        if total > 0.0 {
            share.iter_mut().for_each(|s| *s /= total);
        }
        // a hard constraint takes the share it needs; the other classes make room
        for (k, w) in forced {
            if w > share[k] {
                let others: f64 = share
                    .iter()
                    .enumerate()
                    .filter(|(i, _)| *i != k)
                    .map(|(_, s)| s)
                    .sum();
                let room = (1.0 - w).max(0.0);
                if others > room && others > 0.0 {
                    let f = room / others;
                    share
                        .iter_mut()
                        .enumerate()
                        .filter(|(i, _)| *i != k)
                        .for_each(|(_, s)| *s *= f);
                }
                share[k] = w;
            }
        }
        let free = (1.0 - share.iter().sum::<f64>()).max(0.0) as f32;
        let v = &speech[f];
        let mut pose = Pose::neutral(rig);
        for (c, ctl) in rig.controls.iter().enumerate() {
            let add = e[c] + v[c];
            let value = match opts.blend {
                BlendMode::Weighted => add,
                BlendMode::SpeechAware => {
                    let mut x = free * add;
                    for (k, w) in share.iter().enumerate() {
                        let w = *w as f32;
                        if w > 0.0 {
                            x += w * match rule_of[k][c] {
                                (1, _) => v[c],
                                (2, s) => v[c] + e[c] * s,
                                (3, _) => v[c].max(e[c]),
                                _ => add,
                            };
                        }
                    }
                    x
                }
            };
            pose.values[c] = value.clamp(ctl.min, ctl.max);
        }
        // eyes: blinks close the upper lids, saccades turn the eyes, the lids follow the pitch
        let closure = eye_track.closure(t) as f32;
        let (yaw, pitch) = eye_track.gaze(t);
        for (c, ctl) in rig.controls.iter().enumerate() {
            match ctl.kind {
                ControlKind::GazeYaw => {
                    pose.values[c] =
                        (pose.values[c] + (yaw.to_radians() as f32) / rig.max_yaw).clamp(-1.0, 1.0)
                }
                ControlKind::GazePitch => {
                    pose.values[c] = (pose.values[c] + (pitch.to_radians() as f32) / rig.max_pitch)
                        .clamp(-1.0, 1.0)
                }
                _ => {}
            }
        }
        let pitch_value = (pitch.to_radians() as f32) / rig.max_pitch;
        for (c, ctl) in rig.controls.iter().enumerate() {
            if let ControlKind::Eyelid(k) = ctl.kind {
                if rig.eyelids[k].lid == crate::eye::Lid::Upper {
                    let open = (pose.values[c] + 0.3 * pitch_value).clamp(-1.0, 1.0);
                    pose.values[c] = open + (-1.0 - open) * closure;
                }
            }
        }
        poses.push(pose);
    }
    Ok(Animation {
        fps: opts.fps,
        times,
        poses,
        eyes: eye_track,
    })
}
