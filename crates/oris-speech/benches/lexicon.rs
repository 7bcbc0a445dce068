//! The embedded CMUdict's parse (what the first `Lexicon::cmudict()` of every `oris say`,
//! `animate --text` and `align` pays). Target: under 15 ms.

use criterion::{criterion_group, criterion_main, Criterion};
use oris_speech::pronounce::Lexicon;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("lexicon");
    g.sample_size(20);
    g.bench_function("cmudict-build", |b| {
        b.iter(|| black_box(Lexicon::parse_cmudict()))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
