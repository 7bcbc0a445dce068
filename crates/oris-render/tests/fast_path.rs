//! The edge-adaptive renderer (`render`, `Renderer`, `render_frames`) against full
//! supersampling (`render_supersampled`) on the prepared face, and its determinism.

use glam::Vec3;
use image::RgbImage;
use oris_face::{Face, Pose, PoseField, Rig};
use oris_render::{
    render, render_frames_on, render_supersampled, Camera, RenderOptions, Renderer, View,
};

struct Setup {
    face: Face,
    rig: Rig,
    field: PoseField,
}

fn setup() -> Setup {
    let face = Face::canonical();
    let rig = Rig::default_for(&face);
    let field = PoseField::new(&face, &rig);
    Setup { face, rig, field }
}

fn posed(s: &Setup, controls: &[(&str, f32)]) -> Vec<Vec3> {
    let mut pose = Pose::neutral(&s.rig);
    for &(name, v) in controls {
        pose.set(&s.rig, name, v).expect("control exists");
    }
    s.field.evaluate(&s.rig, &pose)
}

/// Per channel: the largest difference, the mean over all pixels, and the mean over the
/// pixels where anti-aliasing matters (the reference differs from one sample per pixel
/// by more than 2 levels), with their count.
fn compare(fast: &RgbImage, reference: &RgbImage, aliased: &RgbImage) -> (u8, f64, f64, usize) {
    let (mut max, mut sum, mut edge_sum, mut edges) = (0u8, 0u64, 0u64, 0usize);
    for ((p, q), a) in fast.pixels().zip(reference.pixels()).zip(aliased.pixels()) {
        let d: u64 = (0..3).map(|k| p.0[k].abs_diff(q.0[k]) as u64).sum();
        max = max.max((0..3).map(|k| p.0[k].abs_diff(q.0[k])).max().unwrap());
        sum += d;
        if (0..3).any(|k| q.0[k].abs_diff(a.0[k]) > 2) {
            edge_sum += d;
            edges += 1;
        }
    }
    let n = fast.width() as f64 * fast.height() as f64 * 3.0;
    (
        max,
        sum as f64 / n,
        edge_sum as f64 / (3.0 * edges.max(1) as f64),
        edges,
    )
}

/// Bounds: one stray level on average over the pixels that anti-aliasing changes, and no
/// pixel 40 levels off. The differences come from features thinner than a pixel that no
/// pixel centre sees (full supersampling shows them faintly, the fast path not at all)
/// and from shading each triangle at the centroid of its samples within a pixel.
#[test]
fn edge_adaptive_matches_full_supersampling_on_the_prepared_face() {
    let s = setup();
    let poses: [(&str, &[(&str, f32)]); 4] = [
        ("neutral", &[]),
        ("speaking", &[("jaw", 0.45), ("zygomatic_major_left", 0.3)]),
        ("wide open", &[("jaw", 1.0)]),
        ("lips parting", &[("jaw", 0.06)]),
    ];
    for (name, controls) in poses {
        let positions = posed(&s, controls);
        for (view, w, h) in [
            (View::Front, 640, 360),
            (View::ThreeQuarter, 320, 320),
            (View::Profile, 320, 320),
        ] {
            let opts = RenderOptions::new(w, h);
            let cam = Camera::preset(view, s.face.skin_bounds, opts.aspect());
            let fast = render(&s.face.mesh, &positions, &cam, &opts);
            let reference = render_supersampled(&s.face.mesh, &positions, &cam, &opts);
            let aliased = render_supersampled(
                &s.face.mesh,
                &positions,
                &cam,
                &RenderOptions {
                    supersample: 1,
                    ..opts.clone()
                },
            );
            let (max, mean, edge_mean, edges) = compare(&fast, &reference, &aliased);
            eprintln!(
                "{name} {view} {w}x{h}: max {max}, mean {mean:.4}, edge mean {edge_mean:.3} \
                 over {edges} edge pixels"
            );
            assert!(edges > 100, "{name} {view}: the face has edges ({edges})");
            assert!(
                max < 40 && mean < 0.05 && edge_mean < 1.0,
                "{name} {view}: max {max}, mean {mean}, edge mean {edge_mean}"
            );
        }
    }
}

