//! espeak-ng as a [`Synthesizer`], through the GPL-3.0 helper program `oris-espeak`
//! (helpers/oris-espeak): the text on its standard input, phoneme times from the library's
//! events, IPA names mapped to the inventory's.

use super::{check_rate, run_to_wav, Synthesis, Synthesizer, TextInput};
use crate::error::{Error, Result};
use oris_speech::phoneme::{Alphabet, Alphabets};
use std::path::PathBuf;
use std::process::Command;

/// espeak-ng through the GPL-3.0 helper program `oris-espeak` (helpers/oris-espeak, which
/// links libespeak-ng; oris only ever runs it): every language espeak-ng speaks, phoneme
/// times from the library's phoneme events, IPA names.
pub struct EspeakSynth {
    program: PathBuf,
}

/// Environment variable naming the `oris-espeak` helper.
pub const ESPEAK_HELPER_ENV: &str = "ORIS_ESPEAK_HELPER";

impl EspeakSynth {
    /// The helper from `$ORIS_ESPEAK_HELPER`, else `oris-espeak` beside this program or on
    /// PATH; an error saying how to build it if none is there.
    pub fn find() -> Result<EspeakSynth> {
        // beside this program (where a release build can put both), else as the lookup says
        let beside = std::env::current_exe()
            .ok()
            .and_then(|e| e.parent().map(|d| d.join("oris-espeak")))
            .filter(|p| p.is_file() && std::env::var_os(ESPEAK_HELPER_ENV).is_none());
        beside
            .or_else(|| oris_media::find_program(ESPEAK_HELPER_ENV, "oris-espeak"))
            .map(|program| EspeakSynth { program })
            .ok_or_else(|| {
                Error::Missing(format!(
                    "the espeak-ng helper oris-espeak was not found: install espeak-ng's library \
                     (apt-get install libespeak-ng-dev) and build it (cargo build --release \
                     --manifest-path helpers/oris-espeak/Cargo.toml), then put it on PATH or set \
                     {ESPEAK_HELPER_ENV}"
                ))
            })
    }
}

/// The helper's report (see helpers/oris-espeak).
#[derive(serde::Deserialize)]
struct EspeakReport {
    sample_rate: u32,
    samples: u64,
    phonemes: Vec<EspeakPhoneme>,
    #[serde(default)]
    words: Vec<EspeakWord>,
}

#[derive(serde::Deserialize)]
struct EspeakWord {
    start: u64,
    /// 1-based character offset into the text (the helper also prints a `length`, which
    /// leaves out clitics and is not used).
    text_position: usize,
}

#[derive(serde::Deserialize)]
struct EspeakPhoneme {
    name: String,
    start: u64,
    end: u64,
    #[serde(default)]
    espeak: Option<String>,
}

impl Synthesizer for EspeakSynth {
    fn name(&self) -> &str {
        "espeak-ng"
    }

    fn synthesize(
        &self,
        text: &str,
        voice: Option<&str>,
        rate_wpm: Option<f64>,
    ) -> Result<Synthesis> {
        let mut cmd = Command::new(&self.program);
        cmd.args(["--voice", voice.unwrap_or("en-us"), "--ipa"]);
        if let Some(r) = rate_wpm {
            check_rate(r)?;
            cmd.args(["--rate", &format!("{}", r.round())]);
        }
        let (out, audio) = run_to_wav(cmd, &self.program, "--wav", TextInput::Stdin(text))?;
        match out.status.code() {
            Some(0) => {}
            Some(2) => {
                return Err(Error::input(format!(
                    "espeak-ng: {}",
                    String::from_utf8_lossy(&out.stderr).trim()
                )))
            }
            _ => {
                return Err(Error::Missing(format!(
                    "espeak-ng failed: {}",
                    String::from_utf8_lossy(&out.stderr).trim()
                )))
            }
        }
        let report: EspeakReport = serde_json::from_slice(&out.stdout)
            .map_err(|e| Error::Missing(format!("oris-espeak printed no report: {e}")))?;
        let audio = audio.ok_or_else(|| Error::Missing("oris-espeak wrote no WAV".into()))?;
        let rate = report.sample_rate as f64;
        let alphabets = Alphabets::dectalk();
        let mut phones = Vec::with_capacity(report.phonemes.len());
        for p in &report.phonemes {
            if p.end <= p.start {
                continue;
            }
            // pauses have no IPA name: espeak's own `_:` `_!` `_|` are short pauses
            let name = if p.name.is_empty() {
                match p.espeak.as_deref() {
                    Some(e) if e.starts_with('_') && e.len() > 1 => "pau".to_string(),
                    _ => String::new(),
                }
            } else {
                ipa_known(alphabets, &p.name)
            };
            phones.push((p.start as f64 / rate, p.end as f64 / rate, name));
        }
        if report.samples as usize * audio.channels as usize != audio.samples.len() {
            return Err(Error::Missing(format!(
                "oris-espeak reported {} samples but wrote {}",
                report.samples,
                audio.samples.len()
            )));
        }
        // each event names the word of the text it starts in (espeak-ng's own lengths leave
        // out a clitic: "there's" is 5 long); a word it says as several ("27") is one word.
        // Spans of the text's words: (first char, end char, the word).
        let mut spans: Vec<(usize, usize, &str)> = Vec::new();
        let mut open: Option<(usize, usize)> = None; // (char index, byte offset) of a word's start
        let mut n_chars = 0usize;
        for (k, (byte, c)) in text.char_indices().enumerate() {
            match (c.is_whitespace(), open) {
                (false, None) => open = Some((k, byte)),
                (true, Some((ck, cb))) => {
                    spans.push((ck, k, &text[cb..byte]));
                    open = None;
                }
                _ => {}
            }
            n_chars = k + 1;
        }
        if let Some((ck, cb)) = open {
            spans.push((ck, n_chars, &text[cb..]));
        }
        let mut words: Vec<(f64, String)> = Vec::new();
        let mut last_span = usize::MAX;
        for w in &report.words {
            let Some(pos) = w.text_position.checked_sub(1) else {
                continue;
            };
            let Some(k) = spans.iter().position(|&(a, b, _)| a <= pos && pos < b) else {
                continue;
            };
            if k == last_span {
                continue;
            }
            last_span = k;
            let word = spans[k]
                .2
                .trim_matches(|c: char| !c.is_alphanumeric() && c != '\'');
            if !word.is_empty() {
                words.push((w.start as f64 / rate, word.to_string()));
            }
        }
        Ok(Synthesis {
            audio,
            phones,
            alphabet: Alphabet::Ipa,
            words,
        })
    }
}

/// An IPA name with the marks the IPA table does not know left out (tones, rare
/// diacritics), so that every language espeak-ng speaks reaches a viseme; `pau` (read as a
/// pause) when nothing is left.
fn ipa_known(alphabets: &Alphabets, name: &str) -> String {
    if alphabets.resolve(Alphabet::Ipa, name).is_ok() {
        return name.to_string();
    }
    let kept: String = name
        .chars()
        .filter(|c| alphabets.resolve(Alphabet::Ipa, &c.to_string()).is_ok())
        .collect();
    if kept.is_empty() || alphabets.resolve(Alphabet::Ipa, &kept).is_err() {
        "pau".to_string()
    } else {
        kept
    }
}
