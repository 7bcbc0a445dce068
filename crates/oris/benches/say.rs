//! Text to visual speech: a 10-second sentence from text to muscle curves, synthesis by
//! flite included (target: under 0.3 s). Needs flite on PATH; without it the benchmark says
//! so and measures nothing.

use criterion::{criterion_group, criterion_main, Criterion};
use oris::{Character, Curves, Flite, Performance, PerformanceOptions, Speech, TextOptions};

const TEXT: &str = "[happiness 0.5] The quick brown fox jumps over the lazy dog, and then \
    it runs back across the meadow to the barn, where the farmer is waiting patiently \
    with a basket of apples for everybody who helped him with the harvest this year.";

fn bench(c: &mut Criterion) {
    let flite = match Flite::find() {
        Ok(f) => f,
        Err(e) => {
            eprintln!("say benchmark: {e}; nothing measured");
            return;
        }
    };
    let character = Character::embedded();
    let dir = tempfile::tempdir().unwrap();
    let wav = dir.path().join("say.wav");
    let run = || {
        let (speech, tracks) = Speech::from_text(
            TEXT,
            &TextOptions::default(),
            &flite,
            &character.expressions,
            &wav,
        )
        .unwrap();
        let p =
            Performance::new(&character, &speech, &tracks, &PerformanceOptions::default()).unwrap();
        (
            speech.duration,
            Curves::text(oris::CurveFormat::Csv, &character, &p).len(),
        )
    };
    let (seconds, bytes) = run();
    eprintln!("the sentence lasts {seconds:.2} s; curves {bytes} bytes");
    let mut g = c.benchmark_group("say");
    g.sample_size(20);
    g.bench_function("text-to-curves-10s-flite", |b| b.iter(run));
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
