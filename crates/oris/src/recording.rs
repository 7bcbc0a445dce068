//! Recorded speech as a speech source: the recording and its words in, every word and
//! phone with its time out, by forced alignment over the CMU Sphinx en-us acoustic model.
//!
//! Contract: [`align_recording`] takes decoded audio and the words that were said (plain
//! text, or a word-level transcript: Audacity or HTK word labels, whose times are not
//! used), pronounces each word with the lexicon (every variant it lists) or, for a word the
//! lexicon lacks, with espeak-ng's IPA mapped to ARPAbet, and aligns them with
//! [`oris_align`]. The result has the words (with the pronunciation heard and a confidence)
//! and the phones in ARPAbet with the lexicon's stress, silences as empty labels, covering
//! the whole recording. [`Speech::from_recording`] turns it into the [`Speech`] every sink
//! takes. The acoustic model is data found at run time ([`find_model`]): `--model`,
//! `ORIS_ACOUSTIC_MODEL`, then Debian's path; when it is missing, the message names the
//! package.

use crate::espeak::Espeak;
use crate::source::is_silence_word;
use crate::{Error, Result, Speech, Word};
use oris_align::align::{align, Alignment, Options};
use oris_align::frontend::{FeatParams, FrontEnd};
use oris_align::graph::WordModel;
use oris_align::model::AcousticModel;
use oris_media::Audio;
use oris_speech::phoneme::{Alphabet, Alphabets, Inventory};
use oris_speech::pronounce::{normalise, G2p, Lexicon};
use oris_speech::speech::{resolve_phones, Label};
use oris_transcript::{Format, Segment, Tier, TierKind, Transcript};
use std::path::{Path, PathBuf};

/// The environment variable naming the acoustic model's folder.
pub const MODEL_ENV: &str = "ORIS_ACOUSTIC_MODEL";
/// Where Debian's `pocketsphinx-en-us` puts the model.
pub const DEBIAN_MODEL: &str = oris_align::model::DEBIAN_MODEL_DIR;
/// The package that has it.
pub const MODEL_PACKAGE: &str = "pocketsphinx-en-us";

/// The acoustic model's folder: `explicit`, else `$ORIS_ACOUSTIC_MODEL`, else Debian's.
pub fn find_model(explicit: Option<&Path>) -> Result<PathBuf> {
    let (dir, why) = match explicit {
        Some(p) => (p.to_path_buf(), "--model"),
        None => match std::env::var_os(MODEL_ENV) {
            Some(p) => (PathBuf::from(p), MODEL_ENV),
            None => (PathBuf::from(DEBIAN_MODEL), "the default path"),
        },
    };
    if dir.join("mdef").is_file() {
        return Ok(dir);
    }
    Err(Error::Missing(format!(
        "{}: no acoustic model there ({why}; it needs mdef, means, variances, sendump, transition_matrices, feat.params): aligning speech needs CMU Sphinx's en-us model (apt-get install {MODEL_PACKAGE}; or set {MODEL_ENV} or --model to its folder)",
        dir.display()
    )))
}

/// How to align a recording.
#[derive(Clone, Debug, Default)]
pub struct RecordingOptions {
    /// The acoustic model's folder (default: [`find_model`]).
    pub model: Option<PathBuf>,
    /// The language of the words (BCP-47); default: identified from the text. English goes
    /// to the acoustic model; other languages are warped onto espeak-ng's speech of the text
    /// ([`crate::warp`]).
    pub language: Option<String>,
    /// Without the words: what to recognise (words by default, phones on request).
    pub recognise: crate::recognition::Recognise,
}

