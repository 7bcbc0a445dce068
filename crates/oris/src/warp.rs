//! Recorded speech in any language as a speech source: the recording aligned to its text by
//! dynamic time warping against a synthesis of the text, as aeneas does.
//!
//! Contract: [`align_by_synthesis`] takes decoded audio, the words that were said (plain
//! text, or a word-level transcript, as [`words_of_text`] reads them) and their language;
//! a [`Synthesizer`] (espeak-ng through its helper for every language it speaks) says the
//! words, and both the synthesis and the recording become cepstra with the front end of
//! [`oris_align::frontend`] (the en-us model's settings: 25 mel filters 130-6800 Hz, DCT,
//! lifter 22, 10 ms frames). The leading and trailing silence of each is found by its
//! energy and left out (as aeneas does; those silences are mapped onto each other
//! linearly); the speech between is warped ([`oris_align::dtw`]) on the cepstra c1..c12
//! and c0 at weight [`C0_WEIGHT`], each less its utterance's mean, by cosine distance (as
//! aeneas measures), in a band around the scaled diagonal that is doubled until the best
//! path stays inside it. Every phone boundary the synthesizer reported is carried through
//! the warp into the recording's time (to 10 ms). The words are placed on the
//! synthesizer's phones by the rule [`Speech::from_text`](crate::Speech::from_text) uses,
//! with the phone count of each word taken from a second synthesis that says the words one
//! by one, separated by commas (so the counts are the synthesizer's own, in any language);
//! when that synthesis does not split into as many stretches as the text has words,
//! CMUdict's counts are used and a note says so. Phones keep the synthesizer's alphabet
//! (IPA for espeak-ng), silences are empty labels, the phones cover the whole recording,
//! and each word's `pronunciation` is its synthesized phones, space-separated (not ARPAbet).
//!
//! A word's confidence is `1 - d`, clamped to 0..1, where `d` is the mean cosine distance
//! (one minus the cosine of the angle: 0 for the same spectral shape, 1 for unrelated)
//! between the matched synthesis and recording frames (the warped features above) along
//! the path over the word's synthesis frames. It is an absolute scale, not relative to the
//! utterance, so a recording that is not of the text scores low throughout; on the English
//! references of docs/alignment.md words average 0.4 to 0.5.
//!
//! No acoustic model is needed, so this works for every language the synthesizer speaks;
//! it is coarser than the HMM aligner of [`crate::recording`] for English (see
//! docs/alignment.md, "Other languages: dynamic time warping").

use crate::recording::{gap_free, words_of_text, AlignedPhone, AlignedSpeech, AlignedWord};
use crate::synth::{place_words, Synthesis, Synthesizer};
use crate::{Error, Result};
use oris_align::dtw::{self, cepstral_features, Distance, DtwError, Warp};
use oris_align::frontend::{resample, FeatParams, FrontEnd, N_CEP};
use oris_media::Audio;
use oris_speech::pronounce::{normalise, Lexicon};
use oris_speech::speech::Label;

/// Seconds between feature frames.
pub const FRAME_SECONDS: f64 = 0.01;

/// The weight of c0 (the log energy, mean-normalised) beside c1..c12 in the warped frames
/// (chosen on the references of docs/alignment.md: 0 and 1 did worse).
pub const C0_WEIGHT: f32 = 0.5;

/// Where speech starts and ends: the first and last frame whose c0 is above this share of
/// the way from the utterance's 10th to its 90th percentile of c0 (chosen like
/// [`C0_WEIGHT`]).
pub const SPEECH_THRESHOLD: f32 = 0.4;

/// How to warp.
#[derive(Clone, Debug, PartialEq)]
pub struct WarpOptions {
    /// The first band's half-width in seconds around the scaled diagonal (it is doubled
    /// while the best path touches its edge, up to the whole recording or
    /// [`dtw::MAX_CELLS`]).
    pub band_seconds: f64,
    /// The frames' distance.
    pub distance: Distance,
}

impl Default for WarpOptions {
    fn default() -> WarpOptions {
        WarpOptions {
            band_seconds: 5.0,
            distance: Distance::Cosine,
        }
    }
}

/// The en-us model's `feat.params` (Debian's `pocketsphinx-en-us`, BSD), as the model
/// ships it: the warp needs no model installed, but its cepstra are the aligner's.
const EN_US_FEAT_PARAMS: &str = include_str!("../assets/alignment/en-us-feat.params");

/// The front end's parameters: sphinxbase's defaults with the en-us model's filter bank,
/// transform and lifter (its `feat.params`, read as the aligner reads the model's), batch
/// CMN.
pub fn feat_params() -> FeatParams {
    FeatParams::parse(EN_US_FEAT_PARAMS).expect("the embedded en-us feat.params parses")
}

