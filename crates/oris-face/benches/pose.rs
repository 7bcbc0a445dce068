//! Time per pose: the precomputed sparse fields (fast path) against evaluating every muscle
//! formula directly, on the default face and on a face subdivided to over 100,000 vertices.
//! Every control is active (the worst case for the sparse sum).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use oris_face::description::{FaceDescription, CANONICAL_OBJ};
use oris_face::pose::evaluate_direct;
use oris_face::{Face, Pose, PoseField, Rig};
use oris_mesh::TriMesh;
use std::hint::black_box;

fn face_with(subdivisions: u32) -> Face {
    let mut d = FaceDescription::canonical();
    d.preparation.subdivisions = subdivisions;
    Face::prepare(TriMesh::from_obj(CANONICAL_OBJ, "canonical").unwrap(), &d).unwrap()
}

fn busy_pose(rig: &Rig) -> Pose {
    let mut p = Pose::neutral(rig);
    for (i, c) in rig.controls.iter().enumerate() {
        p.values[i] = c.min + 0.6 * (c.max - c.min);
    }
    p
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("pose");
    group.sample_size(20);
    for (label, subdivisions) in [("default", 2), ("100k", 4)] {
        let face = face_with(subdivisions);
        let rig = Rig::default_for(&face);
        let field = PoseField::new(&face, &rig);
        let pose = busy_pose(&rig);
        let id = format!("{label}-{}v", face.mesh.positions.len());
        let mut out = Vec::new();
        group.bench_function(BenchmarkId::new("fast", &id), |b| {
            b.iter(|| {
                field.evaluate_into(&rig, black_box(&pose), &mut out);
                black_box(&out);
            })
        });
        group.bench_function(BenchmarkId::new("direct", &id), |b| {
            b.iter(|| black_box(evaluate_direct(&face, &rig, black_box(&pose))))
        });
        if subdivisions == 4 {
            group.bench_function(BenchmarkId::new("precompute", &id), |b| {
                b.iter(|| black_box(PoseField::new(&face, &rig)))
            });
        }
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
