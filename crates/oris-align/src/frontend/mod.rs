//! The front end: audio to the feature frames the acoustic model was trained on.
//!
//! Contract: mono samples in [-1, 1] at any rate go in; one 39-dimensional frame per 10 ms
//! comes out, as CMU Sphinx computes them for the en-us model (`feat.params`: 25 mel filters
//! 130-6800 Hz, `-transform dct`, `-lifter 22`, `-feat 1s_c_d_dd`, `-cmn batch`). The samples
//! are scaled to the int16 range sphinx reads (x 32768, not rounded), resampled to the
//! model's rate ([`resample()`]), cut into frames and turned into 13 cepstra per frame exactly as
//! sphinxbase's `sphinx_fe` does ([`FrontEnd::cepstra`]: its frame count, its last partial
//! frame, its filters, its rounding), normalised by the utterance's cepstral mean, and joined
//! with deltas and double deltas ([`features`]). Deterministic: no dither, same samples, same
//! bits. Parameters come from the model's own `feat.params` ([`FeatParams::parse`]), which
//! refuses any setting this front end does not implement. Cepstra can be computed in chunks
//! ([`FrontEnd::stream`], [`Resampler`]); batch CMN needs the whole utterance's mean, so
//! [`FrontEnd::features`] takes the whole utterance.

pub mod features;
mod fft;
mod mfcc;
pub mod resample;

pub use mfcc::CepstraStream;

/// Features computed chunk by chunk ([`FrontEnd::feature_stream`]).
pub struct FeatureStream<'a> {
    resampler: Option<Resampler>,
    cepstra: CepstraStream<'a>,
    out: Vec<[f32; N_CEP]>,
    scaled: Vec<f32>,
    resampled: Vec<f32>,
    cmn: Cmn,
}

impl FeatureStream<'_> {
    /// Adds samples in [-1, 1] at the stream's rate.
    pub fn push(&mut self, samples: &[f32]) {
        self.scaled.clear();
        self.scaled.extend(samples.iter().map(|&x| x * 32768.0));
        match &mut self.resampler {
            Some(r) => {
                self.resampled.clear();
                r.push(&self.scaled, &mut self.resampled);
                self.cepstra.push(&self.resampled, &mut self.out);
            }
            None => self.cepstra.push(&self.scaled, &mut self.out),
        }
    }

    /// Ends the audio: the 39-dimensional features of all of it.
    pub fn finish(mut self) -> Vec<[f32; FEAT_DIM]> {
        if let Some(r) = self.resampler.take() {
            self.resampled.clear();
            r.finish(&mut self.resampled);
            self.cepstra.push(&self.resampled, &mut self.out);
        }
        self.out.extend(self.cepstra.finish());
        features::normalise(&mut self.out, self.cmn);
        features::deltas(&self.out)
    }
}
pub use resample::{resample, Resampler};

/// Cepstral coefficients per frame (c0 to c12).
pub const N_CEP: usize = 13;
/// Values per feature frame: cepstra, deltas, double deltas.
pub const FEAT_DIM: usize = 3 * N_CEP;

/// What went wrong with the front end's parameters.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum FrontEndError {
    /// A line of a `feat.params` file that cannot be read or asks for what this front end does
    /// not implement.
    #[error("feat.params line {line} ({text:?}): {reason}")]
    Line {
        /// 1-based line number.
        line: usize,
        /// The line as written (trimmed).
        text: String,
        /// Why it was refused.
        reason: String,
    },
    /// Parameters that cannot make a front end (frames longer than the FFT, filters above the
    /// Nyquist frequency, ...).
    #[error("front-end parameters: {0}")]
    Invalid(String),
}

/// How log mel energies become cepstra (`-transform`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Transform {
    /// `dct`: the orthogonal DCT-II (c0 scaled by sqrt(1/n), the rest by sqrt(2/n)).
    Dct,
    /// `legacy`: sphinx's original transform (first filter weighted by 1/2, everything by 1/n).
    Legacy,
    /// `htk`: the DCT-II with every coefficient, c0 too, scaled by sqrt(2/n).
    Htk,
}

/// Cepstral mean normalisation (`-cmn`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Cmn {
    /// `none`.
    None,
    /// `batch` (or `current`): subtract the whole utterance's mean of each coefficient.
    Batch,
}

