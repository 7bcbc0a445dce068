//! Reading a transcription so that it animates right: which tier, what it holds (phones,
//! words or mouth shapes), which alphabet, and why, in words for the user.
//!
//! Contract: [`read`] takes a parsed [`Transcript`] and the user's choices (a tier by name
//! or number, an alphabet) and gives a [`Reading`]: the tier to animate and what it holds,
//! the alphabet of its labels, the words tier kept beside a phone tier, and notes saying
//! what was decided and by which rule. A tier of words is never read as phones: a tier's
//! kind comes from the file when it says (a format's own tiers, a TextGrid tier's name),
//! else from its labels (single phone symbols, or lexicon words and sentences). Where two
//! readings are plausible the rule is stated in a note. Nothing here knows the face.

use crate::error::{Error, Result};
use oris_speech::phoneme::{Alphabet, Alphabets};
use oris_speech::pronounce::Lexicon;
use oris_transcript::{Format, Tier, TierKind, Transcript};

/// What a tier holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Content {
    /// Phones (or phonemes, or segments) in some alphabet.
    Phones,
    /// Words, to be pronounced through the lexicon.
    Words,
    /// Mouth shapes (Rhubarb, Preston Blair, Oculus visemes).
    MouthShapes,
}

impl Content {
    fn name(self) -> &'static str {
        match self {
            Content::Phones => "phones",
            Content::Words => "words",
            Content::MouthShapes => "mouth shapes",
        }
    }
}

/// How a transcription is read.
#[derive(Clone, Debug)]
pub struct Reading {
    /// The tier to animate (index into the transcript's tiers).
    pub tier: usize,
    /// What it holds.
    pub content: Content,
    /// The alphabet of its labels (phones and mouth shapes; words have none).
    pub alphabet: Option<Alphabet>,
    /// A words tier beside a phone tier (kept for exports; fills in `spn` phones).
    pub words: Option<usize>,
    /// What was decided and why, one sentence each.
    pub notes: Vec<String>,
}

/// Labels that mark silence or noise rather than speech, in the tools that write them.
/// (HTK/Kaldi/MFA sil sp spn, Festival/HTS pau, TIMIT h#, SPPAS #, JSUT silB silE, MAUS
/// <p:>, Buckeye's noise and transcriber marks, pocketsphinx's, Rhubarb's X, Papagayo's rest.)
pub(crate) const SILENCES: [&str; 31] = [
    "", "sil", "sp", "spn", "pau", "h#", "#", "<s>", "</s>", "<sil>", "sil!", "_", "x", "rest",
    "silb", "sile", "<p:>", "<p>", "vocnoise", "noise", "laugh", "iver", "unknown", "[sil]",
    "[noise]", "<noise>", "{ns}", "{sl}", "+nsn+", "+spn+", "<unk>",
];

/// A label that marks silence or noise, not speech.
pub(crate) fn is_silence(label: &str) -> bool {
    let l = label.trim().to_lowercase();
    SILENCES.contains(&l.as_str())
        || l.starts_with('[') && l.ends_with(']')
        || l.starts_with('{') && l.ends_with('}')
}

/// The speech labels of a tier (silences and noise marks left out).
fn speech_labels(tier: &Tier) -> Vec<&str> {
    tier.segments
        .iter()
        .map(|s| s.label.trim())
        .filter(|l| !is_silence(l))
        .collect()
}

/// The alphabet a format writes its phones in, when it always uses one.
fn format_alphabet(format: Format) -> Option<(Alphabet, &'static str)> {
    match format {
        Format::GentleJson => Some((Alphabet::Arpabet, "Gentle writes CMUdict ARPAbet")),
        Format::PocketsphinxJson => {
            Some((Alphabet::Arpabet, "pocketsphinx writes CMUdict ARPAbet"))
        }
        Format::RhubarbTsv | Format::RhubarbJson | Format::RhubarbXml => Some((
            Alphabet::Rhubarb,
            "Rhubarb writes its mouth shapes A-H and X",
        )),
        _ => None,
    }
}

