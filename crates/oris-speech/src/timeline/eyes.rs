//! Spontaneous blinks and small gaze saccades, seeded, from published eye statistics:
//! inter-blink intervals log-normal around the rate (about 26/min in conversation); a blink
//! closes in about 100 ms, stays shut 40 ms and reopens more slowly (closing about 45% faster
//! than opening); saccades mostly under 15 degrees, their sizes falling off exponentially,
//! lasting 2.2 ms per degree + 21 ms, with holds of a few seconds; a large shift (over 33
//! degrees) brings a blink with it; the upper lid follows the eye's pitch.
//!
//! Contract: from a duration, [`EyeOptions`] and a seed, give an [`EyeTrack`] (blink starts
//! and saccades, in seconds and degrees) that the timeline's eye pass samples per frame. The
//! same seed gives the same track on every platform ([`super::rng`]). Nothing here knows
//! speech, emotions or the rig's controls.

use super::rng::Rng;

/// What the eyes do on their own. Defaults: 26 blinks a minute, saccades of 6 degrees mean
/// size every 2.2 s on average, both on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EyeOptions {
    /// Mean spontaneous blink rate, blinks per minute (about 26 in conversation); the
    /// intervals are log-normal around `60 / rate` seconds, never shorter than a blink plus
    /// 150 ms. 0 or less: no spontaneous blinks.
    pub blinks_per_minute: f64,
    /// Spontaneous blinks on or off (blinks brought by large gaze shifts come with the
    /// saccades).
    pub blinks: bool,
    /// Gaze saccades on or off.
    pub saccades: bool,
    /// Mean hold between saccades (s).
    pub gaze_hold: f64,
    /// Mean saccade size (degrees).
    pub saccade_mean_deg: f64,
}

impl Default for EyeOptions {
    fn default() -> EyeOptions {
        EyeOptions {
            blinks_per_minute: 26.0,
            blinks: true,
            saccades: true,
            gaze_hold: 2.2,
            saccade_mean_deg: 6.0,
        }
    }
}

const CLOSE: f64 = 0.100;
const SHUT: f64 = 0.040;
const OPEN: f64 = 0.145;

/// Lid closure 0..1 of a blink starting at 0, at time `t` after its start.
pub fn blink_profile(t: f64) -> f64 {
    let s = oris_face::curve::smoothstep::<f64>;
    if !(0.0..=CLOSE + SHUT + OPEN).contains(&t) {
        0.0
    } else if t < CLOSE {
        s(t / CLOSE)
    } else if t < CLOSE + SHUT {
        1.0
    } else {
        1.0 - s((t - CLOSE - SHUT) / OPEN)
    }
}

/// The length of one blink in seconds: 100 ms closing, 40 ms shut, 145 ms reopening.
pub const BLINK_LENGTH: f64 = CLOSE + SHUT + OPEN;

/// The eyes over time: blink starts, and gaze as (time, yaw deg, pitch deg) targets with
/// their saccade durations.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct EyeTrack {
    /// Start time of each blink in seconds, ascending (spontaneous ones and those brought
    /// by saccades over 33 degrees).
    pub blinks: Vec<f64>,
    /// (start s, duration s, yaw deg, pitch deg) of each saccade, in time order; yaw and
    /// pitch are the gaze it ends at (yaw within ±25, pitch within ±15 degrees, 0 =
    /// straight ahead, toward the listener), and the gaze holds there until the next one.
    pub saccades: Vec<(f64, f64, f64, f64)>,
}

