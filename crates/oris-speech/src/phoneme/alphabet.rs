//! Phonetic alphabets: from the symbols of DECtalk, ARPAbet, IPA, (X-)SAMPA, TIMIT and the viseme
//! sets of Rhubarb and Oculus to inventory codes.
//!
//! Contract: the alphabets file (`assets/phonemes/alphabets.toml`, or a user file of that
//! format) is read once against an [`Inventory`] and every code it names is checked there;
//! afterwards a label resolves to canonical inventory codes, or fails with an
//! [`UnknownSymbol`] that names the label and the alphabet. A viseme set (Rhubarb, Oculus)
//! maps each mouth shape to one representative phoneme. Nothing here knows about timing,
//! faces or files on disk.

use super::{Inventory, PhonemeClass, PhonemeFileError};
use serde::Deserialize;
use std::collections::{BTreeMap, HashMap};
use std::fmt;
use std::sync::OnceLock;

/// The embedded alphabet tables.
pub const DEFAULT_ALPHABETS: &str = include_str!("../../assets/phonemes/alphabets.toml");

/// A phonetic alphabet (or viseme set) whose symbols name inventory phonemes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Alphabet {
    /// DECtalk's arpabet codes, the inventory's own ("iy", "_", "pause"; case-insensitive).
    Dectalk,
    /// DECtalk's one-character symbols ("i", "@", "&"; strings like "hEl'o" are split).
    DectalkAscky,
    /// ARPAbet as in CMUdict, stress digits allowed ("AH0", "IY1"), plus aligner silences.
    Arpabet,
    /// IPA symbols and strings ("tʃ", "ˈtʃiːz").
    Ipa,
    /// X-SAMPA, the ASCII rendering of the whole IPA ("tS", "{", "@U", `r\`).
    Xsampa,
    /// SAMPA for English (Wells).
    Sampa,
    /// The 61 TIMIT phones ("h#", "bcl", "ix").
    Timit,
    /// Rhubarb Lip Sync mouth shapes A..H, X.
    Rhubarb,
    /// The 15 Oculus visemes (sil, PP, FF, ..., ou).
    Oculus,
    /// Preston Blair's mouth shapes as Papagayo and Moho name them (AI, E, O, U, etc, MBP,
    /// FV, L, WQ, rest).
    PrestonBlair,
    /// Festival's Unilex / Combilex phones ("ii", "oo", "@@", "ou", ...).
    Unilex,
    /// Japanese phones of HTS / Open JTalk labels ("a", "cl", "N", "ky", "pau").
    Japanese,
}

impl Alphabet {
    /// Every alphabet, in declaration order.
    pub const ALL: [Alphabet; 12] = [
        Alphabet::Dectalk,
        Alphabet::DectalkAscky,
        Alphabet::Arpabet,
        Alphabet::Ipa,
        Alphabet::Xsampa,
        Alphabet::Sampa,
        Alphabet::Timit,
        Alphabet::Rhubarb,
        Alphabet::Oculus,
        Alphabet::PrestonBlair,
        Alphabet::Unilex,
        Alphabet::Japanese,
    ];

    /// The order in which [`Alphabets::detect`] tries the alphabets, a stated rule for labels
    /// that several alphabets take: ARPAbet first (what aligners and lip-sync tools write;
    /// lower-case ARPAbet is also DECtalk's codes, and DECtalk files say so in their header),
    /// TIMIT (shares ARPAbet's letters), DECtalk's own codes, IPA before the ASCII
    /// transcriptions SAMPA (what European corpora and MAUS write) and X-SAMPA, Unilex and Japanese phones, the mouth-shape sets,
    /// and last DECtalk's one-character symbols (they accept almost any letter, so only as
    /// written, never by splitting a label into letters).
    pub const DETECT_ORDER: [Alphabet; 12] = [
        Alphabet::Arpabet,
        Alphabet::Timit,
        Alphabet::Dectalk,
        Alphabet::Ipa,
        Alphabet::Sampa,
        Alphabet::Xsampa,
        Alphabet::Unilex,
        Alphabet::Japanese,
        Alphabet::Rhubarb,
        Alphabet::PrestonBlair,
        Alphabet::Oculus,
        Alphabet::DectalkAscky,
    ];

