//! Word recognition over Debian's en-us word trigram model and the model's own dictionary,
//! on real recordings with reference transcripts: word error rate, time order and coverage,
//! and bad input. Needs Debian's pocketsphinx-en-us (SKIPPED without it unless
//! ORIS_REQUIRE_SPHINX_MODEL=1).

mod common;

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use oris_align::frontend::{FeatParams, FrontEnd};
use oris_align::lextree::{LexTree, Pronunciation};
use oris_align::lm::{NgramModel, DEBIAN_WORD_LM};
use oris_align::model::AcousticModel;
use oris_align::words::{recognise_words, RecognisedWord, WordOptions};

fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(rel)
}

/// The model's own dictionary beside the word model.
const DICT: &str = "/usr/share/pocketsphinx/model/en-us/cmudict-en-us.dict";

struct Words {
    model: &'static AcousticModel,
    lm: NgramModel,
    tree: LexTree,
}

/// The model, the word LM and the tree of its words, or `None` (SKIPPED).
fn words() -> Option<&'static Words> {
    static W: OnceLock<Option<Words>> = OnceLock::new();
    W.get_or_init(|| {
        let m = common::model()?;
        if !Path::new(DEBIAN_WORD_LM).exists() || !Path::new(DICT).exists() {
            if std::env::var("ORIS_REQUIRE_SPHINX_MODEL").as_deref() == Ok("1") {
                panic!("ORIS_REQUIRE_SPHINX_MODEL=1 but {DEBIAN_WORD_LM} is missing: install pocketsphinx-en-us");
            }
            println!("SKIPPED: install pocketsphinx-en-us");
            return None;
        }
        let lm = NgramModel::load(Path::new(DEBIAN_WORD_LM)).expect("the word LM loads");
        let vocabulary = dictionary(m, &lm);
        let tree = LexTree::new(m, &lm, vocabulary, WordOptions::default().lm_weight);
        Some(Words { model: m, lm, tree })
    })
    .as_ref()
}

/// The dictionary's pronunciations of the LM's words.
fn dictionary(m: &AcousticModel, lm: &NgramModel) -> Vec<Pronunciation> {
    oris_align::lextree::sphinx_dictionary(&std::fs::read_to_string(DICT).unwrap(), m, lm)
}

fn features(m: &AcousticModel, path: &Path) -> Vec<[f32; 39]> {
    let (samples, rate) = common::read_wav(path);
    let samples: Vec<f32> = samples.iter().map(|s| s / 32768.0).collect();
    let front = FrontEnd::new(&FeatParams::parse(&m.feat_params).unwrap()).unwrap();
    front.features(&samples, rate)
}

/// The words of the result (fillers left out), as the LM spells them.
fn spelled(w: &Words, result: &[RecognisedWord]) -> Vec<String> {
    result
        .iter()
        .filter_map(|r| r.pronunciation)
        .map(|p| w.lm.words()[w.tree.vocabulary()[p as usize].word as usize].clone())
        .collect()
}

/// The words tier of a long-format TextGrid, lowercase, markup and silences left out.
fn textgrid_words(path: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut out = Vec::new();
    let mut in_words = false;
    for line in text.lines().map(str::trim) {
        if let Some(name) = line.strip_prefix("name = ") {
            in_words = name.trim_matches('"') == "words";
        } else if let Some(v) = line.strip_prefix("text = ").filter(|_| in_words) {
            out.extend(normalise(v.trim_matches('"')));
        }
    }
    out
}

fn normalise(text: &str) -> Vec<String> {
    text.split_whitespace()
        .map(|w| w.to_lowercase())
        .filter(|w| !w.starts_with('<') && !w.starts_with('[') && !w.is_empty() && w != "sp")
        .collect()
}

struct Run {
    errors: usize,
    words: usize,
    seconds: f64,
    audio: f64,
    hyp: Vec<String>,
    result: Vec<RecognisedWord>,
    frames: usize,
}

impl Run {
    fn wer(&self) -> f64 {
        self.errors as f64 / self.words.max(1) as f64
    }
}

fn run(w: &Words, wav: &Path, reference: &[String], options: &WordOptions) -> Run {
    let frames = features(w.model, wav);
    let t = std::time::Instant::now();
    let result = recognise_words(w.model, &frames, &w.lm, &w.tree, options).unwrap();
    let seconds = t.elapsed().as_secs_f64();
    let hyp = spelled(w, &result);
    Run {
        errors: oris_align::compare::word_errors(reference, &hyp),
        words: reference.len(),
        seconds,
        audio: frames.len() as f64 / 100.0,
        hyp,
        result,
        frames: frames.len(),
    }
}