/// A label that is one phone (or a few whitespace-separated phones) of a phone alphabet,
/// as written or in another case: not a word spelled in letters.
fn is_phone_symbol(alphabets: &Alphabets, label: &str) -> Option<Alphabet> {
    Alphabet::DETECT_ORDER
        .into_iter()
        .filter(|a| !a.is_mouth_shapes() && *a != Alphabet::DectalkAscky)
        .find(|&a| alphabets.is_symbol(a, label))
}

/// What a tier holds, and the reason.
fn classify(tier: &Tier, alphabets: &Alphabets, lexicon: &Lexicon) -> (Content, String) {
    match tier.kind {
        TierKind::Phones => return (Content::Phones, "the file marks it so".into()),
        TierKind::Words => return (Content::Words, "the file marks it so".into()),
        TierKind::MouthShapes => return (Content::MouthShapes, "the file marks it so".into()),
        TierKind::Unknown => {}
    }
    let labels = speech_labels(tier);
    if labels.is_empty() {
        return (Content::Phones, "it holds only silence".into());
    }
    if labels.iter().all(|l| l.parse::<u32>().is_ok()) {
        return (
            Content::Phones,
            "its labels are numbers, as phone ids are".into(),
        );
    }
    let n = labels.len() as f64;
    let phones = labels
        .iter()
        .filter(|l| is_phone_symbol(alphabets, l).is_some())
        .count() as f64
        / n;
    let sentences = labels
        .iter()
        .filter(|l| {
            l.split_whitespace().count() >= 2 && lexicon.coverage(l.split_whitespace()) >= 0.5
        })
        .count() as f64
        / n;
    let words = labels
        .iter()
        .filter(|l| lexicon.contains(l) && is_phone_symbol(alphabets, l).is_none())
        .count() as f64
        / n;
    let spans: Vec<f64> = tier
        .segments
        .iter()
        .filter(|s| !is_silence(&s.label))
        .map(|s| s.duration())
        .collect();
    let mean = spans.iter().sum::<f64>() / spans.len().max(1) as f64;
    let pct = |x: f64| (100.0 * x).round();
    if phones >= 0.9 && words + sentences < 0.3 {
        (
            Content::Phones,
            format!("{}% of its labels are single phone symbols", pct(phones)),
        )
    } else if words + sentences >= 0.5 {
        (
            Content::Words,
            format!(
                "{}% of its labels are English words or sentences, not phone symbols",
                pct(words + sentences)
            ),
        )
    } else if phones >= 0.6 {
        (
            Content::Phones,
            format!("{}% of its labels are phone symbols", pct(phones)),
        )
    } else if mean >= 0.15 {
        (
            Content::Words,
            format!(
                "its labels are not phone symbols and last {:.0} ms on average, as words do",
                1000.0 * mean
            ),
        )
    } else {
        (
            Content::Phones,
            format!(
                "its labels last {:.0} ms on average, as phones do",
                1000.0 * mean
            ),
        )
    }
}

/// The tier `choice` names: a name (exact, then in any case) or a 1-based number.
fn named_tier(t: &Transcript, choice: &str, name: &str) -> Result<usize> {
    let list = || {
        t.tiers
            .iter()
            .enumerate()
            .map(|(i, tier)| format!("{} '{}'", i + 1, tier.name))
            .collect::<Vec<_>>()
            .join(", ")
    };
    if let Ok(k) = choice.trim().parse::<usize>() {
        return if (1..=t.tiers.len()).contains(&k) {
            Ok(k - 1)
        } else {
            Err(Error::input(format!(
                "{name}: --tier {k}: the file has {} tiers ({})",
                t.tiers.len(),
                list()
            )))
        };
    }
    for exact in [true, false] {
        let hits: Vec<usize> = (0..t.tiers.len())
            .filter(|&i| {
                let n = &t.tiers[i].name;
                if exact {
                    n == choice
                } else {
                    n.eq_ignore_ascii_case(choice)
                }
            })
            .collect();
        match hits.as_slice() {
            [] => continue,
            [i] => return Ok(*i),
            many => {
                return Err(Error::input(format!(
                    "{name}: {} tiers are named '{choice}' (numbers {}): give --tier with a number",
                    many.len(),
                    many.iter()
                        .map(|i| (i + 1).to_string())
                        .collect::<Vec<_>>()
                        .join(", ")
                )))
            }
        }
    }
    Err(Error::input(format!(
        "{name}: no tier named '{choice}' (tiers: {})",
        list()
    )))
}

