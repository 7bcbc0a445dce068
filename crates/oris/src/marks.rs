//! Marks in text to speak: `[happiness 0.6] Hello there. [pause 300ms] [sadness] I'm sorry.`
//!
//! Contract: [`split_marks`] reads the marks' syntax alone (no library needed, so text can be
//! spoken while the character loads); [`check_emotions`] then holds every emotion mark
//! against the character's emotions. [`parse_marks`] does both. Every error names the mark's
//! column (1-based, in characters); a control character in the text (a NUL: UTF-16 read as
//! UTF-8) is refused first, with its line and column.

use crate::error::{Error, Result};
use oris_speech::expression::Expressions;

/// A piece of marked-up text.
#[derive(Clone, Debug, PartialEq)]
pub enum Piece {
    /// Words to speak.
    Text(String),
    /// Silence, seconds.
    Pause(f64),
    /// An emotion from the next word on (`neutral` ends the emotions), at a weight 0..1.
    Emotion(String, f32),
}

/// An emotion mark as written: its column and its text, for errors found later.
#[derive(Clone, Debug, PartialEq)]
pub struct EmotionMark {
    /// The emotion named.
    pub name: String,
    /// 1-based column of the mark's `[`.
    pub column: usize,
    /// The mark's text between the brackets.
    pub text: String,
}

/// Split text at its marks: `[happiness 0.6]`, `[sadness]` (weight 1), `[neutral]`,
/// `[pause 300ms]`, `[pause 0.5s]`, `[pause 1]` (seconds). A bad mark is an error naming its
/// column (1-based, in characters), and a control character its line and column. Emotion
/// names are not checked here: the emotion marks
/// come back apart, for [`check_emotions`].
pub fn split_marks(text: &str) -> Result<(Vec<Piece>, Vec<EmotionMark>)> {
    crate::paths::check_characters(text).map_err(Error::input)?;
    let mut out = Vec::new();
    let mut named = Vec::new();
    let mut rest = String::new();
    let chars: Vec<char> = text.chars().collect();
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        if c != '[' {
            if c == ']' {
                return Err(Error::input(format!("column {}: ']' without '['", i + 1)));
            }
            rest.push(c);
            i += 1;
            continue;
        }
        let col = i + 1;
        let close = chars[i..]
            .iter()
            .position(|&x| x == ']')
            .map(|k| i + k)
            .ok_or_else(|| Error::input(format!("column {col}: '[' without ']'")))?;
        let mark: String = chars[i + 1..close].iter().collect();
        let fields: Vec<&str> = mark.split_whitespace().collect();
        let bad = |why: String| Error::input(format!("column {col}: mark [{mark}]: {why}"));
        if !rest.trim().is_empty() {
            out.push(Piece::Text(rest.trim().to_string()));
        }
        rest.clear();
        match fields.as_slice() {
            ["pause", d] => {
                let secs = if let Some(ms) = d.strip_suffix("ms") {
                    ms.parse::<f64>().map(|x| x / 1000.0)
                } else {
                    d.trim_end_matches('s').parse::<f64>()
                }
                .ok()
                .filter(|x| x.is_finite() && *x >= 0.0 && *x <= 60.0)
                .ok_or_else(|| bad(format!("'{d}' is not a duration (300ms, 0.5s) up to 60 s")))?;
                out.push(Piece::Pause(secs));
            }
            ["neutral"] => out.push(Piece::Emotion("neutral".into(), 0.0)),
            [name] | [name, _] => {
                let weight = match fields.get(1) {
                    Some(w) => w
                        .parse::<f32>()
                        .ok()
                        .filter(|x| (0.0..=1.0).contains(x))
                        .ok_or_else(|| bad(format!("'{w}' is not a weight 0..1")))?,
                    None => 1.0,
                };
                named.push(EmotionMark {
                    name: name.to_string(),
                    column: col,
                    text: mark.clone(),
                });
                out.push(Piece::Emotion(name.to_string(), weight));
            }
            _ => {
                return Err(bad(
                    "expected [EMOTION WEIGHT], [neutral] or [pause 300ms]".into()
                ))
            }
        }
        i = close + 1;
    }
    if !rest.trim().is_empty() {
        out.push(Piece::Text(rest.trim().to_string()));
    }
    // punctuation alone ("...", "!?") is no word: flite would make a breath of silence
    let has_words = |t: &str| t.chars().any(char::is_alphanumeric);
    if !out
        .iter()
        .any(|p| matches!(p, Piece::Text(t) if has_words(t)))
    {
        return Err(Error::input("the text has no words to say"));
    }
    Ok((out, named))
}

/// Every emotion mark names an emotion of `emotions`; the first that does not is an error
/// naming its column and the emotions there are.
pub fn check_emotions(marks: &[EmotionMark], emotions: &Expressions) -> Result<()> {
    match marks
        .iter()
        .find(|m| !emotions.emotions.contains_key(&m.name))
    {
        None => Ok(()),
        Some(m) => Err(Error::input(format!(
            "column {}: mark [{}]: unknown mark '{}' (pause, neutral, or an emotion: {})",
            m.column,
            m.text,
            m.name,
            emotions
                .emotions
                .keys()
                .cloned()
                .collect::<Vec<_>>()
                .join(", ")
        ))),
    }
}

/// [`split_marks`], then [`check_emotions`]: the pieces of text whose marks all hold.
pub fn parse_marks(text: &str, emotions: &Expressions) -> Result<Vec<Piece>> {
    let (pieces, named) = split_marks(text)?;
    check_emotions(&named, emotions)?;
    Ok(pieces)
}
