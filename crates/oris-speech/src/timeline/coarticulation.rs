//! The speech track: per frame, the viseme posture of the moment, by one of three modes.
//!
//! - `linear`: Edge & Maddock's interpolation between key postures at phone centres
//!   (diphthongs: their start at 30% and their end at 80% of the phone);
//! - `coarticulated`: Cohen-Massaro dominance blending, `F(t) = sum D_s(t) T_s / sum D_s(t)`
//!   with per-group reaches, plus hard constraints (closures, labiodental contact);
//! - `dynamic`: each control a damped second-order system driven by the phones' targets,
//!   looked ahead by a lead: coarticulation from muscle properties, bottom-up.
//!
//! Contract: takes the segments (phones with dense viseme targets, dominance and keep
//! class), each control's group and the frame times; gives values that are dense, one per
//! rig control, unclamped (the caller blends and clamps). The table of reaches, dominance
//! magnitudes, constraints and dynamics is data (`assets/animation/coarticulation.toml`,
//! [`Coarticulation`]). Nothing here knows emotions, eyes or control names beyond the
//! groups' patterns.

use super::{Mode, Segment};
use serde::Deserialize;
use std::collections::BTreeMap;

/// The embedded coarticulation table (`assets/animation/coarticulation.toml`), read by
/// [`Coarticulation::embedded`].
pub const COARTICULATION: &str = include_str!("../../assets/animation/coarticulation.toml");

/// One control group (`[[group]]`): controls that share their coarticulation timing, so the
/// lips can anticipate a rounded vowel earlier than the tongue moves. Every control belongs
/// to exactly one group.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GroupSpec {
    /// The group's name (`name`). "tongue" is special: tongue-only phonemes keep their full
    /// dominance over it (see [`TongueOnly`]); "lips" is the group whose dominance gives the
    /// keep classes their share of the speech.
    pub name: String,
    /// The controls of the group (`controls`): control names, side-less stems covering both
    /// sides, prefix patterns such as `"tongue_*"`, or `"*"` for every control. The first
    /// group (in file order) that matches a control is its group; a control no group matches
    /// falls to the last group.
    pub controls: Vec<String>,
    /// Anticipation reach in milliseconds (`anticipation_ms`): how far before a phone's
    /// centre (beyond the held middle 70% of the phone) its dominance has fallen to 1/e.
    /// Embedded: 200 ms for rounding, 85 ms for jaw and lips, 70 ms for the tongue.
    pub anticipation_ms: f64,
    /// Carry-over reach in milliseconds (`carryover_ms`): the same after the centre.
    /// Embedded: 150 ms for rounding, 75 ms for jaw and lips, 70 ms for the tongue.
    pub carryover_ms: f64,
    /// Dynamic mode: natural frequency of the group's controls, Hz (`frequency_hz`; embedded
    /// 4 to 8 Hz).
    pub frequency_hz: f64,
    /// Dynamic mode: damping ratio (`damping`; 1 = critically damped, below 1 overshoots).
    pub damping: f64,
}

/// Phonemes whose visible articulation is the tongue (`[tongue_only]`): their dominance over
/// every group but "tongue" is scaled down, so the lips and jaw take their neighbours' shape
/// (t, d, n, k, g, ... in the embedded table).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TongueOnly {
    /// Inventory codes of the tongue-only phonemes (`phonemes`), compared with each phone's
    /// code as written.
    pub phonemes: Vec<String>,
    /// Factor on their dominance outside the tongue group (`lip_scale`, 0..1; embedded 0.25).
    pub lip_scale: f64,
}

/// Hard constraints of the coarticulated mode (`[constraints]`): a phone whose viseme's keep
/// class is listed reaches the controls that class holds exactly over the middle of the
/// phone, whatever the dominance blend says, and blends in and out around it.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Constraints {
    /// Keep classes that are hard constraints (`classes`; embedded "closure" and
    /// "labiodental": the lips must close for p b m, touch the teeth for f v).
    pub classes: Vec<String>,
    /// Start of the held core as a fraction of the phone's duration (`from`, 0..1; embedded
    /// 0.2).
    pub from: f64,
    /// End of the held core as a fraction of the phone's duration (`to`, 0..1; embedded
    /// 0.8). The centre is always held, even when `from > 0.5` or `to < 0.5`.
    pub to: f64,
    /// Linear ramp in and out of the core, milliseconds (`ramp_ms`; embedded 35 ms).
    pub ramp_ms: f64,
}

