//! The speech track: per frame, the viseme posture of the moment, by one of three modes.
//!
//! - `linear`: Edge & Maddock's interpolation between key postures at phone centres
//!   (diphthongs: their start at 30% and their end at 80% of the phone);
//! - `coarticulated`: Cohen-Massaro dominance blending, `F(t) = sum D_s(t) T_s / sum D_s(t)`
//!   with per-group reaches, plus hard constraints (closures, labiodental contact);
//! - `dynamic`: each control a damped second-order system driven by the phones' targets,
//!   looked ahead by a lead: coarticulation from muscle properties, bottom-up.
//!
//! Values are dense, one per rig control, unclamped (the caller blends and clamps).

use super::{Mode, Segment};
use serde::Deserialize;
use std::collections::BTreeMap;

pub const COARTICULATION: &str = include_str!("../../assets/animation/coarticulation.toml");

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GroupSpec {
    pub name: String,
    pub controls: Vec<String>,
    pub anticipation_ms: f64,
    pub carryover_ms: f64,
    pub frequency_hz: f64,
    pub damping: f64,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TongueOnly {
    pub phonemes: Vec<String>,
    pub lip_scale: f64,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Constraints {
    pub classes: Vec<String>,
    pub from: f64,
    pub to: f64,
    pub ramp_ms: f64,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DynamicSpec {
    pub lead_ms: f64,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Coarticulation {
    pub shape: f64,
    pub dominance: BTreeMap<String, f64>,
    pub group: Vec<GroupSpec>,
    pub tongue_only: TongueOnly,
    pub constraints: Constraints,
    pub dynamic: DynamicSpec,
}

impl Coarticulation {
    pub fn embedded() -> Coarticulation {
        toml::from_str(COARTICULATION).expect("embedded coarticulation table")
    }

    /// The group index of each control name.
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
