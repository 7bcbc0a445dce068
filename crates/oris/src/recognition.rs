//! Recognition of a recording whose words are unknown: which search runs, where its language
//! model is, and the recognised words aligned like a text's.
//!
//! Contract: [`Recognise`] names the two searches (`words`, the default, or `phones`);
//! [`recognise_recording`] runs the one asked for on a recording (decoded, or a file
//! streamed), words falling back to phones with a note when the word model is missing.
//! [`recognise_words`] takes a recording's features and the acoustic model and, when the
//! word trigram model `en-us.lm.bin` is beside the model's folder (as Debian's
//! `pocketsphinx-en-us` installs it; [`find_word_lm`]), recognises words with
//! [`oris_align::words`] over every word of that model that the lexicon (the embedded
//! CMUdict, every variant) can pronounce, then aligns the words heard to the recording as
//! [`crate::recording::align_recording`] aligns a text's: words with a confidence and the
//! pronunciation heard, ARPAbet phones with stress, silences empty. Without the model it
//! says why (the package to install) so that the caller can fall back to phones. Nothing
//! here reads audio or writes files.

use std::path::{Path, PathBuf};

use crate::recording::{
    align_frames, gap_free, prepare, AlignedPhone, AlignedSpeech, Recording, RecordingOptions,
    MODEL_PACKAGE,
};
use crate::{Error, Result};
use oris_align::align::Alignment;
use oris_align::lextree::{LexTree, Pronunciation};
use oris_align::lm::NgramModel;
use oris_align::model::AcousticModel;
use oris_align::words::WordOptions;
use oris_speech::phoneme::Alphabet;
use oris_speech::pronounce::Lexicon;

/// The file name of the word trigram model beside the acoustic model's folder.
pub const WORD_LM: &str = "en-us.lm.bin";

/// What recognition of a recording without its words gives.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Recognise {
    /// Words, by the word trigram model, then aligned: words with confidences and their
    /// phones with stress (the default: its phones fit the reference alignments better than
    /// the phone loop's, see docs/alignment.md).
    #[default]
    Words,
    /// Phones only, by the phone loop and the phone trigram model: no words.
    Phones,
}

impl std::str::FromStr for Recognise {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "words" => Ok(Recognise::Words),
            "phones" => Ok(Recognise::Phones),
            _ => Err(format!("'{s}': recognise words or phones")),
        }
    }
}

/// The word trigram model beside (or in) the acoustic model's folder `dir`.
pub fn find_word_lm(dir: &Path) -> Option<PathBuf> {
    [
        dir.parent().map(|p| p.join(WORD_LM)),
        Some(dir.join(WORD_LM)),
    ]
    .into_iter()
    .flatten()
    .find(|p| p.is_file())
}

/// The words of the language model that `lexicon` pronounces, every variant, as CI phones
/// of `model` (markup such as `<s>` and words with a phone the model lacks left out).
pub fn vocabulary(model: &AcousticModel, lm: &NgramModel, lexicon: &Lexicon) -> Vec<Pronunciation> {
    let mut out = Vec::with_capacity(lm.words().len() * 11 / 10);
    for (id, word) in lm.words().iter().enumerate() {
        if word.starts_with('<') {
            continue;
        }
        let Some(variants) = lexicon.pronunciations(word) else {
            continue;
        };
        for v in variants {
            let phones: Option<Vec<u16>> = v
                .split_whitespace()
                .map(|sym| {
                    let base: String = sym.chars().filter(|c| c.is_ascii_alphabetic()).collect();
                    model.mdef.ci_phone(&base.to_ascii_uppercase())
                })
                .collect();
            if let Some(phones) = phones.filter(|p| !p.is_empty()) {
                out.push(Pronunciation {
                    word: id as u32,
                    phones,
                });
            }
        }
    }
    out
}