/// The dynamic mode's settings (`[dynamic]`).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DynamicSpec {
    /// How far ahead the targets are looked up, milliseconds (`lead_ms`; embedded 50 ms):
    /// muscles act before the sound.
    pub lead_ms: f64,
}

/// The coarticulation table: how speech postures flow into each other. Cohen & Massaro's
/// dominance `D = alpha * exp(-(|tau|' / reach)^shape)`, where `tau` is the time to the
/// phone's centre, `|tau|'` is `|tau|` less 35% of the phone's duration (0 inside the held
/// middle), and the reach is the group's anticipation (before the centre) or carry-over
/// (after it).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Coarticulation {
    /// The dominance functions' curve shape `c` (`shape`; embedded 1.4): 1 is a plain
    /// exponential fall-off, higher values hold longer and fall off faster.
    pub shape: f64,
    /// Dominance magnitude alpha by the phoneme's dominance class (`[dominance]`: keys
    /// "lowest", "low", "medium", "high", as in the inventory; embedded 0.05, 0.4, 0.8, 1.0).
    /// A class missing here gives 0.6.
    pub dominance: BTreeMap<String, f64>,
    /// The control groups, in file order (`[[group]]`); the last should catch every control
    /// (`"*"`). Must not be empty.
    pub group: Vec<GroupSpec>,
    /// The tongue-only phonemes and their lip scale.
    pub tongue_only: TongueOnly,
    /// The hard constraints of the coarticulated mode.
    pub constraints: Constraints,
    /// The dynamic mode's look-ahead.
    pub dynamic: DynamicSpec,
}

impl Coarticulation {
    /// The embedded table ([`COARTICULATION`]).
    pub fn embedded() -> Coarticulation {
        toml::from_str(COARTICULATION).expect("embedded coarticulation table")
    }

    /// The group index of each control name (the first group whose `controls` match it,
    /// else the last group).
    pub fn groups_of(&self, names: &[String]) -> Vec<usize> {
        names
            .iter()
            .map(|n| {
                let stem = oris_face::curve::side_stem(n).map_or(n.as_str(), |(s, _)| s);
                self.group
                    .iter()
                    .position(|g| {
                        g.controls.iter().any(|c| {
                            c == "*"
                                || c == n
                                || c == stem
                                || c.strip_suffix('*').is_some_and(|p| n.starts_with(p))
                        })
                    })
                    .unwrap_or(self.group.len() - 1)
            })
            .collect()
    }
}

/// Dominance of segment `s` over group `g` at time `t`.
pub(crate) fn dominance(co: &Coarticulation, s: &Segment, g: &GroupSpec, t: f64) -> f64 {
    let tau = s.centre - t; // > 0: before the centre (anticipation)
    let reach = if tau >= 0.0 {
        g.anticipation_ms
    } else {
        g.carryover_ms
    } / 1000.0;
    let alpha = if g.name != "tongue" {
        s.alpha * s.lip_scale
    } else {
        s.alpha
    };
    // a long phone holds its dominance over its own span before falling off
    let inside = (tau.abs() - 0.35 * s.duration).max(0.0);
    alpha * (-(inside / reach).powf(co.shape)).exp()
}

/// The speech posture at each time, per control.
pub(crate) fn speech_track(
    co: &Coarticulation,
    segments: &[Segment],
    groups: &[usize],
    times: &[f64],
    mode: Mode,
) -> Vec<Vec<f32>> {
    let n = groups.len();
    match mode {
        Mode::Linear => {
            let keys: Vec<(f64, &[f32])> = segments.iter().flat_map(|s| s.keys()).collect();
            times.iter().map(|&t| linear_at(&keys, n, t)).collect()
        }
        Mode::Coarticulated => {
            let mut out: Vec<Vec<f32>> = times
                .iter()
                .map(|&t| dominance_at(co, segments, groups, t))
                .collect();
            enforce_constraints(co, segments, times, &mut out);
            out
        }
        Mode::Dynamic => dynamic(co, segments, groups, times),
    }
}

