//! The timeline: phones and emotion tracks in, one pose per frame out (Edge & Maddock 2.3,
//! with the coarticulation, eyes and tongue the paper lists as missing).
//!
//! Contract: from phones with times ([`crate::speech`]), the viseme table and keep rules
//! bound to the rig, the coarticulation table, emotion tracks with envelopes, and options
//! (fps, duration, mode, seed), compute a [`Pose`] for every frame. Same inputs and seed,
//! same poses. Nothing here renders or reads files.
//!
//! The work is a chain of passes over the frame times, each with its own contract:
//! 1. `segments`: each phone with its viseme targets (by control index), dominance and
//!    keep class;
//! 2. `envelopes`: the emotion tracks summed under their envelopes, per frame;
//! 3. the speech track (`coarticulation::speech_track`, by [`Mode`]): the coarticulated
//!    viseme targets, per frame;
//! 4. `class_shares`: each keep class's share of the speech (by dominance, with the hard
//!    constraints taking what they need), per frame;
//! 5. `blend_frames`: emotion and speech combined per control by the shares' treatments
//!    (or summed, for the weighted blend), clamped;
//! 6. `eye_pass`: blinks close the upper lids, saccades turn the eyes, the lids follow.
//!
//! (These passes are private; [`animate`] and [`animate_at`] run them in this order.)

pub mod coarticulation;
pub mod eyes;
pub mod rng;

use crate::error::Error;
use crate::expression::Posture;
use crate::keep::{KeepRules, Treatment};
use crate::phoneme::{Dominance, Inventory};
use crate::pose::Pose;
use crate::rig::{ControlKind, Rig};
use crate::speech::Phone;
use crate::viseme::{BlendMode, BoundVisemes};
pub use coarticulation::Coarticulation;
pub use eyes::{EyeOptions, EyeTrack};
use oris_face::curve::{smoothstep, smoothstep_clamped};

/// How the speech track moves from viseme to viseme. Parsed from "linear", "coarticulated"
/// or "dynamic".
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Mode {
    /// The paper's: linear interpolation between viseme targets.
    Linear,
    /// Cohen-Massaro dominance blending with hard constraints (the default).
    #[default]
    Coarticulated,
    /// Each control a damped second-order system (per-group natural frequency and damping
    /// ratio) driven by the step targets of the phone under way `lead_ms` ahead; no
    /// dominance functions and no hard constraints: coarticulation comes from the dynamics.
    Dynamic,
}

impl std::str::FromStr for Mode {
    type Err = Error;
    fn from_str(s: &str) -> Result<Mode, Error> {
        match s {
            "linear" => Ok(Mode::Linear),
            "coarticulated" => Ok(Mode::Coarticulated),
            "dynamic" => Ok(Mode::Dynamic),
            o => Err(Error::UnknownMode(o.to_string())),
        }
    }
}

/// An emotion over time: its posture at full weight, scaled by `weight`, ramping in over
/// `onset` seconds from `start` and out over `offset` seconds before `end`.
#[derive(Clone, Debug, PartialEq)]
pub struct EmotionTrack {
    /// The posture at full weight.
    pub posture: Posture,
    /// 0..1.
    pub weight: f32,
    /// Seconds.
    pub start: f64,
    /// Seconds (infinite: to the end).
    pub end: f64,
    /// Ramp-in seconds.
    pub onset: f64,
    /// Ramp-out seconds.
    pub offset: f64,
}

impl EmotionTrack {
    /// The track's weight at time `t` (smooth ramps in and out, 0 outside the track).
    pub fn envelope(&self, t: f64) -> f32 {
        if t < self.start || t > self.end {
            return 0.0;
        }
        let up = if self.onset > 0.0 {
            smoothstep_clamped((t - self.start) / self.onset)
        } else {
            1.0
        };
        let down = if self.offset > 0.0 {
            smoothstep_clamped((self.end - t) / self.offset)
        } else {
            1.0
        };
        self.weight * (up.min(down)) as f32
    }
}

/// Frame rate, length, coarticulation, blend, eyes and seed of an animation.
#[derive(Clone, Debug, PartialEq)]
pub struct AnimationOptions {
    /// Frames per second (0..1000).
    pub fps: f64,
    /// Seconds; frames cover `0..duration` (round(duration * fps) frames).
    pub duration: f64,
    /// How the speech track moves.
    pub mode: Mode,
    /// How emotion and speech combine.
    pub blend: BlendMode,
    /// Blinks and saccades.
    pub eyes: EyeOptions,
    /// Seed of the blinks and saccades.
    pub seed: u64,
}

