//! Dynamic time warping of two feature sequences, in a band around the diagonal.
//!
//! Contract: two sequences of frames (`a`, the reference, e.g. a synthesis of the text, and
//! `b`, e.g. the recording) go in; the monotone, continuous warping path of least total
//! distance from `(0, 0)` to `(n - 1, m - 1)` comes out ([`Warp`]), with the distance of
//! every matched pair, and a map from `a`'s frame boundaries to `b`'s
//! ([`Warp::boundaries`]). Steps are aeneas's: `(i - 1, j)`, `(i, j - 1)` and
//! `(i - 1, j - 1)`, each adding the distance of the cell reached, unweighted.
//!
//! Only cells within `band` columns of the *scaled* diagonal are considered (a
//! Sakoe-Chiba band that follows the line from `(0, 0)` to `(n - 1, m - 1)`, so a global
//! difference of tempo costs no width; aeneas's "stripe" is the same idea): memory is one
//! byte per cell of the band, `n * (2 * band + 1)`, and two rows of costs, never `n * m`.
//! When the best path touches the band's edge (anywhere the edge is not the matrix's own
//! border) the band was too narrow for the lag between the sequences and the answer is
//! [`DtwError::BandTooNarrow`], naming the cell, so the caller can widen it; the band is
//! widened silently only to the least width that connects the corners (the slope `m / n`).
//!
//! Features: [`cepstral_features`] turns 13 cepstra per frame into what is warped here:
//! c1..c12, the spectral shape, and c0, the log energy, down-weighted (a synthesizer's
//! loudness and a microphone's gain differ, so energy alone must not drive the warp, but
//! it is what tells a pause from speech; weight 0 leaves it out), each coefficient less the
//! sequence's mean (cepstral mean normalisation: the voice's and the channel's average
//! spectral tilt and level are constants in the cepstral domain). Pure: no I/O.

/// Why two sequences could not be warped.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum DtwError {
    /// A sequence without frames.
    #[error("dynamic time warping: the {which} sequence has no frames")]
    Empty {
        /// `"first"` or `"second"`.
        which: &'static str,
    },
    /// The best path in the band touches its edge at `(a_frame, b_frame)`: the lag between the
    /// sequences there is at least `band` frames off the diagonal, so the band is too narrow.
    #[error("dynamic time warping: the band of {band} frames is too narrow: the best path reaches its edge at frame {a_frame} of the first sequence and {b_frame} of the second")]
    BandTooNarrow {
        /// The band's half-width in frames, as used.
        band: usize,
        /// The frame of the first sequence.
        a_frame: usize,
        /// The frame of the second.
        b_frame: usize,
    },
    /// The band would need more cells than [`MAX_CELLS`].
    #[error("dynamic time warping: {cells} cells in the band exceed the limit of {MAX_CELLS}")]
    TooLarge {
        /// Cells the band would hold.
        cells: u64,
    },
}

/// The most cells (bytes of back-pointers) a band may hold: 1 GiB.
pub const MAX_CELLS: u64 = 1 << 30;

/// How two frames' distance is measured.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Distance {
    /// Euclidean distance.
    Euclidean,
    /// One minus the cosine of the angle between the frames (0 same direction, 1
    /// orthogonal, 2 opposite), as aeneas measures MFCC frames; 1 when either is zero.
    Cosine,
}

impl Distance {
    /// The distance of two frames.
    pub fn between(self, x: &[f32], y: &[f32]) -> f32 {
        match self {
            Distance::Euclidean => x
                .iter()
                .zip(y)
                .map(|(a, b)| (a - b) * (a - b))
                .sum::<f32>()
                .sqrt(),
            Distance::Cosine => cosine(dot(x, y), dot(x, x), dot(y, y)),
        }
    }
}

/// The sum of `x[k] * y[k]`, in order (so a frame's squared norm computed once is the same
/// bits as computed beside every product).
fn dot(x: &[f32], y: &[f32]) -> f32 {
    x.iter().zip(y).fold(0f32, |s, (a, b)| s + a * b)
}

/// The cosine distance from a dot product and the two squared norms.
fn cosine(xy: f32, xx: f32, yy: f32) -> f32 {
    if xx <= 0.0 || yy <= 0.0 {
        1.0
    } else {
        (1.0 - xy / (xx * yy).sqrt()).max(0.0)
    }
}