    /// The mouth-shape sets (a tier of mouth cues is read in one of these).
    pub const MOUTH_SHAPES: [Alphabet; 3] =
        [Alphabet::Rhubarb, Alphabet::PrestonBlair, Alphabet::Oculus];

    /// True for the mouth-shape sets.
    pub fn is_mouth_shapes(self) -> bool {
        Alphabet::MOUTH_SHAPES.contains(&self)
    }

    /// The name shown in messages and used as table name in the alphabets file.
    pub fn name(self) -> &'static str {
        match self {
            Alphabet::Dectalk => "dectalk",
            Alphabet::DectalkAscky => "dectalk-ascky",
            Alphabet::Arpabet => "arpabet",
            Alphabet::Ipa => "ipa",
            Alphabet::Xsampa => "x-sampa",
            Alphabet::Sampa => "sampa",
            Alphabet::Timit => "timit",
            Alphabet::Rhubarb => "rhubarb",
            Alphabet::Oculus => "oculus",
            Alphabet::PrestonBlair => "preston-blair",
            Alphabet::Unilex => "unilex",
            Alphabet::Japanese => "japanese",
        }
    }
}

impl fmt::Display for Alphabet {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A name that is no [`Alphabet`].
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown alphabet '{0}' (dectalk, dectalk-ascky, arpabet/cmudict, ipa, x-sampa, sampa, timit, unilex, japanese, rhubarb, preston-blair, oculus)")]
pub struct UnknownAlphabet(pub String);

impl std::str::FromStr for Alphabet {
    type Err = UnknownAlphabet;
    /// Case-insensitive; also accepts "ascky", "cmudict", "cmu", "xsampa", "papagayo",
    /// "combilex", "festival-unilex", "open-jtalk".
    fn from_str(s: &str) -> Result<Self, UnknownAlphabet> {
        Ok(match s.trim().to_ascii_lowercase().as_str() {
            "dectalk" => Alphabet::Dectalk,
            "dectalk-ascky" | "dectalk_ascky" | "ascky" => Alphabet::DectalkAscky,
            "arpabet" | "cmudict" | "cmu" => Alphabet::Arpabet,
            "ipa" => Alphabet::Ipa,
            "x-sampa" | "xsampa" | "x_sampa" => Alphabet::Xsampa,
            "sampa" => Alphabet::Sampa,
            "timit" => Alphabet::Timit,
            "rhubarb" => Alphabet::Rhubarb,
            "oculus" => Alphabet::Oculus,
            "preston-blair" | "prestonblair" | "papagayo" => Alphabet::PrestonBlair,
            "unilex" | "combilex" | "festival-unilex" => Alphabet::Unilex,
            "japanese" | "open-jtalk" | "openjtalk" | "ja" => Alphabet::Japanese,
            _ => return Err(UnknownAlphabet(s.to_string())),
        })
    }
}

/// A symbol an alphabet does not know, with where it occurred when the caller said so.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UnknownSymbol {
    /// The label as given (the whole label, not just the part that failed).
    pub symbol: String,
    /// The alphabet it was looked up in.
    pub alphabet: Alphabet,
    /// Where the symbol was found ("bobby_phones.TextGrid:42"), set with [`UnknownSymbol::at`].
    pub location: Option<String>,
    /// The alphabet's symbols nearest to it (edit distance, at most three), for the message.
    pub nearest: Vec<String>,
}

impl UnknownSymbol {
    /// The same error, located.
    pub fn at(mut self, location: impl Into<String>) -> Self {
        self.location = Some(location.into());
        self
    }
}

impl fmt::Display for UnknownSymbol {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "unknown {} symbol '{}'", self.alphabet, self.symbol)?;
        if let Some(location) = &self.location {
            write!(f, " at {location}")?;
        }
        if !self.nearest.is_empty() {
            write!(f, " (nearest known: {})", self.nearest.join(", "))?;
        }
        Ok(())
    }
}

impl std::error::Error for UnknownSymbol {}

