//! Flite (Debian `flite`, BSD-style licence) as a [`Synthesizer`]: run as a program, the
//! text in a scratch file, the phones' end times from its `-psdur` output.

use super::{check_rate, run_to_wav, Synthesis, Synthesizer, TextInput};
use crate::error::{Error, Result};
use oris_speech::phoneme::Alphabet;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Flite (Debian `flite`, BSD-style licence), run as a program: `flite -voice V -psdur -t
/// TEXT -o out.wav` prints every phone with its end time (lower-case ARPAbet, `pau` for
/// silence). Voices kal, kal16, awb, rms, slt (the default).
pub struct Flite {
    program: PathBuf,
    /// The voices `flite -lv` lists, asked once when a voice is named.
    voices: std::sync::OnceLock<Vec<String>>,
}

/// Environment variable naming the flite executable.
pub const FLITE_ENV: &str = "ORIS_FLITE";

/// Flite's own speaking rate, in words per minute, that `--rate` is relative to.
pub const FLITE_WPM: f64 = 170.0;

impl Flite {
    /// Flite from `$ORIS_FLITE`, else `flite` on PATH; an error naming the package if
    /// neither is there.
    pub fn find() -> Result<Flite> {
        let program = oris_media::find_program(FLITE_ENV, "flite");
        program
            .map(|program| Flite {
                program,
                voices: Default::default(),
            })
            .ok_or_else(|| {
                Error::Missing(format!(
                    "flite was not found: install it (apt-get install {}) or set {FLITE_ENV}",
                    oris_media::package_of("flite")
                ))
            })
    }

    /// A voice flite has (`flite -lv`), or a voice file (`.flitevox`) that exists: flite
    /// itself speaks with kal, exit 0, for any name it does not know.
    fn check_voice(&self, voice: &str) -> Result<()> {
        let voices = self.voices.get_or_init(|| {
            Command::new(&self.program)
                .arg("-lv")
                .output()
                .map(|o| {
                    let text = String::from_utf8_lossy(&o.stdout).into_owned();
                    let list = text.split_once(':').map_or(text.as_str(), |(_, l)| l);
                    list.split_whitespace().map(str::to_string).collect()
                })
                .unwrap_or_default()
        });
        // a flite that lists nothing is not second-guessed
        if voices.is_empty() || voices.iter().any(|v| v == voice) || Path::new(voice).is_file() {
            return Ok(());
        }
        Err(Error::input(format!(
            "flite: unknown voice '{voice}' (flite has {}; or give a .flitevox file)",
            voices.join(", ")
        )))
    }
}

/// Parse flite's `-psdur` output: `phone:end phone:end ...` (seconds).
pub fn parse_psdur(text: &str) -> Result<Vec<(String, f64)>> {
    text.split_whitespace()
        .map(|item| {
            let (p, t) = item
                .rsplit_once(':')
                .ok_or_else(|| Error::Input(format!("flite printed '{item}', not phone:time")))?;
            let t: f64 = t
                .parse()
                .ok()
                .filter(|t: &f64| t.is_finite() && *t >= 0.0)
                .ok_or_else(|| Error::Input(format!("flite printed '{item}': bad time")))?;
            Ok((p.to_string(), t))
        })
        .collect()
}

impl Synthesizer for Flite {
    fn name(&self) -> &str {
        "flite"
    }

    fn synthesize(
        &self,
        text: &str,
        voice: Option<&str>,
        rate_wpm: Option<f64>,
    ) -> Result<Synthesis> {
        if let Some(v) = voice {
            self.check_voice(v)?;
        }
        let mut cmd = Command::new(&self.program);
        cmd.args(["-voice", voice.unwrap_or("slt"), "-psdur"]);
        if let Some(r) = rate_wpm {
            check_rate(r)?;
            cmd.args(["--setf", &format!("duration_stretch={:.4}", FLITE_WPM / r)]);
        }
        let (out, audio) = run_to_wav(cmd, &self.program, "-o", TextInput::File("-f", text))?;
        let Some(audio) = audio else {
            let why = String::from_utf8_lossy(&out.stderr).trim().to_string();
            return Err(
                if why.contains("not a known voice") || why.contains("voice") {
                    Error::input(format!(
                        "flite: unknown voice '{}' (kal, kal16, awb, rms, slt): {why}",
                        voice.unwrap_or("slt")
                    ))
                } else {
                    Error::Missing(format!("flite failed: {why}"))
                },
            );
        };
        let ends = parse_psdur(&String::from_utf8_lossy(&out.stdout))?;
        let mut phones = Vec::with_capacity(ends.len());
        let mut t = 0.0;
        for (p, end) in ends {
            let end = end.max(t);
            phones.push((t, end, p));
            t = end;
        }
        // flite prints milliseconds, and the wave it writes can stop a few milliseconds into
        // the closing pause: the audio decides where the last phone (that pause) ends
        let d = audio.duration();
        while phones.len() > 1 && phones.last().is_some_and(|p| p.0 >= d && p.2 == "pau") {
            phones.pop();
        }
        if let Some(last) = phones.last_mut() {
            if (last.1 - d).abs() <= 0.0015 || (last.2 == "pau" && last.1 > d) {
                last.1 = d;
            }
        }
        Ok(Synthesis {
            audio,
            phones,
            alphabet: Alphabet::Arpabet,
            words: Vec::new(),
        })
    }
}