/// The best warping path.
#[derive(Clone, Debug, PartialEq)]
pub struct Warp {
    /// Frames of the first sequence.
    pub n: usize,
    /// Frames of the second.
    pub m: usize,
    /// Matched pairs `(i, j)` from `(0, 0)` to `(n - 1, m - 1)`, each a step of at most one
    /// frame in each sequence from the one before, neither index ever decreasing.
    pub path: Vec<(usize, usize)>,
    /// The distance of each pair of `path`.
    pub local: Vec<f32>,
    /// The sum of `local`.
    pub total: f64,
    /// The band's half-width used (at least the one asked for).
    pub band: usize,
}

impl Warp {
    /// Where each frame boundary of the first sequence falls in the second: `n + 1`
    /// values, non-decreasing, the `k`-th the first frame of the second sequence matched to
    /// frame `k` of the first (so boundary 0 is 0 and boundary `n` is `m`). A boundary
    /// between frames `k - 1` and `k` of the first sequence is thus at the start of the
    /// second sequence's first frame matched to `k`.
    pub fn boundaries(&self) -> Vec<usize> {
        let mut out = vec![usize::MAX; self.n + 1];
        for &(i, j) in &self.path {
            if out[i] == usize::MAX {
                out[i] = j;
            }
        }
        out[self.n] = self.m;
        out
    }

    /// The mean distance along the path over the pairs whose first-sequence frame is in
    /// `range` (NaN when none is).
    pub fn mean_distance(&self, range: std::ops::Range<usize>) -> f64 {
        let (mut sum, mut count) = (0f64, 0usize);
        for (&(i, _), &d) in self.path.iter().zip(&self.local) {
            if range.contains(&i) {
                sum += d as f64;
                count += 1;
            }
        }
        if count == 0 {
            f64::NAN
        } else {
            sum / count as f64
        }
    }
}

/// What is warped of 13 cepstra per frame: c1..c12, then c0 times `c0_weight` (0 leaves
/// the energy out), each coefficient less the sequence's mean of it (see the module's notes).
pub fn cepstral_features(cepstra: &[[f32; 13]], c0_weight: f32) -> Vec<[f32; 13]> {
    let mut mean = [0f64; 13];
    for c in cepstra {
        for (s, &v) in mean.iter_mut().zip(c) {
            *s += v as f64;
        }
    }
    let n = cepstra.len().max(1) as f64;
    let mean: [f32; 13] = std::array::from_fn(|k| (mean[k] / n) as f32);
    cepstra
        .iter()
        .map(|c| {
            std::array::from_fn(|k| {
                if k < 12 {
                    c[k + 1] - mean[k + 1]
                } else {
                    (c[0] - mean[0]) * c0_weight
                }
            })
        })
        .collect()
}

/// Columns `[lo, hi]` of row `i` in the band of half-width `w` around the scaled diagonal.
fn row_range(i: usize, n: usize, m: usize, w: usize) -> (usize, usize) {
    let centre = if n <= 1 {
        0
    } else {
        ((i as u128 * (m as u128 - 1) + (n as u128 - 1) / 2) / (n as u128 - 1)) as usize
    };
    (centre.saturating_sub(w), (centre + w).min(m - 1))
}

const FROM_DIAGONAL: u8 = 0;
const FROM_ABOVE: u8 = 1; // (i - 1, j)
const FROM_LEFT: u8 = 2; // (i, j - 1)