/// Levenshtein distance between two strings of characters.
fn edit_distance(a: &[char], b: &[char]) -> usize {
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.iter().enumerate() {
        let mut cur = vec![i + 1; b.len() + 1];
        for (j, cb) in b.iter().enumerate() {
            cur[j + 1] = (prev[j] + (ca != cb) as usize)
                .min(prev[j + 1] + 1)
                .min(cur[j] + 1);
        }
        prev = cur;
    }
    prev[b.len()]
}

/// One alphabet's symbols and how to read them.
#[derive(Clone, Debug, Default)]
struct Table {
    case_insensitive: bool,
    compound: bool,
    ignore: Vec<String>,
    /// Symbol as written -> inventory codes.
    exact: HashMap<String, Vec<String>>,
    /// Lowercased symbol -> codes, for case-insensitive alphabets.
    folded: HashMap<String, Vec<String>>,
    /// Length in chars of the longest symbol.
    longest: usize,
}

impl Table {
    fn lookup(&self, s: &str, lenient: bool) -> Option<&[String]> {
        if let Some(codes) = self.exact.get(s) {
            return Some(codes);
        }
        if lenient && self.case_insensitive {
            return self.folded.get(&s.to_lowercase()).map(Vec::as_slice);
        }
        None
    }

    /// Codes of one whitespace-free part: whole symbol, else (lenient, compound) split greedily.
    fn resolve_part<'t>(&'t self, part: &str, lenient: bool, out: &mut Vec<&'t str>) -> bool {
        let mut s = part.to_string();
        for mark in &self.ignore {
            s = s.replace(mark.as_str(), "");
        }
        if s.is_empty() {
            return false;
        }
        if let Some(codes) = self.lookup(&s, lenient) {
            out.extend(codes.iter().map(String::as_str));
            return true;
        }
        if !(lenient && self.compound) {
            return false;
        }
        let chars: Vec<char> = s.chars().collect();
        let mut i = 0;
        'outer: while i < chars.len() {
            for len in (1..=self.longest.min(chars.len() - i)).rev() {
                let piece: String = chars[i..i + len].iter().collect();
                if let Some(codes) = self.lookup(&piece, lenient) {
                    out.extend(codes.iter().map(String::as_str));
                    i += len;
                    continue 'outer;
                }
            }
            return false;
        }
        true
    }

    /// Every whitespace-separated part is one symbol, in any case where the table allows it
    /// (marks dropped), not a concatenation of symbols.
    fn is_symbol(&self, label: &str) -> bool {
        if label.trim().is_empty() {
            return true;
        }
        label.split_whitespace().all(|part| {
            let mut s = part.to_string();
            for mark in &self.ignore {
                s = s.replace(mark.as_str(), "");
            }
            !s.is_empty() && self.lookup(&s, true).is_some()
        })
    }

    /// Strict: every whitespace-separated symbol is one symbol of the table as written (after
    /// dropping ignored marks). Lenient: also in any case and as concatenations of symbols.
    fn resolve(&self, symbol: &str, lenient: bool) -> Option<Vec<&str>> {
        if symbol.trim().is_empty() {
            // an empty interval is silence in every alphabet unless its table says otherwise
            return Some(self.exact.get("").map_or(vec!["_"], |codes| {
                codes.iter().map(String::as_str).collect()
            }));
        }
        let mut out = Vec::new();
        for part in symbol.split_whitespace() {
            if !self.resolve_part(part, lenient, &mut out) {
                return None;
            }
        }
        Some(out)
    }

    fn insert(&mut self, symbol: &str, codes: Vec<String>) {
        self.longest = self.longest.max(symbol.chars().count());
        self.exact.insert(symbol.to_string(), codes);
    }

    fn build_folded(&mut self) -> Result<(), String> {
        self.folded.clear();
        if !self.case_insensitive {
            return Ok(());
        }
        let mut symbols: Vec<&String> = self.exact.keys().collect();
        symbols.sort();
        for symbol in symbols {
            let codes = &self.exact[symbol];
            let key = symbol.to_lowercase();
            match self.folded.get(&key) {
                Some(other) if other != codes => {
                    return Err(format!(
                        "symbols differing only in case map differently ('{symbol}' -> {})",
                        codes.join(" ")
                    ))
                }
                _ => {
                    self.folded.insert(key, codes.clone());
                }
            }
        }
        Ok(())
    }
}

