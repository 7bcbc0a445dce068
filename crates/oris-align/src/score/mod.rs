//! Senone scoring: each frame's log-likelihood under each senone, as pocketsphinx's `ptm_mgau`
//! computes it.
//!
//! Contract: a [`SenoneScorer`] is made once for a set of senones (only their codebooks are
//! ever evaluated) and scores 39-dimensional feature frames (`[cep 0..13, delta 13..26,
//! double delta 26..39]`, split into the model's streams). For each frame, codebook and stream
//! it evaluates every diagonal Gaussian (variances floored at `-varfloor` 1e-4, as
//! `ms_gauden.c` does) and keeps the top N (pocketsphinx's `-topn` 4; exact per frame, without
//! its frame-to-frame shortlist); each kept density is floored at [`ScoreOptions::score_range`]
//! below the stream's best density over the evaluated codebooks (pocketsphinx's
//! `MAX_NEG_ASCR` clamp); a senone's stream likelihood is the log of the sum over the kept
//! Gaussians of weight times density, and the streams' log-likelihoods add. The maths is
//! pocketsphinx's, in natural-log `f32` rather than its 8-bit log-base-1.0001 integers, and the
//! scores are not normalised by the frame's best (they are log-likelihoods; alignment does not
//! care about a per-frame constant). Frames must be finite; the scorer never panics on them.

use crate::model::{AcousticModel, FEATURE_LEN, LOG_STEP};

/// Gaussians kept per codebook and stream (pocketsphinx's `-topn` default).
pub const TOP_N: usize = 4;
/// The most Gaussians [`ScoreOptions::top_n`] may ask for.
pub const MAX_TOP_N: usize = 16;
/// The variance floor (pocketsphinx's `-varfloor` default).
pub const VAR_FLOOR: f32 = 1e-4;
/// pocketsphinx's `MAX_NEG_ASCR`: densities are floored this many 8-bit steps below the best.
pub const MAX_NEG_ASCR: u8 = 96;

/// Frames evaluated together (so a codebook's parameters stay in cache across them).
const BLOCK: usize = 32;

/// How senones are scored; the defaults are pocketsphinx's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScoreOptions {
    /// Gaussians kept per codebook and stream (clamped to 1..=[`MAX_TOP_N`] and the codebook
    /// size).
    pub top_n: usize,
    /// Variances below this are raised to it.
    pub var_floor: f32,
    /// Natural-log distance below the best density of a stream (over the evaluated codebooks)
    /// at which densities are floored; `f32::INFINITY` for no floor. Default
    /// `MAX_NEG_ASCR * 1024 * ln(1.0001)`, about 9.83.
    pub score_range: f32,
}

impl Default for ScoreOptions {
    fn default() -> Self {
        ScoreOptions {
            top_n: TOP_N,
            var_floor: VAR_FLOOR,
            score_range: (f64::from(MAX_NEG_ASCR) * LOG_STEP) as f32,
        }
    }
}

/// Gaussians evaluated together in registers (two AVX vectors, four SSE ones).
const LANES: usize = 16;

/// One stream of one codebook, precomputed, its Gaussians in chunks of [`LANES`] and each
/// chunk laid out dimension by dimension (`[chunk][dim][lane]`), so the inner loop runs over
/// Gaussians held in registers. The last chunk is padded with Gaussians of density 0.
struct Stream {
    offset: usize,
    len: usize,
    /// Means, `[chunk][dim][lane]`.
    mean: Vec<f32>,
    /// `1 / (2 var)`, `[chunk][dim][lane]`.
    half_precision: Vec<f32>,
    /// `sum over dims of ln(1 / sqrt(2 pi var))` per Gaussian (`-inf` for padding).
    log_norm: Vec<f32>,
}

/// An evaluated codebook and the requested senones that use it.
struct Book {
    streams: Vec<Stream>,
    /// Senone ids.
    senones: Vec<u16>,
    /// Where each senone's score goes in a frame's row.
    outputs: Vec<u32>,
}

