//! The phoneme inventory: DECtalk's phonemes with durations and visible articulation targets.
//!
//! Contract: reads an inventory file (`assets/phonemes/inventory.toml` or a user file of its
//! format), checks it (unique codes, ranks in range, minimum <= inherent duration, an end
//! target exactly for diphthongs, aliases naming real phonemes) and answers look-ups by code
//! or alias. Targets are ranks, not millimetres or muscle values: mapping them to a face is
//! for the viseme table.

use super::PhonemeFileError;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, HashMap};
use std::sync::OnceLock;

/// The embedded DECtalk US inventory (silence, the 55 phonemes of DECtalk 4.1, pause).
pub const DEFAULT_INVENTORY: &str = include_str!("../../assets/phonemes/inventory.toml");

/// Code of the silence phoneme (mouth closed, at rest).
pub const SILENCE: &str = "_";
/// Code of the pause phoneme (mouth relaxed, slightly open).
pub const PAUSE: &str = "pause";

named_enum! {
    /// What must touch for the phoneme to be seen (articulation.tsv `contact`).
    #[derive(Default)]
    pub enum Contact {
        /// No contact is needed (the default; omitted in the file).
        #[default]
        None = "none",
        /// Both lips closed (p b m).
        BilabialClosure = "bilabial_closure",
        /// Lower lip against the upper teeth (f v).
        LowerLipToUpperTeeth = "lower_lip_to_upper_teeth",
        /// Tongue tip visible between the teeth (th dh).
        TongueTipBetweenTeeth = "tongue_tip_between_teeth",
        /// Tongue tip against the teeth (dz).
        TongueTipToTeeth = "tongue_tip_to_teeth",
        /// Teeth nearly closed (s z sh zh ch jh).
        TeethNearClosed = "teeth_near_closed",
    }
}

named_enum! {
    /// How strongly a phoneme holds its shape against its neighbours: `High` must be reached,
    /// `Lowest` takes the neighbours' shape. Ordered: `Lowest < Low < Medium < High`. The
    /// coarticulation table (`[dominance]` in `coarticulation.toml`) gives each level its
    /// dominance magnitude alpha, the peak of the phone's Cohen-Massaro dominance function.
    #[derive(PartialOrd, Ord)]
    pub enum Dominance {
        /// Takes its neighbours' shape almost entirely (q, the glottal stop); embedded
        /// alpha 0.05.
        Lowest = "lowest",
        /// Reduced vowels and tongue consonants (ax, ix, ah, n, k, g, hx...); embedded
        /// alpha 0.4.
        Low = "low",
        /// Most vowels and t, d, l; embedded alpha 0.8.
        Medium = "medium",
        /// Contacts and strong lip shapes (p b m, f v, th dh, s z sh zh ch jh, w, r, uw,
        /// ow), silence and pause: must be reached; embedded alpha 1.0.
        High = "high",
    }
}

named_enum! {
    /// Coarse class of a phoneme; a `Diphthong` is any phoneme with a glide (an end target).
    pub enum PhonemeClass {
        /// A monophthong: one target (iy ih eh ae aa ah ao uh uw ax ix, and rr, the
        /// r-coloured vowel of "anothER").
        Vowel = "vowel",
        /// A vowel with a glide: a `start` and an `end` target (ey ay aw ow oy yu ir er ar
        /// or ur).
        Diphthong = "diphthong",
        /// Any consonant; syllabic el and en count as consonants. The only class that may
        /// lack a target of its own.
        Consonant = "consonant",
        /// Silence `_` and `pause`.
        Silence = "silence",
    }
}

named_enum! {
    /// The perceptual classes a..h of Table 2 of Edge & Maddock (2001):
    /// a) p b m  b) w  c) f v  d) ae eh ih  e) ow  f) r rx  g) ao  h) sh zh z.
    pub enum Table2Class {
        /// a) bilabials p b m.
        A = "a",
        /// b) w.
        B = "b",
        /// c) labiodentals f v.
        C = "c",
        /// d) front vowels ae eh ih.
        D = "d",
        /// e) ow.
        E = "e",
        /// f) r rx.
        F = "f",
        /// g) ao.
        G = "g",
        /// h) sibilants sh zh z.
        H = "h",
    }
}

