//! The one error type of the crate.
//!
//! Contract: every fallible function of oris-media returns [`MediaError`]; each variant
//! that concerns a file carries its path, and the message names the file, what was being
//! done and why it failed.

use std::path::PathBuf;

/// Everything that can go wrong reading, writing, encoding or probing media.
///
/// Variants that concern a file carry its path, so the message alone tells the user which
/// file and why.
#[derive(Debug, thiserror::Error)]
pub enum MediaError {
    /// The operating system refused to read, write, create or rename a file.
    #[error("{path}: {action}: {source}")]
    Io {
        /// The file or directory concerned.
        path: PathBuf,
        /// What was being done ("read", "create temp file", ...).
        action: &'static str,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The file has zero bytes or holds no audio samples.
    #[error("{path}: empty: {detail}")]
    Empty {
        /// The file concerned.
        path: PathBuf,
        /// What was empty.
        detail: String,
    },
    /// The bytes are not a container or codec this crate decodes.
    #[error("{path}: unsupported format: {reason}")]
    UnsupportedFormat {
        /// The file concerned.
        path: PathBuf,
        /// What was found instead.
        reason: String,
    },
    /// The path is a FIFO, a device or a socket: reading it could block for ever (a FIFO no
    /// one writes to) or never end (`/dev/zero`).
    #[error("{path}: not a regular file ({kind}); oris reads audio from files")]
    NotAFile {
        /// The path concerned.
        path: PathBuf,
        /// What it is ("a FIFO", "a character device", ...).
        kind: &'static str,
    },
    /// The audio is longer than oris decodes ([`crate::MAX_SAMPLE_VALUES`]).
    #[error("{path}: too long: {detail}")]
    TooLong {
        /// The file concerned.
        path: PathBuf,
        /// How long, and the limit.
        detail: String,
    },
    /// The file ends before the data its header announces.
    #[error("{path}: truncated: {detail}")]
    Truncated {
        /// The file concerned.
        path: PathBuf,
        /// How much was announced and how much was there.
        detail: String,
    },
    /// The container was recognised but its contents could not be decoded.
    #[error("{path}: cannot decode: {reason}")]
    Decode {
        /// The file concerned.
        path: PathBuf,
        /// The decoder's complaint.
        reason: String,
    },
    /// The caller asked for something impossible (odd H.264 dimensions, zero channels, ...).
    #[error("invalid request: {0}")]
    Invalid(String),
    /// A pushed frame does not have `width * height * 3` bytes.
    #[error("frame {index} has {got} bytes, expected {expected} (rgb24, {width}x{height})")]
    FrameSize {
        /// 1-based number of the offending frame.
        index: u64,
        /// Bytes received.
        got: usize,
        /// Bytes expected.
        expected: usize,
        /// Frame width in pixels.
        width: u32,
        /// Frame height in pixels.
        height: u32,
    },
    /// No `ffmpeg` executable could be found.
    #[error("ffmpeg was not found on PATH (set ORIS_FFMPEG or install it, e.g. `apt-get install ffmpeg`){}", env_note(.env_value))]
    FfmpegMissing {
        /// The value of `ORIS_FFMPEG`, when it was set but does not name an executable.
        env_value: Option<PathBuf>,
    },
    /// No `ffprobe` executable could be found.
    #[error("ffprobe was not found on PATH (set ORIS_FFPROBE or install ffmpeg, e.g. `apt-get install ffmpeg`){}", env_note(.env_value))]
    FfprobeMissing {
        /// The value of `ORIS_FFPROBE`, when it was set but does not name an executable.
        env_value: Option<PathBuf>,
    },
    /// ffmpeg or ffprobe ran and failed.
    #[error("{program} failed for {path}: {reason}{}", tail_note(.stderr_tail))]
    Tool {
        /// "ffmpeg" or "ffprobe".
        program: &'static str,
        /// The file being written or probed.
        path: PathBuf,
        /// Exit status or what went wrong.
        reason: String,
        /// The last lines ffmpeg wrote to stderr.
        stderr_tail: String,
    },
}

fn env_note(value: &Option<PathBuf>) -> String {
    match value {
        Some(v) => format!("; the override {} is not an executable file", v.display()),
        None => String::new(),
    }
}

fn tail_note(tail: &str) -> String {
    if tail.trim().is_empty() {
        String::new()
    } else {
        format!("\n--- last lines of its stderr ---\n{}", tail.trim_end())
    }
}

impl MediaError {
    pub(crate) fn io(
        path: impl Into<PathBuf>,
        action: &'static str,
        source: std::io::Error,
    ) -> Self {
        MediaError::Io {
            path: path.into(),
            action,
            source,
        }
    }
}