/// One code or several, as written in the alphabets file.
#[derive(Deserialize)]
#[serde(untagged)]
enum Codes {
    One(String),
    Many(Vec<String>),
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawTable {
    #[serde(default)]
    case_insensitive: bool,
    #[serde(default)]
    compound: bool,
    #[serde(default)]
    stress_digits: bool,
    #[serde(default)]
    ignore: Vec<String>,
    #[serde(default)]
    symbols: BTreeMap<String, Codes>,
}

/// The symbol tables of every [`Alphabet`], checked against an [`Inventory`].
#[derive(Clone, Debug)]
pub struct Alphabets {
    tables: Vec<Table>,
}

impl Default for Alphabets {
    /// The embedded tables over the embedded inventory.
    fn default() -> Self {
        Alphabets::dectalk().clone()
    }
}

impl Alphabets {
    /// The embedded tables over [`Inventory::dectalk`], shared.
    pub fn dectalk() -> &'static Alphabets {
        static DEFAULT: OnceLock<Alphabets> = OnceLock::new();
        DEFAULT.get_or_init(|| {
            Alphabets::parse(
                DEFAULT_ALPHABETS,
                "embedded alphabets.toml",
                Inventory::dectalk(),
            )
            .expect("the embedded alphabets are valid")
        })
    }

    /// Read an alphabets file (format of `assets/phonemes/alphabets.toml`): every code must be
    /// in `inventory` (aliases are replaced by their phoneme's code). The `dectalk` and
    /// `dectalk-ascky` tables start from the inventory's codes, aliases and ascky symbols.
    pub fn parse(
        text: &str,
        source_name: &str,
        inventory: &Inventory,
    ) -> Result<Alphabets, PhonemeFileError> {
        let mut raw: BTreeMap<String, RawTable> =
            toml::from_str(text).map_err(|e| PhonemeFileError::toml(source_name, text, &e))?;
        if let Some(name) = raw
            .keys()
            .find(|n| !Alphabet::ALL.iter().any(|a| a.name() == n.as_str()))
        {
            return Err(PhonemeFileError::new(
                source_name,
                format!("[{name}]: unknown alphabet"),
            ));
        }
        let mut tables = Vec::with_capacity(Alphabet::ALL.len());
        for alphabet in Alphabet::ALL {
            let spec = raw.remove(alphabet.name()).unwrap_or_default();
            let fail = |m: String| PhonemeFileError::new(source_name, format!("[{alphabet}]: {m}"));
            let mut table = Table {
                case_insensitive: spec.case_insensitive,
                compound: spec.compound,
                ignore: spec.ignore,
                ..Table::default()
            };
            match alphabet {
                Alphabet::Dectalk => {
                    for p in inventory {
                        table.insert(&p.code, vec![p.code.clone()]);
                    }
                    for (alias, code) in inventory.aliases() {
                        table.insert(alias, vec![code.to_string()]);
                    }
                }
                Alphabet::DectalkAscky => {
                    for p in inventory {
                        if let Some(c) = p.ascky {
                            if !table.exact.contains_key(&c.to_string()) {
                                table.insert(&c.to_string(), vec![p.code.clone()]);
                            }
                        }
                    }
                }
                _ => {}
            }
            for (symbol, codes) in spec.symbols {
                let codes = match codes {
                    Codes::One(c) => vec![c],
                    Codes::Many(cs) => cs,
                };
                if codes.is_empty() {
                    return Err(fail(format!("'{symbol}' maps to no phoneme")));
                }
                let mut canonical = Vec::with_capacity(codes.len());
                for code in &codes {
                    match inventory.canonical(code) {
                        Some(c) => canonical.push(c.to_string()),
                        None => {
                            return Err(fail(format!("'{symbol}' -> unknown phoneme '{code}'")))
                        }
                    }
                }
                table.insert(&symbol, canonical);
            }
            if spec.stress_digits {
                let vowel = |codes: &[String]| {
                    codes.len() == 1
                        && inventory.get(&codes[0]).is_some_and(|p| {
                            matches!(p.class, PhonemeClass::Vowel | PhonemeClass::Diphthong)
                        })
                };
                let stressable: Vec<(String, Vec<String>)> = table
                    .exact
                    .iter()
                    .filter(|(_, codes)| vowel(codes))
                    .map(|(s, c)| (s.clone(), c.clone()))
                    .collect();
                for (symbol, codes) in stressable {
                    for digit in ['0', '1', '2'] {
                        let stressed = format!("{symbol}{digit}");
                        if !table.exact.contains_key(&stressed) {
                            table.insert(&stressed, codes.clone());
                        }
                    }
                }
            }
            table.build_folded().map_err(fail)?;
            tables.push(table);
        }
        Ok(Alphabets { tables })
    }