/// Aligns a recording to `words` in their language: English by the acoustic model
/// ([`align_recording`]), any other language by dynamic time warping against espeak-ng's
/// speech of them ([`crate::warp::align_by_synthesis`]; a file is decoded whole for it). The
/// choice is the first note.
pub fn align_words(
    recording: Recording,
    words: &[String],
    name: &str,
    options: &RecordingOptions,
) -> Result<AlignedSpeech> {
    let (language, why) = match &options.language {
        Some(l) => (l.clone(), "as asked".to_string()),
        // the acoustic model aligns English far better than the warp: a text half in the
        // English lexicon ("montreal forced aligner") is English here
        None => crate::source::identify_language_from(&words.join(" "), Lexicon::cmudict(), 0.5),
    };
    let mut aligned = if crate::synth::is_english(&language) {
        align_recording(recording, words, name, options)?
    } else {
        let synth = crate::EspeakSynth::find()?;
        let decoded;
        let audio = match recording {
            Recording::Audio(a) => a,
            Recording::File(p) => {
                decoded = oris_media::read_audio(p).map_err(|e| Error::input(e.to_string()))?;
                &decoded
            }
        };
        crate::warp::align_by_synthesis(audio, &words.join(" "), &language, &synth, name)?
    };
    let how = if aligned.alphabet == Alphabet::Arpabet {
        "the en-us acoustic model"
    } else {
        "warping onto espeak-ng's speech of the text"
    };
    aligned
        .notes
        .insert(0, format!("language {language} ({why}): aligned by {how}"));
    Ok(aligned)
}

/// A word of an aligned recording.
#[derive(Clone, Debug, PartialEq)]
pub struct AlignedWord {
    /// Seconds.
    pub start: f64,
    /// Seconds.
    pub end: f64,
    /// As written in the text.
    pub text: String,
    /// The pronunciation heard, ARPAbet with stress ("HH AH0 L OW1").
    pub pronunciation: String,
    /// 0..1: how well the audio fits it.
    pub confidence: f32,
}

/// A phone of an aligned recording.
#[derive(Clone, Debug, PartialEq)]
pub struct AlignedPhone {
    /// Seconds.
    pub start: f64,
    /// Seconds.
    pub end: f64,
    /// ARPAbet with the lexicon's stress; "" for silence.
    pub label: String,
}

/// A recording aligned to its words.
#[derive(Clone, Debug, PartialEq)]
pub struct AlignedSpeech {
    /// The words in order.
    pub words: Vec<AlignedWord>,
    /// Gap-free phones and silences over `0..duration`.
    pub phones: Vec<AlignedPhone>,
    /// Seconds.
    pub duration: f64,
    /// How it was done: the model, the words that went through espeak-ng.
    pub notes: Vec<String>,
    /// The phones' alphabet: ARPAbet from the acoustic model, IPA from the warp against
    /// espeak-ng.
    pub alphabet: Alphabet,
}

/// The words of a text: a word-level transcript's labels (Audacity, HTK), else the text's
/// whitespace-separated words. A text that is plainly a transcript (a TextGrid, JSON, or
/// lines that each start with two times) but does not parse is an error naming `name`'s
/// line, not its raw lines read as words; so is a control character (a NUL: a UTF-16 file).
pub fn words_of_text(text: &str, name: &str) -> Result<Vec<String>> {
    crate::paths::check_characters(text).map_err(|e| Error::input(format!("{name}: {e}")))?;
    // a transcript with a tier of words (TextGrid, Audacity or HTK word labels, ...)
    match oris_transcript::parse(text.as_bytes(), name, &Default::default()) {
        Ok(t) => {
            let labelled = t.format == Format::Audacity || t.format == Format::HtkLab;
            let mut tier = t
                .tiers
                .iter()
                .find(|t| t.kind == TierKind::Words)
                .or(if labelled { t.tiers.first() } else { None });
            // a TextGrid (or JSON, ...) is never its own words: its one tier of no known
            // kind (a speaker's name) holds them, else it has none to align
            if tier.is_none() && plainly_a_transcript(text) {
                let unknown: Vec<_> = t
                    .tiers
                    .iter()
                    .filter(|t| t.kind == TierKind::Unknown)
                    .collect();
                if unknown.len() != 1 {
                    let names: Vec<String> =
                        t.tiers.iter().map(|t| format!("{:?}", t.name)).collect();
                    return Err(Error::input(format!(
                        "{name}: no tier of words to align (its tiers: {}); name the tier of words \"words\"",
                        if names.is_empty() { "none".to_string() } else { names.join(", ") }
                    )));
                }
                tier = unknown.first().copied();
            }
            if let Some(tier) = tier {
                return Ok(tier
                    .segments
                    .iter()
                    .flat_map(|s| {
                        s.label
                            .split_whitespace()
                            .map(str::to_string)
                            .collect::<Vec<_>>()
                    })
                    .filter(|l| !is_silence_word(l) && !normalise(l).is_empty())
                    .collect());
            }
        }
        Err(e) if plainly_a_transcript(text) => return Err(Error::input(e.to_string())),
        Err(_) => {}
    }
    Ok(text
        .split_whitespace()
        .filter(|w| !is_silence_word(w) && !normalise(w).is_empty())
        .map(str::to_string)
        .collect())
}

