//! Pronunciation: words to phones, through a lexicon with variants and stress, and timed
//! words split into timed phones by the phonemes' measured durations.
//!
//! Contract: a [`Lexicon`] maps a normalised word (lower case, outer punctuation removed,
//! inner apostrophes and hyphens kept) to its pronunciations in file order, each a list of
//! symbols of the lexicon's alphabet (CMUdict: ARPAbet with stress digits). The embedded
//! lexicon is CMUdict 0.7b (BSD-2-Clause, `assets/lexicon/LICENSE-cmudict`); user files in
//! the same format extend or replace entries. Words the lexicon lacks go to a
//! grapheme-to-phoneme converter behind the [`G2p`] trait, which this crate does not
//! implement (the espeak-ng program is found at run time by the front end). [`split_word`]
//! shares a word's time among its phones in proportion to the inventory's inherent
//! durations. Nothing here reads files or runs programs.

use crate::phoneme::Inventory;
use crate::speech::Phone;
use std::borrow::Cow;
use std::collections::{HashMap, HashSet};
use std::sync::OnceLock;

/// CMUdict 0.7b: about 135,000 words, ARPAbet with stress digits, variants as `word(2)`.
pub const CMUDICT: &str = include_str!("../assets/lexicon/cmudict.dict");

/// A line of a lexicon file that cannot be read.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{source_name}:{line}: {reason}")]
pub struct LexiconError {
    /// The file (or `<embedded cmudict>`).
    pub source_name: String,
    /// 1-based line.
    pub line: usize,
    /// What is wrong.
    pub reason: String,
}

/// Words to pronunciations. The embedded dictionary is borrowed, not copied: its words and
/// pronunciations are slices of the text compiled in.
#[derive(Clone, Debug, Default)]
pub struct Lexicon {
    /// Normalised word -> its pronunciations: a range of `phones`.
    entries: HashMap<Cow<'static, str>, (u32, u32)>,
    /// Every pronunciation, its symbols separated by spaces; a word's are consecutive (one
    /// allocation for the whole dictionary, not one per word).
    phones: Vec<Cow<'static, str>>,
}

/// The entries of a lexicon text: (line, word as written, variant or not, phones).
fn entries<'t>(
    text: &'t str,
    source_name: &str,
) -> impl Iterator<Item = Result<(&'t str, bool, &'t str), LexiconError>> + 't {
    let source_name = source_name.to_string();
    text.lines().enumerate().filter_map(move |(i, raw)| {
        let line = raw.split('#').next().unwrap_or("").trim();
        if line.is_empty() || line.starts_with(";;;") {
            return None;
        }
        let err = |reason: String| LexiconError {
            source_name: source_name.clone(),
            line: i + 1,
            reason,
        };
        let (head, phones) = match line.split_once(char::is_whitespace) {
            Some((h, p)) if !p.trim().is_empty() => (h, p.trim()),
            _ => return Some(Err(err(format!("'{line}' has no phones")))),
        };
        let (word, variant) = match head.rfind('(') {
            Some(p)
                if head.ends_with(')') && head[p + 1..head.len() - 1].parse::<u32>().is_ok() =>
            {
                (&head[..p], true)
            }
            _ => (head, false),
        };
        if normalise_cow(word).is_empty() {
            return Some(Err(err(format!("'{head}' is not a word"))));
        }
        Some(Ok((word, variant, phones)))
    })
}