/// Scores frames under a fixed set of senones.
pub struct SenoneScorer<'m> {
    model: &'m AcousticModel,
    options: ScoreOptions,
    n_out: usize,
    n_density: usize,
    books: Vec<Book>,
    /// Linear weight of each quantised mixture weight.
    weight: [f32; 256],
}

impl<'m> SenoneScorer<'m> {
    /// A scorer of `senones` (in this order; repeats allowed) with pocketsphinx's defaults.
    ///
    /// # Panics
    /// If a senone id is not below the model's number of senones.
    pub fn new(model: &'m AcousticModel, senones: &[u16]) -> Self {
        SenoneScorer::with_options(model, senones, ScoreOptions::default())
    }

    /// A scorer of `senones` with the given options.
    ///
    /// # Panics
    /// If a senone id is not below the model's number of senones.
    pub fn with_options(
        model: &'m AcousticModel,
        senones: &[u16],
        mut options: ScoreOptions,
    ) -> Self {
        let cb = &model.codebooks;
        let nd = cb.n_density();
        options.top_n = options.top_n.clamp(1, MAX_TOP_N.min(nd));
        let n_sen = model.mdef.n_senones();
        let mut book_of = vec![usize::MAX; cb.n_codebooks()];
        let mut books: Vec<Book> = Vec::new();
        for (out, &s) in senones.iter().enumerate() {
            assert!(
                usize::from(s) < n_sen,
                "senone {s} out of range (the model has {n_sen})"
            );
            let c = model.mdef.codebook(s);
            if book_of[c] == usize::MAX {
                book_of[c] = books.len();
                books.push(Book {
                    streams: precompute(model, c, options.var_floor),
                    senones: vec![],
                    outputs: vec![],
                });
            }
            let b = &mut books[book_of[c]];
            b.senones.push(s);
            b.outputs.push(out as u32);
        }
        // Each codebook's senones in id order, for locality in the weight rows.
        for b in &mut books {
            let mut pairs: Vec<(u16, u32)> = b
                .senones
                .iter()
                .copied()
                .zip(b.outputs.iter().copied())
                .collect();
            pairs.sort_unstable();
            (b.senones, b.outputs) = pairs.into_iter().unzip();
        }
        let mut weight = [0f32; 256];
        for (q, w) in weight.iter_mut().enumerate() {
            *w = (-(q as f64) * LOG_STEP).exp() as f32;
        }
        SenoneScorer {
            model,
            options,
            n_out: senones.len(),
            n_density: nd,
            books,
            weight,
        }
    }

    /// Number of senones scored per frame (the length of the slice given to `new`).
    pub fn n_senones(&self) -> usize {
        self.n_out
    }

    /// Number of codebooks evaluated per frame.
    pub fn n_codebooks(&self) -> usize {
        self.books.len()
    }

    /// The options in use (after clamping).
    pub fn options(&self) -> ScoreOptions {
        self.options
    }

    /// Natural-log likelihood of each senone (in the order given to `new`) for each frame:
    /// `frames.len() x n_senones` values, row-major (frame by frame).
    pub fn score(&self, frames: &[[f32; FEATURE_LEN]]) -> Vec<f32> {
        let mut out = vec![0f32; frames.len() * self.n_out];
        if self.n_out == 0 {
            return out;
        }
        let per_frame = self.books.len() * self.model.codebooks.n_streams() * self.options.top_n;
        let mut scratch = Scratch {
            top_score: vec![0f32; BLOCK * per_frame],
            top_index: vec![0u16; BLOCK * per_frame],
            acc: vec![0f32; 2 * self.n_density.div_ceil(LANES) * LANES],
            density: vec![0f32; per_frame],
            base: vec![0f32; self.books.len()],
            floor: vec![0f32; self.model.codebooks.n_streams()],
            prob: vec![
                0f32;
                self.books
                    .iter()
                    .map(|b| b.senones.len())
                    .max()
                    .unwrap_or(0)
            ],
        };
        for (block, rows) in frames.chunks(BLOCK).zip(out.chunks_mut(BLOCK * self.n_out)) {
            #[cfg(target_arch = "x86_64")]
            if std::arch::is_x86_feature_detected!("avx2") {
                // SAFETY: the CPU has AVX2.
                unsafe { self.block_avx2(block, rows, &mut scratch) };
                continue;
            }
            self.block(block, rows, &mut scratch);
        }
        out
    }