#[test]
fn renderer_reuse_threads_and_sizes_give_identical_bytes() {
    let s = setup();
    let frames: Vec<Vec<Vec3>> = [0.0, 0.3, 0.7, 1.0, 0.15]
        .iter()
        .map(|&j| posed(&s, &[("jaw", j), ("risorius_left", 0.5 * j)]))
        .collect();
    let opts = RenderOptions::new(240, 136);
    let cam = Camera::preset(View::ThreeQuarter, s.face.skin_bounds, opts.aspect());
    let fresh: Vec<RgbImage> = frames
        .iter()
        .map(|f| Renderer::new().render(&s.face.mesh, f, &cam, &opts))
        .collect();
    // One renderer, reused, with a different size in between.
    let mut r = Renderer::new();
    for (f, want) in frames.iter().zip(&fresh) {
        let other = RenderOptions::new(97, 203);
        let _ = r.render(&s.face.mesh, f, &cam, &other);
        assert_eq!(
            r.render(&s.face.mesh, f, &cam, &opts).as_raw(),
            want.as_raw()
        );
        let mut buf = vec![7u8; 240 * 136 * 3];
        r.render_into(&s.face.mesh, f, &cam, &opts, &mut buf);
        assert_eq!(&buf, want.as_raw());
    }
    for threads in [1, 2, 3] {
        let par = render_frames_on(&s.face.mesh, &frames, &cam, &opts, threads);
        assert_eq!(par.len(), frames.len());
        for (p, want) in par.iter().zip(&fresh) {
            assert_eq!(p.as_raw(), want.as_raw(), "{threads} threads");
        }
    }
    assert_eq!(
        render(&s.face.mesh, &frames[2], &cam, &opts).as_raw(),
        fresh[2].as_raw()
    );
}

#[test]
#[should_panic(expected = "width * height * 3")]
fn render_into_checks_the_buffer_size() {
    let s = setup();
    let opts = RenderOptions::new(16, 16);
    let cam = Camera::preset(View::Front, s.face.skin_bounds, 1.0);
    let mut buf = vec![0u8; 16 * 16];
    Renderer::new().render_into(&s.face.mesh, &s.face.mesh.positions, &cam, &opts, &mut buf);
}

/// A cube of 12 triangles around the origin, wound outward (or inward).
fn cube(outward: bool) -> oris_mesh::TriMesh {
    let mut m = oris_mesh::TriMesh::default();
    for i in 0..8 {
        m.positions.push(Vec3::new(
            if i & 1 == 0 { -1.0 } else { 1.0 },
            if i & 2 == 0 { -1.0 } else { 1.0 },
            if i & 4 == 0 { -1.0 } else { 1.0 },
        ));
    }
    // Counter-clockwise seen from outside.
    let quads = [
        [0, 2, 3, 1], // -z
        [4, 5, 7, 6], // +z
        [0, 1, 5, 4], // -y
        [2, 6, 7, 3], // +y
        [0, 4, 6, 2], // -x
        [1, 3, 7, 5], // +x
    ];
    for q in quads {
        for t in [[q[0], q[1], q[2]], [q[0], q[2], q[3]]] {
            m.triangles
                .push(if outward { t } else { [t[0], t[2], t[1]] });
            m.materials.push(oris_mesh::Material::Skin);
        }
    }
    m
}

/// Closed parts skip the faces that cannot be seen: the picture is the reference's, for
/// both windings, for a cube cut open (not closed, nothing skipped) and from inside.
#[test]
fn closed_parts_look_the_same_with_hidden_faces_skipped() {
    let opts = RenderOptions::new(96, 96);
    let outside = Camera {
        eye: Vec3::new(2.5, 3.0, 6.0),
        target: Vec3::ZERO,
        up: Vec3::Y,
        fov_y_deg: 40.0,
    };
    let inside = Camera {
        eye: Vec3::new(0.2, 0.1, 0.3),
        target: Vec3::new(0.0, 0.0, -1.0),
        up: Vec3::Y,
        fov_y_deg: 60.0,
    };
    let mut open = cube(true);
    open.triangles.truncate(10);
    open.materials.truncate(10);
    for (name, mesh, cam) in [
        ("outward", cube(true), outside),
        ("inward", cube(false), outside),
        ("open", open, outside),
        ("from inside", cube(true), inside),
    ] {
        let fast = render(&mesh, &mesh.positions, &cam, &opts);
        let reference = render_supersampled(&mesh, &mesh.positions, &cam, &opts);
        let diffs: Vec<u8> = fast
            .pixels()
            .zip(reference.pixels())
            .flat_map(|(p, q)| (0..3).map(move |k| p.0[k].abs_diff(q.0[k])))
            .collect();
        let max = *diffs.iter().max().unwrap();
        let mean = diffs.iter().map(|&d| d as f64).sum::<f64>() / diffs.len() as f64;
        // Edge samples may flip where the two snap vertices to different grids (1/256
        // of a pixel here, of a sample there; near-vertical edges amplify that along
        // y): one sample in nine, at most 93 levels between black and white in linear
        // light (63 seen, dark cavity against the light background).
        assert!(max <= 93 && mean < 0.1, "{name}: max {max}, mean {mean}");
        // The centre shows the right side: skin from outside an outward cube, the cavity
        // look for the inward one (its visible faces are back faces).
        let c = fast.get_pixel(48, 48).0;
        let cavity = c[0] < 90 && c[1] < 60;
        assert_eq!(
            cavity,
            name == "inward" || name == "from inside",
            "{name}: {c:?}"
        );
    }
}

