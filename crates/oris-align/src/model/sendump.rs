//! The mixture weights: the `sendump` file.
//!
//! Contract: as pocketsphinx's `read_sendump` (`ptm_mgau.c`) reads it: length-prefixed,
//! NUL-terminated strings (a title and a format description, then `name value` strings such as
//! `cluster_count 0`, `feature_count 3`) ended by a zero length; the title's length (1 to 999)
//! tells the byte order. Then, for unclustered files (`cluster_count 0`), the number of rows
//! (Gaussians per codebook) and columns (senones, maybe padded), then for each feature stream
//! and Gaussian one row of unsigned bytes, one per senone: each is a quantised negated log
//! weight, `-log_1.0001(w) >> 10`, which the writer capped at 159 (pocketsphinx's
//! `MAX_NEG_MIXW`: that cap is the weight floor, about 8.5e-8; `-mixwfloor` applies only to
//! float mixture weights). The bytes are used as they are, as pocketsphinx does.
//! Clustered (4-bit) files are refused as unsupported.

use std::path::Path;

use super::bytes::Reader;
use super::ModelError;

/// Natural log of sphinx's log base, ln(1.0001) (the phone language model's scores are in
/// it too).
pub const LN_BASE: f64 = 0.000_099_995_000_333_308_34;

/// Natural log of one quantisation step of sphinx's 8-bit scores: `1024 * ln(1.0001)`
/// (log base 1.0001, shifted right by `SENSCR_SHIFT` = 10 bits).
pub const LOG_STEP: f64 = 1024.0 * LN_BASE;

/// The largest quantised weight the sendump writer produces (pocketsphinx's `MAX_NEG_MIXW`).
pub const MAX_NEG_MIXW: u8 = 159;

/// Mixture weights of every senone over its codebook's Gaussians, per feature stream.
#[derive(Debug, Clone)]
pub struct MixtureWeights {
    n_streams: usize,
    n_density: usize,
    n_senones: usize,
    /// `[stream][gaussian][senone]`, quantised as in the file (see the module contract).
    quantised: Vec<u8>,
}

impl MixtureWeights {
    /// Reads `data`, the contents of `file`, for a model of `n_streams` feature streams,
    /// `n_density` Gaussians per codebook and `n_senones` senones (the defaults sphinx uses
    /// when the file's strings do not say; what they say must agree).
    pub fn parse(
        file: &Path,
        data: &[u8],
        n_streams: usize,
        n_density: usize,
        n_senones: usize,
    ) -> Result<MixtureWeights, ModelError> {
        let mut r = Reader::new(file, data);
        let first = r.u32("the title's length")?;
        if !(1..=999).contains(&first) {
            if (1..=999).contains(&first.swap_bytes()) {
                r.big_endian = true;
            } else {
                return Err(ModelError::BadMagic {
                    file: file.to_path_buf(),
                    reason: format!(
                        "title length {first:#x} is out of range (not a sendump file?)"
                    ),
                });
            }
        }
        r.seek(0, "the title")?;
        let (mut feat, mut density, mut senones) = (n_streams, n_density, n_senones);
        let (mut n_clust, mut n_bits) = (0usize, 8usize);
        let mut n_strings = 0;
        loop {
            let len = r.count("a header string's length")?;
            if len == 0 {
                if n_strings < 2 {
                    return Err(r.malformed("the header has no title and description"));
                }
                break;
            }
            if len > 65_536 {
                return Err(r.malformed(format!("header string of {len} bytes")));
            }
            let bytes = r.take(len, "a header string")?;
            // Only the title and the description must end in NUL (as pocketsphinx checks):
            // writers pad the data to 4 bytes with a string such as `!!!` that does not.
            if n_strings < 2 && bytes[len - 1] != 0 {
                return Err(r.malformed("title or description not NUL-terminated"));
            }
            n_strings += 1;
            let text = String::from_utf8_lossy(bytes.strip_suffix(&[0]).unwrap_or(bytes));
            let mut words = text.split_whitespace();
            let (Some(name), Some(value)) = (words.next(), words.next()) else {
                continue;
            };
            let number = || {
                value
                    .parse::<usize>()
                    .map_err(|_| r.malformed(format!("header {name:?} has value {value:?}")))
            };
            match name {
                "feature_count" => feat = number()?,
                "mixture_count" => density = number()?,
                "model_count" => senones = number()?,
                "cluster_count" => n_clust = number()?,
                "cluster_bits" => n_bits = number()?,
                _ => {}
            }
        }
        let mismatch = |what: &str, file_says: usize, model: usize| ModelError::Mismatch {
            file: file.to_path_buf(),
            reason: format!("{file_says} {what}, but the model has {model}"),
        };
        if feat != n_streams {
            return Err(mismatch("feature streams", feat, n_streams));
        }
        if density != n_density {
            return Err(mismatch("Gaussians per codebook", density, n_density));
        }
        if senones != n_senones {
            return Err(mismatch("senones", senones, n_senones));
        }
        if n_clust != 0 || n_bits != 8 {
            return Err(ModelError::Unsupported {
                file: file.to_path_buf(),
                reason: format!(
                    "clustered mixture weights (cluster_count {n_clust}, cluster_bits {n_bits}); only 8-bit unclustered ones are read"
                ),
            });
        }
        let rows = r.count("the number of rows")?;
        let cols = r.count("the number of columns")?;
        if rows != n_density {
            return Err(mismatch("rows (Gaussians)", rows, n_density));
        }
        if cols < n_senones {
            return Err(mismatch("columns (senones)", cols, n_senones));
        }
        let n_rows = n_streams
            .checked_mul(rows)
            .ok_or_else(|| r.malformed("too many rows"))?;
        let body = r.take_array(n_rows, cols, "the mixture weights")?;
        if r.remaining() != 0 {
            return Err(r.malformed(format!("{} bytes after the end of the data", r.remaining())));
        }
        let mut quantised = Vec::with_capacity(n_rows * n_senones);
        for row in body.chunks_exact(cols) {
            quantised.extend_from_slice(&row[..n_senones]);
        }
        Ok(MixtureWeights {
            n_streams,
            n_density,
            n_senones,
            quantised,
        })
    }

    /// Number of feature streams.
    pub fn n_streams(&self) -> usize {
        self.n_streams
    }

    /// Gaussians per codebook.
    pub fn n_density(&self) -> usize {
        self.n_density
    }

    /// Number of senones.
    pub fn n_senones(&self) -> usize {
        self.n_senones
    }

    /// The quantised negated log weights of Gaussian `gaussian` of stream `stream` for every
    /// senone (indexed by senone id); the natural log weight is `-(q as f64) * LOG_STEP`.
    ///
    /// # Panics
    /// If an index is out of range.
    pub fn quantised_row(&self, stream: usize, gaussian: usize) -> &[u8] {
        assert!(stream < self.n_streams && gaussian < self.n_density);
        let start = (stream * self.n_density + gaussian) * self.n_senones;
        &self.quantised[start..start + self.n_senones]
    }

    /// Natural log of the weight of Gaussian `gaussian` (of the senone's codebook) in senone
    /// `senone`'s mixture for stream `stream`.
    ///
    /// # Panics
    /// If an index is out of range.
    pub fn log_weight(&self, senone: usize, stream: usize, gaussian: usize) -> f32 {
        (-f64::from(self.quantised_row(stream, gaussian)[senone]) * LOG_STEP) as f32
    }
}
