//! Rendering benchmarks: `cargo bench -p oris-render --bench render`.
//!
//! * `render_prepared_front`: the prepared face (`Face::canonical()`: ~17k vertices, ~34k
//!   triangles with teeth, tongue and eyeballs) in a speaking pose (jaw 0.45, a little
//!   smile), front preset framed on the rest skin, as a video frame is drawn:
//!   - `default`: [`render`] with `RenderOptions::new` (3 x 3 samples in edge pixels);
//!   - `video`: a reused [`Renderer`] drawing into one buffer with `RenderOptions::video`
//!     (2 x 2), as a video pipeline would;
//!   - `two-frames-2-threads`: [`render_frames_on`] drawing two frames on two threads
//!     (one call = two frames);
//!   - `reference-ss3`: [`render_supersampled`], full 3 x 3 supersampling (the renderer
//!     before the edge-adaptive one; kept as the test reference).
//! * `render_sequence_1280x720`: 30 frames of speech-like motion drawn in full
//!   (`render_into`) and with frame-to-frame coherence (`render_next`).
//! * `render_canonical_front`: the raw MediaPipe mesh from the repository's data/mediapipe.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use oris_face::{Face, Pose, PoseField, Rig};
use oris_mesh::TriMesh;
use oris_render::{
    render, render_frames_on, render_supersampled, Camera, RenderOptions, Renderer, View,
};
use std::path::PathBuf;
use std::time::Duration;

fn canonical_face() -> Option<TriMesh> {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../data/mediapipe/canonical_face_model.obj");
    let text = std::fs::read_to_string(&path).ok()?;
    Some(TriMesh::from_obj(&text, "canonical").expect("canonical face parses"))
}

/// The prepared face with the jaw a little open and a slight smile (teeth and tongue show).
fn speaking_face() -> (Face, Vec<glam::Vec3>) {
    let face = Face::canonical();
    let rig = Rig::default_for(&face);
    let mut pose = Pose::neutral(&rig);
    pose.set(&rig, "jaw", 0.45).expect("jaw control");
    pose.set(&rig, "zygomatic_major_left", 0.3)
        .expect("smile control");
    let positions = PoseField::new(&face, &rig).evaluate(&rig, &pose);
    (face, positions)
}

fn prepared(c: &mut Criterion) {
    let (face, positions) = speaking_face();
    let mesh = &face.mesh;
    let mut group = c.benchmark_group("render_prepared_front");
    group
        .sample_size(20)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(4));
    for (w, h) in [(1280u32, 720u32), (512, 512)] {
        let opts = RenderOptions::new(w, h);
        let cam = Camera::preset(View::Front, face.skin_bounds, opts.aspect());
        let size = format!("{w}x{h}");
        group.bench_function(BenchmarkId::new(&size, "default"), |b| {
            b.iter(|| render(mesh, &positions, &cam, &opts))
        });
        let video = RenderOptions::video(w, h);
        let mut renderer = Renderer::new();
        let mut buf = vec![0u8; w as usize * h as usize * 3];
        group.bench_function(BenchmarkId::new(&size, "video"), |b| {
            b.iter(|| renderer.render_into(mesh, &positions, &cam, &video, &mut buf))
        });
        if w == 1280 {
            let frames = [positions.clone(), positions.clone()];
            group.bench_function(BenchmarkId::new(&size, "two-frames-2-threads"), |b| {
                b.iter(|| render_frames_on(mesh, &frames, &cam, &opts, 2))
            });
            group.bench_function(BenchmarkId::new(&size, "reference-ss3"), |b| {
                b.iter(|| render_supersampled(mesh, &positions, &cam, &opts))
            });
        }
    }
    group.finish();
}

fn canonical(c: &mut Criterion) {
    let Some(face) = canonical_face() else {
        eprintln!(
            "render_canonical_front skipped: data/mediapipe/canonical_face_model.obj is missing"
        );
        return;
    };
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

/// Two seconds of speech-like motion at 30 fps (jaw and lips cycling at syllable rate, a
/// steady smile, one blink), 1280x720 with `RenderOptions::video`, every second frame as
/// one of two video workers sees it.
fn speech_sequence(face: &Face) -> Vec<Vec<glam::Vec3>> {
    let rig = Rig::default_for(face);
    let field = PoseField::new(face, &rig);
    (0..60)
        .step_by(2)
        .map(|i| {
            let t = i as f32 / 30.0;
            let syl = (t * 4.0 * std::f32::consts::TAU).sin() * 0.5 + 0.5;
            let mut pose = Pose::neutral(&rig);
            let mut set = |n: &str, v: f32| pose.set(&rig, n, v).expect("control");
            set("jaw", 0.1 + 0.35 * syl);
            set("orbicularis_oris", 0.4 * (1.0 - syl));
            set("depressor_labii_inferioris_left", 0.2 * syl);
            set("depressor_labii_inferioris_right", 0.2 * syl);
            set("zygomatic_major_left", 0.3);
            set("zygomatic_major_right", 0.3);
            let blink = (1.0 - ((t - 1.0) / 0.1).abs()).max(0.0);
            set("upper_lid_left", blink);
            set("upper_lid_right", blink);
            field.evaluate(&rig, &pose)
        })
        .collect()
}

/// Drawing a speech sequence frame after frame: full renders against
/// [`Renderer::render_next`], which redraws only what changed (the same bytes).
fn sequence(c: &mut Criterion) {
    let face = Face::canonical();
    let frames = speech_sequence(&face);
    let opts = RenderOptions::video(1280, 720);
    let cam = Camera::preset(View::Front, face.skin_bounds, opts.aspect());
    let mut group = c.benchmark_group("render_sequence_1280x720");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(6));
    let mut renderer = Renderer::new();
    let mut buf = vec![0u8; 1280 * 720 * 3];
    group.bench_function("30-frames-full", |b| {
        b.iter(|| {
            for f in &frames {
                renderer.render_into(&face.mesh, f, &cam, &opts, &mut buf);
            }
        })
    });
    let mut coherent = Renderer::new();
    group.bench_function("30-frames-coherent", |b| {
        b.iter(|| {
            for f in &frames {
                coherent.render_next(&face.mesh, f, &cam, &opts);
            }
        })
    });
    group.finish();
}

criterion_group!(benches, prepared, canonical, sequence);
criterion_main!(benches);
