//! Forced alignment of a real recording: 26.7 s of conversational speech (the Montreal
//! Forced Aligner's test corpus) to its words, model loading included, and the model's
//! loading alone (the difference is what pocketsphinx's timed alignment passes compare
//! with; target: at least 100x real time on one core). Needs Debian's pocketsphinx-en-us;
//! without it the benchmark says so and measures nothing.

use criterion::{criterion_group, criterion_main, Criterion};
use oris::recording::{align_recording, find_model, words_of_text, Recording, RecordingOptions};
use std::path::PathBuf;

fn bench(c: &mut Criterion) {
    if let Err(e) = find_model(None) {
        eprintln!("align benchmark: {e}; nothing measured");
        return;
    }
    let data = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/alignment");
    let audio = oris_media::read_audio(&data.join("mfa-acoustic_corpus.wav")).unwrap();
    let text = std::fs::read_to_string(data.join("mfa-acoustic_corpus.TextGrid")).unwrap();
    let words = words_of_text(&text, "mfa-acoustic_corpus.TextGrid").unwrap();
    let options = RecordingOptions::default();
    let mut g = c.benchmark_group("align");
    g.sample_size(10);
    g.bench_function("26.7 s recording, model load included", |b| {
        b.iter(|| align_recording(Recording::Audio(&audio), &words, "bench", &options).unwrap())
    });
    let dir = find_model(None).unwrap();
    g.bench_function("model load alone", |b| {
        b.iter(|| oris::align::model::AcousticModel::load(&dir).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
