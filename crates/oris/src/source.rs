//! Speech sources: timed phones, with the audio they were spoken in when there is one.
//!
//! Contract: every source (a transcription today; text and recordings later) yields a
//! [`Speech`]: gap-free phones over `0..duration` in the phoneme inventory's codes, the
//! alphabet they were read in, a name for messages, and optionally the audio. Nothing
//! downstream knows which source it came from. This is the one place where a transcription
//! becomes phones.

use crate::error::{Error, Result};
use oris_media::Audio;
use oris_speech::phoneme::{Alphabet, Alphabets, Inventory};
use oris_speech::speech::{resolve_phones, Label, Phone};
use std::path::{Path, PathBuf};

/// The transcription shipped with oris: the paper's "one five zero zero six" (native JSON).
pub const DEMO_TRANSCRIPT: &str = include_str!("../assets/demo_one_five_zero_zero_six.json");

/// How to read a transcription; `None` everywhere detects from the content.
#[derive(Clone, Debug, Default)]
pub struct TranscriptOptions {
    /// The format by name (see oris-transcript's README), instead of detecting it.
    pub format: Option<String>,
    /// The phone alphabet, instead of the one the file declares or that is detected.
    pub alphabet: Option<Alphabet>,
    /// The utterance's length in seconds (default: the audio's, else the last label's end).
    pub duration: Option<f64>,
}

/// Phones with times, and the audio when there is one.
#[derive(Clone, Debug)]
pub struct Speech {
    /// Gap-free phones over `0..duration`, inventory codes ("_" is silence).
    pub phones: Vec<Phone>,
    /// Seconds.
    pub duration: f64,
    /// The alphabet the labels were read in.
    pub alphabet: Alphabet,
    /// What the speech came from, for messages and titles ("bobby.TextGrid").
    pub name: String,
    /// The decoded audio, and the file it came from (muxed into videos).
    pub audio: Option<(Audio, PathBuf)>,
}

impl Speech {
    /// Read a transcription file, with its audio if given (the audio sets the duration).
    pub fn from_transcript_file(
        path: &Path,
        audio: Option<&Path>,
        options: &TranscriptOptions,
    ) -> Result<Speech> {
        let bytes = std::fs::read(path)
            .map_err(|e| Error::input(format!("{}: cannot read: {e}", path.display())))?;
        Speech::from_transcript(&bytes, &path.display().to_string(), audio, options)
    }

    /// The paper's example, from the embedded transcription.
    pub fn demo(audio: Option<&Path>, options: &TranscriptOptions) -> Result<Speech> {
        Speech::from_transcript(
            DEMO_TRANSCRIPT.as_bytes(),
            "<embedded demo: one five zero zero six>",
            audio,
            options,
        )
    }

    /// Read a transcription's bytes (`name` is used in messages), with its audio if given.
    pub fn from_transcript(
        bytes: &[u8],
        name: &str,
        audio: Option<&Path>,
        options: &TranscriptOptions,
    ) -> Result<Speech> {
        let audio = match audio {
            Some(p) => Some((
                oris_media::read_audio(p).map_err(|e| Error::input(e.to_string()))?,
                p.to_path_buf(),
            )),
            None => None,
        };
        let (labels, hint, end) = labels_of(bytes, name, options.format.as_deref())?;
        let duration = match (&audio, options.duration) {
            (Some((au, _)), _) => au.duration(),
            (None, Some(d)) if d.is_finite() && d > 0.0 => d,
            (None, Some(d)) => {
                return Err(Error::input(format!("--duration {d} must be positive")))
            }
            (None, None) => end,
        };
        let (phones, alphabet) = resolve_phones(
            &labels,
            options.alphabet.or(hint),
            Alphabets::dectalk(),
            Inventory::dectalk(),
            Some(duration),
        )
        .map_err(|e| Error::input(e.to_string()))?;
        Ok(Speech {
            phones,
            duration,
            alphabet,
            name: name.to_string(),
            audio,
        })
    }

    /// The audio file, if there is one.
    pub fn audio_path(&self) -> Option<&Path> {
        self.audio.as_ref().map(|(_, p)| p.as_path())
    }
}

/// A transcription's phone tier as labels, the alphabet it implies, and its end (seconds).
pub fn labels_of(
    bytes: &[u8],
    name: &str,
    format: Option<&str>,
) -> Result<(Vec<Label>, Option<Alphabet>, f64)> {
    let mut opts = oris_transcript::ParseOptions::default();
    if let Some(f) = format {
        opts.format = Some(
            oris_transcript::Format::from_name(f)
                .ok_or_else(|| Error::input(format!("unknown --format '{f}'")))?,
        );
    }
    let t = oris_transcript::parse(bytes, name, &opts).map_err(|e| Error::input(e.to_string()))?;
    let tier = t
        .phone_tier()
        .ok_or_else(|| Error::input(format!("{name}: no phone tier found")))?;
    let hint = match tier.kind {
        oris_transcript::TierKind::MouthShapes => Some(Alphabet::Rhubarb),
        _ => t.alphabet.as_deref().and_then(|a| a.parse().ok()),
    };
    let end = tier.segments.iter().map(|s| s.end).fold(0.0, f64::max);
    let labels = tier
        .segments
        .iter()
        .map(|s| Label {
            start: s.start,
            end: s.end,
            text: s.label.clone(),
            location: format!("{name}:{}", s.line),
        })
        .collect();
    Ok((labels, hint, end))
}
