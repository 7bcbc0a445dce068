//! Cepstra as sphinxbase's `sphinx_fe` computes them (float build): pre-emphasis carried
//! across frames, Hamming window, power spectrum, triangular mel filters, natural log with a
//! floor of -10, the DCT of `-transform`, sine liftering.
//!
//! The arithmetic follows sphinxbase's types where they matter for agreement: frames, spectra
//! and log mel energies in f64; filter edges, filter weights, cosines and cepstral sums in f32
//! (sphinxbase's `mfcc_t`), each cepstral sum rounded to f32 after every term as the C code's
//! `float +=` does.

use super::fft::{FftScratch, PowerSpectrum};
use super::{FeatParams, FrontEndError, Transform, N_CEP};

/// The log of a mel energy that is zero or negative (sphinxbase's floor).
const LOG_FLOOR: f64 = -10.0;

/// One triangular filter: its first power-spectrum bin and a weight per bin from there.
#[derive(Clone, Debug)]
pub(crate) struct MelFilter {
    pub(crate) first_bin: usize,
    pub(crate) weights: Vec<f32>,
}

/// Sphinx's mel scale, 2595 log10(1 + f / 700), rounded to f32 as `fe_mel` does.
fn mel(hz: f32) -> f32 {
    (2595.0 * (1.0 + hz as f64 / 700.0).log10()) as f32
}

/// The inverse of [`mel`], rounded to f32 as `fe_melinv` does.
fn mel_inverse(m: f32) -> f32 {
    (700.0 * (10f64.powf(m as f64 / 2595.0) - 1.0)) as f32
}

/// The filter bank of `fe_build_melfilters`: `n` filters equally spaced on the mel scale
/// between `lower` and `upper` Hz (each spans two neighbours' centres), edges rounded to DFT
/// bins when `round`, each normalised to unit area when `unit_area`.
pub(crate) fn mel_filters(p: &FeatParams) -> Result<Vec<MelFilter>, FrontEndError> {
    let n = p.n_filters;
    let fft_freq = p.sample_rate / p.nfft as f32;
    let mel_min = mel(p.lower_freq);
    let mel_max = mel(p.upper_freq);
    let mel_width = (mel_max - mel_min) / (n as f32 + 1.0);
    let half = p.nfft / 2;
    let mut filters = Vec::with_capacity(n);
    for i in 0..n {
        let mut f = [0f32; 3];
        for (j, edge) in f.iter_mut().enumerate() {
            let hz = mel_inverse((i + j) as f32 * mel_width + mel_min);
            *edge = if p.round_filters {
                ((hz / fft_freq) as f64 + 0.5) as i32 as f32 * fft_freq
            } else {
                hz
            };
        }
        // The bins from the first at or above the left edge, up to the last at or below the
        // right edge, never the Nyquist bin (sphinxbase stops its scan there).
        let first = (0..=half).find(|&b| b as f32 * fft_freq >= f[0]);
        let Some(first) = first else {
            return Err(FrontEndError::Invalid(format!(
                "mel filter {i} starts above the Nyquist frequency"
            )));
        };
        let end = (first..=half)
            .find(|&b| b as f32 * fft_freq > f[2] || b == half)
            .unwrap_or(half);
        let mut weights = Vec::with_capacity(end - first);
        for b in first..end {
            let hz = b as f32 * fft_freq;
            let mut lo = (hz - f[0]) / (f[1] - f[0]);
            let mut hi = (f[2] - hz) / (f[2] - f[1]);
            if p.unit_area {
                let area = 2.0 / (f[2] - f[0]);
                lo *= area;
                hi *= area;
            }
            let w = if lo < hi { lo } else { hi };
            if !w.is_finite() {
                return Err(FrontEndError::Invalid(format!(
                    "mel filter {i} is degenerate (edges {} {} {} Hz): too many filters for the FFT size",
                    f[0], f[1], f[2]
                )));
            }
            weights.push(w);
        }
        if weights.is_empty() {
            return Err(FrontEndError::Invalid(format!(
                "mel filter {i} covers no DFT bin"
            )));
        }
        filters.push(MelFilter {
            first_bin: first,
            weights,
        });
    }
    Ok(filters)
}

