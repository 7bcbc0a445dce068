//! Errors of the TOML data files (rigs, expressions, visemes): the file, the line or the
//! entry, and the reason. One type for all of them, so every loader reports alike.

/// A data file that could not be read as TOML, or whose content is not valid.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum DataFileError {
    #[error("{source_name}: {message}")]
    Syntax {
        source_name: String,
        message: String,
    },
    #[error("{source_name}: {what}: {reason}")]
    Invalid {
        source_name: String,
        what: String,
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