/// [`words_of_text`], with a text of no words (punctuation, emoji, an empty tier) an error
/// naming the text rather than the recording.
pub fn words_to_align(text: &str, name: &str) -> Result<Vec<String>> {
    let words = words_of_text(text, name)?;
    if words.is_empty() {
        return Err(Error::input(format!(
            "{name}: the text has no words to align"
        )));
    }
    Ok(words)
}

/// Whether a text that failed to parse as a transcript is one all the same: a format known
/// by its header or its brackets (TextGrid, MLF, JSON, TOML, ...), or lines that each start
/// with two times (label files; a plain text whose first words are numbers has other lines,
/// or is one line).
fn plainly_a_transcript(text: &str) -> bool {
    use Format::*;
    let Some(format) = oris_transcript::detect_format(text.as_bytes()) else {
        return false;
    };
    match format {
        TextGrid
        | TextGridChronological
        | HtkMlf
        | Papagayo
        | MohoSwitch
        | RhubarbXml
        | RhubarbJson
        | GentleJson
        | PocketsphinxJson
        | NativeJson
        | NativeToml => true,
        _ => {
            let lines: Vec<&str> = text.lines().filter(|l| !l.trim().is_empty()).collect();
            let timed = |l: &&str| {
                let mut f = l.split_whitespace();
                let num = |t: Option<&str>| t.is_some_and(|t| t.parse::<f64>().is_ok());
                num(f.next()) && num(f.next())
            };
            (lines.len() >= 2 || text.contains('\t')) && lines.iter().all(timed)
        }
    }
}

/// The phones of CMUdict (and of the acoustic model).
const CMUDICT_PHONES: &str = "AA AE AH AO AW AY B CH D DH EH ER EY F G HH IH IY JH K L M N NG OW OY P R S SH T TH UH UW V W Y Z ZH";

/// ARPAbet symbols without stress, for the model's CI phones; IPA through the inventory.
struct Pronouncer<'a> {
    lexicon: &'a Lexicon,
    g2p: Option<Espeak>,
    /// Inventory code -> ARPAbet symbol.
    arpabet_of_code: std::collections::HashMap<String, String>,
    through_g2p: Vec<String>,
}

