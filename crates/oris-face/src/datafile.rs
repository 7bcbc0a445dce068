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

/// The largest magnitude a number in a data file may have: lengths are reference
/// centimetres, angles degrees, weights and contractions about 0..1.
pub const MAX_MAGNITUDE: f64 = 1e4;

/// A number in a data file that no entry may hold: not finite (`nan`, `inf`) or larger
/// than [`MAX_MAGNITUDE`]. Gives the key path ("teeth.radius") and the 1-based line.
pub fn bad_number(text: &str) -> Option<(String, usize, f64)> {
    let table: toml::Table = text.parse().ok()?;
    fn walk(v: &toml::Value, path: &mut Vec<String>, out: &mut Option<(String, f64)>) {
        if out.is_some() {
            return;
        }
        match v {
            toml::Value::Float(x) if !x.is_finite() || x.abs() > MAX_MAGNITUDE => {
                *out = Some((path.join("."), *x))
            }
            toml::Value::Integer(i) if (*i as f64).abs() > MAX_MAGNITUDE * 1e3 => {
                *out = Some((path.join("."), *i as f64))
            }
            toml::Value::Table(t) => {
                for (k, v) in t {
                    path.push(k.clone());
                    walk(v, path, out);
                    path.pop();
                }
            }
            toml::Value::Array(a) => {
                for (i, v) in a.iter().enumerate() {
                    path.push(i.to_string());
                    walk(v, path, out);
                    path.pop();
                }
            }
            _ => {}
        }
    }
    let mut found = None;
    for (k, v) in &table {
        walk(v, &mut vec![k.clone()], &mut found);
    }
    let (path, x) = found?;
    // the line: the last key of the path with a value that spells the bad number
    let key = path
        .rsplit('.')
        .find(|p| p.parse::<usize>().is_err())
        .unwrap_or(&path)
        .to_string();
    // the line where that key is given that value
    let holds = |l: &str| {
        l.match_indices(key.as_str()).any(|(i, _)| {
            let before_ok = l[..i]
                .chars()
                .last()
                .map_or(true, |c| !(c.is_alphanumeric() || c == '_'));
            let rest = l[i + key.len()..].trim_start();
            let Some(value) = rest.strip_prefix('=') else {
                return false;
            };
            let token: String = value
                .trim_start()
                .chars()
                .take_while(|c| !matches!(c, ',' | '}' | ']' | '#') && !c.is_whitespace())
                .collect();
            before_ok
                && token
                    .replace('_', "")
                    .parse::<f64>()
                    .is_ok_and(|v| v == x || v.is_nan() && x.is_nan())
        })
    };
    let line = text.lines().position(holds).map_or(0, |i| i + 1);
    Some((path, line, x))
}

/// [`bad_number`] as an error of the file.
pub fn check_numbers(text: &str, source_name: &str) -> Result<(), DataFileError> {
    match bad_number(text) {
        None => Ok(()),
        Some((path, line, x)) => Err(DataFileError::Syntax {
            source_name: source_name.to_string(),
            message: format!(
                "line {line}: {path} = {x} is not a usable number (finite, at most {MAX_MAGNITUDE} in size)"
            ),
        }),
    }
}
