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
use std::collections::hash_map::Entry;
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
    /// Normalised word -> its pronunciations: a range of `phones`. Hashed by foldhash (seeded
    /// per process), not SipHash, which was a fifth of building the embedded dictionary.
    entries: HashMap<Cow<'static, str>, (u32, u32), foldhash::fast::RandomState>,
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
        let (word, variant) = split_variant(head);
        if normalise_cow(word).is_empty() {
            return Some(Err(err(format!("'{head}' is not a word"))));
        }
        Some(Ok((word, variant, phones)))
    })
}

/// `word(2)` -> (`word`, a variant); anything else is the word itself.
fn split_variant(head: &str) -> (&str, bool) {
    if !head.ends_with(')') {
        return (head, false);
    }
    match head.rfind('(') {
        Some(p) if head[p + 1..head.len() - 1].parse::<u32>().is_ok() => (&head[..p], true),
        _ => (head, false),
    }
}

/// The embedded text's entries as [`entries`] reads them, found by a plain scan for the
/// text's own shape (ASCII, `word PH PH ...` with single spaces, `#` comments on a few
/// lines), each given to `each` as (word as written, variant or not, phones). The test
/// `embedded_scan_matches_the_general_parser` holds the two to the same pronunciations;
/// user files keep the general parser and its line-numbered errors.
fn embedded_entries(text: &'static str, mut each: impl FnMut(&'static str, bool, &'static str)) {
    // one vectorised search of the whole text finds the line ends and the few comments
    let bytes = text.as_bytes();
    let unterminated = (!bytes.is_empty() && !bytes.ends_with(b"\n")).then_some(bytes.len());
    let (mut start, mut comment) = (0, None);
    for end in memchr::memchr2_iter(b'\n', b'#', bytes).chain(unterminated) {
        if bytes.get(end) == Some(&b'#') {
            comment = comment.or(Some(end));
            continue;
        }
        let line = match comment.take() {
            Some(c) => text[start..c].trim_end(),
            None => &text[start..end],
        };
        start = end + 1;
        if line.is_empty() || line.starts_with(";;;") {
            continue;
        }
        let Some(space) = memchr::memchr(b' ', line.as_bytes()) else {
            panic!("the embedded CMUdict's '{line}' has phones");
        };
        let head = &line[..space];
        let (word, variant) = split_variant(head);
        each(word, variant, &line[space + 1..]);
    }
}

/// True when [`normalise`] would give a word of the embedded text back unchanged: a small
/// letter or a digit at each end. (The text's words have no capitals and are ASCII, which
/// `embedded_words_are_normal_when_their_ends_are` proves, so only the ends are looked at.)
fn has_normal_ends(word: &str) -> bool {
    let edge = |b: Option<&u8>| b.is_some_and(|b| b.is_ascii_lowercase() || b.is_ascii_digit());
    edge(word.as_bytes().first()) && edge(word.as_bytes().last())
}

impl Lexicon {
    /// The embedded CMUdict, parsed once on first use (borrowing the compiled-in text).
    pub fn cmudict() -> &'static Lexicon {
        static L: OnceLock<Lexicon> = OnceLock::new();
        L.get_or_init(Lexicon::parse_cmudict)
    }

    /// The embedded CMUdict parsed anew, without the cache [`Lexicon::cmudict`] keeps (it
    /// calls this once): for measuring the parse.
    pub fn parse_cmudict() -> Lexicon {
        let mut l = Lexicon::default();
        l.entries.reserve(126_000);
        l.phones.reserve(135_200);
        embedded_entries(CMUDICT, |word, variant, phones| {
            let key = if has_normal_ends(word) {
                Cow::Borrowed(word)
            } else {
                normalise_cow(word)
            };
            assert!(!key.is_empty(), "the embedded CMUdict's '{word}' is a word");
            // nearly every word is new: one probe of the table; a word seen before (a
            // variant, or two spellings of one key) goes through `insert`
            let end = l.phones.len() as u32;
            match l.entries.entry(key) {
                Entry::Vacant(v) => {
                    v.insert((end, end + 1));
                    l.phones.push(Cow::Borrowed(phones));
                }
                Entry::Occupied(o) => {
                    let key = o.key().clone();
                    l.insert(key, variant, Cow::Borrowed(phones), None);
                }
            }
        });
        l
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
        let range = self.entries.entry(key).or_insert((end, end));
        if clear {
            // replaced: the old pronunciations are left unreferenced
            *range = (end, end + 1);
        } else if range.1 == end {
            range.1 += 1;
        } else {
            // another variant of a word given earlier: its list moves to the end
            let (a, b) = *range;
            *range = (end, end + (b - a) + 1);
            for k in a..b {
                let p = self.phones[k as usize].clone();
                self.phones.push(p);
            }
        }
        self.phones.push(phones);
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

    /// A word's pronunciations as stored, looked up without normalising the key again.
    fn stored<'l>(l: &'l Lexicon, key: &str) -> Option<&'l [Cow<'static, str>]> {
        l.entries
            .get(key)
            .map(|&(a, b)| &l.phones[a as usize..b as usize])
    }

    #[test]
    fn embedded_scan_matches_the_general_parser() {
        let mut general = Lexicon::default();
        general.add(CMUDICT, "<embedded cmudict>").unwrap();
        let scanned = Lexicon::parse_cmudict();
        assert_eq!(scanned.len(), general.len());
        // same number of words and each of the general parser's words with the same
        // pronunciations in the same order: the same lexicon
        for key in general.entries.keys() {
            assert_eq!(stored(&scanned, key), stored(&general, key), "{key}");
        }
        assert_eq!(Lexicon::cmudict().len(), scanned.len());
    }

    #[test]
    fn embedded_words_are_normal_when_their_ends_are() {
        let mut plain = 0;
        for e in entries(CMUDICT, "<embedded cmudict>") {
            let (word, _, _) = e.unwrap();
            if has_normal_ends(word) {
                assert_eq!(normalise(word), word);
                plain += 1;
            }
        }
        assert!(plain > 130_000, "{plain}");
    }

    #[test]
    fn embedded_scan_reads_comments_variants_and_an_unterminated_line() {
        let text = ";;; a comment\n\nabc AH0 B # note # more\nabc(2) EY1 B IY1\n\
                    ab(c) K\nlonger-than-eight L AO1 NG\n'em AH0 M#\nzed Z EH1 D";
        let mut scanned = vec![];
        embedded_entries(text, |w, v, p| scanned.push((w, v, p)));
        let general: Vec<_> = entries(text, "t").map(Result::unwrap).collect();
        assert_eq!(scanned, general);
        assert_eq!(scanned.len(), 6);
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