/// Choose the tier and alphabet of a transcription (see the module's contract).
pub fn read(
    t: &Transcript,
    name: &str,
    tier_choice: Option<&str>,
    alphabet_choice: Option<Alphabet>,
    alphabets: &Alphabets,
    lexicon: &Lexicon,
) -> Result<Reading> {
    let mut notes: Vec<String> = t.notes.clone();
    let timed: Vec<usize> = (0..t.tiers.len())
        .filter(|&i| t.tiers[i].segments.iter().any(|s| s.end > s.start))
        .collect();
    if t.tiers.is_empty() || t.tiers.iter().all(|x| x.segments.is_empty()) {
        return Err(Error::input(format!("{name}: the file holds no labels")));
    }
    if timed.is_empty() {
        return Err(Error::input(format!(
            "{name}: no tier has timing (every label is a point or has no length)"
        )));
    }
    let kinds: Vec<(Content, String)> = t
        .tiers
        .iter()
        .map(|tier| classify(tier, alphabets, lexicon))
        .collect();
    let describe = |i: usize| {
        let tier = &t.tiers[i];
        format!(
            "tier '{}' ({} of {}, {} labels)",
            tier.name,
            i + 1,
            t.tiers.len(),
            tier.segments.len()
        )
    };
    let tier = match tier_choice {
        Some(c) => {
            let i = named_tier(t, c, name)?;
            notes.push(format!(
                "{}: as asked; it holds {}: {}",
                describe(i),
                kinds[i].0.name(),
                kinds[i].1
            ));
            i
        }
        None => {
            // phones first (a tier whose name says it is aligned beats an unaligned
            // phonetization; then the most labels), then mouth shapes (a lip-sync file's own
            // animation), then words
            let pick = [Content::Phones, Content::MouthShapes, Content::Words]
                .into_iter()
                .find_map(|want| {
                    timed
                        .iter()
                        .copied()
                        .filter(|&i| kinds[i].0 == want)
                        .max_by_key(|&i| {
                            // SPPAS: PhonAlign beats Phonetization, TokensAlign beats Tokens
                            let n = t.tiers[i].name.to_lowercase();
                            let aligned = n.contains("align");
                            let unaligned =
                                !aligned && (n.contains("phonetization") || n.contains("tokens"));
                            (
                                aligned,
                                !unaligned,
                                t.tiers[i].segments.len(),
                                std::cmp::Reverse(i),
                            )
                        })
                })
                .expect("some tier is timed");
            let others = timed.len() - 1;
            notes.push(format!(
                "{}: it holds {}: {}{}",
                describe(pick),
                kinds[pick].0.name(),
                kinds[pick].1,
                if others > 0 {
                    format!(
                        "; phones are read before mouth shapes and mouth shapes before words ({others} other tier{} not animated; --tier chooses)",
                        if others == 1 { "" } else { "s" }
                    )
                } else {
                    String::new()
                }
            ));
            pick
        }
    };
    let content = kinds[tier].0;
    let words = (content == Content::Phones)
        .then(|| {
            timed
                .iter()
                .copied()
                .filter(|&i| i != tier && kinds[i].0 == Content::Words)
                .max_by_key(|&i| t.tiers[i].segments.len())
        })
        .flatten();
    if let Some(w) = words {
        notes.push(format!("{}: words, kept beside the phones", describe(w)));
    }
    let alphabet = match content {
        Content::Words => None,
        _ => Some(choose_alphabet(
            t,
            &t.tiers[tier],
            content,
            alphabet_choice,
            alphabets,
            &mut notes,
        )?),
    };
    Ok(Reading {
        tier,
        content,
        alphabet,
        words,
        notes,
    })
}

