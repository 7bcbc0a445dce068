//! Rendering the canonical face: `cargo bench -p oris-render --bench render`.
//! Needs the shared data (`$ORIS_SHARED`, else `shared/` beside the checkout).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use oris_core::mesh::TriMesh;
use oris_render::{render, Camera, RenderOptions, View};
use std::path::PathBuf;
use std::time::Duration;

fn canonical_face() -> TriMesh {
    let root = std::env::var_os("ORIS_SHARED")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared"));
    let path = root.join("data/mediapipe/canonical_face_model.obj");
    let text = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("{}: {e}; set ORIS_SHARED", path.display()));
    TriMesh::from_obj(&text, "canonical").expect("canonical face parses")
}

fn bench(c: &mut Criterion) {
    let face = canonical_face();
    let mut group = c.benchmark_group("render_canonical_front");
    group
        .sample_size(20)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(4));
    for (w, h) in [(512u32, 512u32), (1280, 720)] {
        for ss in [2u32, 3] {
            let opts = RenderOptions {
                supersample: ss,
                ..RenderOptions::new(w, h)
            };
            let cam = Camera::preset(View::Front, face.bounds(), opts.aspect());
            group.bench_with_input(
                BenchmarkId::new(format!("{w}x{h}"), format!("ss{ss}")),
                &opts,
                |b, opts| b.iter(|| render(&face, &face.positions, &cam, opts)),
            );
        }
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