/// The blinks and saccades of `duration` seconds, drawn from `seed`. Saccade sizes are
/// exponential (capped at 40 degrees), pulled back toward the listener when the gaze is far
/// off, and last `2.2 ms/deg * amplitude + 21 ms`; holds between them are exponential with
/// mean [`EyeOptions::gaze_hold`].
pub fn eye_track(duration: f64, opts: &EyeOptions, seed: u64) -> EyeTrack {
    let mut rng = Rng::new(seed);
    let mut track = EyeTrack::default();
    if opts.blinks && opts.blinks_per_minute > 0.0 {
        let mean = 60.0 / opts.blinks_per_minute;
        // log-normal with this mean: median = mean / exp(sigma^2 / 2)
        let sigma = 0.6f64;
        let median = mean / (sigma * sigma / 2.0).exp();
        let mut t = rng.uniform() * mean;
        while t < duration {
            track.blinks.push(t);
            t += rng.log_normal(median, sigma).max(BLINK_LENGTH + 0.15);
        }
    }
    if opts.saccades {
        let (mut yaw, mut pitch) = (0.0f64, 0.0f64);
        let mut t = rng.exponential(opts.gaze_hold);
        while t < duration {
            let size = rng.exponential(opts.saccade_mean_deg).min(40.0);
            let dir = rng.uniform() * std::f64::consts::TAU;
            // pull back toward the listener (mutual gaze) when far off
            let (ny, np) = (
                yaw * 0.4 + size * dir.cos(),
                pitch * 0.4 + 0.6 * size * dir.sin(),
            );
            let amplitude = ((ny - yaw).powi(2) + (np - pitch).powi(2)).sqrt();
            let d = (2.2 * amplitude + 21.0) / 1000.0;
            track
                .saccades
                .push((t, d, ny.clamp(-25.0, 25.0), np.clamp(-15.0, 15.0)));
            if amplitude > 33.0 {
                track.blinks.push(t);
            }
            yaw = ny.clamp(-25.0, 25.0);
            pitch = np.clamp(-15.0, 15.0);
            t += d + rng.exponential(opts.gaze_hold);
        }
        track.blinks.sort_by(f64::total_cmp);
    }
    track
}

impl EyeTrack {
    /// Lid closure 0..1 at `t`.
    pub fn closure(&self, t: f64) -> f64 {
        let i = self.blinks.partition_point(|&b| b <= t);
        self.blinks[i.saturating_sub(2)..i]
            .iter()
            .map(|&b| blink_profile(t - b))
            .fold(0.0, f64::max)
    }

    /// Gaze (yaw, pitch) in degrees at `t`.
    pub fn gaze(&self, t: f64) -> (f64, f64) {
        let (mut yaw, mut pitch) = (0.0, 0.0);
        for &(s, d, y, p) in &self.saccades {
            if t >= s + d {
                yaw = y;
                pitch = p;
            } else if t > s {
                let a = (t - s) / d;
                let a = oris_face::curve::smoothstep(a);
                return (yaw + (y - yaw) * a, pitch + (p - pitch) * a);
            } else {
                break;
            }
        }
        (yaw, pitch)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blinks_close_faster_than_they_open() {
        let close_half = (0..1000)
            .map(|i| i as f64 / 10000.0)
            .find(|&t| blink_profile(t) >= 0.5)
            .unwrap();
        let open_half = (0..3000)
            .map(|i| CLOSE + SHUT + i as f64 / 10000.0)
            .find(|&t| blink_profile(t) <= 0.5)
            .unwrap()
            - (CLOSE + SHUT);
        assert!(close_half < 0.7 * open_half, "{close_half} {open_half}");
        assert!((0.23..=0.30).contains(&BLINK_LENGTH));
    }

    #[test]
    fn rate_seed_and_saccade_timing() {
        let opts = EyeOptions::default();
        let a = eye_track(600.0, &opts, 3);
        assert_eq!(a, eye_track(600.0, &opts, 3));
        assert_ne!(a, eye_track(600.0, &opts, 4));
        let per_min = a.blinks.len() as f64 / 10.0;
        assert!((20.0..=34.0).contains(&per_min), "{per_min} blinks/min");
        // intervals are skewed like a log-normal: mean above median
        let mut iv: Vec<f64> = a.blinks.windows(2).map(|w| w[1] - w[0]).collect();
        let mean = iv.iter().sum::<f64>() / iv.len() as f64;
        iv.sort_by(f64::total_cmp);
        assert!(mean > iv[iv.len() / 2]);
        for &(_, d, y, p) in &a.saccades {
            assert!(
                (0.021..0.021 + 0.0022 * 60.0).contains(&d) && y.abs() <= 25.0 && p.abs() <= 15.0
            );
        }
    }
}