/// Everything fixed for one parameter set: sizes, window, filters, cosines, lifter.
#[derive(Clone, Debug)]
pub(crate) struct Analysis {
    pub(crate) frame_size: usize,
    pub(crate) frame_shift: usize,
    nfft: usize,
    /// The pre-emphasis coefficient as f32 (sphinxbase keeps it as `float32`), 0 for none.
    alpha: f64,
    remove_dc: bool,
    /// The first half of the symmetric Hamming window (sphinxbase leaves an odd frame's
    /// middle sample unweighted).
    window: Vec<f64>,
    fft: PowerSpectrum,
    filters: Vec<MelFilter>,
    /// cos(pi / n_filters * i * (j + 0.5)) as f32, row i per cepstrum.
    cosine: Vec<Vec<f32>>,
    sqrt_inv_n: f32,
    sqrt_inv_2n: f32,
    transform: Transform,
    lifter: Option<[f32; N_CEP]>,
}

/// Scratch buffers for one frame, kept between frames.
#[derive(Clone, Debug, Default)]
pub(crate) struct Scratch {
    frame: Vec<f64>,
    work: FftScratch,
    spectrum: Vec<f64>,
    log_mel: Vec<f64>,
}

impl Analysis {
    /// The analysis for checked parameters.
    pub(crate) fn new(p: &FeatParams) -> Result<Analysis, FrontEndError> {
        let frame_shift = (p.sample_rate / p.frame_rate as f32) as f64 + 0.5;
        let frame_size = (p.window_length * p.sample_rate) as f64 + 0.5;
        let (frame_shift, frame_size) = (frame_shift as usize, frame_size as usize);
        if frame_shift < 2 || frame_size < 2 {
            return Err(FrontEndError::Invalid(format!(
                "frames of {frame_size} samples every {frame_shift} are too small"
            )));
        }
        if frame_size > p.nfft {
            return Err(FrontEndError::Invalid(format!(
                "the FFT size {} is smaller than the frame ({frame_size} samples)",
                p.nfft
            )));
        }
        let window = (0..frame_size / 2)
            .map(|i| {
                0.54 - 0.46
                    * (2.0 * std::f64::consts::PI * i as f64 / (frame_size as f64 - 1.0)).cos()
            })
            .collect();
        let filters = mel_filters(p)?;
        let n = p.n_filters;
        let step = std::f64::consts::PI / n as f64;
        let cosine = (0..N_CEP)
            .map(|i| {
                (0..n)
                    .map(|j| (step * i as f64 * (j as f64 + 0.5)).cos() as f32)
                    .collect()
            })
            .collect();
        let lifter = (p.lifter != 0).then(|| {
            let l = p.lifter as i64;
            // Integer halving, as sphinxbase's `lifter_val / 2` on an int32.
            let half = (l / 2) as f64;
            std::array::from_fn(|i| {
                (1.0 + half * (i as f64 * std::f64::consts::PI / l as f64).sin()) as f32
            })
        });
        Ok(Analysis {
            frame_size,
            frame_shift,
            nfft: p.nfft,
            alpha: p.pre_emphasis as f64,
            remove_dc: p.remove_dc,
            window,
            fft: PowerSpectrum::new(p.nfft),
            filters,
            cosine,
            sqrt_inv_n: (1.0 / n as f64).sqrt() as f32,
            sqrt_inv_2n: (2.0 / n as f64).sqrt() as f32,
            transform: p.transform,
            lifter,
        })
    }

    /// The cepstrum of one frame: `raw` holds the frame's samples (at most `frame_size`; a
    /// short last frame is zero-padded after pre-emphasis), `prior` the sample just before it
    /// (0 at the start of the utterance).
    pub(crate) fn frame(&self, raw: &[f32], prior: f32, s: &mut Scratch) -> [f32; N_CEP] {
        debug_assert!(raw.len() <= self.frame_size);
        let frame = &mut s.frame;
        frame.clear();
        frame.resize(self.nfft, 0.0);
        if self.alpha != 0.0 {
            let mut prev = prior as f64;
            for (o, &x) in frame.iter_mut().zip(raw) {
                let x = x as f64;
                *o = x - prev * self.alpha;
                prev = x;
            }
        } else {
            for (o, &x) in frame.iter_mut().zip(raw) {
                *o = x as f64;
            }
        }
        let len = self.frame_size;
        if self.remove_dc {
            let mean = frame[..len].iter().sum::<f64>() / len as f64;
            for v in &mut frame[..len] {
                *v -= mean;
            }
        }
        for (i, &w) in self.window.iter().enumerate() {
            frame[i] *= w;
            frame[len - 1 - i] *= w;
        }
        s.spectrum.resize(self.nfft / 2 + 1, 0.0);
        self.fft.power(frame, &mut s.work, &mut s.spectrum);
        s.log_mel.clear();
        for f in &self.filters {
            let e: f64 = s.spectrum[f.first_bin..f.first_bin + f.weights.len()]
                .iter()
                .zip(&f.weights)
                .map(|(&p, &w)| p * w as f64)
                .sum();
            s.log_mel.push(if e > 0.0 { e.ln() } else { LOG_FLOOR });
        }
        let mut c = self.transform_log_mel(&s.log_mel);
        if let Some(l) = &self.lifter {
            for (c, l) in c.iter_mut().zip(l) {
                *c *= l;
            }
        }
        c
    }