fn linear_at(keys: &[(f64, &[f32])], n: usize, t: f64) -> Vec<f32> {
    let i = keys.partition_point(|k| k.0 < t);
    match (i.checked_sub(1).map(|j| keys[j]), keys.get(i).copied()) {
        (None, None) => vec![0.0; n],
        (None, Some(k)) | (Some(k), None) => k.1.to_vec(),
        (Some((pt, pv)), Some((kt, kv))) => {
            let a = if kt > pt {
                ((t - pt) / (kt - pt)) as f32
            } else {
                1.0
            };
            (0..n).map(|c| pv[c] + (kv[c] - pv[c]) * a).collect()
        }
    }
}

/// Segments whose dominance can matter at `t` (within 1.5 s).
fn window(segments: &[Segment], t: f64) -> &[Segment] {
    let lo = segments.partition_point(|s| s.end < t - 1.5);
    let hi = segments.partition_point(|s| s.start <= t + 1.5);
    &segments[lo..hi.max(lo)]
}

fn dominance_at(co: &Coarticulation, segments: &[Segment], groups: &[usize], t: f64) -> Vec<f32> {
    let near = window(segments, t);
    let mut out = vec![0.0f32; groups.len()];
    for (gi, g) in co.group.iter().enumerate() {
        let (mut num, mut den) = (vec![0.0f64; groups.len()], 0.0f64);
        for s in near {
            let d = dominance(co, s, g, t);
            if d < 1e-9 {
                continue;
            }
            den += d;
            let target = s.target_at(t);
            for (c, &cg) in groups.iter().enumerate() {
                if cg == gi {
                    num[c] += d * target[c] as f64;
                }
            }
        }
        for (c, &cg) in groups.iter().enumerate() {
            if cg == gi && den > 0.0 {
                out[c] = (num[c] / den) as f32;
            }
        }
    }
    out
}

/// How strongly a constrained segment holds at `t` (1 over its core, ramping to 0).
pub(crate) fn constraint_weight(co: &Coarticulation, s: &Segment, t: f64) -> f64 {
    let c = &co.constraints;
    let (a, b) = (s.start + c.from * s.duration, s.start + c.to * s.duration);
    let ramp = c.ramp_ms / 1000.0;
    if (a..=b).contains(&t) || (t - s.centre).abs() < 1e-9 {
        1.0
    } else {
        let d = if t < a { a - t } else { t - b };
        (1.0 - d / ramp).max(0.0)
    }
}

fn enforce_constraints(
    co: &Coarticulation,
    segments: &[Segment],
    times: &[f64],
    out: &mut [Vec<f32>],
) {
    for (f, &t) in times.iter().enumerate() {
        for s in window(segments, t) {
            let Some(held) = s.held.as_ref() else {
                continue;
            };
            if !co
                .constraints
                .classes
                .iter()
                .any(|k| Some(k) == s.keep.as_ref())
            {
                continue;
            }
            let w = constraint_weight(co, s, t) as f32;
            if w <= 0.0 {
                continue;
            }
            let target = s.target_at(t);
            for &c in held {
                out[f][c] += (target[c] - out[f][c]) * w;
            }
        }
    }
}

fn dynamic(
    co: &Coarticulation,
    segments: &[Segment],
    groups: &[usize],
    times: &[f64],
) -> Vec<Vec<f32>> {
    let n = groups.len();
    let lead = co.dynamic.lead_ms / 1000.0;
    let target = |t: f64| -> Vec<f32> {
        let t = t + lead;
        let i = segments
            .partition_point(|s| s.end <= t)
            .min(segments.len().saturating_sub(1));
        segments
            .get(i)
            .map(|s| s.target_at(t).to_vec())
            .unwrap_or_else(|| vec![0.0; n])
    };
    let dt = 0.0005;
    let mut x: Vec<f64> = target(times.first().copied().unwrap_or(0.0) - lead)
        .iter()
        .map(|&v| v as f64)
        .collect();
    let mut v = vec![0.0f64; n];
    let mut t = times.first().copied().unwrap_or(0.0);
    let mut out = Vec::with_capacity(times.len());
    for &ft in times {
        while t + dt <= ft + 1e-12 {
            let goal = target(t);
            for c in 0..n {
                let g = &co.group[groups[c]];
                let w = std::f64::consts::TAU * g.frequency_hz;
                let acc = w * w * (goal[c] as f64 - x[c]) - 2.0 * g.damping * w * v[c];
                v[c] += acc * dt; // semi-implicit Euler: stable for w * dt << 1
                x[c] += v[c] * dt;
            }
            t += dt;
        }
        out.push(x.iter().map(|&a| a as f32).collect());
    }
    out
}
