//! Errors of the TOML data files (rigs, expressions, visemes): the file, the line or the
//! entry, and the reason. One type for all of them, so every loader reports alike.
//!
//! Contract: takes a source name and either a TOML error (with the text it came from) or an
//! entry and a reason, and gives one error type whose message is `source: line N: reason`
//! or `source: entry: reason`. It knows no data file's content and reads no files.

/// A data file that could not be read as TOML, or whose content is not valid.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum DataFileError {
    /// The text is not valid TOML, or an entry has a missing, unknown or mistyped field.
    #[error("{source_name}: {message}")]
    Syntax {
        /// The file (or embedded source) it came from.
        source_name: String,
        /// "line N: reason", as [`toml_message`] renders it.
        message: String,
    },
    /// An entry parses but a value is not admissible (or a landmark is unknown).
    #[error("{source_name}: {what}: {reason}")]
    Invalid {
        /// The file (or embedded source) it came from.
        source_name: String,
        /// The entry at fault, usually a control's name.
        what: String,
        /// Why it is refused.
        reason: String,
    },
}

/// Render a TOML error as "line N: reason".
pub fn toml_message(text: &str, e: &toml::de::Error) -> String {
    let reason = e.message().trim().to_string();
    match e.span() {
        Some(span) => {
            let line = text[..span.start.min(text.len())].matches('\n').count() + 1;
            format!("line {line}: {reason}")
        }
        None => reason,
    }
}