named_enum! {
    /// The visible tongue pose (articulation.tsv `tongue`).
    pub enum Tongue {
        /// Lying in the floor of the mouth (silence, pause, p b m, f v, hx).
        Rest = "rest",
        /// Body high and front (iy ih ix yx).
        FrontHigh = "front_high",
        /// Body front, mid-high (ey).
        Front = "front",
        /// Body front, mid (eh).
        FrontMid = "front_mid",
        /// Body front, low (ae).
        FrontLow = "front_low",
        /// Body low, central (the start of ay and aw).
        Low = "low",
        /// Body low and back (aa ao).
        LowBack = "low_back",
        /// Central, neutral (ah ax).
        Mid = "mid",
        /// Body back, mid (ow oy).
        Back = "back",
        /// Body high and back (uh uw w).
        BackHigh = "back_high",
        /// Back raised against the soft palate (k g nx).
        BackUp = "back_up",
        /// Bunched for r-colouring (r rr rx and the end of the r-coloured vowels).
        Bunched = "bunched",
        /// Tip raised and visible behind the upper teeth (l el).
        TipUpVisible = "tip_up_visible",
        /// Tip raised, body back: the dark l (lx).
        TipUpAndBack = "tip_up_and_back",
        /// Tip on the alveolar ridge (t d n en s z ch jh dx tx).
        TipUpAlveolar = "tip_up_alveolar",
        /// Tip against the back of the teeth (dz).
        TipAtTeeth = "tip_at_teeth",
        /// Tip visible between the teeth (th dh).
        TipBetweenTeeth = "tip_between_teeth",
        /// Blade raised behind the ridge (sh zh).
        BladeUp = "blade_up",
    }
}

/// A visible articulation target, as ranks (not millimetres).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Articulation {
    /// Jaw opening, 0 (closed) ..= 5 (widest).
    pub jaw: i8,
    /// Lip opening, 0 (lips touching) ..= 5.
    pub lip_open: i8,
    /// Mouth width, -2 (narrow, rounded) ..= +2 (spread).
    pub width: i8,
    /// Lip protrusion, 0 ..= 3.
    pub protrusion: i8,
    /// Visible tongue pose.
    pub tongue: Tongue,
}

impl Articulation {
    /// Relaxed, slightly open mouth (the pause's target); stands in for phonemes with no
    /// target of their own.
    pub const RELAXED: Articulation = Articulation {
        jaw: 1,
        lip_open: 1,
        width: 0,
        protrusion: 0,
        tongue: Tongue::Rest,
    };

    /// Allowed ranges of (jaw, lip_open, width, protrusion).
    pub const RANGES: [(&'static str, i8, i8); 4] = [
        ("jaw", 0, 5),
        ("lip_open", 0, 5),
        ("width", -2, 2),
        ("protrusion", 0, 3),
    ];

    /// The four ranks in the order of [`Articulation::RANGES`].
    pub fn ranks(&self) -> [i8; 4] {
        [self.jaw, self.lip_open, self.width, self.protrusion]
    }
}

/// DECtalk's inherent and minimum durations in milliseconds, versions 4.1 and 4.3.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Durations {
    /// Inherent duration in DECtalk 4.1, ms: the base that DECtalk's (Klatt-style) duration
    /// rules scale toward the minimum.
    pub inherent_41: u16,
    /// Minimum duration in DECtalk 4.1, ms (`<= inherent_41`).
    pub minimum_41: u16,
    /// Inherent duration in DECtalk 4.3, ms.
    pub inherent_43: u16,
    /// Minimum duration in DECtalk 4.3, ms (`<= inherent_43`).
    pub minimum_43: u16,
}

/// One phoneme of the inventory.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Phoneme {
    /// Lowercase DECtalk arpabet code: "iy", "_" (silence), "pause".
    pub code: String,
    /// DECtalk's one-character symbol (not unique: 'R' is rr, er and rx); `None` for pause.
    pub ascky: Option<char>,
    /// DECtalk's example word, the phoneme in capitals ("bEAn").
    pub example: String,
    /// Vowel, diphthong, consonant or silence (`class`).
    pub class: PhonemeClass,
    /// DECtalk's inherent and minimum durations (`duration`).
    pub duration: Durations,
    /// The target (for a diphthong: where the glide starts). [`Articulation::RELAXED`] when
    /// `own_target` is false.
    pub start: Articulation,
    /// Where a diphthong's glide ends; `None` for every other phoneme.
    pub end: Option<Articulation>,
    /// False when the phoneme has no visible shape of its own (q, the glottal stop: it takes its
    /// neighbours' shape).
    pub own_target: bool,
    /// What must touch for the phoneme to be seen (`contact`; [`Contact::None`] when the
    /// file omits it).
    pub contact: Contact,
    /// How strongly it holds its shape against its neighbours (`dominance`).
    pub dominance: Dominance,
    /// Perceptual class of the paper's Table 2, where the phoneme has one.
    pub table2: Option<Table2Class>,
}