    /// [`SenoneScorer::block`] compiled for AVX2 (without FMA, so the results are the same
    /// bits as without AVX2).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn block_avx2(
        &self,
        frames: &[[f32; FEATURE_LEN]],
        out: &mut [f32],
        scratch: &mut Scratch,
    ) {
        self.block(frames, out, scratch);
    }

    /// Scores up to [`BLOCK`] frames into `out` (their rows).
    #[inline(always)]
    fn block(&self, frames: &[[f32; FEATURE_LEN]], out: &mut [f32], scratch: &mut Scratch) {
        let nb = self.books.len();
        let ns = self.model.codebooks.n_streams();
        let tn = self.options.top_n;
        let nd = self.n_density;
        let per_frame = nb * ns * tn;
        let mixw = &self.model.mixture_weights;
        let Scratch {
            top_score,
            top_index,
            acc,
            density,
            base,
            floor,
            prob,
        } = scratch;

        // Top-N Gaussians of every codebook and stream, codebook by codebook (so that its
        // parameters stay in cache over the frames).
        for (b, book) in self.books.iter().enumerate() {
            for (f, st) in book.streams.iter().enumerate() {
                let half = acc.len() / 2;
                let (acc0, acc1) = acc.split_at_mut(half);
                let x = |t: usize| &frames[t][st.offset..st.offset + st.len];
                for t in (0..frames.len()).step_by(2) {
                    let t1 = (t + 1).min(frames.len() - 1);
                    let [max0, max1] = evaluate2(st, x(t), x(t1), acc0, acc1);
                    for (t, acc, lane_max) in [(t, &*acc0, max0), (t1, &*acc1, max1)] {
                        let at = ((t * nb + b) * ns + f) * tn;
                        select_top(
                            &acc[..nd],
                            &lane_max,
                            &mut top_score[at..at + tn],
                            &mut top_index[at..at + tn],
                        );
                    }
                }
            }
        }
        for (t, row) in out.chunks_mut(self.n_out).enumerate().take(frames.len()) {
            let tops = &top_score[t * per_frame..(t + 1) * per_frame];
            let idx = &top_index[t * per_frame..(t + 1) * per_frame];
            // Each stream's floor: `range` below its best density over the codebooks.
            for (f, fl) in floor.iter_mut().enumerate() {
                let best = (0..nb)
                    .map(|b| tops[(b * ns + f) * tn])
                    .fold(f32::NEG_INFINITY, f32::max);
                *fl = best - self.options.score_range;
            }
            // Densities relative to each codebook's best, and the sum of the bests.
            for (b, base) in base.iter_mut().enumerate() {
                let mut sum = 0f32;
                for (f, &fl) in floor.iter().enumerate() {
                    let at = (b * ns + f) * tn;
                    let best = tops[at].max(fl);
                    sum += best;
                    for j in 0..tn {
                        density[at + j] = (tops[at + j].max(fl) - best).exp();
                    }
                }
                *base = sum;
            }
            // A senone's likelihood: the bests plus the log of the product over streams of
            // sum_j weight_j * density_j (each sum is at least the best Gaussian's weight).
            let w = &self.weight;
            for (b, book) in self.books.iter().enumerate() {
                let dens = &density[b * ns * tn..(b + 1) * ns * tn];
                let row_of = |f: usize, j: usize| {
                    mixw.quantised_row(f, usize::from(idx[(b * ns + f) * tn + j]))
                };
                let prob = &mut prob[..book.senones.len()];
                if ns == 3 && tn == 4 {
                    let r: [&[u8]; 12] = std::array::from_fn(|k| row_of(k / 4, k % 4));
                    let d: &[f32; 12] = dens.try_into().expect("3 x 4 densities");
                    for (p, &s) in prob.iter_mut().zip(&book.senones) {
                        let s = usize::from(s);
                        let mut q = 1f32;
                        for f in 0..3 {
                            let k = f * 4;
                            q *= w[usize::from(r[k][s])] * d[k]
                                + w[usize::from(r[k + 1][s])] * d[k + 1]
                                + w[usize::from(r[k + 2][s])] * d[k + 2]
                                + w[usize::from(r[k + 3][s])] * d[k + 3];
                        }
                        *p = q;
                    }
                } else {
                    let r: Vec<&[u8]> = (0..ns * tn).map(|k| row_of(k / tn, k % tn)).collect();
                    for (p, &s) in prob.iter_mut().zip(&book.senones) {
                        let s = usize::from(s);
                        let mut q = 1f32;
                        for f in 0..ns {
                            q *= (0..tn)
                                .map(|j| w[usize::from(r[f * tn + j][s])] * dens[f * tn + j])
                                .sum::<f32>();
                        }
                        *p = q;
                    }
                }
                for p in prob.iter_mut() {
                    *p = fast_ln(*p);
                }
                for (&p, &o) in prob.iter().zip(&book.outputs) {
                    row[o as usize] = base[b] + p;
                }
            }
        }
    }
}