    fn table(&self, alphabet: Alphabet) -> &Table {
        &self.tables[alphabet as usize]
    }

    /// The inventory codes a symbol stands for. Whitespace separates symbols ("Y UW" -> yx uw);
    /// ignored marks (stress, length, ...) are dropped; case-insensitive alphabets match in any
    /// case; in alphabets that allow it, a string of symbols is split greedily, longest symbol
    /// first ("ˈtʃiːz" -> ch iy z). An empty or blank label is the alphabet's "" symbol
    /// (silence in arpabet and ipa).
    pub fn resolve(&self, alphabet: Alphabet, symbol: &str) -> Result<Vec<&str>, UnknownSymbol> {
        self.table(alphabet)
            .resolve(symbol, true)
            .ok_or_else(|| UnknownSymbol {
                symbol: symbol.to_string(),
                alphabet,
                location: None,
                nearest: self.nearest(alphabet, symbol, 3),
            })
    }

    /// True when `label` is a symbol (or whitespace-separated symbols) of `alphabet`, in any
    /// case the alphabet allows, but not a string of symbols run together: "ax" and "AX1"
    /// are ARPAbet symbols, "spring" is not.
    pub fn is_symbol(&self, alphabet: Alphabet, label: &str) -> bool {
        self.table(alphabet).is_symbol(label)
    }

    /// True when `symbol` is, as written, a symbol (or whitespace-separated symbols) of
    /// `alphabet`: no case folding, no splitting of strings.
    pub fn is_exact_symbol(&self, alphabet: Alphabet, symbol: &str) -> bool {
        self.table(alphabet).resolve(symbol, false).is_some()
    }

    /// The alphabet the labels are written in: the first of [`Alphabet::DETECT_ORDER`] in which
    /// every label is a symbol ([`Alphabets::is_symbol`]: in any case the alphabet allows, not
    /// run together); failing that, the first in which every label resolves
    /// ([`Alphabets::resolve`]), DECtalk's one-letter symbols excepted (they would spell any
    /// word). `None` for no labels or when no alphabet takes them all.
    pub fn detect(&self, symbols: &[&str]) -> Option<Alphabet> {
        if symbols.is_empty() {
            return None;
        }
        [false, true].into_iter().find_map(|lenient| {
            Alphabet::DETECT_ORDER
                .into_iter()
                .filter(|&a| !(lenient && a == Alphabet::DectalkAscky))
                .find(|&a| {
                    let table = self.table(a);
                    symbols.iter().all(|s| {
                        if lenient {
                            table.resolve(s, true).is_some()
                        } else {
                            table.is_symbol(s)
                        }
                    })
                })
        })
    }

    /// The `n` symbols of `alphabet` nearest to `symbol` by edit distance (case-insensitive
    /// in case-insensitive alphabets), nearest first, ties in sorted order; only those within
    /// half the symbol's length (at least 1) of it.
    pub fn nearest(&self, alphabet: Alphabet, symbol: &str, n: usize) -> Vec<String> {
        let table = self.table(alphabet);
        let fold = |s: &str| {
            if table.case_insensitive {
                s.to_lowercase()
            } else {
                s.to_string()
            }
        };
        let want: Vec<char> = fold(symbol.trim()).chars().collect();
        let limit = (want.len() / 2).max(1);
        let mut scored: Vec<(usize, &str)> = table
            .exact
            .keys()
            .filter(|k| !k.is_empty())
            .map(|k| {
                (
                    edit_distance(&want, &fold(k).chars().collect::<Vec<_>>()),
                    k.as_str(),
                )
            })
            .filter(|(d, _)| *d <= limit)
            .collect();
        scored.sort();
        scored.dedup_by(|a, b| fold(a.1) == fold(b.1));
        scored
            .into_iter()
            .take(n)
            .map(|(_, k)| k.to_string())
            .collect()
    }