/// 13 cepstra per 10 ms frame of samples in [-1, 1] at `rate` Hz (before any CMN).
fn cepstra(front: &FrontEnd, samples: &[f32], rate: u32) -> Vec<[f32; N_CEP]> {
    let scaled: Vec<f32> = samples.iter().map(|&x| x * 32768.0).collect();
    let model_rate = front.params().sample_rate.round() as u32;
    let at_rate = if rate == model_rate {
        scaled
    } else {
        resample(&scaled, rate, model_rate)
    };
    front.cepstra(&at_rate)
}

/// Warps `a` onto `b`, widening the band while the path touches its edge.
fn warp_widening(
    a: &[[f32; 13]],
    b: &[[f32; 13]],
    options: &WarpOptions,
    name: &str,
) -> Result<Warp> {
    let mut band = ((options.band_seconds / FRAME_SECONDS).round() as usize).max(1);
    let whole = a.len().max(b.len());
    loop {
        match dtw::dtw(a, b, band, options.distance) {
            Ok(w) => return Ok(w),
            Err(DtwError::BandTooNarrow { .. }) if band < whole => band = (band * 2).min(whole),
            Err(e) => return Err(Error::input(format!("{name}: {e}"))),
        }
    }
}

/// Speech phones of a synthesis, grouped at its pauses: the phone count of each stretch.
fn stretches(s: &Synthesis) -> Vec<Vec<String>> {
    let mut out: Vec<Vec<String>> = vec![Vec::new()];
    for (_, _, p) in &s.phones {
        if is_pause(p) {
            if !out.last().is_some_and(|g| g.is_empty()) {
                out.push(Vec::new());
            }
        } else {
            out.last_mut().expect("one group").push(p.clone());
        }
    }
    if out.last().is_some_and(|g| g.is_empty()) {
        out.pop();
    }
    out
}

fn is_pause(p: &str) -> bool {
    matches!(p, "pau" | "_" | "")
}

/// Aligns `audio` to `text` (plain words or a word-level transcript) in `language` (BCP-47
/// or ISO 639-3; it picks espeak-ng's voice) by dynamic time warping against `synth`'s
/// speech of it; `name` is for messages. See the module's contract.
pub fn align_by_synthesis(
    audio: &Audio,
    text: &str,
    language: &str,
    synth: &dyn Synthesizer,
    name: &str,
) -> Result<AlignedSpeech> {
    align_by_synthesis_with(audio, text, language, synth, name, &WarpOptions::default())
}