impl Lexicon {
    /// The embedded CMUdict, parsed once on first use (borrowing the compiled-in text).
    pub fn cmudict() -> &'static Lexicon {
        static L: OnceLock<Lexicon> = OnceLock::new();
        L.get_or_init(|| {
            let mut l = Lexicon::default();
            l.entries.reserve(126_000);
            l.phones.reserve(135_200);
            for e in entries(CMUDICT, "<embedded cmudict>") {
                let (word, variant, phones) = e.expect("the embedded CMUdict parses");
                l.insert(normalise_cow(word), variant, Cow::Borrowed(phones), None);
            }
            l
        })
    }

    /// Add a pronunciation; with `replaced` (one user file's words so far), a word's first
    /// entry without a variant number replaces what the lexicon had.
    fn insert(
        &mut self,
        key: Cow<'static, str>,
        variant: bool,
        phones: Cow<'static, str>,
        replaced: Option<&mut HashSet<String>>,
    ) {
        let clear = !variant && replaced.is_some_and(|r| r.insert(key.to_string()));
        let end = self.phones.len() as u32;
        match self.entries.get_mut(&key) {
            None => {
                self.entries.insert(key, (end, end + 1));
                self.phones.push(phones);
            }
            Some(range) if clear => {
                // replaced: the old pronunciations are left unreferenced
                *range = (end, end + 1);
                self.phones.push(phones);
            }
            Some(range) if range.1 == end => {
                range.1 += 1;
                self.phones.push(phones);
            }
            Some(range) => {
                // another variant of a word given earlier: its list moves to the end
                let (a, b) = *range;
                *range = (end, end + (b - a) + 1);
                for k in a..b {
                    let p = self.phones[k as usize].clone();
                    self.phones.push(p);
                }
                self.phones.push(phones);
            }
        }
    }

    /// Add entries in CMUdict's format: `word PH PH ...`, a variant as `word(2) ...`, `#`
    /// starts a comment, `;;;` lines are comments. A word given again without a variant
    /// number replaces the entry; a variant adds to it.
    pub fn add(&mut self, text: &str, source_name: &str) -> Result<(), LexiconError> {
        let mut replaced = HashSet::new();
        for e in entries(text, source_name) {
            let (word, variant, phones) = e?;
            let phones = phones.split_whitespace().collect::<Vec<_>>().join(" ");
            self.insert(
                Cow::Owned(normalise(word)),
                variant,
                Cow::Owned(phones),
                Some(&mut replaced),
            );
        }
        Ok(())
    }

    /// A word's pronunciations, most common first, each its symbols separated by single
    /// spaces (None when the word is unknown).
    pub fn pronunciations(&self, word: &str) -> Option<&[Cow<'static, str>]> {
        self.entries
            .get(normalise_cow(word).as_ref())
            .map(|&(a, b)| &self.phones[a as usize..b as usize])
            .filter(|v| !v.is_empty())
    }

    /// True when the lexicon has the word.
    pub fn contains(&self, word: &str) -> bool {
        self.pronunciations(word).is_some()
    }

    /// The share of `words` (ignoring empty ones) the lexicon has, 0..1.
    pub fn coverage<'a>(&self, words: impl IntoIterator<Item = &'a str>) -> f64 {
        let (mut n, mut known) = (0usize, 0usize);
        for w in words {
            if normalise_cow(w).is_empty() {
                continue;
            }
            n += 1;
            known += self.contains(w) as usize;
        }
        if n == 0 {
            0.0
        } else {
            known as f64 / n as f64
        }
    }

    /// Words in the lexicon.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// True when it holds no word.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }
}

/// [`normalise`] without a copy when the word is already normal.
fn normalise_cow(word: &str) -> Cow<'_, str> {
    let t = word.trim_matches(|c: char| !c.is_alphanumeric());
    if t.is_ascii() {
        if t.bytes().any(|b| b.is_ascii_uppercase()) {
            return Cow::Owned(t.to_ascii_lowercase());
        }
        return Cow::Borrowed(t);
    }
    if t.chars().any(|c| c.is_uppercase()) {
        Cow::Owned(t.to_lowercase())
    } else {
        Cow::Borrowed(t)
    }
}

/// A word as the lexicon keys it: lower case, without outer punctuation (quotes, commas,
/// full stops, brackets), inner apostrophes and hyphens kept ("Don't," -> "don't").
pub fn normalise(word: &str) -> String {
    word.trim_matches(|c: char| !c.is_alphanumeric())
        .to_lowercase()
}

/// Phones for words a lexicon lacks, e.g. from espeak-ng's rules.
pub trait G2p {
    /// The phones of `word` in `language` (BCP-47, e.g. "en-US"), as symbols of
    /// [`G2p::alphabet`].
    fn phones(&self, word: &str, language: &str) -> Result<Vec<String>, String>;
    /// The alphabet of the symbols it gives ("ipa", "arpabet").
    fn alphabet(&self) -> &'static str;
}

