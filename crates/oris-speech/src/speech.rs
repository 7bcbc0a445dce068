//! Speech as phones with times: transcription labels resolved to inventory phonemes.
//!
//! Contract: take labelled intervals (seconds, any alphabet the phoneme layer knows) and give
//! a sorted, gap-free list of [`Phone`]s over `0..duration`: a label that stands for several
//! phonemes ("Y UW", "PT") is split into equal parts; gaps are silence, and so are empty
//! labels in the alphabets whose table maps `""` to silence (arpabet, ipa; in the others an
//! empty label is an unknown symbol).
//! Unknown symbols are errors that name the symbol and where it occurred. Nothing here
//! knows about faces or frames.

use crate::phoneme::{Alphabet, Alphabets, Inventory, UnknownSymbol};

/// One labelled interval of a transcription.
#[derive(Clone, Debug, PartialEq)]
pub struct Label {
    /// Start time in seconds.
    pub start: f64,
    /// End time in seconds; a label ending at or before its start (or before the previous
    /// label's end) is dropped.
    pub end: f64,
    /// The label as written, in one alphabet: one symbol, several separated by whitespace
    /// ("Y UW") or, where the alphabet allows it, a run of symbols ("PT", "ˈtʃiːz").
    /// Surrounding whitespace is ignored; an empty label is silence where the alphabet says
    /// so (arpabet, ipa).
    pub text: String,
    /// Where it came from, for error messages ("bobby.TextGrid:42").
    pub location: String,
}

/// One phoneme over an interval: the unit the timeline coarticulates. Phones from
/// [`resolve_phones`] are sorted and gap-free (each starts where the previous ends), and
/// consecutive silences are merged into one.
#[derive(Clone, Debug, PartialEq)]
pub struct Phone {
    /// Start time in seconds.
    pub start: f64,
    /// End time in seconds (`>= start`).
    pub end: f64,
    /// Canonical inventory code ("iy", "_" for silence, "pause"), never an alias.
    pub code: String,
}

impl Phone {
    /// The middle of the phone in seconds: where its dominance peaks and, for a
    /// monophthong, where the linear mode places its key posture.
    pub fn centre(&self) -> f64 {
        0.5 * (self.start + self.end)
    }
    /// `end - start`, in seconds.
    pub fn duration(&self) -> f64 {
        self.end - self.start
    }
}

/// Resolve labels (in `alphabet`, or the detected one) into phones covering `0..duration`
/// (`duration` None: up to the last label). Returns the phones and the alphabet used.
///
/// Labels are taken in order of start time; a label overlapping the previous one is cut to
/// start where it ended. A label standing for several phonemes is split into equal parts;
/// gaps before, between and after labels become silence (`_`). When no alphabet is given and
/// none takes every label ([`Alphabets::detect`]), the labels are read as ARPAbet, so the
/// error names the first label ARPAbet does not know, at its [`Label::location`].
pub fn resolve_phones(
    labels: &[Label],
    alphabet: Option<Alphabet>,
    alphabets: &Alphabets,
    inventory: &Inventory,
    duration: Option<f64>,
) -> Result<(Vec<Phone>, Alphabet), UnknownSymbol> {
    resolve_phones_with(
        labels,
        alphabet,
        alphabets,
        inventory,
        duration,
        Unknown::Error,
    )
    .map(|(p, a, _)| (p, a))
}

/// Join neighbouring silences into one.
pub fn merge_silences(phones: Vec<Phone>) -> Vec<Phone> {
    let mut merged: Vec<Phone> = Vec::with_capacity(phones.len());
    for p in phones {
        match merged.last_mut() {
            Some(last) if last.code == "_" && p.code == "_" => last.end = p.end,
            _ => merged.push(p),
        }
    }
    merged
}

/// What to do with a label the alphabet does not know.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Unknown {
    /// Refuse it: an error naming the label, where it is and the nearest known symbols.
    #[default]
    Error,
    /// Read it as a pause (a relaxed, slightly open mouth).
    Pause,
    /// Leave it out: the phone before it lasts until the next one.
    Skip,
}

impl std::str::FromStr for Unknown {
    type Err = String;
    fn from_str(s: &str) -> Result<Unknown, String> {
        match s {
            "error" => Ok(Unknown::Error),
            "pause" => Ok(Unknown::Pause),
            "skip" => Ok(Unknown::Skip),
            o => Err(format!(
                "unknown --unknown '{o}': choose error, pause or skip"
            )),
        }
    }
}