impl<'a> Pronouncer<'a> {
    fn new(lexicon: &'a Lexicon) -> Pronouncer<'a> {
        // CMUdict's 39 phones are the model's; of the ARPAbet symbols for a code, the one
        // CMUdict uses wins (AXR and ER are both r-coloured schwa: ER)
        let alphabets = Alphabets::dectalk();
        let cmudict = CMUDICT_PHONES
            .split_whitespace()
            .collect::<std::collections::HashSet<_>>();
        let mut arpabet_of_code = std::collections::HashMap::new();
        for (symbol, codes) in alphabets.symbols(Alphabet::Arpabet) {
            let sym = symbol.to_ascii_uppercase();
            if codes.len() == 1 && cmudict.contains(sym.as_str()) {
                arpabet_of_code.entry(codes[0].clone()).or_insert(sym);
            }
        }
        Pronouncer {
            lexicon,
            g2p: Espeak::find(),
            arpabet_of_code,
            through_g2p: Vec::new(),
        }
    }

    /// The word's pronunciations, ARPAbet with stress, at most four.
    fn pronunciations(&mut self, word: &str, at: &str) -> Result<Vec<String>> {
        if let Some(p) = self.lexicon.pronunciations(word) {
            return Ok(p.iter().take(4).map(|s| s.to_string()).collect());
        }
        let Some(g2p) = &self.g2p else {
            return Err(Error::input(format!(
                "{at}: the word '{word}' is not in the lexicon: its phones need espeak-ng, which is not installed (apt-get install {}; or set {})",
                oris_media::package_of("espeak-ng"),
                oris_media::ESPEAK_ENV
            )));
        };
        let ipa = g2p
            .phones(word, "en-US")
            .map_err(|e| Error::input(format!("{at}: word '{word}': {e}")))?;
        let alphabets = Alphabets::dectalk();
        let mut symbols = Vec::new();
        for piece in &ipa {
            let kept: String = piece
                .chars()
                .filter(|ch| alphabets.resolve(Alphabet::Ipa, &ch.to_string()).is_ok())
                .collect();
            if let Ok(codes) = alphabets
                .resolve(Alphabet::Ipa, piece)
                .or_else(|_| alphabets.resolve(Alphabet::Ipa, &kept))
            {
                symbols.extend(
                    codes
                        .iter()
                        .filter_map(|c| self.arpabet_of_code.get(*c).cloned()),
                );
            }
        }
        if symbols.is_empty() {
            return Err(Error::input(format!(
                "{at}: word '{word}': espeak-ng's phones ({}) have no ARPAbet",
                ipa.join(" ")
            )));
        }
        if self.through_g2p.len() < 50 {
            self.through_g2p.push(word.to_string());
        }
        Ok(vec![symbols.join(" ")])
    }
}

/// A recording to align: decoded already, or a file streamed packet by packet (an hour of
/// speech is then never held; only its features are, 156 bytes per 10 ms).
#[derive(Clone, Copy, Debug)]
pub enum Recording<'a> {
    /// Decoded audio.
    Audio(&'a Audio),
    /// An audio file (WAV, FLAC, OGG, MP3, M4A).
    File(&'a Path),
}

/// The share of samples at full scale above which a recording is said to be clipped.
const CLIPPED_SHARE: f64 = 0.001;

/// A note when more than [`CLIPPED_SHARE`] of the samples are at full scale.
fn clipping_note(name: &str, clipped: u64, samples: u64) -> Option<String> {
    let share = clipped as f64 / samples.max(1) as f64;
    (share > CLIPPED_SHARE).then(|| {
        format!(
            "warning: {name} is clipped ({:.1}% of its samples at full scale): the times may be less exact; record it quieter if you can",
            100.0 * share
        )
    })
}

/// Whether a sample is at full scale (16-bit's largest values, and past them).
fn at_full_scale(s: f32) -> bool {
    s.abs() >= 0.9999
}

/// Features of a recording with its length in seconds, mono (channels averaged), and a
/// note if it is clipped.
fn features_of(
    front: &FrontEnd,
    recording: Recording,
    name: &str,
) -> Result<(Vec<[f32; 39]>, f64, Option<String>)> {
    // silent: all samples within 1e-4 of one value (digital silence, or a DC offset alone)
    let silent = |(lo, hi): (f32, f32)| {
        (hi - lo < 2e-4).then(|| {
            let dc = if (hi + lo).abs() / 2.0 >= 1e-4 {
                format!(" (a constant {:.4}: a DC offset alone)", (hi + lo) / 2.0)
            } else {
                String::new()
            };
            Error::input(format!(
                "{name}: the recording is silent: there is no speech in it{dc}"
            ))
        })
    };
    let range = |r: (f32, f32), s: &f32| (r.0.min(*s), r.1.max(*s));
    match recording {
        Recording::Audio(audio) => {
            // a mono recording is read in place (an hour at 16 kHz is 230 MB of samples)
            let mono: std::borrow::Cow<[f32]> = if audio.channels == 1 {
                std::borrow::Cow::Borrowed(&audio.samples)
            } else {
                std::borrow::Cow::Owned(audio.mono())
            };
            if let Some(e) = silent(mono.iter().fold((f32::MAX, f32::MIN), range)) {
                return Err(e);
            }
            let clipped = audio.samples.iter().filter(|s| at_full_scale(**s)).count();
            let note = clipping_note(name, clipped as u64, audio.samples.len() as u64);
            Ok((
                front.features(&mono, audio.sample_rate),
                audio.duration(),
                note,
            ))
        }
        Recording::File(path) => {
            let mut stream = None;
            let mut mono = Vec::new();
            let mut span = (f32::MAX, f32::MIN);
            let (mut clipped, mut samples) = (0u64, 0u64);
            let info = oris_media::stream_audio(path, &mut |chunk, channels, rate| {
                clipped += chunk.iter().filter(|s| at_full_scale(**s)).count() as u64;
                samples += chunk.len() as u64;
                let s = stream.get_or_insert_with(|| front.feature_stream(rate));
                let ch = channels.max(1) as usize;
                mono.clear();
                mono.extend(
                    chunk
                        .chunks_exact(ch)
                        .map(|f| f.iter().sum::<f32>() / ch as f32),
                );
                span = mono.iter().fold(span, range);
                s.push(&mono);
                Ok(())
            })
            .map_err(|e| Error::input(e.to_string()))?;
            if let Some(e) = silent(span) {
                return Err(e);
            }
            let frames = stream.map(|s| s.finish()).unwrap_or_default();
            let note = clipping_note(name, clipped, samples);
            Ok((frames, info.frames as f64 / info.sample_rate as f64, note))
        }
    }
}

/// What [`prepare`] gives: the model's folder and the model, the recording's features and
/// its length, and what to say about the recording (clipping).
pub(crate) struct Prepared {
    pub dir: PathBuf,
    pub model: AcousticModel,
    pub frames: Vec<[f32; 39]>,
    pub duration: f64,
    pub notes: Vec<String>,
}

/// The model, found and loaded, the recording's features and its length (a silent recording
/// is an error: there is nothing to align or recognise).
pub(crate) fn prepare(
    recording: Recording,
    name: &str,
    options: &RecordingOptions,
) -> Result<Prepared> {
    let dir = find_model(options.model.as_deref())?;
    // a model that is there but unreadable (any of its files, feat.params and the phone
    // language model beside it too) is the input's fault (exit 2), with its file named
    let model = AcousticModel::load(&dir).map_err(|e| Error::input(e.to_string()))?;
    let bad_params = |e: oris_align::frontend::FrontEndError| {
        Error::input(format!("{}: {e}", dir.join("feat.params").display()))
    };
    let front = FrontEnd::new(&FeatParams::parse(&model.feat_params).map_err(bad_params)?)
        .map_err(bad_params)?;
    let (frames, duration, clipped) = features_of(&front, recording, name)?;
    Ok(Prepared {
        dir,
        model,
        frames,
        duration,
        notes: clipped.into_iter().collect(),
    })
}

pub use crate::recognition::recognise_recording;

/// Aligns `audio` to `words` (as [`words_of_text`] gives them) by the acoustic model; `name`
/// is for messages.
pub fn align_recording(
    recording: Recording,
    words: &[String],
    name: &str,
    options: &RecordingOptions,
) -> Result<AlignedSpeech> {
    if words.is_empty() {
        return Err(Error::input(format!(
            "{name}: the text has no words to align"
        )));
    }
    let p = prepare(recording, name, options)?;
    let mut aligned = align_frames(&p.dir, &p.model, &p.frames, p.duration, words, name)?;
    aligned.notes.splice(0..0, p.notes);
    Ok(aligned)
}

/// Aligns the features of a recording (`frames`, `duration` seconds) to `words` by `model`
/// (from `dir`); `name` is for messages.
pub(crate) fn align_frames(
    dir: &Path,
    model: &AcousticModel,
    frames: &[[f32; 39]],
    duration: f64,
    words: &[String],
    name: &str,
) -> Result<AlignedSpeech> {
    let lexicon = Lexicon::cmudict();
    let mut pron = Pronouncer::new(lexicon);
    let mut variants: Vec<Vec<String>> = Vec::with_capacity(words.len());
    let mut models = Vec::with_capacity(words.len());
    for (i, w) in words.iter().enumerate() {
        let at = format!("{name}: word {}", i + 1);
        let p = pron.pronunciations(w, &at)?;
        let mut ids = Vec::new();
        for v in &p {
            let mut phones = Vec::new();
            for sym in v.split_whitespace() {
                let base: String = sym.chars().filter(|c| c.is_ascii_alphabetic()).collect();
                let id = model
                    .mdef
                    .ci_phone(&base.to_ascii_uppercase())
                    .ok_or_else(|| {
                        Error::input(format!(
                            "{at}: '{w}': the acoustic model has no phone {base}"
                        ))
                    })?;
                phones.push(id);
            }
            ids.push(phones);
        }
        variants.push(p);
        models.push(WordModel {
            pronunciations: ids,
            repeat: hold(w),
        });
    }
    let a = align(model, frames, &models, &Options::default())
        .map_err(|e| Error::input(format!("{name}: {e}")))?;
    let mut notes = vec![format!(
        "{name}: {} words aligned over the acoustic model in {}",
        words.len(),
        dir.display()
    )];
    if !pron.through_g2p.is_empty() {
        notes.push(format!(
            "{} word{} not in the lexicon went through espeak-ng: {}",
            pron.through_g2p.len(),
            if pron.through_g2p.len() == 1 { "" } else { "s" },
            pron.through_g2p.join(", ")
        ));
    }
    Ok(timed(&a, words, &variants, duration, notes))
}

/// The filled pauses and how long their phones are held (`assets/alignment/filled_pauses.toml`).
const FILLED_PAUSES: &str = include_str!("../assets/alignment/filled_pauses.toml");

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct FilledPauses {
    repeat: usize,
    words: Vec<String>,
}

fn filled_pauses() -> &'static FilledPauses {
    static F: std::sync::OnceLock<FilledPauses> = std::sync::OnceLock::new();
    F.get_or_init(|| toml::from_str(FILLED_PAUSES).expect("the embedded filled_pauses.toml parses"))
}

/// How many HMMs in sequence each phone of `word` gets: the data file's `repeat` for a
/// filled pause ("uh", "um", ...: a hesitation held far longer than a word), else 1.
fn hold(word: &str) -> usize {
    let w: String = word
        .chars()
        .filter(|c| c.is_alphabetic())
        .collect::<String>()
        .to_lowercase();
    let f = filled_pauses();
    if f.words.contains(&w) {
        f.repeat.max(1)
    } else {
        1
    }
}

/// Consecutive phones of an aligner, consecutive silences (empty labels) joined into one,
/// the last ending at the audio's end.
pub(crate) fn gap_free(
    phones: impl Iterator<Item = AlignedPhone>,
    duration: f64,
) -> Vec<AlignedPhone> {
    let mut out: Vec<AlignedPhone> = Vec::new();
    for p in phones {
        match out.last_mut() {
            Some(prev) if p.label.is_empty() && prev.label.is_empty() => prev.end = p.end,
            _ => out.push(p),
        }
    }
    if let Some(last) = out.last_mut() {
        last.end = duration;
    }
    out
}

fn timed(
    a: &Alignment,
    words: &[String],
    variants: &[Vec<String>],
    duration: f64,
    notes: Vec<String>,
) -> AlignedSpeech {
    let at = |f: usize| Alignment::boundary_seconds(f, a.frames, duration);
    let phones = gap_free(
        a.phones.iter().map(|p| AlignedPhone {
            start: at(p.start),
            end: at(p.end),
            // the symbol of the pronunciation heard, with its stress; silences empty
            label: p.word.map_or(String::new(), |w| {
                variants[w.word][w.variant]
                    .split_whitespace()
                    .nth(w.position)
                    .unwrap_or("")
                    .to_string()
            }),
        }),
        duration,
    );
    let words = a
        .words
        .iter()
        .map(|w| AlignedWord {
            start: at(w.start),
            end: at(w.end),
            text: words[w.word].clone(),
            pronunciation: variants[w.word][w.variant].clone(),
            confidence: w.confidence,
        })
        .collect();
    AlignedSpeech {
        words,
        phones,
        duration,
        notes,
        alphabet: Alphabet::Arpabet,
    }
}

impl AlignedSpeech {
    /// Tiers `words` and `phones` (silences as empty intervals), for any transcript writer.
    pub fn transcript(&self, format: Format) -> Transcript {
        let mut t = Transcript::new(format);
        let words = self.words.iter().map(|w| (w.start, w.end, w.text.as_str()));
        t.tiers
            .push(crate::source::words_tier(words, self.duration));
        let mut p = Tier::new("phones", TierKind::Phones);
        for ph in &self.phones {
            p.segments
                .push(Segment::new(ph.start, ph.end, ph.label.clone()));
        }
        t.tiers.push(p);
        t
    }

