//! The acoustic model's files: CMU Sphinx's continuous en-us model, read from its directory.
//!
//! Contract: [`AcousticModel::load`] reads a pocketsphinx model directory (`mdef` in the
//! binary BMDF format, `means`, `variances`, `sendump`, `transition_matrices`, `feat.params`,
//! `noisedict`; Debian's `pocketsphinx-en-us` installs one at [`DEBIAN_MODEL_DIR`]) and checks
//! the files against each other: codebooks, streams, Gaussians, senones and transition matrices
//! must agree, the model must be phonetically tied (one codebook per CI phone, as
//! pocketsphinx's `ptm_mgau` requires) with streams adding up to the 39 features of
//! `1s_c_d_dd`. Every file is read by a bounds-checked reader: a truncated or corrupt file, a
//! wrong byte-order word (the other order is swapped, as sphinx does), a bad checksum or counts
//! that disagree give a [`ModelError`] naming the file, never a panic, and no count is trusted
//! before the bytes it promises are there. Nothing here scores or aligns; [`crate::score`] does.

pub(crate) mod bytes;
mod gauden;
mod mdef;
mod s3;
mod sendump;
mod tmat;

use std::path::{Path, PathBuf};

pub use gauden::Codebooks;
pub use mdef::{Mdef, PhoneId, WordPosition};
pub use sendump::{MixtureWeights, LN_BASE, LOG_STEP, MAX_NEG_MIXW};
pub use tmat::{Transition, N_EMIT_STATE, TRANSITION_FLOOR};

/// Where Debian's `pocketsphinx-en-us` package puts the en-us model.
pub const DEBIAN_MODEL_DIR: &str = "/usr/share/pocketsphinx/model/en-us/en-us";

/// The files of a model folder that [`AcousticModel::load`] reads, in the order it reads them.
pub const MODEL_FILES: [&str; 7] = [
    "mdef",
    "means",
    "variances",
    "sendump",
    "transition_matrices",
    "feat.params",
    "noisedict",
];

/// Length of the feature vector the model's streams cover (13 cepstra, deltas, double deltas).
pub const FEATURE_LEN: usize = 39;

/// Why a model could not be read. Every variant names the file.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    /// The file could not be read at all (missing, unreadable).
    #[error("{}: cannot read: {source}", file.display())]
    Io {
        /// The file.
        file: PathBuf,
        /// The operating system's reason.
        source: std::io::Error,
    },
    /// The file ends before what it promises.
    #[error("{}: truncated: {what} needs {needed} bytes at offset {offset}, {available} left", file.display())]
    Truncated {
        /// The file.
        file: PathBuf,
        /// What was being read.
        what: String,
        /// Where it starts.
        offset: usize,
        /// Bytes it needs (`usize::MAX` when the count overflows).
        needed: usize,
        /// Bytes left in the file.
        available: usize,
    },
    /// The file does not start as its format does (byte-order word or marker).
    #[error("{}: not the expected format: {reason}", file.display())]
    BadMagic {
        /// The file.
        file: PathBuf,
        /// What was found.
        reason: String,
    },
    /// The file's checksum disagrees with its data.
    #[error("{}: checksum mismatch: the file says {stored:#010x}, its data give {computed:#010x}", file.display())]
    Checksum {
        /// The file.
        file: PathBuf,
        /// The checksum stored in the file.
        stored: u32,
        /// The checksum of the data read.
        computed: u32,
    },
    /// The file is internally inconsistent (a count or index out of range, a bad value).
    #[error("{}: malformed: {reason}", file.display())]
    Malformed {
        /// The file.
        file: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// The file disagrees with another file of the model.
    #[error("{}: does not match the rest of the model: {reason}", file.display())]
    Mismatch {
        /// The file.
        file: PathBuf,
        /// What disagrees.
        reason: String,
    },
    /// A valid file of a kind this reader does not take (another topology, clustered weights).
    #[error("{}: unsupported: {reason}", file.display())]
    Unsupported {
        /// The file.
        file: PathBuf,
        /// What is not supported.
        reason: String,
    },
}

impl ModelError {
    /// The file the error is about.
    pub fn file(&self) -> &Path {
        match self {
            ModelError::Io { file, .. }
            | ModelError::Truncated { file, .. }
            | ModelError::BadMagic { file, .. }
            | ModelError::Checksum { file, .. }
            | ModelError::Malformed { file, .. }
            | ModelError::Mismatch { file, .. }
            | ModelError::Unsupported { file, .. } => file,
        }
    }
}

