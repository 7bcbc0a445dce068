//! `oris align` and `oris animate --audio --text` on real recordings with independent
//! reference alignments (tests/data/alignment: the Montreal Forced Aligner's and praatIO's
//! test data, MFA alignments), and what happens without the acoustic model, on silence, on
//! too little audio and on the wrong text. They need Debian's `pocketsphinx-en-us`; without
//! it they say SKIPPED, unless ORIS_REQUIRE_SPHINX_MODEL=1 (CI), where they fail.

mod common;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// What the run said on stderr.
fn err(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn tmp(name: &str) -> PathBuf {
    common::scratch("align", name)
}

fn repo(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(rel)
}

fn oris(args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_oris"));
    c.args(args).env_remove("ORIS_ACOUSTIC_MODEL");
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().unwrap()
}

/// How many reference phones `oris align --reference` matched (its "matched N" report).
fn matched_phones(o: &Output) -> usize {
    String::from_utf8_lossy(&o.stdout)
        .split("matched ")
        .nth(1)
        .and_then(|t| t.split_whitespace().next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no 'matched N' in: {}", String::from_utf8_lossy(&o.stdout)))
}

/// The numbers `--reference` prints: (median ms, p90 ms, % within 20 ms, % of p/b/m onsets within 40 ms).
fn agreement(o: &Output) -> (f64, f64, f64, f64) {
    agreement_of(&String::from_utf8_lossy(&o.stdout))
}

/// The same numbers from one line of the report.
fn agreement_of(s: &str) -> (f64, f64, f64, f64) {
    let num = |after: &str| -> f64 {
        let i = s
            .find(after)
            .unwrap_or_else(|| panic!("no '{after}' in {s}"))
            + after.len();
        s[i..]
            .trim_start()
            .split(|c: char| !(c.is_ascii_digit() || c == '.'))
            .next()
            .unwrap()
            .parse()
            .unwrap()
    };
    (
        num("median"),
        num("p90"),
        num("within 20 ms"),
        num("within 40 ms"),
    )
}

/// `oris align` of a reference recording with `extra` options, written to `out` and scored
/// against the recording's reference TextGrid; it must succeed.
fn align_scored(name: &str, extra: &[&str], out: &Path) -> Output {
    let wav = repo(&format!("tests/data/alignment/{name}.wav"));
    let reference = repo(&format!("tests/data/alignment/{name}.TextGrid"));
    let mut args = vec!["align", wav.to_str().unwrap()];
    args.extend_from_slice(extra);
    args.extend([
        "-o",
        out.to_str().unwrap(),
        "--reference",
        reference.to_str().unwrap(),
    ]);
    let o = oris(&args, &[]);
    assert!(o.status.success(), "{name}: {}", err(&o));
    o
}

/// A reference recording aligned to its own reference's words.
fn align(name: &str) -> Output {
    let reference = repo(&format!("tests/data/alignment/{name}.TextGrid"));
    let out = tmp(&format!("{name}.TextGrid"));
    align_scored(name, &["--text", reference.to_str().unwrap()], &out)
}

#[test]
fn real_recordings_align_within_a_frame_of_the_reference() {
    if !common::have_model() {
        return;
    }
    // 26.7 s of conversational speech: the targets, met
    let (median, p90, within20, bilabials) = agreement(&align("mfa-acoustic_corpus"));
    assert!(median <= 10.0, "median {median} ms");
    assert!(p90 <= 30.0, "p90 {p90} ms");
    // 86.0% before the speaker's feature spread was normalised (oris_align::spread)
    assert!(within20 >= 87.0, "{within20}% within 20 ms");
    assert!(
        bilabials >= 98.0,
        "{bilabials}% of p/b/m onsets within 40 ms"
    );
    // every other recording aligns (pocketsphinx 5 fails on cold_corpus), each within
    // a little of what it reached (docs/alignment.md's table; the two long cold ones are
    // the next test's): the worst median, p90 (ms), share within 20 ms and share of p/b/m
    // onsets within 40 ms (%)
    for (name, at_most_median, at_most_p90, at_least_20, at_least_pbm) in [
        // with the speaker's feature spread normalised (oris_align::spread); before it
        // bobby 18.1 / 32.4 / 71.4 / 66.7, mary 23.7 / 52.6 / 45.5 / 100, promo-mary1
        // 15.0 / 45.0 / 56.7 / 50, im_twelve 17.0 / 71.1 / 62.5 / 100 (the one file it
        // made worse: one boundary of 24)
        ("mfa-michael", 10.0, 40.0, 88.0, 100.0),
        ("praatio-bobby", 11.5, 33.0, 78.0, 66.0),
        ("praatio-mary", 15.5, 44.5, 54.0, 100.0),
        ("promo-mary1", 15.5, 37.0, 56.0, 50.0),
        ("phonlab-im_twelve", 19.0, 71.5, 58.0, 100.0),
    ] {
        let (median, p90, within20, bilabials) = agreement(&align(name));
        assert!(median <= at_most_median, "{name}: median {median} ms");
        assert!(p90 <= at_most_p90, "{name}: p90 {p90} ms");
        assert!(within20 >= at_least_20, "{name}: {within20}% within 20 ms");
        assert!(
            bilabials >= at_least_pbm,
            "{name}: {bilabials}% of p/b/m onsets within 40 ms"
        );
    }
    // the TextGrid has both tiers, ARPAbet with stress, the words in order
    let tg = std::fs::read_to_string(tmp("praatio-bobby.TextGrid")).unwrap();
    assert!(tg.contains("name = \"words\"") && tg.contains("name = \"phones\""));
    let labels: Vec<&str> = tg
        .lines()
        .filter_map(|l| l.trim().strip_prefix("text = \""))
        .map(|l| l.trim_end_matches('"'))
        .filter(|l| !l.is_empty())
        .collect();
    assert_eq!(&labels[..4], ["BOBBY", "RIPPED", "THE", "LEDGER"]);
    assert_eq!(&labels[4..8], ["B", "AA1", "B", "IY0"]);
}

#[test]
fn conversational_recordings_keep_their_filled_pauses_and_loud_frames_out_of_silence() {
    if !common::have_model() {
        return;
    }
    // a speaker with a cold, "uh" and "um" held for hundreds of ms: before filled pauses
    // were held and silence cost at loud frames, mfa-cold_corpus had p90 180 ms and 67.1%
    // within 20 ms, mfa-cold_corpus3 78.3%, the p/b/m onsets of cold_corpus 72.7%; before
    // the speaker's feature spread was normalised (oris_align::spread) cold_corpus had p90
    // 160 ms and 71.4%, cold_corpus3 79.5%
    let (_, p90, within20, bilabials) = agreement(&align("mfa-cold_corpus"));
    assert!(p90 <= 70.0, "mfa-cold_corpus: p90 {p90} ms");
    assert!(
        within20 >= 78.5,
        "mfa-cold_corpus: {within20}% within 20 ms"
    );
    // "one" (MFA: 16.94-17.09 s) was put 2.76 s late, after the pause and its "uh",
    // before the spread was normalised
    let words = tier(&tmp("mfa-cold_corpus.TextGrid"), "words");
    let one: Vec<f64> = words
        .iter()
        .filter(|w| w.2.eq_ignore_ascii_case("one"))
        .map(|w| w.0)
        .collect();
    assert!(
        one.iter().any(|t| (t - 16.94).abs() <= 0.06)
            && !one.iter().any(|t| (17.1..19.6).contains(t)),
        "mfa-cold_corpus: \"one\" starts at {one:?}, not 16.94 s"
    );
    assert!(
        bilabials >= 80.0,
        "mfa-cold_corpus: {bilabials}% of p/b/m onsets"
    );
    // the closure of "p" in "probably", twice heard as a pause, is the p's again (it was
    // 78.6% of p/b/m onsets before oris_align::closure, 79.0% within 20 ms)
    let (_, p90, within20, bilabials) = agreement(&align("mfa-cold_corpus3"));
    assert!(p90 <= 60.0, "mfa-cold_corpus3: p90 {p90} ms");
    assert!(
        within20 >= 81.0,
        "mfa-cold_corpus3: {within20}% within 20 ms"
    );
    assert!(
        bilabials >= 92.0,
        "mfa-cold_corpus3: {bilabials}% of p/b/m onsets"
    );
}

/// The ten reference recordings of tests/data/alignment (docs/alignment.md's table).
const REFERENCES: [&str; 10] = [
    "mfa-acoustic_corpus",
    "mfa-cold_corpus",
    "mfa-cold_corpus3",
    "mfa-michael",
    "praatio-bobby",
    "praatio-mary",
    "promo-mary1",
    "phonlab-im_twelve",
    "phonlab-two_plus_two",
    "phonlab-three_plus_five",
];

#[test]
fn the_ten_references_pooled() {
    if !common::have_model() {
        return;
    }
    // every recording aligned (to its own file name, as the other tests may be writing
    // theirs), then `oris agreement` pools their errors
    let mut pairs: Vec<String> = Vec::new();
    for name in REFERENCES {
        let wav = repo(&format!("tests/data/alignment/{name}.wav"));
        let reference = repo(&format!("tests/data/alignment/{name}.TextGrid"));
        let out = tmp(&format!("pooled-{name}.TextGrid"));
        let (w, r, h) = (
            wav.to_str().unwrap(),
            reference.to_str().unwrap(),
            out.to_str().unwrap(),
        );
        let o = oris(&["align", w, "--text", r, "-o", h, "-q"], &[]);
        assert!(o.status.success(), "{name}: {}", err(&o));
        pairs.extend([r.to_string(), h.to_string()]);
    }
    let args: Vec<&str> = std::iter::once("agreement")
        .chain(pairs.iter().map(String::as_str))
        .collect();
    let o = oris(&args, &[]);
    assert!(o.status.success(), "{}", err(&o));
    let pooled = String::from_utf8_lossy(&o.stdout)
        .lines()
        .find(|l| l.starts_with("pooled"))
        .unwrap_or_else(|| panic!("no pooled line: {}", String::from_utf8_lossy(&o.stdout)))
        .to_string();
    let (median, p90, within20, bilabials) = agreement_of(&pooled);
    // measured over the ten: 10 / 50 ms, 80.8% within 20 ms, 88.0% of the 50 p/b/m onsets
    // (over the first eight, before the speaker's feature spread was normalised
    // (oris_align::spread): 10 / 70 ms, 77.6%, 89.6% of 48; the targets: 10 / 30 /
    // 85% / 98%)
    assert!(median <= 10.0, "pooled median {median} ms");
    assert!(p90 <= 50.0, "pooled p90 {p90} ms");
    assert!(within20 >= 80.5, "pooled: {within20}% within 20 ms");
    assert!(bilabials >= 87.9, "pooled: {bilabials}% of p/b/m onsets");
}

#[test]
fn every_output_format_and_the_same_bytes_twice() {
    if !common::have_model() {
        return;
    }
    let wav = repo("tests/data/alignment/praatio-bobby.wav");
    let w = wav.to_str().unwrap();
    for ext in ["TextGrid", "json", "lab"] {
        let a = tmp(&format!("a.{ext}"));
        let b = tmp(&format!("b.{ext}"));
        for p in [&a, &b] {
            let o = oris(
                &[
                    "align",
                    w,
                    "--text",
                    "Bobby ripped the ledger",
                    "-o",
                    p.to_str().unwrap(),
                    "-q",
                ],
                &[],
            );
            assert!(o.status.success(), "{}", err(&o));
        }
        assert_eq!(
            std::fs::read(&a).unwrap(),
            std::fs::read(&b).unwrap(),
            "{ext}"
        );
    }
    // HTK: 100 ns units; the vowel of "Bobby" starts within two frames of the reference's
    // 0.09 s (the 65 ms of silence before it and the closure of the B are one silence to
    // the model, so the B starts at 0)
    let lab = std::fs::read_to_string(tmp("a.lab")).unwrap();
    let first = lab.lines().find(|l| l.ends_with(" AA1")).unwrap();
    let start: i64 = first.split_whitespace().next().unwrap().parse().unwrap();
    assert!(
        (700_000..=1_100_000).contains(&start),
        "AA1 starts at {start}"
    );
    let o = oris(
        &[
            "align",
            w,
            "--text",
            "x",
            "-o",
            tmp("a.txt").to_str().unwrap(),
        ],
        &[],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(err(&o).contains(".TextGrid, .json or .lab"));
}

#[test]
fn without_the_model_the_message_names_the_package() {
    let wav = repo("tests/data/alignment/praatio-bobby.wav");
    let o = oris(
        &[
            "align",
            wav.to_str().unwrap(),
            "--text",
            "Bobby ripped the ledger",
            "-o",
            tmp("none.TextGrid").to_str().unwrap(),
        ],
        &[("ORIS_ACOUSTIC_MODEL", "/nonexistent/model")],
    );
    assert_eq!(o.status.code(), Some(1), "{}", err(&o));
    let e = err(&o);
    assert!(
        e.contains("pocketsphinx-en-us") && e.contains("/nonexistent/model"),
        "{e}"
    );
    assert!(!tmp("none.TextGrid").exists());
}

fn wav(path: &Path, samples: &[i16], rate: u32) {
    let mut b = common::wav_header(rate, 1, 16, samples.len() as u32 * 2);
    b.extend(samples.iter().flat_map(|s| s.to_le_bytes()));
    std::fs::write(path, b).unwrap();
}

#[test]
fn silence_too_little_audio_and_the_wrong_text_are_said() {
    if !common::have_model() {
        return;
    }
    let silent = tmp("silent.wav");
    wav(&silent, &vec![0; 16000], 16000);
    let o = oris(
        &[
            "align",
            silent.to_str().unwrap(),
            "--text",
            "hello there",
            "-o",
            tmp("s.TextGrid").to_str().unwrap(),
        ],
        &[],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(err(&o).contains("silent"), "{}", err(&o));
    // 50 ms of noise for twenty words
    let short = tmp("short.wav");
    let noise: Vec<i16> = (0..800u32)
        .map(|i| ((i.wrapping_mul(2654435761) >> 16) as i16) / 4)
        .collect();
    wav(&short, &noise, 16000);
    let text = "one two three four five six seven eight nine ten one two three four five six seven eight nine ten";
    let o = oris(
        &[
            "align",
            short.to_str().unwrap(),
            "--text",
            text,
            "-o",
            tmp("t.TextGrid").to_str().unwrap(),
        ],
        &[],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(err(&o).contains("too short"), "{}", err(&o));
    assert!(!tmp("s.TextGrid").exists() && !tmp("t.TextGrid").exists());
    // the wrong words still give an alignment, and say that they fit badly
    let bobby = repo("tests/data/alignment/praatio-bobby.wav");
    let o = oris(
        &[
            "align",
            bobby.to_str().unwrap(),
            "--text",
            "seven shiny kettles",
            "-o",
            tmp("w.TextGrid").to_str().unwrap(),
        ],
        &[],
    );
    assert!(o.status.success(), "{}", err(&o));
    assert!(err(&o).contains("fit the audio poorly"), "{}", err(&o));
}

/// `oris align REC --text TEXT -o NAME.json` (TEXT plain or a transcript's path), read back.
fn align_json(rec: &str, text: &str, name: &str) -> serde_json::Value {
    let out = tmp(&format!("{name}.json"));
    let o = oris(
        &[
            "align",
            rec,
            "--text",
            text,
            "-o",
            out.to_str().unwrap(),
            "-q",
        ],
        &[],
    );
    assert!(o.status.success(), "{name}: {}", err(&o));
    serde_json::from_slice(&std::fs::read(&out).unwrap()).unwrap()
}

/// The word confidences of an alignment's JSON, word by word.
fn confidence_tier(v: &serde_json::Value) -> Vec<f64> {
    let tier = v["tiers"]
        .as_array()
        .unwrap()
        .iter()
        .find(|t| t["name"] == "confidence")
        .unwrap();
    tier["segments"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["label"].as_str().unwrap().parse().unwrap())
        .collect()
}

/// The confidences of `oris align REC --text TEXT` (a transcript's words), word by word.
fn word_confidences(rec: &str, text: &str) -> Vec<f64> {
    let (rec, text) = (repo(rec), repo(text));
    confidence_tier(&align_json(
        rec.to_str().unwrap(),
        text.to_str().unwrap(),
        "conf",
    ))
}

#[test]
fn a_clean_recording_is_confident_and_another_recordings_words_are_not() {
    if !common::have_model() {
        return;
    }
    let d = "tests/data/alignment/";
    let under = |c: &[f64]| c.iter().filter(|&&c| c < 0.2).count();
    // a clean read recording with its own words: few fit poorly (5 of 58 measured; 40
    // when the frames' best was taken over the text's own senones only)
    let own = word_confidences(
        &format!("{d}mfa-acoustic_corpus.wav"),
        &format!("{d}mfa-acoustic_corpus.TextGrid"),
    );
    assert_eq!(own.len(), 58);
    assert!(under(&own) <= 8, "{} of 58 under 0.2: {own:?}", under(&own));
    // the same recording with another's four words: all fit poorly
    let wrong = word_confidences(
        &format!("{d}mfa-acoustic_corpus.wav"),
        &format!("{d}praatio-bobby.TextGrid"),
    );
    assert_eq!(under(&wrong), wrong.len(), "{wrong:?}");
    let median = |mut c: Vec<f64>| {
        c.sort_by(f64::total_cmp);
        c[c.len() / 2]
    };
    assert!(median(own) > 0.3 && median(wrong) < 0.2);
}

/// The samples of a recording in int16 scale, and its rate.
fn samples_of(path: &Path) -> (Vec<i16>, u32) {
    let a = oris_media::read_audio(path).unwrap();
    (
        a.samples
            .iter()
            .map(|&x| (x * 32768.0).round().clamp(-32768.0, 32767.0) as i16)
            .collect(),
        a.sample_rate,
    )
}

#[test]
fn noise_music_and_clipping_give_an_alignment_with_confidences() {
    if !common::have_model() {
        return;
    }
    let text = "montreal forced aligner";
    let confidences = |name: &str, samples: &[i16], rate: u32| -> Vec<f64> {
        let w = tmp(&format!("{name}.wav"));
        wav(&w, samples, rate);
        let v = align_json(w.to_str().unwrap(), text, name);
        let said = v["words"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|w| w["word"].as_str().is_some_and(|w| !w.is_empty()))
            .count();
        assert_eq!(said, 3, "{name}: {}", v["words"]);
        confidence_tier(&v)
    };
    // two seconds of white noise, and of a C major chord swelling twice a second
    let mut x: u32 = 1;
    let noise: Vec<i16> = (0..32000)
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            (x >> 20) as i16 - 2048
        })
        .collect();
    let chord: Vec<i16> = (0..32000)
        .map(|i| {
            let t = i as f64 / 16000.0;
            let f = |hz: f64| (2.0 * std::f64::consts::PI * hz * t).sin();
            (3000.0 * (f(261.6) + f(329.6) + f(392.0)) * (0.5 + 0.5 * f(2.0))) as i16
        })
        .collect();
    for (name, s) in [("noise", &noise), ("chord", &chord)] {
        let c = confidences(name, s, 16000);
        assert!(c.iter().all(|&c| c < 0.2), "{name}: {c:?}");
        // without the text: no words to recognise in them is said (exit 2), or the words
        // heard fit poorly
        let w = tmp(&format!("{name}.wav"));
        let out = tmp(&format!("{name}-recognised.json"));
        let o = oris(
            &["align", w.to_str().unwrap(), "-o", out.to_str().unwrap()],
            &[],
        );
        if o.status.success() {
            let v: serde_json::Value =
                serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
            let c = confidence_tier(&v);
            assert!(!c.is_empty() && c.iter().all(|&c| c < 0.2), "{name}: {c:?}");
        } else {
            assert_eq!(o.status.code(), Some(2), "{name}: {}", err(&o));
            assert!(
                err(&o).contains("no words recognised"),
                "{name}: {}",
                err(&o)
            );
            assert!(!out.exists(), "{name}: nothing written");
        }
    }
    // the real recording clipped hard (x12) still aligns, and fits
    let (michael, rate) = samples_of(&repo("tests/data/alignment/mfa-michael.wav"));
    let clipped: Vec<i16> = michael
        .iter()
        .map(|&s| (s as i32 * 12).clamp(-32768, 32767) as i16)
        .collect();
    let share =
        clipped.iter().filter(|s| s.unsigned_abs() >= 32767).count() as f64 / clipped.len() as f64;
    assert!(share > 0.05, "{share} clipped");
    let c = confidences("clipped", &clipped, rate);
    assert!(c.iter().all(|&c| c > 0.2), "clipped: {c:?}");
    // and it is said to be clipped, with the share; the recording itself is not
    for (w, says) in [
        (tmp("clipped.wav"), true),
        (repo("tests/data/alignment/mfa-michael.wav"), false),
    ] {
        let out = tmp("clip-said.json");
        let o = oris(
            &[
                "align",
                w.to_str().unwrap(),
                "--text",
                text,
                "-o",
                out.to_str().unwrap(),
            ],
            &[],
        );
        assert!(o.status.success(), "{}", err(&o));
        let said = format!(
            "is clipped ({:.1}% of its samples at full scale)",
            100.0 * share
        );
        assert_eq!(
            err(&o).contains(&said),
            says,
            "{}: {}",
            w.display(),
            err(&o)
        );
        assert_eq!(err(&o).contains("clipped"), says, "{}", err(&o));
    }
}

#[test]
fn a_recording_and_its_text_animate_with_the_lips_closed_at_every_bilabial() {
    if !common::have_model() {
        return;
    }
    let wav = repo("tests/data/alignment/praatio-bobby.wav");
    let w = wav.to_str().unwrap();
    let text = "Bobby ripped the ledger";
    let json = tmp("bobby.json");
    assert!(oris(
        &[
            "align",
            w,
            "--text",
            text,
            "-o",
            json.to_str().unwrap(),
            "-q"
        ],
        &[]
    )
    .status
    .success());
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    let phones: Vec<(f64, f64, String)> = v["phones"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            (
                p["start"].as_f64().unwrap(),
                p["end"].as_f64().unwrap(),
                p["phone"].as_str().unwrap_or("").to_string(),
            )
        })
        .collect();
    let cues = tmp("bobby.tsv");
    let o = oris(
        &[
            "animate",
            "--audio",
            w,
            "--text",
            text,
            "--rhubarb",
            cues.to_str().unwrap(),
            "-o",
            tmp("bobby.mp4").to_str().unwrap(),
            "--quiet",
        ],
        &[("ORIS_FFMPEG", "/nonexistent/ffmpeg")],
    );
    let tsv = std::fs::read_to_string(&cues).unwrap_or_else(|_| panic!("no cues: {}", err(&o)));
    let cue: Vec<(f64, String)> = tsv
        .lines()
        .map(|l| {
            let (t, c) = l.split_once('\t').unwrap();
            (t.parse().unwrap(), c.to_string())
        })
        .collect();
    let shape_at = |t: f64| {
        cue.iter()
            .rev()
            .find(|c| c.0 <= t + 1e-9)
            .map(|c| c.1.clone())
            .unwrap()
    };
    let bilabials: Vec<&(f64, f64, String)> = phones
        .iter()
        .filter(|p| matches!(p.2.as_str(), "B" | "P" | "M"))
        .collect();
    assert_eq!(bilabials.len(), 3, "{phones:?}");
    for (s, e, p) in bilabials {
        assert_eq!(shape_at((s + e) / 2.0), "A", "{p} at {s:.2}-{e:.2}: {tsv}");
    }
    let aa = phones.iter().find(|p| p.2 == "AA1").unwrap();
    assert_ne!(
        shape_at((aa.0 + aa.1) / 2.0),
        "A",
        "the vowel of Bobby is open: {tsv}"
    );
}

/// The non-empty intervals of a TextGrid tier: (start, end, label).
fn tier(path: &Path, name: &str) -> Vec<(f64, f64, String)> {
    let t = std::fs::read_to_string(path).unwrap();
    let at = t
        .find(&format!("name = \"{name}\""))
        .unwrap_or_else(|| panic!("no tier {name} in {}", path.display()));
    let body = &t[at..];
    let body = &body[..body[1..].find("name = \"").map_or(body.len(), |e| e + 1)];
    let mut out = Vec::new();
    let (mut a, mut b) = (0.0, 0.0);
    for l in body.lines().map(str::trim) {
        if let Some(v) = l.strip_prefix("xmin = ") {
            a = v.parse().unwrap();
        } else if let Some(v) = l.strip_prefix("xmax = ") {
            b = v.parse().unwrap();
        } else if let Some(v) = l.strip_prefix("text = \"") {
            let v = v.trim_end_matches('"');
            if !v.is_empty() {
                out.push((a, b, v.to_string()));
            }
        }
    }
    out
}

#[test]
fn other_languages_are_warped_onto_espeak_ng_speech() {
    let Some(helper) = std::env::var("ORIS_ESPEAK_HELPER")
        .ok()
        .filter(|p| Path::new(p).is_file())
    else {
        if std::env::var_os("ORIS_REQUIRE_ESPEAK_HELPER").is_some() {
            panic!("ORIS_ESPEAK_HELPER does not name the built helper");
        }
        eprintln!("SKIPPED: the oris-espeak helper is not built");
        return;
    };
    // a German "recording" spoken slowly, with its true word times, then aligned against
    // espeak-ng's speech at its own pace
    let text = "Guten Morgen, wie geht es dir heute? Ich habe lange auf dich gewartet.";
    let (wav, truth) = (tmp("de.wav"), tmp("de-truth.TextGrid"));
    let env = [("ORIS_ESPEAK_HELPER", helper.as_str())];
    let o = oris(
        &[
            "say",
            text,
            "--language",
            "de",
            "--rate",
            "120",
            "--audio-out",
            wav.to_str().unwrap(),
            "--phones",
            truth.to_str().unwrap(),
            "--curves",
            tmp("de.csv").to_str().unwrap(),
            "--quiet",
        ],
        &env,
    );
    assert!(o.status.success(), "{}", err(&o));
    let out = tmp("de.TextGrid");
    let o = oris(
        &[
            "align",
            wav.to_str().unwrap(),
            "--text",
            text,
            "--language",
            "de",
            "-o",
            out.to_str().unwrap(),
        ],
        &env,
    );
    assert!(o.status.success(), "{}", err(&o));
    assert!(err(&o).contains("warping onto espeak-ng"), "{}", err(&o));
    let (want, got) = (tier(&truth, "words"), tier(&out, "words"));
    assert_eq!(
        got.iter().map(|w| w.2.as_str()).collect::<Vec<_>>(),
        want.iter().map(|w| w.2.as_str()).collect::<Vec<_>>()
    );
    let mut errors: Vec<f64> = want
        .iter()
        .zip(&got)
        .flat_map(|(w, g)| [(w.0 - g.0).abs(), (w.1 - g.1).abs()])
        .collect();
    errors.sort_by(f64::total_cmp);
    let median = errors[errors.len() / 2];
    assert!(
        median <= 0.08,
        "word boundaries: median {median:.3} s, all {errors:?}"
    );
    // the phones are IPA
    assert!(
        tier(&out, "phones")
            .iter()
            .any(|p| p.2 == "ɡ" || p.2 == "ç" || p.2 == "ʁ"),
        "{:?}",
        tier(&out, "phones")
    );
    // and are scored as IPA against the synthesizer's own phones: the same espeak-ng
    // phones, so nearly all match (read as ARPAbet, most would not)
    let o = oris(
        &[
            "align",
            wav.to_str().unwrap(),
            "--text",
            text,
            "--language",
            "de",
            "-o",
            tmp("de2.TextGrid").to_str().unwrap(),
            "--reference",
            truth.to_str().unwrap(),
        ],
        &env,
    );
    assert!(o.status.success(), "{}", err(&o));
    let said = String::from_utf8_lossy(&o.stdout).into_owned() + &err(&o);
    let share: f64 = said
        .split(" matched ")
        .nth(1)
        .and_then(|r| r.split(['(', '%']).nth(1))
        .and_then(|p| p.parse().ok())
        .unwrap_or_else(|| panic!("no agreement in: {said}"));
    assert!(share >= 90.0, "{share}% of the phones matched: {said}");
}

#[test]
fn a_recording_without_its_words_has_its_phones_recognised() {
    if !common::have_model() {
        return;
    }
    let out = tmp("recognised.TextGrid");
    let o = align_scored("mfa-acoustic_corpus", &["--recognise", "phones"], &out);
    assert!(err(&o).contains("phone trigrams"), "{}", err(&o));
    // measured: 100 of 203 phones matched, median 10 ms, 69.5% within 20 ms (93 and 68.3%
    // before the speaker's spread was normalised in recognition; pocketsphinx 5's allphone
    // search: 83)
    let s = String::from_utf8_lossy(&o.stdout);
    let matched = matched_phones(&o);
    assert!(matched >= 85, "{s}");
    let (median, _, within20, _) = agreement(&o);
    assert!(median <= 15.0 && within20 >= 60.0, "{s}");
    assert!(tier(&out, "words").is_empty(), "no words without a text");
}

#[test]
fn a_recording_without_its_words_has_its_words_recognised() {
    if !common::have_model() {
        return;
    }
    if !Path::new("/usr/share/pocketsphinx/model/en-us/en-us.lm.bin").exists() {
        println!("SKIPPED: no en-us.lm.bin (pocketsphinx-en-us)");
        return;
    }
    let wav = repo("tests/data/alignment/mfa-acoustic_corpus.wav");
    let reference = repo("tests/data/alignment/mfa-acoustic_corpus.TextGrid");
    let out = tmp("recognised-words.TextGrid");
    let o = align_scored("mfa-acoustic_corpus", &[], &out);
    assert!(err(&o).contains("words recognised with"), "{}", err(&o));
    // the words in time order, over the whole recording
    let words = tier(&out, "words");
    let said: Vec<&str> = words
        .iter()
        .map(|w| w.2.as_str())
        .filter(|w| !w.is_empty())
        .collect();
    assert!(said.len() >= 30, "{said:?}");
    for pair in words.windows(2) {
        assert!(pair[0].1 <= pair[1].0 + 1e-9, "{pair:?}");
    }
    assert!(
        words[0].0 >= 0.0 && words.last().unwrap().1 <= 26.72 + 1e-9,
        "{words:?}"
    );
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(
        text.contains("xmax = 26.723"),
        "the tiers cover the recording"
    );
    // measured: 27 errors of the 58 reference words (46.6%; 36 before the speaker's spread
    // was normalised in recognition; pocketsphinx 5's three passes: 26)
    let truth: Vec<String> = tier(&reference, "words")
        .into_iter()
        .map(|w| w.2.to_lowercase())
        .filter(|w| !w.is_empty() && !w.starts_with('<'))
        .collect();
    let truth: Vec<&str> = truth.iter().map(String::as_str).collect();
    let wer = oris::align::compare::word_errors(&truth, &said) as f64 / truth.len() as f64;
    assert!(wer <= 0.55, "WER {wer:.3}: {said:?}");
    // the phones of the words heard: 139 of the 203 reference phones matched (133 before the
    // spread in recognition; the phone loop: 100), median 10 ms, 86.3% within 20 ms
    let s = String::from_utf8_lossy(&o.stdout);
    let matched = matched_phones(&o);
    assert!(matched >= 120, "{s}");
    let (median, _, within20, _) = agreement(&o);
    assert!(median <= 15.0 && within20 >= 75.0, "{s}");
    // and straight to an animation
    let curves = tmp("recognised.csv");
    let o = oris(
        &[
            "animate",
            "--audio",
            wav.to_str().unwrap(),
            "--curves",
            curves.to_str().unwrap(),
            "-o",
            tmp("recognised.mp4").to_str().unwrap(),
            "--quiet",
        ],
        &[("ORIS_FFMPEG", "/nonexistent/ffmpeg")],
    );
    let rows = std::fs::read_to_string(&curves)
        .unwrap_or_else(|_| panic!("{}", err(&o)))
        .lines()
        .count()
        - 1;
    // 26.72 s at 30 fps
    assert!((801..=803).contains(&rows), "{rows} frames");
}

#[test]
fn a_damaged_model_is_refused_naming_its_file() {
    if !common::have_model() {
        return;
    }
    let dir = tmp("damaged-model");
    std::fs::create_dir_all(&dir).unwrap();
    for f in oris::align::model::MODEL_FILES {
        std::fs::copy(
            Path::new(oris::recording::DEBIAN_MODEL).join(f),
            dir.join(f),
        )
        .unwrap();
    }
    // the mixture weights cut short
    let sendump = std::fs::read(dir.join("sendump")).unwrap();
    std::fs::write(dir.join("sendump"), &sendump[..sendump.len() / 3]).unwrap();
    let wav = repo("tests/data/alignment/praatio-bobby.wav");
    let out = tmp("damaged.TextGrid");
    let o = oris(
        &[
            "align",
            wav.to_str().unwrap(),
            "--text",
            "Bobby ripped the ledger",
            "-o",
            out.to_str().unwrap(),
            "--model",
            dir.to_str().unwrap(),
        ],
        &[],
    );
    assert_eq!(o.status.code(), Some(2), "{}", err(&o));
    let e = err(&o);
    assert!(e.contains("sendump") && !e.contains("panicked"), "{e}");
    assert!(!out.exists());
    // the same for its feat.params and for the phone language model beside it
    std::fs::write(dir.join("sendump"), &sendump).unwrap();
    let params = std::fs::read_to_string(dir.join("feat.params")).unwrap();
    std::fs::write(dir.join("feat.params"), format!("{params}\n-frate 50\n")).unwrap();
    let args = [
        "align",
        wav.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--model",
    ];
    let o = oris(&[&args[..], &[dir.to_str().unwrap()]].concat(), &[]);
    assert_eq!(o.status.code(), Some(2), "{}", err(&o));
    assert!(
        err(&o).contains("feat.params") && err(&o).contains("frame rate"),
        "{}",
        err(&o)
    );
    std::fs::write(dir.join("feat.params"), params).unwrap();
    std::fs::write(dir.join("en-us-phone.lm.bin"), b"Darpa Trie LM\0 cut short").unwrap();
    let o = oris(&[&args[..], &[dir.to_str().unwrap()]].concat(), &[]);
    assert_eq!(o.status.code(), Some(2), "{}", err(&o));
    assert!(err(&o).contains("en-us-phone.lm.bin"), "{}", err(&o));
    assert!(!out.exists());
}

#[test]
fn a_word_the_lexicon_lacks_needs_espeak_ng_and_says_so() {
    if !common::have_model() {
        return;
    }
    let wav = repo("tests/data/alignment/praatio-bobby.wav");
    let out = tmp("oov.TextGrid");
    let o = oris(
        &[
            "align",
            wav.to_str().unwrap(),
            "--text",
            "Bobby ripped the zxqwledger",
            "-o",
            out.to_str().unwrap(),
        ],
        &[("ORIS_ESPEAK", "/nonexistent/espeak-ng")],
    );
    // as for a transcript's words: the input names what it needs (exit 2)
    assert_eq!(o.status.code(), Some(2), "{}", err(&o));
    let e = err(&o);
    assert!(
        e.contains("word 4")
            && e.contains("'zxqwledger'")
            && e.contains("apt-get install espeak-ng"),
        "{e}"
    );
    assert!(!out.exists());
}

#[test]
fn without_the_word_model_phones_are_recognised_and_the_package_named() {
    if !common::have_model() {
        return;
    }
    // the acoustic model alone, with no en-us.lm.bin beside it
    let dir = tmp("model-without-lm").join("en-us");
    std::fs::create_dir_all(&dir).unwrap();
    for f in oris::align::model::MODEL_FILES {
        let to = dir.join(f);
        if !to.exists() {
            std::os::unix::fs::symlink(Path::new(oris::recording::DEBIAN_MODEL).join(f), &to)
                .unwrap();
        }
    }
    let out = tmp("without-lm.TextGrid");
    let o = oris(
        &[
            "align",
            repo("tests/data/alignment/mfa-michael.wav")
                .to_str()
                .unwrap(),
            "--model",
            dir.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ],
        &[],
    );
    assert!(o.status.success(), "{}", err(&o));
    let said = err(&o);
    assert!(
        said.contains("no word language model") && said.contains("pocketsphinx-en-us"),
        "{said}"
    );
    assert!(tier(&out, "words").is_empty(), "phones only");
    assert!(!tier(&out, "phones").is_empty());
}

#[test]
fn agreement_without_matches_says_so_rather_than_nan() {
    // two different utterances: a few phones match, none of them a p, b or m
    let a = repo("tests/data/alignment/mfa-michael.TextGrid");
    let b = repo("tests/data/alignment/praatio-bobby.TextGrid");
    let o = oris(
        &["agreement", a.to_str().unwrap(), b.to_str().unwrap()],
        &[],
    );
    assert!(o.status.success(), "{}", err(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(!out.contains("NaN"), "{out}");
    assert!(out.contains("no p/b/m onsets matched"), "{out}");
    assert!(out.contains("phones 18 matched 7"), "{out}");
}