impl Phoneme {
    /// The final target: `end` for a diphthong, `start` otherwise.
    pub fn end_target(&self) -> &Articulation {
        self.end.as_ref().unwrap_or(&self.start)
    }

    /// True for silence and pause.
    pub fn is_silence(&self) -> bool {
        self.class == PhonemeClass::Silence
    }
}

/// The phonemes, in file order, with aliases (other codes for the same phoneme).
#[derive(Clone, Debug)]
pub struct Inventory {
    phonemes: Vec<Phoneme>,
    index: HashMap<String, usize>,
    aliases: BTreeMap<String, String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawInventory {
    #[serde(default)]
    aliases: BTreeMap<String, String>,
    phoneme: Vec<RawPhoneme>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPhoneme {
    code: String,
    #[serde(default)]
    ascky: Option<String>,
    #[serde(default)]
    example: String,
    class: PhonemeClass,
    duration: Durations,
    #[serde(default)]
    start: Option<Articulation>,
    #[serde(default)]
    end: Option<Articulation>,
    #[serde(default)]
    contact: Contact,
    dominance: Dominance,
    #[serde(default)]
    table2: Option<Table2Class>,
}

impl Inventory {
    /// The embedded DECtalk US inventory (57 phonemes: silence, the 55, pause; alias df = dx).
    pub fn dectalk() -> &'static Inventory {
        static DECTALK: OnceLock<Inventory> = OnceLock::new();
        DECTALK.get_or_init(|| {
            Inventory::parse(DEFAULT_INVENTORY, "embedded inventory.toml")
                .expect("the embedded inventory is valid")
        })
    }

    /// Read an inventory file (format of `assets/phonemes/inventory.toml`); `source_name`
    /// names it in errors.
    pub fn parse(text: &str, source_name: &str) -> Result<Inventory, PhonemeFileError> {
        let raw: RawInventory =
            toml::from_str(text).map_err(|e| PhonemeFileError::toml(source_name, text, &e))?;
        let err = |code: &str, message: String| {
            PhonemeFileError::new(source_name, format!("phoneme '{code}': {message}"))
        };
        let mut phonemes = Vec::with_capacity(raw.phoneme.len());
        let mut index = HashMap::new();
        for p in raw.phoneme {
            let code = p.code.trim().to_string();
            if code.is_empty() || code.chars().any(char::is_whitespace) {
                return Err(err(&p.code, "a code must be one non-empty word".into()));
            }
            if index.insert(code.clone(), phonemes.len()).is_some() {
                return Err(err(&code, "listed twice".into()));
            }
            let ascky = match p.ascky.as_deref() {
                None => None,
                Some(s) => {
                    let mut chars = s.chars();
                    match (chars.next(), chars.next()) {
                        (Some(c), None) => Some(c),
                        _ => return Err(err(&code, format!("ascky '{s}' is not one character"))),
                    }
                }
            };
            let d = p.duration;
            if d.minimum_41 > d.inherent_41 || d.minimum_43 > d.inherent_43 {
                return Err(err(
                    &code,
                    "minimum duration exceeds inherent duration".into(),
                ));
            }
            for a in p.start.iter().chain(p.end.iter()) {
                for ((name, lo, hi), v) in Articulation::RANGES.iter().zip(a.ranks()) {
                    if v < *lo || v > *hi {
                        return Err(err(&code, format!("{name} {v} outside {lo}..={hi}")));
                    }
                }
            }
            let diphthong = p.class == PhonemeClass::Diphthong;
            if diphthong != p.end.is_some() {
                return Err(err(
                    &code,
                    "a diphthong needs an end target, other classes must not have one".into(),
                ));
            }
            if p.start.is_none() && p.class != PhonemeClass::Consonant {
                return Err(err(
                    &code,
                    "only a consonant may lack a start target".into(),
                ));
            }
            phonemes.push(Phoneme {
                code,
                ascky,
                example: p.example,
                class: p.class,
                duration: d,
                start: p.start.unwrap_or(Articulation::RELAXED),
                end: p.end,
                own_target: p.start.is_some(),
                contact: p.contact,
                dominance: p.dominance,
                table2: p.table2,
            });
        }
        for (alias, target) in &raw.aliases {
            if index.contains_key(alias) {
                return Err(PhonemeFileError::new(
                    source_name,
                    format!("alias '{alias}' is also a phoneme code"),
                ));
            }
            if !index.contains_key(target) {
                return Err(PhonemeFileError::new(
                    source_name,
                    format!("alias '{alias}' names unknown phoneme '{target}'"),
                ));
            }
        }
        Ok(Inventory {
            phonemes,
            index,
            aliases: raw.aliases,
        })
    }

    /// The phoneme of a code or alias ("iy", "df" -> dx's entry).
    pub fn get(&self, code: &str) -> Option<&Phoneme> {
        self.index_of(code).map(|i| &self.phonemes[i])
    }

    /// Position in file order of a code or alias.
    pub fn index_of(&self, code: &str) -> Option<usize> {
        let code = self.aliases.get(code).map(String::as_str).unwrap_or(code);
        self.index.get(code).copied()
    }

    /// The phoneme code a code or alias stands for ("df" -> "dx", "iy" -> "iy").
    pub fn canonical(&self, code: &str) -> Option<&str> {
        self.get(code).map(|p| p.code.as_str())
    }

    /// The phonemes in file order.
    pub fn iter(&self) -> std::slice::Iter<'_, Phoneme> {
        self.phonemes.iter()
    }

