//! Speaker variance normalisation: each feature's spread over the recording moved part of
//! the way toward the acoustic model's.
//!
//! Contract: [`Normalisation::toward_model`] measures the utterance's feature frames and
//! gives the per-frame map ([`Normalisation::apply`]; [`toward_model`] applies it to all of
//! them) that scales every dimension but c0 and its deltas about the utterance's own mean by
//! `(model spread / utterance spread) ^ strength`, where a spread is a standard deviation:
//! the utterance's over all its frames, the model's over all its Gaussians
//! ([`model_spread`]: each codebook and Gaussian weighted alike, each contributing its
//! variance and its mean's distance from the global mean). `strength` 0 leaves the frames as
//! they are, 1 gives them the model's spread. Means are not moved (batch CMN has already
//! centred the cepstra), and c0 is left alone so that the loudness of silence
//! ([`crate::align::Options`]) is measured as before. A dimension with no spread in the
//! utterance (a constant) is left as it is.
//!
//! Why: the en-us model fits the two "cold" recordings poorly (there silence scores as well
//! as vowels), and their cepstra vary much less than the model's: the model's spread over
//! theirs, geometric mean over c1..c12, is 1.72 and 1.48 (a speaker with a cold, muffled),
//! against 0.88-1.16 on the six other reference recordings (`tests/spread.rs`). A partial
//! step toward the model's spread (strength 0.35) is what helped on the eight reference
//! recordings; a full step made them worse, and an acoustic weight in its place did not
//! help at all (docs/alignment.md, "Error analysis and speaker variance normalisation").

use crate::model::AcousticModel;

/// [`crate::align::Options::spread_strength`]'s default: of 0, 0.1, 0.15, ..., 0.4, 0.5
/// and 1 the best pooled share within 20 ms on the eight reference recordings, so chosen on
/// them; 0.2 to 0.35 are all within 0.7 points of it, 0.4 and more lose p/b/m onsets
/// (docs/alignment.md, "Error analysis and speaker variance normalisation").
pub const STRENGTH: f32 = 0.35;

/// Feature dimensions (c, d, dd of 13 cepstra).
const DIM: usize = 39;
/// Cepstra per stream; dimensions `k * N_CEP` are c0 and its deltas, left alone.
const N_CEP: usize = 13;

/// The model's spread (standard deviation) of each feature dimension over all its
/// Gaussians, or `None` when the model's streams are not 3 x 13.
pub fn model_spread(model: &AcousticModel) -> Option<[f64; DIM]> {
    let cb = &model.codebooks;
    if cb.stream_lens().iter().sum::<usize>() != DIM {
        return None;
    }
    let mut sum = [0f64; DIM];
    let mut square = [0f64; DIM];
    let mut n = 0usize;
    for c in 0..cb.n_codebooks() {
        for g in 0..cb.n_density() {
            let mut at = 0;
            for s in 0..cb.n_streams() {
                for (m, v) in cb.mean(c, s, g).iter().zip(cb.variance(c, s, g)) {
                    sum[at] += f64::from(*m);
                    square[at] += f64::from(*m) * f64::from(*m) + f64::from(*v);
                    at += 1;
                }
            }
            n += 1;
        }
    }
    if n == 0 {
        return None;
    }
    Some(std::array::from_fn(|d| {
        let mean = sum[d] / n as f64;
        (square[d] / n as f64 - mean * mean).max(0.0).sqrt()
    }))
}

/// Each dimension's scale: `(model / utterance) ^ strength`, 1 for c0 and its deltas and
/// for a dimension the utterance does not vary in.
pub fn scales(frames: &[[f32; DIM]], model: &[f64; DIM], strength: f32) -> [f32; DIM] {
    scales_of(&mean_and_spread(frames).1, model, strength)
}

fn scales_of(spread: &[f64; DIM], model: &[f64; DIM], strength: f32) -> [f32; DIM] {
    std::array::from_fn(|d| {
        let ratio = model[d] / spread[d];
        if d % N_CEP == 0 || !ratio.is_finite() || ratio <= 0.0 {
            1.0
        } else {
            ratio.powf(f64::from(strength)) as f32
        }
    })
}

/// The mean and spread of each dimension over the frames whose values are all finite (a
/// frame of NaN or infinity, were the front end ever to make one, would otherwise make
/// every frame's normalisation NaN).
fn mean_and_spread(frames: &[[f32; DIM]]) -> ([f64; DIM], [f64; DIM]) {
    let mut sum = [0f64; DIM];
    let mut square = [0f64; DIM];
    let mut n = 0usize;
    for f in frames.iter().filter(|f| f.iter().all(|v| v.is_finite())) {
        for d in 0..DIM {
            let v = f64::from(f[d]);
            sum[d] += v;
            square[d] += v * v;
        }
        n += 1;
    }
    let n = n.max(1) as f64;
    let mean: [f64; DIM] = std::array::from_fn(|d| sum[d] / n);
    let spread = std::array::from_fn(|d| (square[d] / n - mean[d] * mean[d]).max(0.0).sqrt());
    (mean, spread)
}