    /// The symbols of an alphabet as written in its table (with generated stress variants),
    /// sorted, with their codes.
    pub fn symbols(&self, alphabet: Alphabet) -> Vec<(&str, &[String])> {
        let mut all: Vec<(&str, &[String])> = self
            .table(alphabet)
            .exact
            .iter()
            .map(|(s, c)| (s.as_str(), c.as_slice()))
            .collect();
        all.sort();
        all
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn r(a: Alphabet, s: &str) -> Vec<&'static str> {
        Alphabets::dectalk()
            .resolve(a, s)
            .unwrap_or_else(|e| panic!("{e}"))
    }

    #[test]
    fn phoneme_alphabet_names_round_trip() {
        for a in Alphabet::ALL {
            assert_eq!(a.name().parse::<Alphabet>(), Ok(a));
        }
        assert_eq!("CMUdict".parse::<Alphabet>(), Ok(Alphabet::Arpabet));
        assert_eq!("xsampa".parse::<Alphabet>(), Ok(Alphabet::Xsampa));
        assert!("klingon".parse::<Alphabet>().is_err());
    }

    #[test]
    fn phoneme_arpabet_stress_and_compounds() {
        use Alphabet::Arpabet as A;
        assert_eq!(r(A, "AH0"), ["ax"]);
        assert_eq!(r(A, "AH1"), ["ah"]);
        assert_eq!(r(A, "ah2"), ["ah"]);
        assert_eq!(r(A, "ER0"), ["rr"]);
        assert_eq!(r(A, "IH0"), ["ih"]);
        assert_eq!(r(A, "Y UW1"), ["yx", "uw"]);
        assert_eq!(r(A, "PT"), ["p", "t"]);
        assert_eq!(r(A, ""), ["_"]);
        assert_eq!(r(A, "spn"), ["pause"]);
        assert!(Alphabets::dectalk().resolve(A, "B1").is_err());
    }

    #[test]
    fn phoneme_ipa_strings_tokenize_longest_first() {
        use Alphabet::Ipa;
        assert_eq!(r(Ipa, "ˈtʃiːz"), ["ch", "iy", "z"]);
        assert_eq!(r(Ipa, "t͡ʃ"), ["ch"]);
        assert_eq!(r(Ipa, "ʤɔɪ"), ["jh", "oy"]);
        assert_eq!(r(Ipa, "ɡoʊ"), ["g", "ow"]);
        assert_eq!(r(Ipa, "ˌbɝd"), ["b", "rr", "d"]);
        assert_eq!(r(Ipa, "bʌtn̩"), ["b", "ah", "t", "en"]);
        assert_eq!(r(Ipa, "ʦ"), ["t", "s"]);
        assert!(Alphabets::dectalk().resolve(Ipa, "ˈ").is_err());
    }

    #[test]
    fn phoneme_sampa_differs_from_xsampa() {
        assert_eq!(r(Alphabet::Sampa, "r"), ["r"]);
        assert_eq!(r(Alphabet::Xsampa, "r\\"), ["r"]);
        assert_eq!(r(Alphabet::Sampa, "e"), ["eh"]);
        assert_eq!(r(Alphabet::Xsampa, "e"), ["ey"]);
        assert_eq!(r(Alphabet::Sampa, "g@Ut"), ["g", "ow", "t"]);
        assert_eq!(r(Alphabet::Xsampa, "\"tSi:z"), ["ch", "iy", "z"]);
        assert_eq!(r(Alphabet::DectalkAscky, "hEl'o"), ["hx", "eh", "l", "ow"]);
    }

