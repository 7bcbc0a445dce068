//! Hostile audio and text for `oris align` and `oris animate --audio` (2026-12-16): a
//! transcript given as the words that does not parse, texts without words or with a NUL,
//! audio that is a FIFO or a device, WAV headers that lie, a DC offset alone. Each is
//! refused with exit 2, a message naming the file (and the line where there is one), and no
//! output written. The inputs are made here, in a temporary folder.

mod common;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn repo(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(rel)
}

fn err(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// `oris args`, stopped (and the test failed) if it has not finished after 30 s: a run
/// that waits for a FIFO's writer would otherwise hang the test.
fn run(args: &[&str]) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_oris"))
        .args(args)
        .env_remove("ORIS_ACOUSTIC_MODEL")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > Duration::from_secs(30) {
            child.kill().unwrap();
            panic!("oris {args:?} still running after 30 s");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

/// Exit 2, no panic, every needle in the message, and `out` not written.
fn refused(o: &Output, needles: &[&str], out: &Path) {
    let e = err(o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(!e.contains("panicked"), "{e}");
    for n in needles {
        assert!(e.contains(n), "'{n}' not in: {e}");
    }
    assert!(!out.exists(), "{} was written: {e}", out.display());
}

/// `text` given as `--text` with `audio` is refused with `want` by `oris align` (writing
/// `dir/align_out`) and by `oris animate --curves` alike, neither writing its output.
fn refused_by_align_and_animate(dir: &Path, audio: &str, text: &Path, align_out: &str, want: &str) {
    let t = text.to_str().unwrap();
    let out = dir.join(align_out);
    let o = run(&["align", audio, "--text", t, "-o", out.to_str().unwrap()]);
    refused(&o, &[want], &out);
    let out = dir.join("c.json");
    let o = run(&[
        "animate",
        "--audio",
        audio,
        "--text",
        t,
        "--curves",
        out.to_str().unwrap(),
    ]);
    refused(&o, &[want], &out);
}

/// A 16 kHz mono 16-bit WAV of `samples` (-1..1).
fn wav(path: &Path, samples: &[f32]) {
    let mut b = common::wav_header(16_000, 1, 16, samples.len() as u32 * 2);
    b.extend(
        samples
            .iter()
            .flat_map(|s| ((s * 32767.0) as i16).to_le_bytes()),
    );
    std::fs::write(path, b).unwrap();
}

/// One second of quiet noise: audio that decodes, so the text is what is refused.
fn noise(path: &Path) {
    let s: Vec<f32> = (0..16_000u32)
        .map(|i| ((i.wrapping_mul(2654435761) >> 16) as f32 / 65536.0 - 0.5) * 0.2)
        .collect();
    wav(path, &s);
}

const WORDS_TG: &str = "File type = \"ooTextFile\"\nObject class = \"TextGrid\"\n\nxmin = 0\nxmax = 1\ntiers? <exists>\nsize = 1\nitem []:\n    item [1]:\n        class = \"IntervalTier\"\n        name = \"words\"\n        xmin = 0\n        xmax = 1\n        intervals: size = 3\n        intervals [1]:\n            xmin = 0\n            xmax = 0.4\n            text = \"bobby\"\n        intervals [2]:\n            xmin = 0.4\n            xmax = 0.7\n            text = \"ripped\"\n        intervals [3]:\n            xmin = 0.7\n            xmax = 1\n            text = \"ledger\"\n";

#[test]
fn a_transcript_given_as_the_words_that_does_not_parse_is_refused_with_its_line() {
    let dir = tempfile::tempdir().unwrap();
    let audio = dir.path().join("noise.wav");
    noise(&audio);
    let a = audio.to_str().unwrap();
    // each used to fall back to the file's raw lines as words ("File", "type", "=", ...),
    // and a TextGrid whose interval count was too small was aligned to its first word
    // alone, exit 0
    let cases = [
        (
            "reversed.TextGrid",
            WORDS_TG.replacen(
                "xmin = 0.4\n            xmax = 0.7",
                "xmin = 0.7\n            xmax = 0.4",
                1,
            ),
            "reversed.TextGrid:21: interval 2 of tier \"words\": xmax 0.4 is less than xmin 0.7",
        ),
        (
            "few.TextGrid",
            WORDS_TG.replacen("intervals: size = 3", "intervals: size = 1", 1),
            "few.TextGrid:20: the file goes on past the end of the 1 tier it announces",
        ),
        (
            "no_tiers.TextGrid",
            WORDS_TG.replacen("size = 1", "size = 0", 1),
            "no_tiers.TextGrid:10: the file goes on past the end of the 0 tiers",
        ),
        (
            "cut.TextGrid",
            WORDS_TG[..WORDS_TG.find("text = \"ripped\"").unwrap()].to_string(),
            "cut.TextGrid:22: the file ends where the text of interval 2",
        ),
        (
            "phones.TextGrid",
            WORDS_TG.replacen("name = \"words\"", "name = \"phones\"", 1),
            "phones.TextGrid: no tier of words to align (its tiers: \"phones\")",
        ),
        (
            "reversed.txt",
            "0.41\t0.06\tbobby\n0.66\t0.41\tripped\n".to_string(),
            "reversed.txt:1: segment \"bobby\" in tier \"labels\" ends at 0.06 s, before its start",
        ),
        (
            "reversed.lab",
            "4100000 600000 bobby\n6600000 4100000 ripped\n".to_string(),
            "reversed.lab:1: end time 0.06 s is before start time 0.41 s",
        ),
    ];
    for (name, text, want) in cases {
        let path = dir.path().join(name);
        std::fs::write(&path, text).unwrap();
        // refused before the model is looked for: the same with or without it
        refused_by_align_and_animate(dir.path(), a, &path, "a.TextGrid", want);
    }
    // a tier named for its speaker holds the words, and plain text whose lines start with
    // numbers is plain text
    if common::have_model() {
        for (name, text) in [
            (
                "speaker.TextGrid",
                WORDS_TG.replacen("name = \"words\"", "name = \"Mary\"", 1),
            ),
            ("numbers.txt", "10 20 people came\nand went\n".to_string()),
        ] {
            let path = dir.path().join(name);
            std::fs::write(&path, text).unwrap();
            let out = dir.path().join("ok.json");
            let o = run(&[
                "align",
                a,
                "--text",
                path.to_str().unwrap(),
                "-o",
                out.to_str().unwrap(),
            ]);
            assert!(o.status.success(), "{name}: {}", err(&o));
            std::fs::remove_file(&out).unwrap();
        }
    }
}

#[test]
fn a_text_without_words_or_with_a_nul_is_refused_naming_the_text() {
    let dir = tempfile::tempdir().unwrap();
    let audio = dir.path().join("noise.wav");
    noise(&audio);
    let a = audio.to_str().unwrap();
    let mut utf16 = vec![0xFF, 0xFE];
    utf16.extend("hello there".encode_utf16().flat_map(u16::to_le_bytes));
    // these named the recording ("noise.wav: the text has no words to align"), or sent the
    // NUL to espeak-ng ("nul byte found in provided data")
    for (name, bytes, want) in [
        (
            "punctuation.txt",
            b"... !!! -- ?".to_vec(),
            "punctuation.txt: the text has no words to align",
        ),
        (
            "emoji.txt",
            "😀 🎉 👍🏽".as_bytes().to_vec(),
            "emoji.txt: the text has no words to align",
        ),
        (
            "nul.txt",
            b"hello\0world there".to_vec(),
            "nul.txt: line 1, column 6: a NUL character",
        ),
        (
            "utf16.txt",
            utf16,
            "utf16.txt: not UTF-8 text (byte 0): it is UTF-16",
        ),
    ] {
        let path = dir.path().join(name);
        std::fs::write(&path, bytes).unwrap();
        refused_by_align_and_animate(dir.path(), a, &path, "a.lab", want);
    }
    let out = dir.path().join("a.json");
    for (text, want) in [
        ("?!", "--text: the text has no words to align"),
        (
            "hello\u{1}world",
            "--text: line 1, column 6: the control character U+0001",
        ),
    ] {
        refused(
            &run(&["align", a, "--text", text, "-o", out.to_str().unwrap()]),
            &[want],
            &out,
        );
    }
}

#[cfg(unix)]
#[test]
fn audio_or_text_that_is_a_fifo_or_a_device_is_refused_not_waited_for() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("speech.wav");
    let made = Command::new("mkfifo").arg(&fifo).status();
    if !made.is_ok_and(|s| s.success()) {
        eprintln!("mkfifo is not here; FIFO inputs not tried");
        return;
    }
    let f = fifo.to_str().unwrap();
    let audio = dir.path().join("noise.wav");
    noise(&audio);
    let out = dir.path().join("c.json");
    let c = out.to_str().unwrap();
    // a FIFO no one writes to: oris waited for ever, and SIGTERM did not stop it; /dev/zero
    // was read by animate until the memory ran out
    for (args, want) in [
        (vec!["align", f, "--text", "hello", "-o", c], "a FIFO"),
        (
            vec!["animate", "--audio", f, "--text", "hello", "--curves", c],
            "a FIFO",
        ),
        (
            vec![
                "animate",
                "--audio",
                "/dev/zero",
                "--text",
                "hello",
                "--curves",
                c,
            ],
            "a device",
        ),
        (
            vec!["align", "/dev/null", "--text", "hello", "-o", c],
            "a device",
        ),
    ] {
        let o = run(&args);
        refused(
            &o,
            &[
                &format!("not a regular file ({want}"),
                "oris reads audio from files",
            ],
            &out,
        );
    }
    // a FIFO as the text was aligned as the word "speech.wav"
    let o = run(&["align", audio.to_str().unwrap(), "--text", f, "-o", c]);
    refused(&o, &[f, "a FIFO (named pipe), not a file"], &out);
}

#[test]
fn wav_headers_that_lie_are_refused_with_the_reason() {
    let dir = tempfile::tempdir().unwrap();
    let mut short_fmt =
        b"RIFF\x24\x00\x00\x00WAVEfmt \x04\x00\x00\x00\x01\x00\x01\x00data".to_vec();
    short_fmt.extend(3200u32.to_le_bytes());
    short_fmt.extend(vec![0u8; 3200]);
    // block align 0 (bytes 32-33 of the header)
    let mut no_block = common::wav_header(16_000, 1, 16, 3200);
    no_block[32] = 0;
    no_block.extend(vec![1u8; 3200]);
    for (name, bytes, want) in [
        // the rate was read from the next chunk's bytes: "a sample rate of 1635017060 Hz"
        (
            "short_fmt.wav",
            short_fmt,
            "short_fmt.wav: cannot decode: its 'fmt ' chunk has 4 bytes, too few for a WAV format",
        ),
        // "0 of 0 packets are corrupt and the stream ends in error"
        (
            "no_block.wav",
            no_block,
            "no_block.wav: cannot decode: the stream ends in error before any audio",
        ),
    ] {
        let path = dir.path().join(name);
        std::fs::write(&path, bytes).unwrap();
        let out = dir.path().join("c.json");
        let o = run(&[
            "animate",
            "-t",
            repo("data/speech/bobby_phones.TextGrid").to_str().unwrap(),
            "-a",
            path.to_str().unwrap(),
            "--curves",
            out.to_str().unwrap(),
        ]);
        refused(&o, &[want], &out);
    }
}

#[test]
fn a_dc_offset_alone_is_refused_as_silent() {
    if !common::have_model() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let dc = dir.path().join("dc.wav");
    wav(&dc, &[0.3; 16_000]);
    let out = dir.path().join("dc.TextGrid");
    // aligned before, exit 0, every word at confidence 0.00
    for args in [
        vec![
            "align",
            dc.to_str().unwrap(),
            "--text",
            "hello there",
            "-o",
            out.to_str().unwrap(),
        ],
        vec!["align", dc.to_str().unwrap(), "-o", out.to_str().unwrap()],
    ] {
        refused(
            &run(&args),
            &[
                "dc.wav: the recording is silent",
                "(a constant 0.3000: a DC offset alone)",
            ],
            &out,
        );
    }
}

#[test]
fn an_output_that_is_a_folder_is_refused_before_the_alignment() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.TextGrid");
    std::fs::create_dir(&out).unwrap();
    let audio = repo("tests/data/alignment/mfa-michael.wav");
    // a model folder that is not there: were the alignment run first, that would be the error
    let o = run(&[
        "align",
        audio.to_str().unwrap(),
        "--text",
        "montreal forced aligner",
        "--model",
        dir.path().join("no-model").to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    let e = err(&o);
    // exit 1, as an output in a folder that does not exist: it cannot be written
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(
        e.contains("out.TextGrid: cannot write: a folder of this name is there"),
        "{e}"
    );
    assert!(out.is_dir() && std::fs::read_dir(&out).unwrap().next().is_none());
}