/// [`resolve_phones`] with a policy for unknown labels; also returns the unknown labels
/// that the policy let through, with their locations.
pub fn resolve_phones_with(
    labels: &[Label],
    alphabet: Option<Alphabet>,
    alphabets: &Alphabets,
    inventory: &Inventory,
    duration: Option<f64>,
    unknown: Unknown,
) -> Result<(Vec<Phone>, Alphabet, Vec<UnknownSymbol>), UnknownSymbol> {
    let texts: Vec<&str> = labels
        .iter()
        .map(|l| l.text.trim())
        .filter(|t| !t.is_empty())
        .collect();
    let alphabet = match alphabet.or_else(|| alphabets.detect(&texts)) {
        Some(a) => a,
        None => {
            // name the first label no alphabet accepts in the most likely one (arpabet)
            if unknown == Unknown::Error {
                for l in labels {
                    alphabets
                        .resolve(Alphabet::Arpabet, l.text.trim())
                        .map_err(|e| e.at(l.location.clone()))?;
                }
            }
            Alphabet::Arpabet
        }
    };
    let mut sorted: Vec<&Label> = labels.iter().collect();
    sorted.sort_by(|a, b| a.start.total_cmp(&b.start));
    let mut phones: Vec<Phone> = Vec::new();
    let silence = |start: f64, end: f64| Phone {
        start,
        end,
        code: "_".into(),
    };
    let mut t = 0.0f64;
    let mut let_through = Vec::new();
    for l in sorted {
        let codes = match alphabets.resolve(alphabet, l.text.trim()) {
            Ok(c) => c,
            Err(e) => {
                let e = e.at(l.location.clone());
                match unknown {
                    Unknown::Error => return Err(e),
                    Unknown::Pause => {
                        let_through.push(e);
                        vec!["pause"]
                    }
                    Unknown::Skip => {
                        // the phone before it lasts until the next one
                        let_through.push(e);
                        if let Some(last) = phones.last_mut() {
                            last.end = last.end.max(l.end);
                            t = t.max(last.end);
                        }
                        continue;
                    }
                }
            }
        };
        let (start, end) = (l.start.max(t), l.end.max(l.start.max(t)));
        if start > t + 1e-6 {
            phones.push(silence(t, start));
        }
        if end <= start {
            continue;
        }
        let codes: Vec<&str> = codes
            .into_iter()
            .filter_map(|c| inventory.canonical(c))
            .collect();
        let codes = if codes.is_empty() { vec!["_"] } else { codes };
        let step = (end - start) / codes.len() as f64;
        for (k, c) in codes.iter().enumerate() {
            let s = start + step * k as f64;
            let e = if k + 1 == codes.len() { end } else { s + step };
            phones.push(Phone {
                start: s,
                end: e,
                code: c.to_string(),
            });
        }
        t = end;
    }
    if let Some(d) = duration {
        if d > t + 1e-6 {
            phones.push(silence(t, d));
        }
    }
    Ok((merge_silences(phones), alphabet, let_through))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn label(s: f64, e: f64, t: &str) -> Label {
        Label {
            start: s,
            end: e,
            text: t.into(),
            location: format!("x:{}", (s * 10.0) as i32),
        }
    }

    #[test]
    fn splits_gaps_and_multi_phoneme_labels() {
        let (p, a) = resolve_phones(
            &[
                label(0.1, 0.2, "HH"),
                label(0.2, 0.4, "Y UW"),
                label(0.5, 0.6, ""),
            ],
            None,
            Alphabets::dectalk(),
            Inventory::dectalk(),
            Some(1.0),
        )
        .unwrap();
        assert_eq!(a, Alphabet::Arpabet);
        let codes: Vec<&str> = p.iter().map(|p| p.code.as_str()).collect();
        assert_eq!(codes, ["_", "hx", "yx", "uw", "_"]);
        assert!((p[2].end - 0.3).abs() < 1e-9 && (p[3].start - 0.3).abs() < 1e-9);
        assert_eq!(p.last().unwrap().end, 1.0);
        for w in p.windows(2) {
            assert!((w[0].end - w[1].start).abs() < 1e-9, "gap-free");
        }
    }

    #[test]
    fn unknown_symbols_name_the_place() {
        let e = resolve_phones(
            &[label(0.0, 0.1, "AA1"), label(0.1, 0.2, "QX")],
            Some(Alphabet::Arpabet),
            Alphabets::dectalk(),
            Inventory::dectalk(),
            None,
        )
        .unwrap_err();
        assert!(
            e.to_string().contains("'QX'") && e.to_string().contains("x:1"),
            "{e}"
        );
    }
}
