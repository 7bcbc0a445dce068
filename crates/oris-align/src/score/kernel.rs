//! The Gaussian kernels of senone scoring: each codebook stream's parameters laid out for
//! registers, every Gaussian's log density at four frames at once, the top N of them, and a
//! fast natural log.
//!
//! Contract: the arithmetic is `f32` in a fixed order, each Gaussian dimension's distance
//! taken off by one fused multiply-add (`f32::mul_add`, rounded once wherever it runs: the
//! FMA instruction in the AVX2 build, in the scalar one the CPU's own or libm's exact
//! `fmaf`), and no other contraction, so that the AVX2 build of a caller gives the same bits
//! as the scalar one on every machine; nothing here allocates per frame or panics on
//! non-finite values.

use crate::model::AcousticModel;

/// What a kernel may use beyond the baseline instructions: [`Portable`] everywhere, or
/// [`Avx2`], a value that exists only where the CPU has AVX2 and FMA. Each gives the same
/// results.
pub(super) trait Isa: Copy {
    /// Bit `k` set where `chunk[k] >= threshold`.
    fn at_or_above(self, chunk: &[f32; LANES], threshold: f32) -> u32;
}

/// The baseline instructions.
#[derive(Clone, Copy, Debug)]
pub(super) struct Portable;

impl Isa for Portable {
    #[inline(always)]
    fn at_or_above(self, chunk: &[f32; LANES], threshold: f32) -> u32 {
        let mut bits = 0u32;
        for (k, &v) in chunk.iter().enumerate() {
            bits |= u32::from(v >= threshold) << k;
        }
        bits
    }
}

/// AVX2 and FMA, checked: made only by [`Avx2::detect`].
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy, Debug)]
pub(super) struct Avx2(());

#[cfg(target_arch = "x86_64")]
impl Avx2 {
    /// The token, where the CPU has AVX2 and FMA.
    pub(super) fn detect() -> Option<Avx2> {
        (std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma"))
            .then_some(Avx2(()))
    }
}

#[cfg(target_arch = "x86_64")]
impl Isa for Avx2 {
    #[inline(always)]
    fn at_or_above(self, chunk: &[f32; LANES], threshold: f32) -> u32 {
        use std::arch::x86_64::{
            _mm256_cmp_ps, _mm256_loadu_ps, _mm256_movemask_ps, _mm256_set1_ps, _CMP_GE_OQ,
        };
        const { assert!(LANES == 16) };
        // SAFETY: an `Avx2` exists only where the CPU has AVX2 (`detect`); the two loads
        // read the chunk's 16 values.
        unsafe {
            let t = _mm256_set1_ps(threshold);
            let low = _mm256_loadu_ps(chunk.as_ptr());
            let high = _mm256_loadu_ps(chunk.as_ptr().add(8));
            let low = _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_GE_OQ>(low, t)) as u32;
            let high = _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_GE_OQ>(high, t)) as u32;
            low | (high << 8)
        }
    }
}

/// Gaussians evaluated together in registers (two AVX vectors, four SSE ones).
pub(super) const LANES: usize = 16;

/// One stream of one codebook, precomputed, its Gaussians in chunks of [`LANES`] and each
/// chunk laid out dimension by dimension (`[chunk][dim][lane]`), so the inner loop runs over
/// Gaussians held in registers. The last chunk is padded with Gaussians of density 0.
pub(super) struct Stream {
    pub(super) offset: usize,
    pub(super) len: usize,
    /// Means, `[chunk][dim][lane]`.
    mean: Vec<f32>,
    /// `1 / (2 var)`, `[chunk][dim][lane]`.
    half_precision: Vec<f32>,
    /// `sum over dims of ln(1 / sqrt(2 pi var))` per Gaussian (`-inf` for padding).
    log_norm: Vec<f32>,
}

/// A codebook's streams, precomputed as `gauden_dist_precompute` does.
pub(super) fn precompute(model: &AcousticModel, codebook: usize, var_floor: f32) -> Vec<Stream> {
    let cb = &model.codebooks;
    let nd = cb.n_density();
    let padded = nd.div_ceil(LANES) * LANES;
    let mut offset = 0;
    let mut out = Vec::with_capacity(cb.n_streams());
    for (f, &len) in cb.stream_lens().iter().enumerate() {
        let mut mean = vec![0f32; len * padded];
        let mut half_precision = vec![0f32; len * padded];
        let mut log_norm = vec![f32::NEG_INFINITY; padded];
        for (g, log_norm) in log_norm.iter_mut().enumerate().take(nd) {
            let (m, v) = (cb.mean(codebook, f, g), cb.variance(codebook, f, g));
            let (chunk, lane) = (g / LANES, g % LANES);
            let mut norm = 0f64;
            for d in 0..len {
                let var = f64::from(v[d].max(var_floor));
                let at = (chunk * len + d) * LANES + lane;
                mean[at] = m[d];
                half_precision[at] = (1.0 / (2.0 * var)) as f32;
                norm += -0.5 * (2.0 * std::f64::consts::PI * var).ln();
            }
            *log_norm = norm as f32;
        }
        out.push(Stream {
            offset,
            len,
            mean,
            half_precision,
            log_norm,
        });
        offset += len;
    }
    out
}