/// Share a word's time among its phones (inventory codes) in proportion to their inherent
/// durations (DECtalk 4.3; at least 40 ms each, so a short phoneme keeps a visible share).
/// The first phone starts at `start` and the last ends at `end` exactly; codes the
/// inventory lacks weigh as 80 ms.
pub fn split_word(start: f64, end: f64, codes: &[&str], inventory: &Inventory) -> Vec<Phone> {
    if codes.is_empty() {
        return vec![];
    }
    let weights: Vec<f64> = codes
        .iter()
        .map(|c| {
            inventory
                .get(c)
                .map_or(80.0, |p| p.duration.inherent_43.max(40) as f64)
        })
        .collect();
    let total: f64 = weights.iter().sum();
    let mut out = Vec::with_capacity(codes.len());
    let mut acc = 0.0;
    for (k, (c, w)) in codes.iter().zip(&weights).enumerate() {
        let s = start + (end - start) * acc / total;
        acc += w;
        let e = if k + 1 == codes.len() {
            end
        } else {
            start + (end - start) * acc / total
        };
        out.push(Phone {
            start: s,
            end: e,
            code: c.to_string(),
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cmudict_has_stress_and_variants() {
        let l = Lexicon::cmudict();
        assert!(l.len() > 120_000, "{}", l.len());
        let spring = l.pronunciations("Spring,").unwrap();
        assert_eq!(spring[0], "S P R IH1 NG");
        assert_eq!(spring[1], "S P ER0 IH1 NG");
        assert!(l.contains("don't"));
        assert!(!l.contains("qzxv"));
        assert!((l.coverage(["the", "cat", "qzxv", ""]) - 2.0 / 3.0).abs() < 1e-9);
    }

    #[test]
    fn user_entries_replace_and_errors_name_the_line() {
        let mut l = Lexicon::default();
        l.add(
            "tomato T AH0 M EY1 T OW2\ntomato(2) T AH0 M AA1 T OW2\n",
            "a",
        )
        .unwrap();
        l.add("# mine\ntomato T OW0 M EY1 T OW0\n", "b").unwrap();
        assert_eq!(l.pronunciations("tomato").unwrap().len(), 1);
        // a variant for a word given before other words: its list grows, theirs stay
        l.add("potato P AH0 T EY1 T OW2\n", "c").unwrap();
        l.add("tomato(2) T AH0 M AA1 T OW2\n", "d").unwrap();
        assert_eq!(
            l.pronunciations("tomato").unwrap(),
            ["T OW0 M EY1 T OW0", "T AH0 M AA1 T OW2"]
        );
        assert_eq!(l.pronunciations("Potato,").unwrap(), ["P AH0 T EY1 T OW2"]);
        assert_eq!(
            Lexicon::cmudict().pronunciations("READ").unwrap(),
            ["R EH1 D", "R IY1 D"]
        );
        let e = l.add("ok OW1 K EY1\nbroken\n", "c.dict").unwrap_err();
        assert_eq!((e.line, e.source_name.as_str()), (2, "c.dict"));
        assert!(e.to_string().contains("'broken' has no phones"));
    }

    #[test]
    fn words_split_by_inherent_durations() {
        let inv = Inventory::dectalk();
        let p = split_word(1.0, 1.5, &["s", "p", "r", "ih", "nx"], inv);
        assert_eq!(p.len(), 5);
        assert_eq!(p[0].start, 1.0);
        assert_eq!(p[4].end, 1.5);
        for w in p.windows(2) {
            assert_eq!(w[0].end, w[1].start);
        }
        // not equal shares: the phones' own durations decide
        let d: Vec<f64> = p.iter().map(|x| x.duration()).collect();
        let (lo, hi) = d
            .iter()
            .fold((f64::MAX, 0.0f64), |(a, b), x| (a.min(*x), b.max(*x)));
        assert!(hi > 1.3 * lo, "{d:?}");
        let total_ms: f64 = ["s", "p", "r", "ih", "nx"]
            .iter()
            .map(|c| inv.get(c).unwrap().duration.inherent_43.max(40) as f64)
            .sum();
        let s_ms = inv.get("s").unwrap().duration.inherent_43.max(40) as f64;
        assert!((d[0] - 0.5 * s_ms / total_ms).abs() < 1e-12);
    }
}