    /// The log mel energies to cepstra by the configured DCT (`fe_dct2`, or `fe_spec2cep`
    /// for `legacy`).
    fn transform_log_mel(&self, m: &[f64]) -> [f32; N_CEP] {
        let n = m.len();
        let mut c = [0f32; N_CEP];
        match self.transform {
            Transform::Dct | Transform::Htk => {
                let mut c0 = m[0] as f32;
                for &v in &m[1..] {
                    c0 = (c0 as f64 + v) as f32;
                }
                c[0] = c0
                    * if self.transform == Transform::Htk {
                        self.sqrt_inv_2n
                    } else {
                        self.sqrt_inv_n
                    };
                for (i, ci) in c.iter_mut().enumerate().skip(1) {
                    let mut acc = 0f32;
                    for (&v, &cos) in m.iter().zip(&self.cosine[i]) {
                        acc = (acc as f64 + v * cos as f64) as f32;
                    }
                    *ci = acc * self.sqrt_inv_2n;
                }
            }
            Transform::Legacy => {
                let mut c0 = (m[0] / 2.0) as f32;
                for &v in &m[1..] {
                    c0 = (c0 as f64 + v) as f32;
                }
                c[0] = (c0 as f64 / n as f64) as f32;
                for (i, ci) in c.iter_mut().enumerate().skip(1) {
                    let mut acc = 0f32;
                    for (j, (&v, &cos)) in m.iter().zip(&self.cosine[i]).enumerate() {
                        let beta = if j == 0 { 1.0 } else { 2.0 };
                        acc = (acc as f64 + v * cos as f64 * beta) as f32;
                    }
                    *ci = (acc as f64 / (n as f64 * 2.0)) as f32;
                }
            }
        }
        c
    }
}

/// Cepstra of a stream of 16 kHz samples in int16 scale, fed in chunks of any size: each
/// [`push`](CepstraStream::push) returns the frames its samples complete, and
/// [`finish`](CepstraStream::finish) the last, partial frame that sphinxbase's `fe_end_utt`
/// makes of what is left (zero-padded). Memory is bounded by one frame.
#[derive(Clone, Debug)]
pub struct CepstraStream<'a> {
    analysis: &'a Analysis,
    /// Samples from the start of the next frame on.
    pending: Vec<f32>,
    /// The sample just before `pending[0]` (0 at the start), for pre-emphasis.
    prior: f32,
    scratch: Scratch,
}

impl<'a> CepstraStream<'a> {
    pub(crate) fn new(analysis: &'a Analysis) -> CepstraStream<'a> {
        CepstraStream {
            analysis,
            pending: Vec::new(),
            prior: 0.0,
            scratch: Scratch::default(),
        }
    }

    /// Adds samples; appends to `out` the cepstra of every frame they complete.
    pub fn push(&mut self, samples: &[f32], out: &mut Vec<[f32; N_CEP]>) {
        let (size, shift) = (self.analysis.frame_size, self.analysis.frame_shift);
        self.pending.extend_from_slice(samples);
        let mut start = 0;
        while self.pending.len() - start >= size {
            let c = self.analysis.frame(
                &self.pending[start..start + size],
                self.prior,
                &mut self.scratch,
            );
            out.push(c);
            self.prior = self.pending[start + shift - 1];
            start += shift;
        }
        self.pending.drain(..start);
    }

    /// Ends the utterance: the cepstrum of the last, partial frame (the samples after the
    /// last full frame's start plus one shift, zero-padded), or `None` when no sample is
    /// left (only when nothing at all was pushed).
    pub fn finish(mut self) -> Option<[f32; N_CEP]> {
        if self.pending.is_empty() {
            return None;
        }
        Some(
            self.analysis
                .frame(&self.pending, self.prior, &mut self.scratch),
        )
    }
}