/// A closed part behind an open surface is skipped where every pixel centre in its box is
/// nearer, drawn where it shows: fully behind a wall, half behind it, and beside it.
#[test]
fn closed_parts_behind_other_surfaces() {
    let opts = RenderOptions::new(96, 96);
    let cam = Camera {
        eye: Vec3::new(0.0, 0.0, 8.0),
        target: Vec3::ZERO,
        up: Vec3::Y,
        fov_y_deg: 40.0,
    };
    for shift in [0.0f32, 1.2, 4.0] {
        let mut mesh = cube(true);
        for p in &mut mesh.positions {
            *p = *p * 0.6 + Vec3::new(shift, 0.0, -1.0);
        }
        // An open square wall (two triangles, facing the camera) in front of the cube.
        let base = mesh.positions.len() as u32;
        for p in [[-1.5f32, -1.5], [1.5, -1.5], [1.5, 1.5], [-1.5, 1.5]] {
            mesh.positions.push(Vec3::new(p[0], p[1], 1.0));
        }
        for t in [[0, 1, 2], [0, 2, 3]] {
            mesh.triangles.push(t.map(|i| base + i));
            mesh.materials.push(oris_mesh::Material::Lips);
        }
        let fast = render(&mesh, &mesh.positions, &cam, &opts);
        let reference = render_supersampled(&mesh, &mesh.positions, &cam, &opts);
        let diffs: Vec<u8> = fast
            .pixels()
            .zip(reference.pixels())
            .flat_map(|(p, q)| (0..3).map(move |k| p.0[k].abs_diff(q.0[k])))
            .collect();
        let max = *diffs.iter().max().unwrap();
        let mean = diffs.iter().map(|&d| d as f64).sum::<f64>() / diffs.len() as f64;
        assert!(
            max <= 93 && mean < 0.1,
            "shift {shift}: max {max}, mean {mean}"
        );
    }
}

/// Odd sizes, every sample count up to the cap (and past it), and a camera inside the
/// head (near-plane clipping, closed parts not skipped): close to the reference, no panic.
#[test]
fn odd_sizes_sample_counts_and_a_camera_inside_the_head() {
    let s = setup();
    let positions = posed(&s, &[("jaw", 0.5)]);
    let cases = [
        (1u32, 1u32, 3u32, View::Front),
        (7, 3, 1, View::Profile),
        (130, 67, 2, View::ThreeQuarter),
        (97, 203, 4, View::Front),
        (64, 64, 5, View::Profile),
        (48, 40, 20, View::Front),
    ];
    for (w, h, ss, view) in cases {
        let opts = RenderOptions {
            supersample: ss,
            ..RenderOptions::new(w, h)
        };
        let cam = Camera::preset(view, s.face.skin_bounds, opts.aspect());
        let fast = render(&s.face.mesh, &positions, &cam, &opts);
        assert_eq!((fast.width(), fast.height()), (w, h));
        // The fast path caps the samples at 16 a side; compare with the same count.
        let reference = render_supersampled(
            &s.face.mesh,
            &positions,
            &cam,
            &RenderOptions {
                supersample: ss.min(16),
                ..opts.clone()
            },
        );
        let diffs: Vec<u8> = fast
            .pixels()
            .zip(reference.pixels())
            .flat_map(|(p, q)| (0..3).map(move |k| p.0[k].abs_diff(q.0[k])))
            .collect();
        let mean = diffs.iter().map(|&d| d as f64).sum::<f64>() / diffs.len() as f64;
        // A handful of pixels each holding a whole silhouette have no neighbours to
        // reveal it: only the size is checked there.
        if w >= 40 && h >= 40 {
            assert!(mean < 1.0, "{w}x{h} ss{ss} {view}: mean {mean}");
        }
    }
    // Inside the head, looking forward through the mouth.
    let mouth = s.face.mesh.positions[s.face.tongue_tip as usize];
    let cam = Camera {
        eye: mouth - Vec3::new(0.0, 0.0, 1.5),
        target: mouth + Vec3::new(0.0, 0.0, 5.0),
        up: Vec3::Y,
        fov_y_deg: 70.0,
    };
    let opts = RenderOptions::new(120, 90);
    let fast = render(&s.face.mesh, &positions, &cam, &opts);
    let reference = render_supersampled(&s.face.mesh, &positions, &cam, &opts);
    let diffs: Vec<u8> = fast
        .pixels()
        .zip(reference.pixels())
        .flat_map(|(p, q)| (0..3).map(move |k| p.0[k].abs_diff(q.0[k])))
        .collect();
    let mean = diffs.iter().map(|&d| d as f64).sum::<f64>() / diffs.len() as f64;
    assert!(mean < 0.5, "inside the head: mean {mean}");
}