/// The phones of a recording whose words are unknown: a loop of the model's phones weighted
/// by its phone trigram model (`en-us-phone.lm.bin` beside the model's folder, as Debian
/// installs it; without it, unweighted). No words; phones in ARPAbet without stress,
/// silence and noises as empty labels.
pub fn recognise_recording(
    recording: Recording,
    name: &str,
    options: &RecordingOptions,
) -> Result<AlignedSpeech> {
    let p = prepare(recording, name, options)?;
    let (dir, model, frames, duration) = (&p.dir, &p.model, &p.frames, p.duration);
    let mut notes = p.notes.clone();
    if options.recognise == Recognise::Words {
        match recognise_words(dir, model, frames, duration, name)? {
            Ok(mut aligned) => {
                aligned.notes.splice(0..0, p.notes);
                return Ok(aligned);
            }
            Err(why) => notes.push(why),
        }
    }
    let mut aligned = recognise_phones(dir, model, frames, duration, name)?;
    notes.append(&mut aligned.notes);
    aligned.notes = notes;
    Ok(aligned)
}

/// The phones of a recording's features (see [`recognise_recording`]).
fn recognise_phones(
    dir: &Path,
    model: &AcousticModel,
    frames: &[[f32; 39]],
    duration: f64,
    name: &str,
) -> Result<AlignedSpeech> {
    let lm_path = [
        dir.parent().map(|p| p.join("en-us-phone.lm.bin")),
        Some(dir.join("en-us-phone.lm.bin")),
    ]
    .into_iter()
    .flatten()
    .find(|p| p.is_file());
    let mut notes = vec![format!(
        "{name}: phones recognised over the acoustic model in {} (no words)",
        dir.display()
    )];
    let lm = match &lm_path {
        Some(p) => {
            notes.push(format!("phone trigrams from {}", p.display()));
            Some(
                oris_align::lm::PhoneLm::load(p, &model.mdef)
                    .map_err(|e| Error::input(e.to_string()))?,
            )
        }
        None => {
            notes.push("no phone language model beside the acoustic model: every phone equally likely after every other".to_string());
            None
        }
    };
    let timed = oris_align::recognise::recognise(model, frames, lm.as_ref(), &Default::default())
        .map_err(|e| Error::input(format!("{name}: {e}")))?;
    let at = |f: usize| Alignment::boundary_seconds(f, frames.len(), duration);
    let phones = gap_free(
        timed.iter().map(|p| AlignedPhone {
            start: at(p.start),
            end: at(p.end),
            // silence and noises as empty labels
            label: if model.mdef.is_filler(p.phone) {
                String::new()
            } else {
                model.mdef.ci_phones()[p.phone as usize].clone()
            },
        }),
        duration,
    );
    Ok(AlignedSpeech {
        words: Vec::new(),
        phones,
        duration,
        notes,
        alphabet: Alphabet::Arpabet,
    })
}

/// The words of a recording's features recognised and aligned (see the module contract);
/// `Ok(Err(why))` when there is no word model to recognise them with.
pub(crate) fn recognise_words(
    dir: &Path,
    model: &AcousticModel,
    frames: &[[f32; 39]],
    duration: f64,
    name: &str,
) -> Result<std::result::Result<AlignedSpeech, String>> {
    let Some(lm_path) = find_word_lm(dir) else {
        return Ok(Err(format!(
            "no word language model ({WORD_LM}) beside {}: phones recognised instead of words (apt-get install {MODEL_PACKAGE})",
            dir.display()
        )));
    };
    let lm = NgramModel::load(&lm_path).map_err(|e| Error::input(e.to_string()))?;
    let options = WordOptions::default();
    let tree = LexTree::new(
        model,
        &lm,
        vocabulary(model, &lm, Lexicon::cmudict()),
        options.lm_weight,
    );
    let heard = oris_align::words::recognise_words(model, frames, &lm, &tree, &options)
        .map_err(|e| Error::input(format!("{name}: {e}")))?;
    let words: Vec<String> = heard
        .iter()
        .filter_map(|w| w.pronunciation)
        .map(|p| lm.words()[tree.vocabulary()[p as usize].word as usize].clone())
        .collect();
    if words.is_empty() {
        return Err(Error::input(format!(
            "{name}: no words recognised, only silence and noise (nothing to align; --recognise phones gives the phones)"
        )));
    }
    let mut aligned = align_frames(dir, model, frames, duration, &words, name)?;
    aligned.notes.insert(
        0,
        format!(
            "{name}: {} words recognised with {} ({} pronunciations; language weight {}, word insertion {})",
            words.len(),
            lm_path.display(),
            tree.vocabulary().len(),
            options.lm_weight,
            options.word_insertion.exp()
        ),
    );
    Ok(Ok(aligned))
}