/// The recordings with reference words: the repository's (TextGrid word tiers) and the two
/// LibriVox readings in data/speech (plain text; pocketsphinx's test data, BSD).
fn recordings() -> Vec<(String, PathBuf, Vec<String>)> {
    let mut out = Vec::new();
    for name in [
        "mfa-acoustic_corpus",
        "mfa-cold_corpus",
        "mfa-cold_corpus3",
        "mfa-michael",
        "praatio-bobby",
        "praatio-mary",
        "promo-mary1",
        "phonlab-im_twelve",
    ] {
        let dir = repo("tests/data/alignment");
        let reference = textgrid_words(&dir.join(format!("{name}.TextGrid")));
        out.push((name.to_string(), dir.join(format!("{name}.wav")), reference));
    }
    for name in ["librivox-0870", "librivox-0880"] {
        let dir = repo("data/speech");
        let text = dir.join(format!("{name}.txt"));
        let t =
            std::fs::read_to_string(&text).unwrap_or_else(|e| panic!("{}: {e}", text.display()));
        out.push((
            name.to_string(),
            dir.join(format!("{name}.wav")),
            normalise(&t),
        ));
    }
    out
}

/// Prints each recording's word error rate and speed (`cargo test --release -p oris-align
/// --test words -- --ignored --nocapture`).
#[test]
#[ignore]
fn word_error_rates() {
    let Some(w) = words() else { return };
    println!(
        "tree: {} HMMs, {} pronunciations",
        w.tree.len(),
        w.tree.vocabulary().len()
    );
    let mut options = WordOptions::default();
    let env = |k: &str| std::env::var(k).ok().and_then(|v| v.parse::<f32>().ok());
    if let Some(v) = env("ORIS_WORDS_BEAM") {
        options.beam = v;
        options.phone_beam = v;
    }
    if let Some(v) = env("ORIS_WORDS_WBEAM") {
        options.word_beam = v;
    }
    if let Some(v) = env("ORIS_WORDS_LW") {
        options.lm_weight = v;
    }
    if let Some(v) = env("ORIS_WORDS_WIP") {
        options.word_insertion = v.ln();
    }
    if let Some(v) = env("ORIS_WORDS_MAXHMM") {
        options.max_hmms = v as usize;
    }
    if let Some(v) = env("ORIS_WORDS_MAXWPF") {
        options.max_words = v as usize;
    }
    if let Some(v) = env("ORIS_WORDS_SPREAD") {
        options.spread_strength = v;
    }
    println!("{options:?}");
    let (mut e, mut n, mut s, mut a) = (0, 0, 0.0, 0.0);
    let only = std::env::var("ORIS_WORDS_ONLY").ok();
    for (name, wav, reference) in recordings() {
        if only.as_ref().is_some_and(|o| !name.contains(o.as_str())) {
            continue;
        }
        let r = run(w, &wav, &reference, &options);
        println!(
            "{name}: WER {:.1}% ({} of {}), {:.2} s for {:.1} s ({:.0}x)\n  ref: {}\n  hyp: {}",
            100.0 * r.wer(),
            r.errors,
            r.words,
            r.seconds,
            r.audio,
            r.audio / r.seconds,
            reference.join(" "),
            r.hyp.join(" ")
        );
        e += r.errors;
        n += r.words;
        s += r.seconds;
        a += r.audio;
    }
    println!(
        "pooled: WER {:.1}% ({e} of {n}), {s:.2} s for {a:.1} s ({:.0}x)",
        100.0 * e as f64 / n as f64,
        a / s
    );
}

#[test]
fn a_clean_studio_recording_is_recognised_in_order_over_all_its_frames() {
    let Some(w) = words() else { return };
    let options = WordOptions::default();
    for (name, bound) in [("praatio-mary", 0.5), ("mfa-acoustic_corpus", 0.55)] {
        let dir = repo("tests/data/alignment");
        let reference = textgrid_words(&dir.join(format!("{name}.TextGrid")));
        let r = run(w, &dir.join(format!("{name}.wav")), &reference, &options);
        // measured: praatio-mary 1 error ("mary rolled a barrel"; none without the
        // speaker's spread normalised; pocketsphinx 5: "mary roll the barrel"),
        // mfa-acoustic_corpus 27 of 58 (35 without the spread; pocketsphinx 5: 26)
        assert!(r.wer() <= bound, "{name}: WER {:.2}: {:?}", r.wer(), r.hyp);
        // the words and fillers follow each other and cover every frame
        assert_eq!(r.result.first().unwrap().start, 0, "{name}");
        assert_eq!(r.result.last().unwrap().end, r.frames, "{name}");
        for pair in r.result.windows(2) {
            assert_eq!(pair[0].end, pair[1].start, "{name}: {pair:?}");
            assert!(pair[0].start < pair[0].end, "{name}: {pair:?}");
        }
        for x in &r.result {
            assert!(x.score <= 0.0 && x.score.is_finite(), "{name}: {x:?}");
        }
    }
}