/// A frame's normalisation: each dimension scaled about the utterance's mean. Applied frame
/// by frame where the frames are scored ([`crate::score::RelativeScores::normalised`]), so
/// the utterance's frames are never copied (an hour is 56 MB of them).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Normalisation {
    mean: [f32; DIM],
    scale: [f32; DIM],
}

impl Normalisation {
    /// The normalisation that moves each dimension's spread over `frames` `strength` of
    /// the way (in log terms) toward `model`'s.
    pub fn toward_model(frames: &[[f32; DIM]], model: &[f64; DIM], strength: f32) -> Self {
        let (mean, spread) = mean_and_spread(frames);
        Normalisation {
            mean: std::array::from_fn(|d| mean[d] as f32),
            scale: scales_of(&spread, model, strength),
        }
    }

    /// One frame, normalised.
    pub fn apply(&self, f: &[f32; DIM]) -> [f32; DIM] {
        std::array::from_fn(|d| (f[d] - self.mean[d]) * self.scale[d] + self.mean[d])
    }
}

/// The normalisation of `frames` toward `model`'s spread at `strength`, as every search
/// (forced alignment, word and phone recognition) applies it as it scores the frames;
/// `None` when `strength` is not above 0 or the model's streams are not 3 x 13 (the frames
/// are then scored as they are).
pub fn for_model(
    model: &AcousticModel,
    frames: &[[f32; DIM]],
    strength: f32,
) -> Option<Normalisation> {
    if strength.is_nan() || strength <= 0.0 {
        return None;
    }
    let spread = model_spread(model)?;
    Some(Normalisation::toward_model(frames, &spread, strength))
}

/// The frames with each dimension's spread moved `strength` of the way (in log terms)
/// toward `model`'s, about the utterance's own mean.
pub fn toward_model(frames: &[[f32; DIM]], model: &[f64; DIM], strength: f32) -> Vec<[f32; DIM]> {
    let n = Normalisation::toward_model(frames, model, strength);
    frames.iter().map(|f| n.apply(f)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Frames whose dimension d alternates between -a[d] and +a[d].
    fn frames(a: [f32; DIM]) -> Vec<[f32; DIM]> {
        (0..10)
            .map(|t| std::array::from_fn(|d| if t % 2 == 0 { a[d] } else { -a[d] } + 1.0))
            .collect()
    }

    #[test]
    #[allow(clippy::needless_range_loop)] // (two rows read at each dimension)
    fn spreads_move_part_of_the_way_and_c0_stays() {
        // every dimension spread 1 (about a mean of 1), the model's 4
        let f = frames([1.0; DIM]);
        let model = [4.0; DIM];
        let half = toward_model(&f, &model, 0.5);
        for d in 0..DIM {
            let expect = if d % N_CEP == 0 { 2.0 } else { 3.0 }; // 1 + 1 x 4^0.5
            assert!(
                (half[0][d] - expect).abs() < 1e-5,
                "dim {d}: {}",
                half[0][d]
            );
            assert!((half[1][d] - (2.0 - expect)).abs() < 1e-5, "dim {d}");
        }
        // strength 0 changes nothing, 1 gives the model's spread
        assert_eq!(toward_model(&f, &model, 0.0), f);
        let full = toward_model(&f, &model, 1.0);
        assert!((full[0][1] - 5.0).abs() < 1e-5 && (full[0][0] - 2.0).abs() < 1e-6);
    }

    #[test]
    fn a_constant_dimension_and_no_frames_are_left_alone() {
        let mut a = [1.0; DIM];
        a[5] = 0.0;
        let f = frames(a);
        let out = toward_model(&f, &[2.0; DIM], 1.0);
        assert!(out.iter().all(|x| x[5] == 1.0));
        assert!(out.iter().all(|x| x.iter().all(|v| v.is_finite())));
        assert!(toward_model(&[], &[2.0; DIM], 1.0).is_empty());
        // a frame that is not finite changes neither the others' normalisation nor itself
        // into anything but what it was
        let mut with_nan = frames([1.0; DIM]);
        let clean = toward_model(&with_nan, &[2.0; DIM], 1.0);
        with_nan.push([f32::NAN; DIM]);
        with_nan.push([f32::INFINITY; DIM]);
        let out = toward_model(&with_nan, &[2.0; DIM], 1.0);
        assert_eq!(&out[..clean.len()], &clean[..]);
        assert!(out[clean.len()].iter().all(|v| v.is_nan()));
        assert_eq!(scales(&[], &[2.0; DIM], 1.0), [1.0; DIM]);
    }
}