/// Log density of every Gaussian of one stream at `F` frames `x` into `acc` (frame after
/// frame, each the padded count); the frames share the loads of the parameters. Returns each
/// frame's lane-wise maxima over the chunks (for [`select_top`]).
#[inline(always)]
pub(super) fn evaluate<const F: usize>(
    st: &Stream,
    x: [&[f32]; F],
    acc: &mut [f32],
) -> [[f32; LANES]; F] {
    let len = st.len;
    let padded = st.log_norm.len();
    let x = x.map(|x| &x[..len]);
    let mut lane_max = [[f32::NEG_INFINITY; LANES]; F];
    for c in 0..padded / LANES {
        let norm: [f32; LANES] = st.log_norm[c * LANES..(c + 1) * LANES]
            .try_into()
            .expect("a chunk");
        let mut a = [norm; F];
        let m = &st.mean[c * len * LANES..(c + 1) * len * LANES];
        let h = &st.half_precision[c * len * LANES..(c + 1) * len * LANES];
        for (d, (m, h)) in m.chunks_exact(LANES).zip(h.chunks_exact(LANES)).enumerate() {
            let m: &[f32; LANES] = m.try_into().expect("a chunk");
            let h: &[f32; LANES] = h.try_into().expect("a chunk");
            for i in 0..F {
                let y = x[i][d];
                for k in 0..LANES {
                    let e = y - m[k];
                    // a - (e h) e, rounded once
                    a[i][k] = (-(e * h[k])).mul_add(e, a[i][k]);
                }
            }
        }
        for i in 0..F {
            for k in 0..LANES {
                // (not f32::max: NaN handling would keep this from vectorising; NaN is ignored)
                lane_max[i][k] = if a[i][k] > lane_max[i][k] {
                    a[i][k]
                } else {
                    lane_max[i][k]
                };
            }
            acc[i * padded + c * LANES..i * padded + (c + 1) * LANES].copy_from_slice(&a[i]);
        }
    }
    lane_max
}

/// Natural log of a positive normal `x`, to about 1e-7 relative (branch-free, so a loop of
/// it vectorises): `x = 2^e m` with `m` in `[sqrt(1/2), sqrt(2))`, and
/// `ln m = 2 atanh((m - 1) / (m + 1))` by its series to the 9th power.
#[inline(always)]
pub(super) fn fast_ln(x: f32) -> f32 {
    let bits = x.to_bits();
    let e = ((bits >> 23) & 0xff) as i32 - 127;
    let m = f32::from_bits((bits & 0x007f_ffff) | 0x3f80_0000);
    let big = m > std::f32::consts::SQRT_2;
    let m = if big { m * 0.5 } else { m };
    let e = (e + i32::from(big)) as f32;
    let t = (m - 1.0) / (m + 1.0);
    let t2 = t * t;
    let series =
        t * (2.0 + t2 * (2.0 / 3.0 + t2 * (2.0 / 5.0 + t2 * (2.0 / 7.0 + t2 * (2.0 / 9.0)))));
    e * std::f32::consts::LN_2 + series
}

/// The `score.len()` best values of `acc`, best first, with their indices (the earlier of
/// equal values first).
///
/// `lane_max` holds the lane-wise maxima of `acc` over its chunks of [`LANES`] (any values at
/// most those would do). They are distinct elements, so the smallest of those that fewer than
/// n others exceed (there are at least n of them) is at most the n-th best of all, and only
/// values at or above it are ranked (a vectorised pass, then a scan whose branch nearly
/// always goes the same way).
#[inline(always)]
pub(super) fn select_top<I: Isa>(
    isa: I,
    acc: &[f32],
    lane_max: &[f32; LANES],
    score: &mut [f32],
    index: &mut [u16],
) {
    let n = score.len();
    if n <= LANES && acc.len() >= LANES {
        // (counts and selects rather than a sort: no branch depends on the values)
        let mut above = [0u32; LANES];
        for &v in lane_max {
            for (a, &m) in above.iter_mut().zip(lane_max) {
                *a += u32::from(v > m);
            }
        }
        let mut threshold = f32::INFINITY;
        for (&a, &m) in above.iter().zip(lane_max) {
            threshold = if a < n as u32 && m < threshold {
                m
            } else {
                threshold
            };
        }
        if rank(isa, acc, threshold, score, index) == n {
            return;
        }
    }
    // Fewer than n values at or above the bound (NaN) or a small codebook: rank them all.
    rank(isa, acc, f32::NEG_INFINITY, score, index);
}

