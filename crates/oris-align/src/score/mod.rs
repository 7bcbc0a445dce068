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

mod kernel;

use crate::model::{AcousticModel, FEATURE_LEN, LOG_STEP};
use crate::spread::Normalisation;

#[cfg(target_arch = "x86_64")]
use kernel::Avx2;
use kernel::{evaluate, fast_ln, precompute, select_top, Isa, Portable, Stream, LANES};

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
/// Frames whose Gaussians are evaluated at once (sharing the loads of the parameters).
const FRAMES: usize = 4;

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

/// An evaluated codebook and the requested senones that use it.
struct Book {
    streams: Vec<Stream>,
    /// Senone ids.
    senones: Vec<u16>,
    /// Where each senone's score goes in a frame's row.
    outputs: Vec<u32>,
    /// The linear mixture weights of its senones, `[stream][gaussian][senone]` (the
    /// senones in the order of `senones`), so that a frame's mixing runs along rows.
    weights: Vec<f32>,
}

/// Scores frames under a fixed set of senones.
pub struct SenoneScorer<'m> {
    model: &'m AcousticModel,
    options: ScoreOptions,
    n_out: usize,
    n_density: usize,
    books: Vec<Book>,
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
                    weights: vec![],
                });
            }
            let b = &mut books[book_of[c]];
            b.senones.push(s);
            b.outputs.push(out as u32);
        }
        let mut weight = [0f32; 256];
        for (q, w) in weight.iter_mut().enumerate() {
            *w = (-(q as f64) * LOG_STEP).exp() as f32;
        }
        let mixw = &model.mixture_weights;
        for b in &mut books {
            // each codebook's senones in id order
            let mut pairs: Vec<(u16, u32)> = b
                .senones
                .iter()
                .copied()
                .zip(b.outputs.iter().copied())
                .collect();
            pairs.sort_unstable();
            (b.senones, b.outputs) = pairs.into_iter().unzip();
            b.weights.reserve(cb.n_streams() * nd * b.senones.len());
            for f in 0..cb.n_streams() {
                for g in 0..nd {
                    let row = mixw.quantised_row(f, g);
                    let of = |&s: &u16| weight[usize::from(row[usize::from(s)])];
                    b.weights.extend(b.senones.iter().map(of));
                }
            }
        }
        SenoneScorer {
            model,
            options,
            n_out: senones.len(),
            n_density: nd,
            books,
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
        let mut out = Vec::new();
        self.score_into(frames, &mut out, &mut Scratch::new(self));
        out
    }

    /// [`SenoneScorer::score`] into `out` (resized), with working memory that can be reused.
    fn score_into(&self, frames: &[[f32; FEATURE_LEN]], out: &mut Vec<f32>, scratch: &mut Scratch) {
        // (every value is written below: no need to clear what is kept)
        out.resize(frames.len() * self.n_out, 0.0);
        if self.n_out == 0 {
            return;
        }
        for (block, rows) in frames.chunks(BLOCK).zip(out.chunks_mut(BLOCK * self.n_out)) {
            #[cfg(target_arch = "x86_64")]
            if let Some(avx2) = Avx2::detect() {
                // SAFETY: the CPU has AVX2 and FMA (the token says so).
                unsafe { self.block_avx2(avx2, block, rows, scratch) };
                continue;
            }
            self.block(Portable, block, rows, scratch);
        }
    }

    /// [`SenoneScorer::block`] compiled for AVX2 and FMA (the kernels' one fused multiply-add
    /// per dimension is exact either way, so the results are the same bits as without them).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn block_avx2(
        &self,
        avx2: Avx2,
        frames: &[[f32; FEATURE_LEN]],
        out: &mut [f32],
        scratch: &mut Scratch,
    ) {
        self.block(avx2, frames, out, scratch);
    }

    /// Scores up to [`BLOCK`] frames into `out` (their rows).
    #[inline(always)]
    fn block<I: Isa>(
        &self,
        isa: I,
        frames: &[[f32; FEATURE_LEN]],
        out: &mut [f32],
        scratch: &mut Scratch,
    ) {
        let nb = self.books.len();
        let ns = self.model.codebooks.n_streams();
        let tn = self.options.top_n;
        let nd = self.n_density;
        let padded = nd.div_ceil(LANES) * LANES;
        let per_frame = nb * ns * tn;
        let Scratch {
            top_score,
            top_index,
            acc,
            density,
            base,
            floor,
            prob,
            sum,
        } = scratch;

        // Top-N Gaussians of every codebook and stream, codebook by codebook (so that its
        // parameters stay in cache over the frames).
        for (b, book) in self.books.iter().enumerate() {
            for (f, st) in book.streams.iter().enumerate() {
                let x = |t: usize| &frames[t][st.offset..st.offset + st.len];
                for t in (0..frames.len()).step_by(FRAMES) {
                    let ts: [usize; FRAMES] =
                        std::array::from_fn(|i| (t + i).min(frames.len() - 1));
                    let lane_max = evaluate(st, ts.map(x), acc);
                    for (i, (&t, lane_max)) in ts.iter().zip(&lane_max).enumerate() {
                        if i > 0 && t == ts[i - 1] {
                            break;
                        }
                        let at = ((t * nb + b) * ns + f) * tn;
                        select_top(
                            isa,
                            &acc[i * padded..i * padded + nd],
                            lane_max,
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
                    // (the best's own is exp(0), exactly 1)
                    density[at] = 1.0;
                    for j in 1..tn {
                        density[at + j] = (tops[at + j].max(fl) - best).exp();
                    }
                }
                *base = sum;
            }
            // A senone's likelihood: the bests plus the log of the product over streams of
            // sum_j weight_j * density_j (each sum is at least the best Gaussian's weight),
            // computed along the weight rows of the kept Gaussians, all senones at once.
            for (b, book) in self.books.iter().enumerate() {
                let n = book.senones.len();
                let prob = &mut prob[..n];
                let sum = &mut sum[..n];
                prob.fill(1.0);
                for f in 0..ns {
                    sum.fill(0.0);
                    for j in 0..tn {
                        let at = (b * ns + f) * tn + j;
                        let g = usize::from(idx[at]);
                        let weights = &book.weights[(f * nd + g) * n..(f * nd + g + 1) * n];
                        let d = density[at];
                        for (s, &w) in sum.iter_mut().zip(weights) {
                            *s += w * d;
                        }
                    }
                    for (p, &s) in prob.iter_mut().zip(sum.iter()) {
                        *p *= s;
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

/// Working memory of scoring.
struct Scratch {
    top_score: Vec<f32>,
    top_index: Vec<u16>,
    acc: Vec<f32>,
    density: Vec<f32>,
    base: Vec<f32>,
    floor: Vec<f32>,
    prob: Vec<f32>,
    sum: Vec<f32>,
}

impl Scratch {
    fn new(scorer: &SenoneScorer) -> Self {
        let nb = scorer.books.len();
        let per_frame = nb * scorer.model.codebooks.n_streams() * scorer.options.top_n;
        let widest = scorer.books.iter().map(|b| b.senones.len()).max();
        Scratch {
            top_score: vec![0f32; BLOCK * per_frame],
            top_index: vec![0u16; BLOCK * per_frame],
            acc: vec![0f32; FRAMES * scorer.n_density.div_ceil(LANES) * LANES],
            density: vec![0f32; per_frame],
            base: vec![0f32; nb],
            floor: vec![0f32; scorer.model.codebooks.n_streams()],
            prob: vec![0f32; widest.unwrap_or(0)],
            sum: vec![0f32; widest.unwrap_or(0)],
        }
    }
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
    normalisation: Option<Normalisation>,
    normalised: Vec<[f32; FEATURE_LEN]>,
    chunk: Vec<f32>,
    chunk_start: usize,
    scratch: Scratch,
}

impl<'s, 'm> RelativeScores<'s, 'm> {
    /// The scores of `frames` by `scorer`.
    pub fn new(scorer: &'s SenoneScorer<'m>, frames: &'s [[f32; FEATURE_LEN]]) -> Self {
        RelativeScores {
            scorer,
            frames,
            normalisation: None,
            normalised: Vec::new(),
            chunk: Vec::new(),
            chunk_start: usize::MAX,
            scratch: Scratch::new(scorer),
        }
    }

    /// The scores of `frames` by `scorer`, each frame normalised first (the speaker's
    /// spread, [`crate::spread`]); `None` scores them as they are.
    pub fn normalised(
        scorer: &'s SenoneScorer<'m>,
        frames: &'s [[f32; FEATURE_LEN]],
        normalisation: Option<Normalisation>,
    ) -> Self {
        RelativeScores {
            normalisation,
            ..RelativeScores::new(scorer, frames)
        }
    }

    /// Frame `t`'s scores, one per senone in the scorer's order. Frames are best read in
    /// order: a frame outside the current chunk scores its whole chunk.
    pub fn frame(&mut self, t: usize) -> &[f32] {
        let width = self.scorer.n_senones();
        let start = t - t % CHUNK;
        if start != self.chunk_start {
            let end = (start + CHUNK).min(self.frames.len());
            let frames = &self.frames[start..end];
            let frames = match &self.normalisation {
                Some(n) => {
                    self.normalised.clear();
                    self.normalised.extend(frames.iter().map(|f| n.apply(f)));
                    &self.normalised[..]
                }
                None => frames,
            };
            self.scorer
                .score_into(frames, &mut self.chunk, &mut self.scratch);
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

#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
    use super::*;

    /// The AVX2 and FMA build of a block of frames gives the scalar build's bits: the
    /// contract that makes scores (and so alignments) the same on every machine.
    #[test]
    fn the_avx2_build_gives_the_scalar_bits() {
        let model = match AcousticModel::load_debian() {
            Ok(m) => m,
            Err(e) => {
                eprintln!("SKIPPED: install pocketsphinx-en-us ({e})");
                return;
            }
        };
        let Some(avx2) = Avx2::detect() else {
            eprintln!("SKIPPED: this CPU has no AVX2 and FMA");
            return;
        };
        let senones: Vec<u16> = (0..model.mdef.n_senones() as u16).step_by(5).collect();
        let scorer = SenoneScorer::new(&model, &senones);
        // frames near one Gaussian of each stream, deterministic
        let cb = &model.codebooks;
        let mut state = 12_345u32;
        let mut next = move || {
            state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            (state >> 8) as f32 / (1u32 << 24) as f32 - 0.5
        };
        let frames: Vec<[f32; FEATURE_LEN]> = (0..BLOCK)
            .map(|t| {
                let mut x = [0f32; FEATURE_LEN];
                for f in 0..3 {
                    let (m, v) = (cb.mean(t % 40, f, t % 128), cb.variance(t % 40, f, t % 128));
                    for d in 0..13 {
                        x[f * 13 + d] = m[d] + 2.0 * next() * v[d].sqrt();
                    }
                }
                x
            })
            .collect();
        let n = scorer.n_senones();
        let (mut plain, mut fast) = (vec![0f32; BLOCK * n], vec![0f32; BLOCK * n]);
        scorer.block(Portable, &frames, &mut plain, &mut Scratch::new(&scorer));
        // SAFETY: the CPU has AVX2 and FMA (checked above).
        unsafe { scorer.block_avx2(avx2, &frames, &mut fast, &mut Scratch::new(&scorer)) };
        let differ = plain
            .iter()
            .zip(&fast)
            .filter(|(a, b)| a.to_bits() != b.to_bits())
            .count();
        assert_eq!(differ, 0, "{differ} of {} scores differ", plain.len());
        assert!(plain.iter().all(|v| v.is_finite()));
    }
}