/// Per-call working memory.
struct Scratch {
    top_score: Vec<f32>,
    top_index: Vec<u16>,
    acc: Vec<f32>,
    density: Vec<f32>,
    base: Vec<f32>,
    floor: Vec<f32>,
    prob: Vec<f32>,
}

/// A codebook's streams, precomputed as `gauden_dist_precompute` does.
fn precompute(model: &AcousticModel, codebook: usize, var_floor: f32) -> Vec<Stream> {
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

/// Log density of every Gaussian of one stream at two frames `x0` and `x1` (each `acc` holds
/// the padded count); two frames at once share the loads of the parameters. Returns each
/// frame's lane-wise maxima over the chunks (for [`select_top`]).
#[inline(always)]
fn evaluate2(
    st: &Stream,
    x0: &[f32],
    x1: &[f32],
    acc0: &mut [f32],
    acc1: &mut [f32],
) -> [[f32; LANES]; 2] {
    let len = st.len;
    let mut lane_max = [[f32::NEG_INFINITY; LANES]; 2];
    for (c, (out0, out1)) in acc0
        .chunks_exact_mut(LANES)
        .zip(acc1.chunks_exact_mut(LANES))
        .enumerate()
    {
        let mut a: [f32; LANES] = st.log_norm[c * LANES..(c + 1) * LANES]
            .try_into()
            .expect("a chunk");
        let mut b = a;
        let m = &st.mean[c * len * LANES..(c + 1) * len * LANES];
        let h = &st.half_precision[c * len * LANES..(c + 1) * len * LANES];
        for (((&y0, &y1), m), h) in x0
            .iter()
            .zip(x1)
            .zip(m.chunks_exact(LANES))
            .zip(h.chunks_exact(LANES))
        {
            for k in 0..LANES {
                let d0 = y0 - m[k];
                let d1 = y1 - m[k];
                a[k] -= d0 * d0 * h[k];
                b[k] -= d1 * d1 * h[k];
            }
        }
        for k in 0..LANES {
            // (not f32::max: NaN handling would keep this from vectorising; NaN is ignored)
            lane_max[0][k] = if a[k] > lane_max[0][k] {
                a[k]
            } else {
                lane_max[0][k]
            };
            lane_max[1][k] = if b[k] > lane_max[1][k] {
                b[k]
            } else {
                lane_max[1][k]
            };
        }
        out0.copy_from_slice(&a);
        out1.copy_from_slice(&b);
    }
    lane_max
}

/// Natural log of a positive normal `x`, to about 1e-7 relative (branch-free, so a loop of
/// it vectorises): `x = 2^e m` with `m` in `[sqrt(1/2), sqrt(2))`, and
/// `ln m = 2 atanh((m - 1) / (m + 1))` by its series to the 9th power.
#[inline(always)]
fn fast_ln(x: f32) -> f32 {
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
/// most those would do). They are distinct elements; split into n groups,
/// the smallest of the groups' maxima is at most the n-th best of all, so only values at or
/// above it are ranked (a vectorised pass, then a scan whose branch nearly always goes the
/// same way).
#[inline(always)]
fn select_top(acc: &[f32], lane_max: &[f32; LANES], score: &mut [f32], index: &mut [u16]) {
    let n = score.len();
    if n <= LANES && acc.len() >= LANES {
        // n groups of lanes: the smallest of their maxima is below n distinct elements.
        let mut threshold = f32::INFINITY;
        for g in 0..n {
            let group = &lane_max[g * LANES / n..(g + 1) * LANES / n];
            threshold = threshold.min(group.iter().copied().fold(f32::NEG_INFINITY, f32::max));
        }
        if rank(acc, threshold, score, index) == n {
            return;
        }
    }
    // Fewer than n values at or above the bound (NaN) or a small codebook: rank them all.
    rank(acc, f32::NEG_INFINITY, score, index);
}

/// Ranks the values of `acc` not below `threshold` into the top `score.len()`; returns how
/// many slots were filled. Chunk by chunk, a mask of the values at or above the threshold
/// (a vector compare) says which few to look at.
#[inline(always)]
fn rank(acc: &[f32], threshold: f32, score: &mut [f32], index: &mut [u16]) -> usize {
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
    for (c, chunk) in chunks.enumerate() {
        let mut mask = 0u32;
        for (k, &v) in chunk.iter().enumerate() {
            mask |= u32::from(v >= threshold) << k;
        }
        while mask != 0 {
            let k = mask.trailing_zeros() as usize;
            mask &= mask - 1;
            consider(c * LANES + k, chunk[k]);
        }
    }
    let base = acc.len() - tail.len();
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

/// Frames scored at once by [`RelativeScores`].
const CHUNK: usize = 128;

/// The senone scores of an utterance frame by frame, each relative to the frame's best
/// senone (so the best is 0 and path scores stay near 0 however long the audio), computed
/// in chunks of 128 frames so that memory does not grow with its length. What both searches
/// (forced alignment and recognition) read.
pub struct RelativeScores<'s, 'm> {
    scorer: &'s SenoneScorer<'m>,
    frames: &'s [[f32; FEATURE_LEN]],
    chunk: Vec<f32>,
    chunk_start: usize,
}

impl<'s, 'm> RelativeScores<'s, 'm> {
    /// The scores of `frames` by `scorer`.
    pub fn new(scorer: &'s SenoneScorer<'m>, frames: &'s [[f32; FEATURE_LEN]]) -> Self {
        RelativeScores {
            scorer,
            frames,
            chunk: Vec::new(),
            chunk_start: usize::MAX,
        }
    }

    /// Frame `t`'s scores, one per senone in the scorer's order. Frames are best read in
    /// order: a frame outside the current chunk scores its whole chunk.
    pub fn frame(&mut self, t: usize) -> &[f32] {
        let width = self.scorer.n_senones();
        let start = t - t % CHUNK;
        if start != self.chunk_start {
            let end = (start + CHUNK).min(self.frames.len());
            self.chunk = self.scorer.score(&self.frames[start..end]);
            for row in self.chunk.chunks_mut(width.max(1)) {
                let best = row.iter().copied().fold(f32::NEG_INFINITY, f32::max);
                for v in row {
                    *v -= best;
                }
            }
            self.chunk_start = start;
        }
        let k = t - start;
        &self.chunk[k * width..(k + 1) * width]
    }
}

#[cfg(test)]
mod tests {
    use super::{select_top, LANES};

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
        select_top(&acc, &lanes(&acc), &mut s, &mut i);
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
            select_top(&acc, &lanes(&acc), &mut s, &mut i);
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
            &[f32::NAN; 128],
            &[f32::NEG_INFINITY; LANES],
            &mut s,
            &mut i,
        );
        assert_eq!(i, [0, 1, 2, 3]);
    }
}