/// [`align_by_synthesis`] with the band and distance chosen.
pub fn align_by_synthesis_with(
    audio: &Audio,
    text: &str,
    language: &str,
    synth: &dyn Synthesizer,
    name: &str,
    options: &WarpOptions,
) -> Result<AlignedSpeech> {
    let words = words_of_text(text, name)?;
    if words.is_empty() {
        return Err(Error::input(format!(
            "{name}: the text has no words to align"
        )));
    }
    let duration = audio.duration();
    let mono = audio.mono();
    if mono.iter().all(|&s| s.abs() < 1e-4) {
        return Err(Error::input(format!(
            "{name}: the recording is silent: there is no speech to align the words to"
        )));
    }
    let voice = (synth.name() == "espeak-ng").then(|| crate::espeak::voice_for(language));
    let spoken = words.join(" ");
    let s = synth.synthesize(&spoken, voice.as_deref(), None)?;
    let front = FrontEnd::new(&feat_params()).map_err(|e| Error::Missing(e.to_string()))?;
    let ca = cepstra(&front, &s.audio.mono(), s.audio.sample_rate);
    let cb = cepstra(&front, &mono, audio.sample_rate);
    let (n, m) = (ca.len(), cb.len());
    // the speech of each, its leading and trailing silence left out (as aeneas does); those
    // silences are mapped onto each other linearly
    let (a0, a1) = speech_span(&ca);
    let (b0, b1) = speech_span(&cb);
    // the recording's own pauses (PAUSE_FRAMES or longer) are left out of the warp: the
    // synthesis has nothing to match them, and the warp would stretch a word over them
    let kept = without_pauses(&cb, b0, b1);
    let a = cepstral_features(&ca[a0..a1], C0_WEIGHT);
    let b = cepstral_features(&kept.iter().map(|&i| cb[i]).collect::<Vec<_>>(), C0_WEIGHT);
    let w = warp_widening(&a, &b, options, name)?;
    let inner = w.boundaries();
    // a boundary of the warp (an index into the kept frames) in the recording's frames: a
    // start at the kept frame after it, an end just after the kept frame before it, so that
    // a pause left out falls between the phones around it
    let start_of = |j: usize| kept.get(j).copied().unwrap_or(b1);
    let end_of = |j: usize| if j == 0 { b0 } else { kept[j - 1] + 1 };
    let map = |k: usize, inside: &dyn Fn(usize) -> usize| -> usize {
        if k <= a0 {
            (k * b0).checked_div(a0).unwrap_or(b0)
        } else if k <= a1 {
            inside(inner[k - a0])
        } else {
            b1 + (k - a1) * (m - b1) / (n - a1)
        }
    };
    let starts: Vec<usize> = (0..=n).map(|k| map(k, &start_of)).collect();
    let ends: Vec<usize> = (0..=n).map(|k| map(k, &end_of)).collect();
    // a time of the synthesis to its frame boundary, and a frame boundary of the recording
    // to its time
    let frame_of = |t: f64| ((t / FRAME_SECONDS).round().max(0.0) as usize).min(n);
    // (seconds as the aligner writes them: 0.35, not 0.35000000000000003)
    let seconds = |f: usize| oris_align::align::Alignment::boundary_seconds(f, m, duration);
    let at_start = |t: f64| seconds(starts[frame_of(t)]);
    let at_end = |t: f64| seconds(ends[frame_of(t)]);

    // phones, in the recording's time, silences empty (a gap is silence), then gap-free
    // over 0..duration as the aligner's; a phone warped onto no time is left out
    let mut spans: Vec<AlignedPhone> = Vec::new();
    let mut t = 0.0;
    for (ps, pe, label) in &s.phones {
        let (start, end) = (at_start(*ps).max(t), at_end(*pe).max(t));
        if start > t {
            spans.push(AlignedPhone {
                start: t,
                end: start,
                label: String::new(),
            });
        }
        let label = if is_pause(label) {
            String::new()
        } else {
            label.clone()
        };
        spans.push(AlignedPhone { start, end, label });
        t = end.max(t);
    }
    if t < duration {
        spans.push(AlignedPhone {
            start: t,
            end: duration,
            label: String::new(),
        });
    }
    let dropped = spans
        .iter()
        .filter(|p| p.end <= p.start && !p.label.is_empty())
        .count();
    let phones = gap_free(spans.into_iter().filter(|p| p.end > p.start), duration);

    // words: on the synthesis's phones, counted by the synthesizer saying them one by one
    let labels: Vec<Label> = s
        .phones
        .iter()
        .enumerate()
        .map(|(i, (a, b, p))| Label {
            start: *a,
            end: *b,
            text: if is_pause(p) { "_".into() } else { p.clone() },
            location: format!("{} phone {}", synth.name(), i + 1),
        })
        .collect();
    let mut notes = vec![format!(
        "{name}: {} words aligned by dynamic time warping against {}'s speech of them{} ({:.2} s), band {:.1} s",
        words.len(),
        synth.name(),
        voice.as_ref().map_or(String::new(), |v| format!(" (voice {v})")),
        s.audio.duration(),
        w.band as f64 * FRAME_SECONDS,
    )];
    // words: where the synthesizer timed every one of them (espeak-ng's word events), on
    // those times; else on its phones, counted by the synthesizer saying the words one by one
    let timed = crate::synth::words_at(&s.words, &labels);
    let placed = if timed.len() == words.len() {
        timed
    } else {
        if !s.words.is_empty() {
            notes.push(format!(
                "{} timed {} of the {} words: words placed by counting their phones",
                synth.name(),
                timed.len(),
                words.len()
            ));
        }
        let written: Vec<String> = words
            .iter()
            .map(|w| {
                w.trim_matches(|c: char| !c.is_alphanumeric() && c != '\'')
                    .to_string()
            })
            .collect();
        let one_by_one = synth.synthesize(&written.join(", "), voice.as_deref(), None)?;
        let groups = stretches(&one_by_one);
        let own;
        let lexicon = if groups.len() == words.len() {
            let mut l = Lexicon::default();
            let entries: String = written
                .iter()
                .zip(&groups)
                .filter(|(w, _)| !normalise(w).is_empty())
                .map(|(w, g)| format!("{} {}\n", normalise(w), g.join(" ")))
                .collect();
            l.add(&entries, "<synthesis word by word>")
                .map_err(|e| Error::Missing(format!("{name}: {e}")))?;
            own = l;
            &own
        } else {
            notes.push(format!(
                    "{}'s speech of the words one by one had {} stretches for {} words: words placed by CMUdict's phone counts",
                    synth.name(),
                    groups.len(),
                    words.len()
                ));
            Lexicon::cmudict()
        };
        place_words(&spoken, &labels, lexicon)
    };
    let aligned_words = placed
        .iter()
        .map(|pw| {
            let (k0, k1) = (frame_of(pw.start), frame_of(pw.end));
            let pronunciation = s
                .phones
                .iter()
                .filter(|(a, b, p)| *a >= pw.start - 1e-9 && *b <= pw.end + 1e-9 && !is_pause(p))
                .map(|(_, _, p)| p.as_str())
                .collect::<Vec<_>>()
                .join(" ");
            let d = cosine_along(
                &w,
                &a,
                &b,
                k0.saturating_sub(a0)..k1.max(k0 + 1).saturating_sub(a0),
                options.distance,
            );
            AlignedWord {
                start: at_start(pw.start),
                end: at_end(pw.end).max(at_start(pw.start)),
                text: pw.text.clone(),
                pronunciation,
                confidence: (1.0 - d).clamp(0.0, 1.0) as f32,
            }
        })
        .collect::<Vec<_>>();
    if aligned_words.len() < words.len() {
        notes.push(format!(
            "{} of {} words found no phones of the synthesis and are left out",
            words.len() - aligned_words.len(),
            words.len()
        ));
    }
    if dropped > 0 {
        notes.push(format!(
            "{dropped} synthesized phones warped onto no time of the recording and are left out"
        ));
    }
    Ok(AlignedSpeech {
        words: aligned_words,
        phones,
        duration,
        notes,
        alphabet: oris_speech::phoneme::Alphabet::Ipa,
    })
}

