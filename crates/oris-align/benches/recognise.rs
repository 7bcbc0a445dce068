//! Phone and word recognition of a real recording: the 26.7 s of
//! tests/data/alignment/mfa-acoustic_corpus.wav (features computed once, outside the timing),
//! with the en-us phone trigram model and without a language model, and words with the en-us
//! word trigram model over the model's own dictionary (the tree built once, outside the
//! timing; its building and the model's reading apart). Target: over 10x real time on one
//! core (26.7 s of speech in under 2.67 s; measured 0.57 s with the phone trigram, 0.26 s
//! without a language model; words: see docs/alignment.md).
//! Needs Debian's `pocketsphinx-en-us`; without it the benchmark says so and measures nothing.

use std::path::Path;

use criterion::{criterion_group, criterion_main, Criterion};
use oris_align::frontend::{FeatParams, FrontEnd};
use oris_align::lextree::{LexTree, Pronunciation};
use oris_align::lm::{NgramModel, PhoneLm, DEBIAN_WORD_LM};
use oris_align::model::AcousticModel;
use oris_align::recognise::{recognise, RecogniseOptions};
use oris_align::words::{recognise_words, WordOptions};

/// The model's own dictionary beside the word model.
const DICT: &str = "/usr/share/pocketsphinx/model/en-us/cmudict-en-us.dict";

/// The dictionary's pronunciations of the LM's words.
fn dictionary(m: &AcousticModel, lm: &NgramModel) -> Vec<Pronunciation> {
    oris_align::lextree::sphinx_dictionary(&std::fs::read_to_string(DICT).unwrap(), m, lm)
}

/// The samples of a 16-bit PCM mono WAV in [-1, 1], and its rate.
fn read_wav(path: &Path) -> (Vec<f32>, u32) {
    let b = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let (mut at, mut rate, mut samples) = (12, 0, Vec::new());
    while at + 8 <= b.len() {
        let len = u32::from_le_bytes(b[at + 4..at + 8].try_into().unwrap()) as usize;
        let body = &b[at + 8..(at + 8 + len).min(b.len())];
        match &b[at..at + 4] {
            b"fmt " => rate = u32::from_le_bytes(body[4..8].try_into().unwrap()),
            b"data" => {
                samples = body
                    .chunks_exact(2)
                    .map(|s| f32::from(i16::from_le_bytes([s[0], s[1]])) / 32768.0)
                    .collect()
            }
            _ => {}
        }
        at += 8 + len + (len & 1);
    }
    (samples, rate)
}

fn bench(c: &mut Criterion) {
    let (model, lm) = match AcousticModel::load_debian()
        .and_then(|m| PhoneLm::load_debian(&m.mdef).map(|lm| (m, lm)))
    {
        Ok(x) => x,
        Err(e) => {
            eprintln!("SKIPPED: install pocketsphinx-en-us ({e})");
            return;
        }
    };
    let wav = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/data/alignment/mfa-acoustic_corpus.wav");
    let (samples, rate) = read_wav(&wav);
    let front = FrontEnd::new(&FeatParams::parse(&model.feat_params).unwrap()).unwrap();
    let frames = front.features(&samples, rate);
    let options = RecogniseOptions::default();
    let mut group = c.benchmark_group("recognise 26.7 s");
    group.sample_size(10);
    group.bench_function("phone trigram", |b| {
        b.iter(|| recognise(&model, std::hint::black_box(&frames), Some(&lm), &options).unwrap())
    });
    group.bench_function("no language model", |b| {
        b.iter(|| recognise(&model, std::hint::black_box(&frames), None, &options).unwrap())
    });
    group.bench_function("front end and phone trigram", |b| {
        b.iter(|| {
            let f = front.features(std::hint::black_box(&samples), rate);
            recognise(&model, &f, Some(&lm), &options).unwrap()
        })
    });
    group.finish();
    let Ok(words_lm) = NgramModel::load(Path::new(DEBIAN_WORD_LM)) else {
        eprintln!("SKIPPED words: no {DEBIAN_WORD_LM}");
        return;
    };
    let wo = WordOptions::default();
    let vocabulary = dictionary(&model, &words_lm);
    let tree = LexTree::new(&model, &words_lm, vocabulary.clone(), wo.lm_weight);
    let mut group = c.benchmark_group("recognise words 26.7 s");
    group.sample_size(10);
    group.bench_function("word trigram", |b| {
        b.iter(|| {
            recognise_words(&model, std::hint::black_box(&frames), &words_lm, &tree, &wo).unwrap()
        })
    });
    group.bench_function("read en-us.lm.bin", |b| {
        b.iter(|| NgramModel::load(Path::new(DEBIAN_WORD_LM)).unwrap())
    });
    group.bench_function("build the lexical tree", |b| {
        b.iter(|| LexTree::new(&model, &words_lm, vocabulary.clone(), wo.lm_weight))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