fn choose_alphabet(
    t: &Transcript,
    tier: &Tier,
    content: Content,
    choice: Option<Alphabet>,
    alphabets: &Alphabets,
    notes: &mut Vec<String>,
) -> Result<Alphabet> {
    if let Some(a) = choice {
        notes.push(format!("alphabet {a}: as asked"));
        return Ok(a);
    }
    if let Some(a) = t
        .alphabet
        .as_deref()
        .and_then(|a| a.parse::<Alphabet>().ok())
    {
        notes.push(format!("alphabet {a}: the file says so"));
        return Ok(a);
    }
    let labels: Vec<&str> = tier
        .segments
        .iter()
        .map(|s| s.label.trim())
        .filter(|l| !l.is_empty())
        .collect();
    if let Some((a, why)) = format_alphabet(t.format) {
        let fits = content != Content::MouthShapes || a.is_mouth_shapes();
        if fits
            && labels
                .iter()
                .all(|l| is_silence(l) || alphabets.resolve(a, l).is_ok())
        {
            notes.push(format!("alphabet {a}: {why}"));
            return Ok(a);
        }
    }
    let candidates: Vec<Alphabet> = Alphabet::DETECT_ORDER
        .into_iter()
        .filter(|a| a.is_mouth_shapes() == (content == Content::MouthShapes))
        .collect();
    // silence and noise marks become silence whatever the alphabet
    let takes = |a: Alphabet, lenient: bool| {
        labels.iter().all(|l| {
            is_silence(l)
                || if lenient {
                    alphabets.resolve(a, l).is_ok()
                } else {
                    alphabets.is_symbol(a, l)
                }
        })
    };
    let symbols_of = |a: Alphabet| {
        labels
            .iter()
            .filter(|l| !is_silence(l) && alphabets.is_symbol(a, l))
            .count()
    };
    let order = || {
        candidates
            .iter()
            .map(|x| x.name())
            .collect::<Vec<_>>()
            .join(" > ")
    };
    // every label one of its symbols: the first such alphabet in the stated order
    let exact: Vec<Alphabet> = candidates
        .iter()
        .copied()
        .filter(|&a| takes(a, false))
        .collect();
    if let Some(&a) = exact.first() {
        let also = if exact.len() > 1 {
            format!(
                "; {} would also take them, and the stated order ({}) picks {a}; --alphabet overrides",
                exact[1..].iter().map(|x| x.name()).collect::<Vec<_>>().join(", "),
                order()
            )
        } else {
            String::new()
        };
        notes.push(format!(
            "alphabet {a}: every label is one of its symbols{also}"
        ));
        return Ok(a);
    }
    // labels written as runs of symbols ("ˈtʃiːz"): the alphabet that takes them all with
    // the most single symbols, unless one that fails some labels has far more symbols
    // (then those labels are errors to show, not strings to split)
    let best_symbols = candidates
        .iter()
        .copied()
        .filter(|&a| a != Alphabet::DectalkAscky)
        .max_by_key(|&a| {
            (
                symbols_of(a),
                usize::MAX - candidates.iter().position(|&c| c == a).unwrap_or(0),
            )
        });
    let lenient = candidates
        .iter()
        .copied()
        .filter(|&a| a != Alphabet::DectalkAscky && takes(a, true))
        .max_by_key(|&a| {
            (
                symbols_of(a),
                usize::MAX - candidates.iter().position(|&c| c == a).unwrap_or(0),
            )
        });
    if let Some(a) = lenient {
        let far_better = best_symbols.filter(|&b| {
            b != a && symbols_of(b) * 2 > labels.len() && symbols_of(b) >= 2 * symbols_of(a).max(1)
        });
        if far_better.is_none() {
            notes.push(format!(
                "alphabet {a}: every label is written in its symbols ({} of {} are single symbols)",
                symbols_of(a),
                labels.len()
            ));
            return Ok(a);
        }
    }
    // none takes every label: the one with the most symbols, so that the error names the
    // labels that are not
    let best = best_symbols.unwrap_or(Alphabet::Arpabet);
    notes.push(format!(
        "alphabet {best}: no alphabet takes every label as symbols; {best} has the most ({} of {})",
        symbols_of(best),
        labels.len()
    ));
    Ok(best)
}