/// The front end's parameters: sphinxbase's defaults, overridden by a model's `feat.params`.
#[derive(Clone, Debug, PartialEq)]
pub struct FeatParams {
    /// The model's sample rate in Hz (`-samprate`, 16000).
    pub sample_rate: f32,
    /// Frames per second (`-frate`, 100).
    pub frame_rate: u32,
    /// Analysis window in seconds (`-wlen`, 0.025625: 410 samples at 16 kHz).
    pub window_length: f32,
    /// FFT points (`-nfft`, 512), a power of two at least the window's samples.
    pub nfft: usize,
    /// Lower edge of the mel filter bank in Hz (`-lowerf`, default 133.33334).
    pub lower_freq: f32,
    /// Upper edge of the mel filter bank in Hz (`-upperf`, default 6855.4976).
    pub upper_freq: f32,
    /// Mel filters (`-nfilt`, default 40).
    pub n_filters: usize,
    /// Cepstra per frame (`-ncep`); this front end makes [`N_CEP`] only.
    pub n_cep: usize,
    /// Sine lifter length (`-lifter`), 0 for none: `c[i] *= 1 + (L/2) sin(pi i / L)`
    /// (L/2 rounded down, as sphinxbase's integer division).
    pub lifter: u32,
    /// Pre-emphasis coefficient (`-alpha`, 0.97), 0 for none.
    pub pre_emphasis: f32,
    /// The cepstral transform (`-transform`, default legacy).
    pub transform: Transform,
    /// Cepstral mean normalisation (`-cmn`, default batch).
    pub cmn: Cmn,
    /// Normalise each mel filter to unit area (`-unit_area`, yes).
    pub unit_area: bool,
    /// Round filter edges to DFT bins (`-round_filters`, yes).
    pub round_filters: bool,
    /// Subtract each frame's mean before windowing (`-remove_dc`, no).
    pub remove_dc: bool,
    /// The initial cepstral mean for live CMN (`-cmninit`), as written; batch CMN ignores it.
    pub cmn_init: Vec<f32>,
    /// The model's subvector specification (`-svspec`), as written: the scorer's business.
    pub svspec: Option<String>,
}

impl Default for FeatParams {
    /// sphinxbase's defaults (`fe.h`, `feat.h`), before any `feat.params`.
    fn default() -> FeatParams {
        FeatParams {
            sample_rate: 16000.0,
            frame_rate: 100,
            window_length: 0.025625,
            nfft: 512,
            lower_freq: 133.33334,
            upper_freq: 6855.4976,
            n_filters: 40,
            n_cep: N_CEP,
            lifter: 0,
            pre_emphasis: 0.97,
            transform: Transform::Legacy,
            cmn: Cmn::Batch,
            unit_area: true,
            round_filters: true,
            remove_dc: false,
            cmn_init: Vec::new(),
            svspec: None,
        }
    }
}

fn parse_bool(v: &str) -> Result<bool, String> {
    match v.to_ascii_lowercase().as_str() {
        "yes" | "true" | "1" | "on" => Ok(true),
        "no" | "false" | "0" | "off" => Ok(false),
        _ => Err(format!("{v:?} is not yes or no")),
    }
}

fn parse_num<T: std::str::FromStr>(v: &str) -> Result<T, String> {
    v.parse()
        .map_err(|_| format!("{v:?} is not a number of the right kind"))
}

fn positive(v: f32, what: &str) -> Result<f32, String> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(format!("the {what} must be positive"))
    }
}

impl FeatParams {
    /// Reads a model's `feat.params`: one `-name value` per line (blank lines and `#`
    /// comments allowed), over sphinxbase's defaults. Refuses, naming the line, what this
    /// front end does not implement: another `-feat` than `1s_c_d_dd`, `-model` other than
    /// `ptm`, `-agc` other than `none`, `-varnorm yes`, live CMN, `-ncep` other than 13,
    /// dither, noise or silence removal, VTLN warping, log-spectral output, double-bandwidth
    /// filters, and any name it does not know. Values are checked for range here;
    /// [`FrontEnd::new`] checks that they fit together.
    pub fn parse(text: &str) -> Result<FeatParams, FrontEndError> {
        let mut p = FeatParams::default();
        for (i, raw) in text.lines().enumerate() {
            let line = raw.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let fail = |reason: String| FrontEndError::Line {
                line: i + 1,
                text: line.to_string(),
                reason,
            };
            let mut words = line.split_whitespace();
            let name = words.next().unwrap_or_default();
            let (Some(value), None) = (words.next(), words.next()) else {
                return Err(fail("expected `-name value`".into()));
            };
            p.set(name, value).map_err(fail)?;
        }
        Ok(p)
    }

