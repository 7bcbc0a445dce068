//! Runs the oris-espeak program (needs libespeak-ng and espeak-ng-data installed).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};

use serde_json::Value;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_oris-espeak"))
}

/// A scratch folder of its own (tests run in parallel), removed when dropped.
struct Scratch(PathBuf);

impl Scratch {
    fn new() -> Scratch {
        static NEXT: AtomicUsize = AtomicUsize::new(0);
        let n = NEXT.fetch_add(1, Ordering::Relaxed);
        let dir = std::env::temp_dir().join(format!("oris-espeak-test-{}-{n}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        Scratch(dir)
    }
    fn path(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The WAV's sample rate and 16-bit samples, read chunk by chunk.
fn read_wav(path: &Path) -> (u32, Vec<i16>) {
    let b = std::fs::read(path).unwrap();
    assert_eq!(&b[0..4], b"RIFF");
    assert_eq!(&b[8..12], b"WAVE");
    assert_eq!(
        u32::from_le_bytes(b[4..8].try_into().unwrap()) as usize,
        b.len() - 8,
        "RIFF size"
    );
    let mut i = 12;
    let mut rate = None;
    while i + 8 <= b.len() {
        let id = &b[i..i + 4];
        let len = u32::from_le_bytes(b[i + 4..i + 8].try_into().unwrap()) as usize;
        let body = &b[i + 8..i + 8 + len];
        match id {
            b"fmt " => {
                assert_eq!(u16::from_le_bytes([body[0], body[1]]), 1, "PCM");
                assert_eq!(u16::from_le_bytes([body[2], body[3]]), 1, "mono");
                assert_eq!(u16::from_le_bytes([body[14], body[15]]), 16, "16-bit");
                rate = Some(u32::from_le_bytes(body[4..8].try_into().unwrap()));
            }
            b"data" => {
                let s = body
                    .chunks_exact(2)
                    .map(|c| i16::from_le_bytes([c[0], c[1]]))
                    .collect();
                return (rate.expect("fmt before data"), s);
            }
            _ => {}
        }
        i += 8 + len + (len & 1);
    }
    panic!("no data chunk in {}", path.display());
}

/// Runs oris-espeak, checks the JSON against the WAV and returns the JSON.
fn speak(voice: &str, ipa: bool, text: &str) -> Value {
    let dir = Scratch::new();
    let wav = dir.path("out.wav");
    let mut c = bin();
    c.args(["--voice", voice, "--wav"]).arg(&wav);
    if ipa {
        c.arg("--ipa");
    }
    let o = c.args(["--", text]).output().unwrap();
    assert!(o.status.success(), "oris-espeak failed: {}", stderr(&o));
    let j: Value = serde_json::from_slice(&o.stdout).expect("stdout is one JSON object");

    let n = j["samples"].as_u64().unwrap() as usize;
    let rate = j["sample_rate"].as_u64().unwrap() as u32;
    assert_eq!(rate, 22050);
    assert_eq!(j["voice"], voice);
    let (wav_rate, samples) = read_wav(&wav);
    assert_eq!(wav_rate, rate);
    assert_eq!(
        samples.len(),
        n,
        "the WAV's data chunk holds `samples` samples"
    );
    assert!(n > rate as usize / 4, "at least a quarter second of speech");
    assert!(
        samples.iter().any(|&s| s.unsigned_abs() > 1000),
        "not silent"
    );

    let ph = j["phonemes"].as_array().unwrap();
    assert!(ph.len() >= 6, "{ph:?}");
    let mut prev = 0;
    for (k, p) in ph.iter().enumerate() {
        let (s, e) = (p["start"].as_u64().unwrap(), p["end"].as_u64().unwrap());
        assert!(s >= prev, "starts are non-decreasing: {ph:?}");
        assert!(e >= s);
        match ph.get(k + 1) {
            Some(next) => assert_eq!(
                e,
                next["start"].as_u64().unwrap(),
                "ends where the next starts"
            ),
            None => assert_eq!(e as usize, n, "the last phoneme ends at `samples`"),
        }
        assert!(p["name"].is_string());
        assert_eq!(
            p.get("espeak").is_some(),
            ipa,
            "espeak's own names come with --ipa"
        );
        prev = s;
    }

    let words = j["words"].as_array().unwrap();
    assert_eq!(words.len(), text.split_whitespace().count(), "{words:?}");
    assert_eq!(words[0]["text_position"], 1);
    let second = text.find(' ').unwrap() + 2; // 1-based character offset of the second word
    assert_eq!(words[1]["text_position"].as_u64().unwrap() as usize, second);
    for w in words {
        assert!(w["start"].as_u64().unwrap() as usize <= n);
        assert!(w["length"].as_u64().unwrap() > 0);
    }
    j
}

fn names(j: &Value, key: &str) -> Vec<String> {
    j["phonemes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p[key].as_str().unwrap().to_string())
        .collect()
}

#[test]
fn hello_world_in_american_english() {
    let j = speak("en-us", false, "hello world");
    let n = names(&j, "name");
    println!("en-us espeak names: {n:?}");
    for want in ["h", "l", "w"] {
        assert!(n.iter().any(|p| p.starts_with(want)), "{want} in {n:?}");
    }
    assert!(n.last().unwrap().starts_with('_'), "ends on a pause: {n:?}");
}

#[test]
fn guten_morgen_in_german() {
    let j = speak("de", false, "Guten Morgen");
    let n = names(&j, "name");
    println!("de espeak names: {n:?}");
    for want in ["g", "m", "n"] {
        assert!(n.iter().any(|p| p == want), "{want} in {n:?}");
    }
}

#[test]
fn ipa_names() {
    let en = speak("en-us", true, "hello world");
    let de = speak("de", true, "Guten Morgen");
    for (voice, j) in [("en-us", &en), ("de", &de)] {
        let ipa = names(j, "name");
        let own = names(j, "espeak");
        println!("{voice} IPA names: {ipa:?}");
        println!("{voice} espeak names: {own:?}");
        // espeak-ng 1.51 gives pauses an empty IPA name; their own names start with '_'.
        for (i, o) in ipa.iter().zip(&own) {
            assert_eq!(i.is_empty(), o.starts_with('_'), "{i:?} / {o:?}");
        }
    }
    let ipa = names(&en, "name");
    for want in ["h", "l", "w"] {
        assert!(ipa.iter().any(|p| p == want), "{want} in {ipa:?}");
    }
    // The IPA run and the plain run time the phonemes the same.
    let plain = speak("en-us", false, "hello world");
    assert_eq!(
        plain["phonemes"].as_array().unwrap().len(),
        en["phonemes"].as_array().unwrap().len()
    );
    assert_eq!(plain["samples"], en["samples"]);
    assert_eq!(names(&plain, "name"), names(&en, "espeak"));
}

#[test]
fn text_from_stdin() {
    let dir = Scratch::new();
    let wav = dir.path("stdin.wav");
    let mut child = bin()
        .args(["--rate", "220", "--wav"])
        .arg(&wav)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all("hello world\n".as_bytes())
        .unwrap();
    let o = child.wait_with_output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let j: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(j["voice"], "en-us", "the default voice");
    assert_eq!(j["words"].as_array().unwrap().len(), 2);
    assert_eq!(
        read_wav(&wav).1.len() as u64,
        j["samples"].as_u64().unwrap()
    );
}

#[test]
fn bad_voice_and_arguments_exit_2() {
    let dir = Scratch::new();
    let wav = dir.path("bad.wav");
    let cases: &[&[&str]] = &[
        &["--voice", "no-such-voice", "--wav", "W", "hello"],
        &["--rate", "5", "--wav", "W", "hello"],
        &["--rate", "fast", "--wav", "W", "hello"],
        &["--bogus", "--wav", "W", "hello"],
        &["hello"],                 // no --wav
        &["--wav", "W", "--", " "], // nothing to say
        &["--wav"],
    ];
    for args in cases {
        let args: Vec<String> = args
            .iter()
            .map(|a| {
                if *a == "W" {
                    wav.display().to_string()
                } else {
                    a.to_string()
                }
            })
            .collect();
        let o = bin().args(&args).stdin(Stdio::null()).output().unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(o.stdout.is_empty(), "{args:?}");
        assert!(
            stderr(&o).starts_with("oris-espeak: "),
            "{args:?}: {}",
            stderr(&o)
        );
        assert!(!wav.exists(), "{args:?} wrote a WAV");
    }
}

#[test]
fn unwritable_wav_exits_1() {
    let o = bin()
        .args(["--wav", "/nonexistent-dir/x.wav", "hello"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
}