/// Ranks the values of `acc` not below `threshold` into the top `score.len()`; returns how
/// many slots were filled. Chunk by chunk, a mask of the values at or above the threshold
/// (a vector compare) says which few to look at.
#[inline(always)]
fn rank<I: Isa>(
    isa: I,
    acc: &[f32],
    threshold: f32,
    score: &mut [f32],
    index: &mut [u16],
) -> usize {
    let n = score.len();
    let mut filled = 0;
    let mut consider = |k: usize, v: f32| {
        if filled < n {
            filled += 1;
        } else if v <= score[n - 1] {
            // (v is never NaN here: it passed `v >= threshold`)
            return;
        }
        let mut j = filled - 1;
        while j > 0 && v > score[j - 1] {
            score[j] = score[j - 1];
            index[j] = index[j - 1];
            j -= 1;
        }
        score[j] = v;
        index[j] = k as u16;
    };
    let chunks = acc.chunks_exact(LANES);
    let tail = chunks.remainder();
    let base = acc.len() - tail.len();
    // four chunks' masks in one word, so that the loop over the few set bits branches once
    // per 64 values rather than per chunk
    for (w, group) in acc[..base].chunks(4 * LANES).enumerate() {
        let mut mask = 0u64;
        for (c, chunk) in group.chunks_exact(LANES).enumerate() {
            let chunk: &[f32; LANES] = chunk.try_into().expect("a chunk");
            mask |= u64::from(isa.at_or_above(chunk, threshold)) << (c * LANES);
        }
        while mask != 0 {
            let k = mask.trailing_zeros() as usize;
            mask &= mask - 1;
            consider(w * 4 * LANES + k, group[k]);
        }
    }
    for (k, &v) in tail.iter().enumerate() {
        if v >= threshold {
            consider(base + k, v);
        }
    }
    if filled < n && threshold == f32::NEG_INFINITY {
        // Only NaNs left: fill with the first indices so that every slot is an index.
        for j in filled..n {
            score[j] = f32::NAN;
            index[j] = j as u16;
        }
        return n;
    }
    filled
}

#[cfg(test)]
mod tests {
    use super::{select_top, Isa, Portable, LANES};

    fn lanes(acc: &[f32]) -> [f32; LANES] {
        let mut m = [f32::NEG_INFINITY; LANES];
        for (k, &v) in acc.iter().enumerate() {
            m[k % LANES] = m[k % LANES].max(v);
        }
        m
    }

    #[test]
    fn top_n_is_the_best_in_order() {
        let acc = [0.5, -3.0, 7.0, 2.0, 7.5, -1.0, 6.0, 0.0];
        let (mut s, mut i) = ([0f32; 4], [0u16; 4]);
        select_top(Portable, &acc, &lanes(&acc), &mut s, &mut i);
        assert_eq!(s, [7.5, 7.0, 6.0, 2.0]);
        assert_eq!(i, [4, 2, 6, 3]);
    }

    #[test]
    fn the_bounded_selection_agrees_with_a_sort() {
        let mut state = 1u32;
        for _ in 0..500 {
            let acc: Vec<f32> = (0..128)
                .map(|_| {
                    state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
                    (state >> 16) as f32 / 100.0
                })
                .collect();
            let mut sorted: Vec<(f32, u16)> = acc
                .iter()
                .enumerate()
                .map(|(k, &v)| (v, k as u16))
                .collect();
            sorted.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
            let (mut s, mut i) = ([0f32; 4], [0u16; 4]);
            select_top(Portable, &acc, &lanes(&acc), &mut s, &mut i);
            assert_eq!(
                s.to_vec(),
                sorted[..4].iter().map(|p| p.0).collect::<Vec<_>>()
            );
            assert_eq!(
                i.to_vec(),
                sorted[..4].iter().map(|p| p.1).collect::<Vec<_>>()
            );
        }
        let (mut s, mut i) = ([0f32; 4], [9u16; 4]);
        select_top(
            Portable,
            &[f32::NAN; 128],
            &[f32::NEG_INFINITY; LANES],
            &mut s,
            &mut i,
        );
        assert_eq!(i, [0, 1, 2, 3]);
    }

    /// The AVX2 mask is the portable one, NaN, infinities and ties included.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn the_avx2_mask_is_the_portable_one() {
        let Some(avx2) = super::Avx2::detect() else {
            eprintln!("SKIPPED: this CPU has no AVX2 and FMA");
            return;
        };
        let special = [f32::NAN, f32::INFINITY, f32::NEG_INFINITY, 0.0, -0.0, 1.5];
        let mut state = 7u32;
        let (mut some, mut not_all) = (0, 0);
        for round in 0..2000 {
            let chunk: [f32; LANES] = std::array::from_fn(|_| {
                state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
                match state >> 29 {
                    0 => special[(state >> 8) as usize % special.len()],
                    _ => ((state >> 12) % 7) as f32 - 3.0,
                }
            });
            let threshold = special[round % special.len()];
            let want = Portable.at_or_above(&chunk, threshold);
            assert_eq!(
                avx2.at_or_above(&chunk, threshold),
                want,
                "{chunk:?} >= {threshold}"
            );
            some += usize::from(want != 0);
            not_all += usize::from(want != 0xffff);
        }
        assert!(some > 500 && not_all > 500, "{some} {not_all}");
    }
}