/// A continuous (phonetically tied mixture) acoustic model.
#[derive(Debug, Clone)]
pub struct AcousticModel {
    /// Phones, triphones, their senones and transition matrices.
    pub mdef: Mdef,
    /// The Gaussians, one codebook per CI phone.
    pub codebooks: Codebooks,
    /// Each senone's mixture weights over its codebook.
    pub mixture_weights: MixtureWeights,
    /// The HMM transition matrices ([`Mdef::transition`] indexes them).
    pub transitions: Vec<Transition>,
    /// The text of `feat.params` (the front end's settings; [`crate::frontend`] parses it).
    pub feat_params: String,
    /// `noisedict`: each filler word and its phone, e.g. (`<sil>`, `SIL`), (`[NOISE]`, `+NSN+`).
    pub noise_words: Vec<(String, String)>,
}

/// The bytes of a model file, an I/O error naming it.
pub(crate) fn read(file: &Path) -> Result<Vec<u8>, ModelError> {
    std::fs::read(file).map_err(|source| ModelError::Io {
        file: file.to_path_buf(),
        source,
    })
}

impl AcousticModel {
    /// Reads the model in directory `dir` (see the module contract).
    pub fn load(dir: &Path) -> Result<AcousticModel, ModelError> {
        let path = |name: &str| dir.join(name);

        let mdef_file = path("mdef");
        let mdef = Mdef::parse(&mdef_file, &read(&mdef_file)?)?;

        let (means_file, vars_file) = (path("means"), path("variances"));
        let codebooks = Codebooks::parse(
            &means_file,
            &read(&means_file)?,
            &vars_file,
            &read(&vars_file)?,
        )?;
        if codebooks.n_codebooks() != mdef.ci_phones().len() {
            return Err(ModelError::Unsupported {
                file: means_file,
                reason: format!(
                    "{} codebooks for {} CI phones: not phonetically tied mixtures (ptm)",
                    codebooks.n_codebooks(),
                    mdef.ci_phones().len()
                ),
            });
        }
        if codebooks.stream_lens().iter().sum::<usize>() != FEATURE_LEN {
            return Err(ModelError::Unsupported {
                file: means_file,
                reason: format!(
                    "feature streams of {:?} dimensions (this reader takes {FEATURE_LEN} in all)",
                    codebooks.stream_lens()
                ),
            });
        }

        let sendump_file = path("sendump");
        let mixture_weights = MixtureWeights::parse(
            &sendump_file,
            &read(&sendump_file)?,
            codebooks.n_streams(),
            codebooks.n_density(),
            mdef.n_senones(),
        )?;

        let tmat_file = path("transition_matrices");
        let transitions = tmat::parse(&tmat_file, &read(&tmat_file)?)?;
        if transitions.len() != mdef.n_transitions() {
            return Err(ModelError::Mismatch {
                file: tmat_file,
                reason: format!(
                    "{} transition matrices, but the mdef has {}",
                    transitions.len(),
                    mdef.n_transitions()
                ),
            });
        }

        let params_file = path("feat.params");
        let feat_params =
            String::from_utf8(read(&params_file)?).map_err(|_| ModelError::Malformed {
                file: params_file.clone(),
                reason: "not UTF-8 text".to_string(),
            })?;

        let noise_file = path("noisedict");
        let noise_words = parse_noisedict(&noise_file, &read(&noise_file)?, &mdef)?;

        Ok(AcousticModel {
            mdef,
            codebooks,
            mixture_weights,
            transitions,
            feat_params,
            noise_words,
        })
    }

    /// Reads Debian's model ([`DEBIAN_MODEL_DIR`]).
    pub fn load_debian() -> Result<AcousticModel, ModelError> {
        AcousticModel::load(Path::new(DEBIAN_MODEL_DIR))
    }
}

/// `word phone` lines (blank lines and `##` comments skipped); every phone must be a CI phone.
fn parse_noisedict(
    file: &Path,
    data: &[u8],
    mdef: &Mdef,
) -> Result<Vec<(String, String)>, ModelError> {
    let text = std::str::from_utf8(data).map_err(|_| ModelError::Malformed {
        file: file.to_path_buf(),
        reason: "not UTF-8 text".to_string(),
    })?;
    let mut out = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let words: Vec<&str> = line.split_whitespace().collect();
        if words.is_empty() || words[0].starts_with("##") {
            continue;
        }
        let [word, phone] = words[..] else {
            return Err(ModelError::Malformed {
                file: file.to_path_buf(),
                reason: format!(
                    "line {}: expected a word and one phone, found {:?}",
                    n + 1,
                    line
                ),
            });
        };
        if mdef.ci_phone(phone).is_none() {
            return Err(ModelError::Mismatch {
                file: file.to_path_buf(),
                reason: format!("line {}: phone {phone:?} is not in the mdef", n + 1),
            });
        }
        out.push((word.to_string(), phone.to_string()));
    }
    Ok(out)
}