    #[test]
    fn phoneme_detect_prefers_exact_symbols() {
        let a = Alphabets::dectalk();
        assert_eq!(a.detect(&["hx", "eh", "l", "ow"]), Some(Alphabet::Dectalk));
        assert_eq!(
            a.detect(&["HH", "AH0", "L", "OW1"]),
            Some(Alphabet::Arpabet)
        );
        assert_eq!(a.detect(&["sil", "PP", "aa", "E"]), Some(Alphabet::Oculus));
        assert_eq!(a.detect(&["X", "B", "C", "A"]), Some(Alphabet::Rhubarb));
        // SAMPA and X-SAMPA both take these; the stated order reads SAMPA first
        assert_eq!(a.detect(&["h", "{", "l", "@U"]), Some(Alphabet::Sampa));
        assert_eq!(
            a.detect(&["h", "{", "l", "@U", "r\\"]),
            Some(Alphabet::Xsampa)
        );
        // lower-case ARPAbet (Gentle, Festival) is ARPAbet, not DECtalk's look-alike codes
        assert_eq!(a.detect(&["b", "aa", "er", "iy"]), Some(Alphabet::Arpabet));
        assert_eq!(
            a.detect(&["pau", "hh", "ax", "l", "ow", "sil"]),
            Some(Alphabet::Arpabet)
        );
        assert_eq!(a.detect(&["h#", "bcl", "b", "ix"]), Some(Alphabet::Timit));
        assert_eq!(
            a.detect(&["pau", "k", "o", "N", "n", "i", "ch", "i", "cl"]),
            Some(Alphabet::Japanese)
        );
        assert_eq!(
            a.detect(&["MBP", "AI", "etc", "rest"]),
            Some(Alphabet::PrestonBlair)
        );
        assert_eq!(a.detect(&["ii", "oo", "@@", "ou"]), Some(Alphabet::Unilex));
        assert_eq!(a.detect(&[]), None);
        assert_eq!(a.detect(&["#!"]), None);
        // a word is never split into DECtalk's one-letter symbols (IPA letters take it: a
        // tier of words is told from phones by the reader, not by the alphabet)
        assert_eq!(a.detect(&["spring", "hello", "!!"]), None);
        assert_eq!(a.detect(&["spring", "hello"]), Some(Alphabet::Ipa));
    }

    #[test]
    fn new_phone_sets_and_nearest_symbols() {
        assert_eq!(r(Alphabet::Japanese, "ky"), ["k", "yx"]);
        assert_eq!(r(Alphabet::Japanese, "e:"), ["eh"]);
        assert_eq!(r(Alphabet::Unilex, "d_cl"), ["d"]);
        assert_eq!(r(Alphabet::Unilex, "i@"), ["ih", "r"]);
        assert_eq!(r(Alphabet::PrestonBlair, "WQ"), ["w"]);
        assert_eq!(r(Alphabet::Sampa, ""), ["_"]);
        assert_eq!(r(Alphabet::Arpabet, "pau"), ["pause"]);
        assert_eq!(r(Alphabet::Ipa, "β"), ["b"]);
        let a = Alphabets::dectalk();
        let e = a.resolve(Alphabet::Arpabet, "SHH").unwrap_err();
        assert!(e.nearest.contains(&"SH".to_string()), "{:?}", e.nearest);
        assert_eq!(
            e.to_string(),
            "unknown arpabet symbol 'SHH' (nearest known: HH, SH)"
        );
        assert!(a.is_symbol(Alphabet::Arpabet, "ax") && a.is_symbol(Alphabet::Arpabet, "AX1"));
        assert!(!a.is_symbol(Alphabet::Arpabet, "spring"));
    }

    #[test]
    fn phoneme_alphabets_file_errors() {
        let inv = Inventory::dectalk();
        let e = Alphabets::parse("[arpabet.symbols]\nQX = \"zz\"\n", "a.toml", inv).unwrap_err();
        assert_eq!(
            e.to_string(),
            "a.toml: [arpabet]: 'QX' -> unknown phoneme 'zz'"
        );
        let e = Alphabets::parse("[klingon]\n", "b.toml", inv).unwrap_err();
        assert_eq!(e.to_string(), "b.toml: [klingon]: unknown alphabet");
        let clash = "[timit]\ncase_insensitive = true\nsymbols = { aa = \"aa\", AA = \"ae\" }\n";
        assert!(Alphabets::parse(clash, "c.toml", inv).is_err());
    }
}