    /// The phonemes in file order, as a slice (index = [`Inventory::index_of`]).
    pub fn phonemes(&self) -> &[Phoneme] {
        &self.phonemes
    }

    /// (alias, phoneme code) pairs, sorted by alias.
    pub fn aliases(&self) -> impl Iterator<Item = (&str, &str)> {
        self.aliases.iter().map(|(a, c)| (a.as_str(), c.as_str()))
    }

    /// The number of phonemes (aliases not counted).
    pub fn len(&self) -> usize {
        self.phonemes.len()
    }

    /// True when the inventory has no phonemes.
    pub fn is_empty(&self) -> bool {
        self.phonemes.is_empty()
    }
}

impl<'a> IntoIterator for &'a Inventory {
    type Item = &'a Phoneme;
    type IntoIter = std::slice::Iter<'a, Phoneme>;
    fn into_iter(self) -> Self::IntoIter {
        self.phonemes.iter()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn phoneme_embedded_inventory_shape() {
        let inv = Inventory::dectalk();
        assert_eq!(inv.len(), 57);
        assert_eq!(inv.phonemes()[0].code, SILENCE);
        assert_eq!(inv.phonemes()[56].code, PAUSE);
        assert_eq!(inv.canonical("df"), Some("dx"));
        assert_eq!(inv.index_of("df"), inv.index_of("dx"));
        let q = inv.get("q").unwrap();
        assert!(!q.own_target);
        assert_eq!(q.start, Articulation::RELAXED);
        assert_eq!(q.dominance, Dominance::Lowest);
        let ow = inv.get("ow").unwrap();
        assert_eq!(ow.start.jaw, 3);
        assert_eq!(ow.end_target().jaw, 1);
        assert_eq!(ow.end_target().protrusion, 3);
        assert_eq!(ow.table2, Some(Table2Class::E));
        assert_eq!(inv.get("m").unwrap().contact, Contact::BilabialClosure);
        assert_eq!(inv.get("pause").unwrap().ascky, None);
        assert!(Dominance::Lowest < Dominance::High);
    }

    #[test]
    fn phoneme_inventory_errors_name_source_and_line() {
        let e = Inventory::parse("[[phoneme]]\ncode = \"x\"\nclass = \"vowl\"\n", "my.toml")
            .unwrap_err();
        assert_eq!(e.source_name, "my.toml");
        assert!(e.message.starts_with("line 3:"), "{e}");
        let glide_missing = r#"
            [[phoneme]]
            code = "ey"
            class = "diphthong"
            duration = { inherent_41 = 1, minimum_41 = 1, inherent_43 = 1, minimum_43 = 1 }
            start = { jaw = 2, lip_open = 2, width = 1, protrusion = 0, tongue = "front" }
            dominance = "medium"
        "#;
        let e = Inventory::parse(glide_missing, "g.toml").unwrap_err();
        assert!(e.to_string().contains("phoneme 'ey'"), "{e}");
        let bad_rank = glide_missing
            .replace("diphthong", "vowel")
            .replace("jaw = 2", "jaw = 6");
        let e = Inventory::parse(&bad_rank, "r.toml").unwrap_err();
        assert!(e.message.contains("jaw 6 outside 0..=5"), "{e}");
    }

    #[test]
    fn phoneme_named_enums_round_trip() {
        for t in Tongue::ALL {
            assert_eq!(t.as_str().parse::<Tongue>(), Ok(*t));
        }
        assert_eq!(
            "teeth_near_closed".parse::<Contact>(),
            Ok(Contact::TeethNearClosed)
        );
        assert!("closed"
            .parse::<Contact>()
            .unwrap_err()
            .contains("bilabial_closure"));
    }
}