    /// Sets one parameter from its `feat.params` name and value.
    fn set(&mut self, name: &str, v: &str) -> Result<(), String> {
        let unsupported = |what: &str| Err(format!("{what} is not implemented by this front end"));
        match name {
            "-samprate" => self.sample_rate = positive(parse_num(v)?, "sample rate")?,
            "-frate" => {
                let r: u32 = parse_num(v)?;
                if r != 100 {
                    // alignments and recognitions are timed in 10 ms frames
                    return unsupported(&format!("a frame rate of {r} a second (only 100)"));
                }
                self.frame_rate = r;
            }
            "-wlen" => self.window_length = positive(parse_num(v)?, "window length")?,
            "-nfft" => {
                let n: usize = parse_num(v)?;
                if n < 4 || !n.is_power_of_two() {
                    return Err(format!("the FFT size {n} is not a power of two (automatic sizing, 0, is not implemented)"));
                }
                self.nfft = n;
            }
            "-lowerf" => {
                let f: f32 = parse_num(v)?;
                if !(f.is_finite() && f >= 0.0) {
                    return Err("the lower frequency must not be negative".into());
                }
                self.lower_freq = f;
            }
            "-upperf" => self.upper_freq = positive(parse_num(v)?, "upper frequency")?,
            "-nfilt" => {
                let n: usize = parse_num(v)?;
                if n == 0 {
                    return Err("there must be at least one filter".into());
                }
                self.n_filters = n;
            }
            "-ncep" => {
                let n: usize = parse_num(v)?;
                if n != N_CEP {
                    return unsupported(&format!("{n} cepstra (only {N_CEP})"));
                }
                self.n_cep = n;
            }
            "-lifter" => self.lifter = parse_num(v)?,
            "-alpha" => {
                let a: f32 = parse_num(v)?;
                if !(a.is_finite() && (0.0..1.0).contains(&a)) {
                    return Err("the pre-emphasis must be in [0, 1)".into());
                }
                self.pre_emphasis = a;
            }
            "-transform" => {
                self.transform = match v {
                    "dct" => Transform::Dct,
                    "legacy" => Transform::Legacy,
                    "htk" => Transform::Htk,
                    _ => return Err(format!("unknown transform {v:?} (dct, legacy or htk)")),
                }
            }
            "-cmn" => {
                self.cmn = match v {
                    "batch" | "current" => Cmn::Batch,
                    "none" => Cmn::None,
                    "live" | "prior" => return unsupported(&format!("-cmn {v}")),
                    _ => return Err(format!("unknown CMN {v:?}")),
                }
            }
            "-cmninit" => {
                self.cmn_init = v.split(',').map(parse_num).collect::<Result<_, _>>()?;
            }
            "-varnorm" => {
                if parse_bool(v)? {
                    return unsupported("variance normalisation");
                }
            }
            "-agc" => {
                if v != "none" {
                    return unsupported(&format!("-agc {v}"));
                }
            }
            "-feat" => {
                if v != "1s_c_d_dd" {
                    return unsupported(&format!("-feat {v} (only 1s_c_d_dd)"));
                }
            }
            "-model" => {
                if v != "ptm" {
                    return unsupported(&format!("-model {v} (only ptm)"));
                }
            }
            "-svspec" => self.svspec = Some(v.to_string()),
            "-unit_area" => self.unit_area = parse_bool(v)?,
            "-round_filters" => self.round_filters = parse_bool(v)?,
            "-remove_dc" => self.remove_dc = parse_bool(v)?,
            "-dither" | "-remove_noise" | "-remove_silence" | "-doublebw" | "-logspec"
            | "-smoothspec" => {
                if parse_bool(v)? {
                    return unsupported(&format!("{name} yes"));
                }
            }
            "-warp_type" => {
                if v != "inverse_linear" {
                    return unsupported(&format!("warping {v}"));
                }
            }
            "-warp_params" => return unsupported("frequency warping (VTLN)"),
            "-input_endian" | "-seed" => {}
            _ => return Err(format!("unknown parameter {name:?}")),
        }
        Ok(())
    }
}

/// A front end made for one parameter set (filters, window and cosines computed once).
/// Cheap to share: computing takes `&self`.
#[derive(Clone, Debug)]
pub struct FrontEnd {
    params: FeatParams,
    analysis: mfcc::Analysis,
}

