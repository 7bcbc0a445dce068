//! espeak-ng as the grapheme-to-phoneme converter for words the lexicon lacks and for
//! languages other than English. It is a program found at run time (`ORIS_ESPEAK`, else
//! `espeak-ng` on PATH; GPL-3.0, never linked, so oris stays MIT/Apache): `espeak-ng -q
//! --ipa -v VOICE -- WORD` prints the word's IPA, which the IPA alphabet reads.

use oris_speech::pronounce::G2p;
use std::collections::HashMap;
use std::path::PathBuf;
use std::process::Command;
use std::sync::Mutex;

/// BCP-47 language (or ISO 639-3, as language identification gives) to espeak-ng voice.
const VOICES: [(&str, &str); 24] = [
    ("en", "en-us"),
    ("eng", "en-us"),
    ("en-us", "en-us"),
    ("en-gb", "en-gb"),
    ("de", "de"),
    ("deu", "de"),
    ("fr", "fr"),
    ("fra", "fr"),
    ("es", "es"),
    ("spa", "es"),
    ("it", "it"),
    ("ita", "it"),
    ("pt", "pt"),
    ("por", "pt"),
    ("nl", "nl"),
    ("nld", "nl"),
    ("ru", "ru"),
    ("rus", "ru"),
    ("zh", "cmn"),
    ("cmn", "cmn"),
    ("ja", "ja"),
    ("jpn", "ja"),
    ("vi", "vi"),
    ("vie", "vi"),
];

/// The espeak-ng voice for a language tag ("en-US" -> "en-us", "zh" -> "cmn"); unknown
/// tags are passed on in lower case (espeak-ng names most voices by their ISO code).
pub fn voice_for(language: &str) -> String {
    let l = language.trim().to_lowercase().replace('_', "-");
    VOICES
        .iter()
        .find(|(k, _)| *k == l)
        .or_else(|| {
            let primary = l.split('-').next().unwrap_or("");
            VOICES.iter().find(|(k, _)| *k == primary)
        })
        .map_or(l.clone(), |(_, v)| v.to_string())
}

/// espeak-ng, found.
pub struct Espeak {
    program: PathBuf,
    cache: Mutex<HashMap<(String, String), Vec<String>>>,
}

impl Espeak {
    /// espeak-ng if it is installed.
    pub fn find() -> Option<Espeak> {
        oris_media::find_espeak().map(|program| Espeak {
            program,
            cache: Mutex::new(HashMap::new()),
        })
    }
}

impl G2p for Espeak {
    fn phones(&self, word: &str, language: &str) -> Result<Vec<String>, String> {
        let voice = voice_for(language);
        let key = (word.to_string(), voice.clone());
        if let Some(hit) = self.cache.lock().ok().and_then(|c| c.get(&key).cloned()) {
            return Ok(hit);
        }
        let out = Command::new(&self.program)
            .args(["-q", "--ipa", "-v", &voice, "--", word])
            .output()
            .map_err(|e| format!("cannot run {}: {e}", self.program.display()))?;
        if !out.status.success() {
            return Err(format!(
                "{} -v {voice} failed: {}",
                self.program.display(),
                String::from_utf8_lossy(&out.stderr).trim()
            ));
        }
        let ipa: Vec<String> = String::from_utf8_lossy(&out.stdout)
            .split_whitespace()
            .map(str::to_string)
            .collect();
        if ipa.is_empty() {
            return Err(format!("espeak-ng gave no phones for '{word}' ({voice})"));
        }
        if let Ok(mut c) = self.cache.lock() {
            c.insert(key, ipa.clone());
        }
        Ok(ipa)
    }

    fn alphabet(&self) -> &'static str {
        "ipa"
    }
}