/// The best path from `(0, 0)` to `(a.len() - 1, b.len() - 1)` within `band` frames of the
/// scaled diagonal (see the module's contract).
pub fn dtw<const D: usize>(
    a: &[[f32; D]],
    b: &[[f32; D]],
    band: usize,
    distance: Distance,
) -> Result<Warp, DtwError> {
    let (n, m) = (a.len(), b.len());
    if n == 0 {
        return Err(DtwError::Empty { which: "first" });
    }
    if m == 0 {
        return Err(DtwError::Empty { which: "second" });
    }
    // the least width that connects consecutive rows: the diagonal's slope
    let slope = if n <= 1 { m } else { (m - 1).div_ceil(n - 1) };
    let w = band.max(slope).max(1);
    let width = (2 * w + 1).min(m);
    let cells = n as u64 * width as u64;
    if cells > MAX_CELLS {
        return Err(DtwError::TooLarge { cells });
    }
    // the cosine's squared norms once per frame, not once per cell
    let norms = |s: &[[f32; D]]| -> Vec<f32> {
        match distance {
            Distance::Cosine => s.iter().map(|f| dot(f, f)).collect(),
            Distance::Euclidean => Vec::new(),
        }
    };
    let (norm_a, norm_b) = (norms(a), norms(b));
    let cell = |i: usize, j: usize| -> f32 {
        match distance {
            Distance::Cosine => cosine(dot(&a[i], &b[j]), norm_a[i], norm_b[j]),
            Distance::Euclidean => distance.between(&a[i], &b[j]),
        }
    };
    let mut from = vec![FROM_DIAGONAL; n * width];
    let mut prev = vec![f64::INFINITY; width];
    let mut cur = vec![f64::INFINITY; width];
    let mut prev_lo = 0usize;
    let mut prev_hi = 0usize;
    for i in 0..n {
        let (lo, hi) = row_range(i, n, m, w);
        for j in lo..=hi {
            let d = cell(i, j) as f64;
            let up = |jj: usize| {
                if i > 0 && jj >= prev_lo && jj <= prev_hi {
                    prev[jj - prev_lo]
                } else {
                    f64::INFINITY
                }
            };
            let (best, dir) = if i == 0 && j == 0 {
                (0.0, FROM_DIAGONAL)
            } else {
                let diag = if j > 0 { up(j - 1) } else { f64::INFINITY };
                let above = up(j);
                let left = if j > lo {
                    cur[j - 1 - lo]
                } else {
                    f64::INFINITY
                };
                // ties: the diagonal, then above, then left (deterministic)
                let mut best = (diag, FROM_DIAGONAL);
                if above < best.0 {
                    best = (above, FROM_ABOVE);
                }
                if left < best.0 {
                    best = (left, FROM_LEFT);
                }
                best
            };
            cur[j - lo] = best + d;
            from[i * width + (j - lo)] = dir;
        }
        std::mem::swap(&mut prev, &mut cur);
        prev_lo = lo;
        prev_hi = hi;
    }
    // back from the end
    let mut path = Vec::with_capacity(n + m);
    let (mut i, mut j) = (n - 1, m - 1);
    loop {
        path.push((i, j));
        let (lo, hi) = row_range(i, n, m, w);
        if (j == lo && lo > 0) || (j == hi && hi < m - 1) {
            return Err(DtwError::BandTooNarrow {
                band: w,
                a_frame: i,
                b_frame: j,
            });
        }
        if i == 0 && j == 0 {
            break;
        }
        match from[i * width + (j - lo)] {
            FROM_ABOVE => i -= 1,
            FROM_LEFT => j -= 1,
            _ => {
                i -= 1;
                j -= 1;
            }
        }
    }
    path.reverse();
    let local: Vec<f32> = path.iter().map(|&(i, j)| cell(i, j)).collect();
    let total = local.iter().map(|&d| d as f64).sum();
    Ok(Warp {
        n,
        m,
        path,
        local,
        total,
        band: w,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A smooth, non-repeating 3-dimensional signal at time `t` (in frames of the original).
    fn signal(t: f64) -> [f32; 3] {
        let x = t / 7.0;
        [
            (x.sin() + 0.5 * (2.3 * x).cos()) as f32,
            ((1.7 * x).cos() * (0.31 * x).sin()) as f32,
            (0.9 * x).sin() as f32 + (0.05 * t) as f32 % 1.0,
        ]
    }

    #[test]
    fn a_time_stretched_copy_recovers_the_stretch_within_a_frame() {
        // b is a stretched 1.6 times (and a 20-frame lead-in of a's first value)
        let a: Vec<[f32; 3]> = (0..300).map(|t| signal(t as f64)).collect();
        let lead = 20;
        let b: Vec<[f32; 3]> = (0..lead)
            .map(|_| signal(0.0))
            .chain((0..480).map(|t| signal(t as f64 / 1.6)))
            .collect();
        let w = dtw(&a, &b, 40, Distance::Euclidean).unwrap();
        let map = w.boundaries();
        assert_eq!(map.len(), 301);
        assert_eq!((map[0], map[300]), (0, b.len()));
        let mut worst = 0f64;
        for (k, &j) in map.iter().enumerate().take(300).skip(1) {
            let want = lead as f64 + k as f64 * 1.6;
            worst = worst.max((j as f64 - want).abs());
        }
        assert!(worst <= 1.0, "worst boundary error {worst} frames");
        assert!(map.windows(2).all(|p| p[0] <= p[1]));
        // the path is continuous and monotone
        for p in w.path.windows(2) {
            let (di, dj) = (p[1].0 - p[0].0, p[1].1 - p[0].1);
            assert!(di <= 1 && dj <= 1 && di + dj >= 1, "{p:?}");
        }
        assert!(
            w.mean_distance(0..300) < 0.05,
            "{}",
            w.mean_distance(0..300)
        );
    }

    #[test]
    fn the_same_sequence_warps_onto_the_diagonal_at_no_cost() {
        let a: Vec<[f32; 3]> = (0..100).map(|t| signal(t as f64)).collect();
        for d in [Distance::Euclidean, Distance::Cosine] {
            let w = dtw(&a, &a, 3, d).unwrap();
            assert_eq!(w.path, (0..100).map(|i| (i, i)).collect::<Vec<_>>());
            assert!(w.total.abs() < 1e-3, "{d:?}: {}", w.total);
            assert_eq!(w.boundaries(), (0..=100).collect::<Vec<_>>());
        }
    }

    #[test]
    fn a_band_too_narrow_for_the_lag_is_reported() {
        // b is a delayed by 60 frames (a silence before it): the path must leave the
        // diagonal by about 60 frames
        let a: Vec<[f32; 3]> = (0..300)
            .map(|t| signal(t as f64))
            .chain((0..60).map(|_| [0.0; 3]))
            .collect();
        let b: Vec<[f32; 3]> = (0..60)
            .map(|_| [0.0; 3])
            .chain((0..300).map(|t| signal(t as f64)))
            .collect();
        match dtw(&a, &b, 20, Distance::Euclidean) {
            Err(DtwError::BandTooNarrow { band, .. }) => assert_eq!(band, 20),
            other => panic!("{other:?}"),
        }
        // wide enough: the delay is recovered
        let w = dtw(&a, &b, 80, Distance::Euclidean).unwrap();
        let map = w.boundaries();
        for k in [10, 100, 250] {
            assert!(
                (map[k] as i64 - (k as i64 + 60)).abs() <= 1,
                "{k}: {}",
                map[k]
            );
        }
    }

    #[test]
    fn empty_inputs_are_errors() {
        let a = vec![[1.0f32; 3]; 5];
        assert_eq!(
            dtw(&[], &a, 4, Distance::Euclidean),
            Err(DtwError::Empty { which: "first" })
        );
        assert_eq!(
            dtw(&a, &[], 4, Distance::Cosine),
            Err(DtwError::Empty { which: "second" })
        );
    }

    #[test]
    fn a_band_narrower_than_the_slope_is_widened_to_connect_the_corners() {
        // 10 frames against 100 on the diagonal: the slope is 11 columns a row
        let a: Vec<[f32; 1]> = (0..10).map(|t| [11.0 * t as f32]).collect();
        let b: Vec<[f32; 1]> = (0..100).map(|t| [t as f32]).collect();
        let w = dtw(&a, &b, 0, Distance::Euclidean).unwrap();
        assert_eq!(w.band, 11);
        assert_eq!(*w.path.last().unwrap(), (9, 99));
        let one = dtw(&[[0.0f32]], &b, 0, Distance::Euclidean).unwrap();
        assert_eq!(one.path.len(), 100);
    }

    #[test]
    fn too_many_cells_are_refused() {
        let a = vec![[0f32; 1]; 1 << 16];
        let b = vec![[0f32; 1]; 1 << 16];
        assert!(matches!(
            dtw(&a, &b, 1 << 14, Distance::Euclidean),
            Err(DtwError::TooLarge { .. })
        ));
    }

    #[test]
    fn cepstral_features_weigh_c0_and_drop_the_mean() {
        let mut c = [[0f32; 13]; 2];
        c[0][..3].copy_from_slice(&[5.0, 1.0, 2.0]);
        c[1][..3].copy_from_slice(&[-3.0, 3.0, 2.0]);
        c[1][12] = 1.0;
        let f = cepstral_features(&c, 0.5);
        assert_eq!(f[0][..2], [-1.0, 0.0]);
        assert_eq!(f[1][..2], [1.0, 0.0]);
        assert_eq!((f[0][11], f[1][11]), (-0.5, 0.5));
        // c0: 5 and -3 about their mean 1, halved
        assert_eq!((f[0][12], f[1][12]), (2.0, -2.0));
        assert_eq!(cepstral_features(&c, 0.0)[0][12], 0.0);
        assert!(cepstral_features(&[], 1.0).is_empty());
    }

    #[test]
    fn cosine_distance_is_bounded() {
        let d = Distance::Cosine;
        assert!(d.between(&[1.0, 0.0], &[2.0, 0.0]).abs() < 1e-6);
        assert!((d.between(&[1.0, 0.0], &[0.0, 3.0]) - 1.0).abs() < 1e-6);
        assert!((d.between(&[1.0, 0.0], &[-1.0, 0.0]) - 2.0).abs() < 1e-6);
        assert_eq!(d.between(&[0.0, 0.0], &[1.0, 0.0]), 1.0);
    }
}