impl FrontEnd {
    /// A front end for `p`, or why `p` cannot make one (frames longer than the FFT, the upper
    /// filter edge above the Nyquist frequency, filters too narrow for the DFT bins, a
    /// cepstrum count other than 13).
    pub fn new(p: &FeatParams) -> Result<FrontEnd, FrontEndError> {
        if p.n_cep != N_CEP {
            return Err(FrontEndError::Invalid(format!(
                "{} cepstra requested; only {N_CEP} are made",
                p.n_cep
            )));
        }
        if !p.nfft.is_power_of_two() || p.nfft < 4 {
            return Err(FrontEndError::Invalid(format!(
                "the FFT size {} is not a power of two",
                p.nfft
            )));
        }
        if !(p.sample_rate.is_finite() && p.sample_rate >= 1.0) || p.frame_rate == 0 {
            return Err(FrontEndError::Invalid(
                "the sample and frame rates must be positive".into(),
            ));
        }
        if p.upper_freq > p.sample_rate / 2.0 + 1.0 || p.lower_freq >= p.upper_freq {
            return Err(FrontEndError::Invalid(format!(
                "the filter bank {}-{} Hz does not fit below the Nyquist frequency {} Hz",
                p.lower_freq,
                p.upper_freq,
                p.sample_rate / 2.0
            )));
        }
        let analysis = mfcc::Analysis::new(p)?;
        Ok(FrontEnd {
            params: p.clone(),
            analysis,
        })
    }

    /// The parameters this front end was made with.
    pub fn params(&self) -> &FeatParams {
        &self.params
    }

    /// Samples per frame (410 at 16 kHz) and between frame starts (160).
    pub fn frame_size_and_shift(&self) -> (usize, usize) {
        (self.analysis.frame_size, self.analysis.frame_shift)
    }

    /// The number of frames [`cepstra`](FrontEnd::cepstra) makes of `n` samples, as
    /// `sphinx_fe` does: none for none, one (zero-padded) below a full frame, otherwise
    /// 1 + (n - frame) / shift full frames and one last partial frame.
    pub fn frame_count(&self, n: usize) -> usize {
        let (size, shift) = self.frame_size_and_shift();
        match n {
            0 => 0,
            n if n < size => 1,
            n => 2 + (n - size) / shift,
        }
    }

    /// A stream computing cepstra chunk by chunk (same output as [`cepstra`](FrontEnd::cepstra)
    /// on the whole).
    pub fn stream(&self) -> CepstraStream<'_> {
        CepstraStream::new(&self.analysis)
    }

    /// Cepstra (13 per frame) of samples at the model's rate in int16 scale, as `sphinx_fe`
    /// writes them (before CMN): frame t starts at sample t * shift; pre-emphasis runs on
    /// across frames from a zero before the first sample; the last frame holds what follows
    /// the last full frame, zero-padded (see [`frame_count`](FrontEnd::frame_count)).
    pub fn cepstra(&self, samples: &[f32]) -> Vec<[f32; N_CEP]> {
        let mut out = Vec::with_capacity(self.frame_count(samples.len()));
        let mut s = self.stream();
        s.push(samples, &mut out);
        out.extend(s.finish());
        out
    }

    /// The whole way: samples at `rate` Hz in [-1, 1] are scaled to int16 range, resampled
    /// to the model's rate, made cepstra, normalised by the configured CMN, and joined with
    /// deltas: 39 values per frame, [c 0..13, d 13..26, dd 26..39], one per 1 / frame rate.
    ///
    /// # Panics
    /// When `rate` is zero.
    pub fn features(&self, samples: &[f32], rate: u32) -> Vec<[f32; FEAT_DIM]> {
        let mut stream = self.feature_stream(rate);
        for chunk in samples.chunks(1 << 16) {
            stream.push(chunk);
        }
        stream.finish()
    }

    /// [`features`](FrontEnd::features) chunk by chunk, for audio too long to hold: the
    /// stream keeps only the cepstra (13 floats per frame) and a frame's worth of samples.
    /// The same chunks in any sizes give the same features as the whole at once.
    ///
    /// # Panics
    /// When `rate` is zero.
    pub fn feature_stream(&self, rate: u32) -> FeatureStream<'_> {
        let model_rate = self.params.sample_rate.round() as u32;
        FeatureStream {
            resampler: (rate != model_rate).then(|| Resampler::new(rate, model_rate)),
            cepstra: self.stream(),
            out: Vec::new(),
            scaled: Vec::new(),
            resampled: Vec::new(),
            cmn: self.params.cmn,
        }
    }
}