/// The speaker's spread normalised (`WordOptions::spread_strength`, as forced alignment
/// has it) is what makes the words of the recording with a cold come out better.
#[test]
fn the_cold_recording_is_recognised_better_with_the_speakers_spread_normalised() {
    let Some(w) = words() else { return };
    let name = "mfa-cold_corpus";
    let dir = repo("tests/data/alignment");
    let reference = textgrid_words(&dir.join(format!("{name}.TextGrid")));
    let wav = dir.join(format!("{name}.wav"));
    let r = run(w, &wav, &reference, &WordOptions::default());
    // measured: 50 errors of 64 (78.1%); 60 (93.8%) with the frames scored as they are
    // (strength 0, the search before); pocketsphinx 5's three passes: 58
    assert_eq!(r.words, 64);
    assert!(r.errors <= 54, "{name}: {} errors: {:?}", r.errors, r.hyp);
    assert_eq!(r.result.last().unwrap().end, r.frames, "{name}");
}

#[test]
fn silence_noise_and_a_few_milliseconds_give_an_error_or_a_result_never_a_panic() {
    let Some(w) = words() else { return };
    let o = WordOptions::default();
    let front = FrontEnd::new(&FeatParams::parse(&w.model.feat_params).unwrap()).unwrap();
    // no frames, and two: errors
    assert!(recognise_words(w.model, &[], &w.lm, &w.tree, &o).is_err());
    let few = front.features(&[0.01f32; 400], 16000);
    assert!(few.len() < 3, "{}", few.len());
    assert!(recognise_words(w.model, &few, &w.lm, &w.tree, &o).is_err());
    // two seconds of digital silence, and of white noise: a result covering them
    let mut x = 12345u32;
    let noise: Vec<f32> = (0..32000)
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            (x as f32 / u32::MAX as f32 - 0.5) * 0.5
        })
        .collect();
    for (what, samples) in [("silence", vec![0.0f32; 32000]), ("noise", noise)] {
        let frames = front.features(&samples, 16000);
        let r = recognise_words(w.model, &frames, &w.lm, &w.tree, &o)
            .unwrap_or_else(|e| panic!("{what}: {e}"));
        assert_eq!(r.last().unwrap().end, frames.len(), "{what}");
        let words = spelled(w, &r);
        println!("{what}: {words:?}");
        assert!(words.len() <= 6, "{what}: {words:?}");
    }
}

#[test]
fn a_truncated_or_corrupt_word_lm_is_an_error_never_a_panic() {
    let Some(w) = words() else { return };
    let bytes = std::fs::read(DEBIAN_WORD_LM).unwrap();
    let file = Path::new("en-us.lm.bin");
    let unigrams = 19 + 1 + 12 + 4 + 3 * 65536 * 4;
    for cut in [0, 25, unigrams + 100, bytes.len() / 2, bytes.len() - 1] {
        let e = NgramModel::parse(file, &bytes[..cut]).unwrap_err();
        assert!(e.to_string().starts_with("en-us.lm.bin: "), "{e}");
    }
    // corrupted bytes in the unigrams, the bigram and trigram tries and the words: a model
    // or an error, and a model's lookups never panic
    let spots = (unigrams..unigrams + 12 * 72_548)
        .step_by(97_001)
        .chain((unigrams + 12 * 72_548..bytes.len()).step_by(2_400_017))
        .chain([bytes.len() - 3]);
    let mut b = bytes.clone();
    for at in spots {
        b[at] ^= 0x5a;
        if let Ok(lm) = NgramModel::parse(file, &b) {
            let n = lm.words().len() as u32;
            for x in [0, 1, n / 2, n - 1, n, u32::MAX] {
                let _ = lm.word_log_prob(&[x, n / 3], x);
                let _ = lm.ngram(&[x, x, x, x]);
            }
        }
        b[at] ^= 0x5a;
    }
    // the real model's lookups: a known trigram, and words past the end
    let id = |s: &str| w.lm.word(s).unwrap();
    let p = w.lm.word_log_prob(&[id("of"), id("the")], id("world"));
    assert!(p.is_finite() && p < 0.0 && p > -20.0, "{p}");
    assert_eq!(w.lm.word_log_prob(&[], u32::MAX), f32::NEG_INFINITY);
    assert!(w.lm.ngram(&[u32::MAX, id("the")]).is_none());
}