/// What the timeline needs from the data files, bound to the rig.
pub struct Library<'a> {
    /// The viseme table, by control index.
    pub visemes: &'a BoundVisemes,
    /// The speech-aware blend's keep rules, compiled for the rig.
    pub keep: &'a KeepRules,
    /// Durations and dominance of the phonemes.
    pub inventory: &'a Inventory,
    /// Reaches, dominance values, constraints, dynamics.
    pub coarticulation: &'a Coarticulation,
}

/// Poses over time.
#[derive(Clone, Debug, PartialEq)]
pub struct Animation {
    /// Frames per second.
    pub fps: f64,
    /// The time of each frame (seconds).
    pub times: Vec<f64>,
    /// One pose per frame.
    pub poses: Vec<Pose>,
    /// The blinks and saccades that were added.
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
    /// The keep class's number in the compiled rules.
    pub class: Option<usize>,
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
                let a = smoothstep(x) as f32;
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

/// Pass 1. Each phone with its viseme's targets, its dominance (from the inventory, through
/// the coarticulation table), its lip scale (tongue-only phonemes move the lips less) and
/// its keep class with the controls that class holds. A phone without a viseme is an error.
fn segments(lib: &Library, phones: &[Phone]) -> Result<Vec<Segment>, Error> {
    let co = lib.coarticulation;
    phones
        .iter()
        .map(|ph| {
            let v = lib
                .visemes
                .get(&ph.code)
                .ok_or_else(|| Error::NoViseme(ph.code.clone()))?;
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
            let held = v.class.map(|k| {
                lib.keep
                    .treatments(k)
                    .iter()
                    .enumerate()
                    .filter(|(_, t)| **t == Treatment::Hold)
                    .map(|(c, _)| c)
                    .collect::<Vec<usize>>()
            });
            Ok(Segment {
                start: ph.start,
                end: ph.end,
                centre: ph.centre(),
                duration: ph.duration(),
                alpha,
                lip_scale,
                keep: v.class.map(|k| lib.keep.classes()[k].clone()),
                class: v.class,
                held,
                start_target: v.start.clone(),
                end_target: v.end.clone(),
            })
        })
        .collect()
}

/// Pass 2. The emotion at each frame: every track's posture (by control index) times its
/// envelope, summed in track order.
fn envelopes(rig: &Rig, emotions: &[EmotionTrack], times: &[f64]) -> Vec<Vec<f32>> {
    let n = rig.controls.len();
    let dense: Vec<Vec<f32>> = emotions.iter().map(|e| e.posture.dense(rig)).collect();
    times
        .iter()
        .map(|&t| {
            let mut e = vec![0.0f32; n];
            for (track, dense) in emotions.iter().zip(&dense) {
                let w = track.envelope(t);
                if w > 0.0 {
                    for c in 0..n {
                        e[c] += w * dense[c];
                    }
                }
            }
            e
        })
        .collect()
}

/// Each keep class's share of the speech at one frame, and the share no class claims.
pub(crate) struct Shares {
    pub share: Vec<f64>,
    pub free: f32,
}

/// Pass 4. At each frame, each keep class's share of the speech: its phones' dominance over
/// the lips as a fraction of all nearby phones' (within 1.5 s); in coarticulated mode a
/// constrained class (closure, labiodental) takes the share its constraint needs and the
/// other classes make room.
fn class_shares(lib: &Library, segs: &[Segment], times: &[f64], mode: Mode) -> Vec<Shares> {
    let co = lib.coarticulation;
    let classes = lib.keep.classes();
    let lips_group = co
        .group
        .iter()
        .find(|g| g.name == "lips")
        .unwrap_or(&co.group[co.group.len() - 1]);
    times
        .iter()
        .map(|&t| {
            let mut share = vec![0.0f64; classes.len()];
            let mut total = 0.0;
            let mut forced: Vec<(usize, f64)> = Vec::new();
            let near_lo = segs.partition_point(|s| s.end < t - 1.5);
            for s in segs[near_lo..].iter().take_while(|s| s.start <= t + 1.5) {
                let d = coarticulation::dominance(co, s, lips_group, t);
                total += d;
                if let Some(k) = s.class {
                    share[k] += d;
                    if mode == Mode::Coarticulated
                        && co.constraints.classes.iter().any(|c| *c == classes[k])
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
            Shares { share, free }
        })
        .collect()
}

/// Pass 5. Emotion `e` and speech `v` into one pose per frame: summed (weighted blend), or
/// speech-aware: the unclaimed share sums them, each keep class's share applies its
/// treatment per control. Values are clamped to each control's range.
fn blend_frames(
    rig: &Rig,
    keep: &KeepRules,
    blend: BlendMode,
    emotion: &[Vec<f32>],
    speech: &[Vec<f32>],
    shares: &[Shares],
) -> Vec<Pose> {
    (0..speech.len())
        .map(|f| {
            let (e, v, sh) = (&emotion[f], &speech[f], &shares[f]);
            let mut pose = Pose::neutral(rig);
            for (c, ctl) in rig.controls.iter().enumerate() {
                let add = e[c] + v[c];
                let value = match blend {
                    BlendMode::Weighted => add,
                    BlendMode::SpeechAware => {
                        let mut x = sh.free * add;
                        for (k, w) in sh.share.iter().enumerate() {
                            let w = *w as f32;
                            if w > 0.0 {
                                x += w * keep.treatments(k)[c].at_full_weight(e[c], v[c]);
                            }
                        }
                        x
                    }
                };
                pose.values[c] = value.clamp(ctl.min, ctl.max);
            }
            pose
        })
        .collect()
}

/// Pass 6. The eyes: saccades add to the gaze controls, the upper lids follow the eyes'
/// pitch and close with each blink.
fn eye_pass(rig: &Rig, track: &EyeTrack, times: &[f64], poses: &mut [Pose]) {
    for (pose, &t) in poses.iter_mut().zip(times) {
        let closure = track.closure(t) as f32;
        let (yaw, pitch) = track.gaze(t);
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
    }
}

/// The most frames an animation may hold: 2.5 hours at 60 fps (each frame keeps a pose and
/// the passes' per-frame vectors, about 1 KiB with the default rig).
pub const MAX_FRAMES: u64 = 540_000;

/// The frames an animation of `duration` seconds at `fps` holds, `round(duration * fps)`,
/// or why it cannot be made: a frame rate outside 0..=1000, a duration outside 0..=24 h, or
/// more than [`MAX_FRAMES`]. A front end can ask before the speech exists (`oris say` with
/// its pauses).
pub fn frame_count(duration: f64, fps: f64) -> Result<u64, Error> {
    if !(fps.is_finite() && fps > 0.0 && fps <= 1000.0) {
        return Err(Error::FrameRate(fps));
    }
    if !(0.0..=24.0 * 3600.0).contains(&duration) {
        return Err(Error::Duration(duration));
    }
    let frames = (duration * fps).round() as u64;
    if frames > MAX_FRAMES {
        return Err(Error::TooManyFrames {
            frames,
            duration,
            fps,
            max: MAX_FRAMES,
        });
    }
    Ok(frames)
}

/// Animate phones and emotions into one pose per frame (`round(duration * fps)` frames).
pub fn animate(
    rig: &Rig,
    lib: &Library,
    phones: &[Phone],
    emotions: &[EmotionTrack],
    opts: &AnimationOptions,
) -> Result<Animation, Error> {
    let frames = frame_count(opts.duration, opts.fps)?;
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
) -> Result<Animation, Error> {
    let names: Vec<String> = rig.controls.iter().map(|c| c.name.clone()).collect();
    let co = lib.coarticulation;
    let segs = segments(lib, phones)?;
    let emotion = envelopes(rig, emotions, &times);
    let speech = coarticulation::speech_track(co, &segs, &co.groups_of(&names), &times, opts.mode);
    let shares = class_shares(lib, &segs, &times, opts.mode);
    let mut poses = blend_frames(rig, lib.keep, opts.blend, &emotion, &speech, &shares);
    let eye_track = eyes::eye_track(opts.duration, &opts.eyes, opts.seed);
    eye_pass(rig, &eye_track, &times, &mut poses);
    Ok(Animation {
        fps: opts.fps,
        times,
        poses,
        eyes: eye_track,
    })
}