/// The c0 above which a frame is speech: [`SPEECH_THRESHOLD`] of the way from the 10th to
/// the 90th percentile of c0.
fn speech_threshold(c: &[[f32; N_CEP]]) -> f32 {
    let mut e: Vec<f32> = c.iter().map(|x| x[0]).collect();
    e.sort_by(f32::total_cmp);
    let q = |p: f64| e[((e.len() - 1) as f64 * p).round() as usize];
    q(0.1) + SPEECH_THRESHOLD * (q(0.9) - q(0.1))
}

/// Pauses this long (frames below the speech threshold) are left out of the warp: 250 ms.
pub const PAUSE_FRAMES: usize = 25;

/// The frames of `b0..b1` without the pauses of [`PAUSE_FRAMES`] or more inside it (three
/// frames kept at each edge of a pause, as at the ends of the speech).
fn without_pauses(c: &[[f32; N_CEP]], b0: usize, b1: usize) -> Vec<usize> {
    if b1 <= b0 {
        return Vec::new();
    }
    let threshold = speech_threshold(c);
    let mut kept = Vec::with_capacity(b1 - b0);
    let mut i = b0;
    while i < b1 {
        if c[i][0] > threshold {
            kept.push(i);
            i += 1;
            continue;
        }
        let mut j = i;
        while j < b1 && c[j][0] <= threshold {
            j += 1;
        }
        if j - i >= PAUSE_FRAMES && i > b0 && j < b1 {
            kept.extend(i..i + 3);
            kept.extend(j - 3..j);
        } else {
            kept.extend(i..j);
        }
        i = j;
    }
    kept
}

/// The mean cosine distance of the matched frames along the path over synthesis frames
/// `range` (1 when the range has none): the warp's own distances when it warped by
/// `distance` cosine, else computed.
fn cosine_along(
    w: &Warp,
    a: &[[f32; 13]],
    b: &[[f32; 13]],
    range: std::ops::Range<usize>,
    distance: Distance,
) -> f64 {
    let d = if distance == Distance::Cosine {
        w.mean_distance(range)
    } else {
        let d: Vec<f64> = w
            .path
            .iter()
            .filter(|(i, _)| range.contains(i))
            .map(|&(i, j)| Distance::Cosine.between(&a[i], &b[j]) as f64)
            .collect();
        d.iter().sum::<f64>() / d.len() as f64
    };
    if d.is_nan() {
        1.0
    } else {
        d
    }
}

/// The frames from the first to the last of speech (by c0, the log energy: above
/// [`SPEECH_THRESHOLD`] of the way from its 10th to its 90th percentile), three frames of margin either side.
fn speech_span(c: &[[f32; N_CEP]]) -> (usize, usize) {
    if c.is_empty() {
        return (0, 0);
    }
    let threshold = speech_threshold(c);
    let first = c.iter().position(|x| x[0] > threshold).unwrap_or(0);
    let last = c
        .iter()
        .rposition(|x| x[0] > threshold)
        .unwrap_or(c.len() - 1);
    (first.saturating_sub(3), (last + 4).min(c.len()))
}