    /// [`AlignedSpeech::transcript`] with a third tier, `confidence`: each word's interval
    /// labelled with its confidence (0..1, two decimals), and the pronunciation heard as a
    /// fourth, `pronunciation` (for the native JSON, which keeps any tier).
    pub fn transcript_with_confidence(&self, format: Format) -> Transcript {
        let mut t = self.transcript(format);
        let mut c = Tier::new("confidence", TierKind::Unknown);
        let mut p = Tier::new("pronunciation", TierKind::Unknown);
        for w in &self.words {
            c.segments
                .push(Segment::new(w.start, w.end, format!("{:.2}", w.confidence)));
            p.segments
                .push(Segment::new(w.start, w.end, w.pronunciation.clone()));
        }
        t.tiers.push(c);
        t.tiers.push(p);
        t
    }
}

impl Speech {
    /// A recording and the words said in it (the text and its name for messages): the words
    /// and phones timed by forced alignment; without the text, the phones recognised.
    pub fn from_recording(
        audio_path: &Path,
        text: Option<(&str, &str)>,
        options: &RecordingOptions,
    ) -> Result<(Speech, AlignedSpeech)> {
        let audio = oris_media::read_audio(audio_path).map_err(|e| Error::input(e.to_string()))?;
        let name = audio_path.display().to_string();
        let aligned = match text {
            Some((text, text_name)) => align_words(
                Recording::Audio(&audio),
                &words_to_align(text, text_name)?,
                &name,
                options,
            )?,
            None => recognise_recording(Recording::Audio(&audio), &name, options)?,
        };
        let labels: Vec<Label> = aligned
            .phones
            .iter()
            .enumerate()
            .map(|(i, p)| Label {
                start: p.start,
                end: p.end,
                text: p.label.clone(),
                location: format!("{name}: aligned phone {}", i + 1),
            })
            .collect();
        let (phones, alphabet) = resolve_phones(
            &labels,
            Some(aligned.alphabet),
            Alphabets::dectalk(),
            Inventory::dectalk(),
            Some(aligned.duration),
        )
        .map_err(|e| Error::Missing(format!("{name}: {e}")))?;
        let speech = Speech {
            phones,
            words: aligned
                .words
                .iter()
                .map(|w| Word {
                    start: w.start,
                    end: w.end,
                    text: w.text.clone(),
                })
                .collect(),
            duration: aligned.duration,
            alphabet,
            name: audio_path
                .file_name()
                .map_or(name.clone(), |n| n.to_string_lossy().into_owned()),
            notes: aligned.notes.clone(),
            audio: Some((audio, audio_path.to_path_buf())),
        };
        Ok((speech, aligned))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn filled_pauses_are_held_from_the_data_file_and_words_are_not() {
        assert_eq!(filled_pauses().repeat, 2);
        assert_eq!(hold("Um,"), 2);
        assert_eq!(hold("HMM"), 2);
        assert_eq!(hold("uh-huh"), 1); // "uhhuh" is a word, not a hesitation
        assert_eq!(hold("and"), 1);
        assert_eq!(hold("umbrella"), 1);
    }

    #[test]
    fn words_come_from_plain_text_and_from_word_labels() {
        assert_eq!(
            words_of_text("Bobby ripped, the ledger!  ", "t").unwrap(),
            ["Bobby", "ripped,", "the", "ledger!"]
        );
        // Audacity labels: start, end, label; silences left out
        let audacity =
            "0.065\t0.41\tBobby\n0.41\t0.66\tripped\n0.66\t0.74\tsil\n0.74\t1.12\tthe ledger\n";
        assert_eq!(
            words_of_text(audacity, "w.txt").unwrap(),
            ["Bobby", "ripped", "the", "ledger"]
        );
        // HTK word labels in 100 ns units
        let htk = "0 650000 sil\n650000 4100000 BOBBY\n4100000 6600000 RIPPED\n";
        assert_eq!(words_of_text(htk, "w.lab").unwrap(), ["BOBBY", "RIPPED"]);
        // a TextGrid's word tier, not its phones
        let tg = std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../tests/data/alignment/praatio-bobby.TextGrid"
        ))
        .unwrap();
        assert_eq!(
            words_of_text(&tg, "bobby.TextGrid").unwrap(),
            ["BOBBY", "RIPPED", "THE", "LEDGER"]
        );
        // markup that is not a word, and punctuation alone
        assert_eq!(
            words_of_text("well <sil> [noise] -- yes", "t").unwrap(),
            ["well", "yes"]
        );
        // plain text whose lines start with numbers is still plain text
        assert_eq!(
            words_of_text("10 20 people came\nand went", "t").unwrap(),
            ["10", "20", "people", "came", "and", "went"]
        );
    }

    #[test]
    fn a_transcript_that_does_not_parse_is_an_error_not_its_lines_as_words() {
        let reversed = "0.41\t0.06\tbobby\n0.66\t0.41\tripped\n";
        let e = words_of_text(reversed, "w.txt").unwrap_err().to_string();
        assert!(
            e.contains("w.txt:1") && e.contains("before its start"),
            "{e}"
        );
        let tg = "File type = \"ooTextFile\"\nObject class = \"TextGrid\"\nxmin = 0\nxmax = 1\n";
        let e = words_of_text(tg, "w.TextGrid").unwrap_err().to_string();
        assert!(e.contains("w.TextGrid"), "{e}");
        let e = words_of_text("hello\0world", "w.txt")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("w.txt: line 1, column 6: a NUL character"),
            "{e}"
        );
        let e = words_to_align("... !!", "w.txt").unwrap_err().to_string();
        assert_eq!(e, "w.txt: the text has no words to align");
    }
}
