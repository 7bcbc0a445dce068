//! Skin folds (`oris_render::folds`) on the prepared face with the default rig's fold
//! regions: where they show, that both render paths draw them alike, and that a sequence
//! redraws them exactly.

use std::sync::Arc;

use glam::Vec3;
use image::RgbImage;
use oris_face::{Face, Pose, PoseField, Rig};
use oris_render::{render, render_supersampled, Camera, Folds, RenderOptions, Renderer, View};

struct Setup {
    face: Face,
    rig: Rig,
    field: PoseField,
    folds: Folds,
}

fn setup() -> Setup {
    let face = Face::canonical();
    let rig = Rig::default_for(&face);
    let field = PoseField::new(&face, &rig);
    let folds = Folds::new(Arc::new(oris_face::folds::fold_map(&face, &rig.folds)));
    Setup {
        face,
        rig,
        field,
        folds,
    }
}

fn posed(s: &Setup, controls: &[(&str, f32)]) -> Vec<Vec3> {
    let mut pose = Pose::neutral(&s.rig);
    for &(name, v) in controls {
        pose.set(&s.rig, name, v).expect("control exists");
    }
    s.field.evaluate(&s.rig, &pose)
}

/// The brows raised (AU1+2): the forehead squeezed.
const RAISED: &[(&str, f32)] = &[
    ("frontalis_inner_left", 1.0),
    ("frontalis_inner_right", 1.0),
    ("frontalis_outer_left", 1.0),
    ("frontalis_outer_right", 1.0),
];

/// A frown (AU4): the glabella squeezed sideways.
const FROWN: &[(&str, f32)] = &[
    ("corrugator_supercilii_left", 1.0),
    ("corrugator_supercilii_right", 1.0),
    ("procerus", 1.0),
];

fn with_folds(s: &Setup, w: u32, h: u32) -> RenderOptions {
    RenderOptions {
        folds: Some(s.folds.clone()),
        ..RenderOptions::new(w, h)
    }
}

/// Pixels that differ, and the rows they span.
fn differ(a: &RgbImage, b: &RgbImage) -> (usize, u32, u32) {
    let (mut n, mut top, mut bottom) = (0, u32::MAX, 0);
    for (x, y, p) in a.enumerate_pixels() {
        if p != b.get_pixel(x, y) {
            n += 1;
            top = top.min(y);
            bottom = bottom.max(y);
        }
    }
    (n, top, bottom)
}

#[test]
fn folds_show_on_the_squeezed_forehead_and_nowhere_at_rest() {
    let s = setup();
    let (w, h) = (400, 400);
    let plain = RenderOptions::new(w, h);
    let folded = with_folds(&s, w, h);
    let cam = Camera::preset(View::Front, s.face.skin_bounds, 1.0);
    // At rest nothing is squeezed: the same bytes with or without folds.
    let rest = &s.face.mesh.positions;
    assert_eq!(
        render(&s.face.mesh, rest, &cam, &folded).as_raw(),
        render(&s.face.mesh, rest, &cam, &plain).as_raw()
    );
    // Jaw open: the chin swings rigidly and nothing in a fold region is squeezed enough.
    let jaw = posed(&s, &[("jaw", 0.6)]);
    let (n, _, _) = differ(
        &render(&s.face.mesh, &jaw, &cam, &folded),
        &render(&s.face.mesh, &jaw, &cam, &plain),
    );
    assert!(n < 50, "the open jaw folds {n} pixels");
    // Raised brows: lines on the forehead, above the eyes only.
    let brows = posed(&s, RAISED);
    let a = render(&s.face.mesh, &brows, &cam, &folded);
    let b = render(&s.face.mesh, &brows, &cam, &plain);
    let (n, top, bottom) = differ(&a, &b);
    let eyes = {
        let p = s.face.landmark_position("eye_outer_corner_left").unwrap();
        let c = cam.project(p, w, h).expect("the eye is in view");
        c.y as u32
    };
    eprintln!("raised brows: {n} pixels differ, rows {top}..{bottom}, eyes at row {eyes}");
    assert!(n > 2000, "only {n} pixels fold");
    assert!(
        bottom < eyes,
        "folds reach row {bottom}, below the eyes at {eyes}"
    );
    // On the forehead the folds change the shading by several levels on average.
    let lum = |p: &image::Rgb<u8>| {
        0.2126 * p.0[0] as f64 + 0.7152 * p.0[1] as f64 + 0.0722 * p.0[2] as f64
    };
    let band: Vec<f64> = (top..=bottom)
        .flat_map(|y| (150..250).map(move |x| (x, y)))
        .map(|(x, y)| (lum(a.get_pixel(x, y)) - lum(b.get_pixel(x, y))).abs())
        .collect();
    let mean = band.iter().sum::<f64>() / band.len() as f64;
    eprintln!("forehead: the folds change luminance by {mean:.2} levels on average");
    assert!(mean > 3.0, "{mean}");
}

#[test]
fn the_frown_folds_across_and_the_raised_brow_along() {
    let s = setup();
    let (w, h) = (600, 600);
    let cam = Camera::preset(View::Front, s.face.skin_bounds, 1.0);
    let folded = with_folds(&s, w, h);
    let plain = RenderOptions::new(w, h);
    // The glabella between the brows: a frown's furrows run up and down, so luminance
    // varies along a row there more than down a column; the raised brow's lines the other
    // way round on the forehead.
    let g = cam
        .project(s.face.landmark_position("glabella").unwrap(), w, h)
        .unwrap();
    let f = cam
        .project(s.face.landmark_position("forehead_centre").unwrap(), w, h)
        .unwrap();
    let lum = |img: &RgbImage, x: i32, y: i32| {
        let p = img.get_pixel(x as u32, y as u32).0;
        0.2126 * p[0] as f64 + 0.7152 * p[1] as f64 + 0.0722 * p[2] as f64
    };
    // Mean absolute change between neighbours along rows and along columns, with the
    // smooth face (no folds) taken away.
    let grain = |pose: &[(&str, f32)], cx: f32, cy: f32| -> (f64, f64) {
        let p = posed(&s, pose);
        let a = render(&s.face.mesh, &p, &cam, &folded);
        let b = render(&s.face.mesh, &p, &cam, &plain);
        let (mut along_rows, mut along_cols) = (0.0, 0.0);
        for dy in -12..12 {
            for dx in -12..12 {
                let (x, y) = (cx as i32 + dx, cy as i32 + dy);
                let d = |i: &RgbImage, x2, y2| lum(i, x2, y2) - lum(i, x, y);
                along_rows += (d(&a, x + 1, y) - d(&b, x + 1, y)).abs();
                along_cols += (d(&a, x, y + 1) - d(&b, x, y + 1)).abs();
            }
        }
        (along_rows, along_cols)
    };
    let (rows, cols) = grain(FROWN, g.x, g.y - 8.0);
    eprintln!("frown at the glabella: change along rows {rows:.0}, along columns {cols:.0}");
    assert!(rows > 2.0 * cols && rows > 100.0, "{rows} {cols}");
    let (rows, cols) = grain(RAISED, f.x, f.y);
    eprintln!("raised brows on the forehead: along rows {rows:.0}, along columns {cols:.0}");
    assert!(cols > 2.0 * rows && cols > 100.0, "{rows} {cols}");
}

#[test]
fn the_cheek_raiser_folds_crows_feet_beside_the_eye_and_a_smile_alone_does_not() {
    let s = setup();
    let (w, h) = (800, 800);
    let cam = Camera::preset(View::Front, s.face.skin_bounds, 1.0);
    let folded = with_folds(&s, w, h);
    let plain = RenderOptions::new(w, h);
    // 8 mm out from the left eye's outer corner, where the crow's feet fan out
    let corner = s.face.landmark_position("eye_outer_corner_left").unwrap();
    let c = cam
        .project(corner + Vec3::new(0.8, 0.0, -0.3) * s.face.scale, w, h)
        .unwrap();
    let lum = |img: &RgbImage, x: i32, y: i32| {
        let p = img.get_pixel(x as u32, y as u32).0;
        0.2126 * p[0] as f64 + 0.7152 * p[1] as f64 + 0.0722 * p[2] as f64
    };
    // pixels the folds change in a 40 x 40 window there, and the change between
    // neighbours along rows and down columns (the smooth face taken away)
    let folds_at = |pose: &[(&str, f32)]| -> (usize, f64, f64) {
        let p = posed(&s, pose);
        let a = render(&s.face.mesh, &p, &cam, &folded);
        let b = render(&s.face.mesh, &p, &cam, &plain);
        let (mut n, mut rows, mut cols) = (0, 0.0, 0.0);
        for dy in -20..20 {
            for dx in -20..20 {
                let (x, y) = (c.x as i32 + dx, c.y as i32 + dy);
                if (lum(&a, x, y) - lum(&b, x, y)).abs() >= 1.0 {
                    n += 1;
                }
                let d = |i: &RgbImage, x2, y2| lum(i, x2, y2) - lum(i, x, y);
                rows += (d(&a, x + 1, y) - d(&b, x + 1, y)).abs();
                cols += (d(&a, x, y + 1) - d(&b, x, y + 1)).abs();
            }
        }
        (n, rows, cols)
    };
    let (n, rows, cols) = folds_at(&[("orbicularis_oculi_left", 1.0)]);
    eprintln!("cheek raiser beside the eye: {n} pixels fold, along rows {rows:.0}, down columns {cols:.0}");
    // the creases fan out sideways from the corner, so they change the shading more down
    // a column than along a row
    assert!(n > 200, "{n}");
    assert!(cols > 1.5 * rows, "{rows} {cols}");
    // the smile's lip corner puller alone (no AU6) leaves the eye's corner smooth: the
    // Duchenne smile's marker
    let (n, _, _) = folds_at(&[("zygomatic_major_left", 1.0)]);
    assert!(n < 20, "the smile alone folds {n} pixels beside the eye");
}

/// As the renderer's other bounds (tests/fast_path.rs): the folds are shaded alike by one
/// sample a pixel with edge-adaptive coverage and by full supersampling.
#[test]
fn folds_match_between_the_fast_path_and_full_supersampling() {
    let s = setup();
    for (name, pose) in [("raised", RAISED), ("frown", FROWN)] {
        let p = posed(&s, pose);
        for (view, w, h) in [(View::Front, 480, 480), (View::ThreeQuarter, 320, 320)] {
            let opts = with_folds(&s, w, h);
            let cam = Camera::preset(view, s.face.skin_bounds, opts.aspect());
            let fast = render(&s.face.mesh, &p, &cam, &opts);
            let reference = render_supersampled(&s.face.mesh, &p, &cam, &opts);
            let (n, _, _) = differ(
                &fast,
                &render(&s.face.mesh, &p, &cam, &RenderOptions::new(w, h)),
            );
            assert!(n > 200, "{name} {view}: the folds show ({n} pixels)");
            let (mut max, mut sum, mut far) = (0u8, 0u64, 0usize);
            for (a, b) in fast.pixels().zip(reference.pixels()) {
                let d = (0..3).map(|k| a.0[k].abs_diff(b.0[k])).max().unwrap();
                max = max.max(d);
                sum += (0..3).map(|k| a.0[k].abs_diff(b.0[k]) as u64).sum::<u64>();
                far += (d > 20) as usize;
            }
            let mean = sum as f64 / (w * h * 3) as f64;
            eprintln!("{name} {view}: max {max}, mean {mean:.4}, {far} pixels over 20 levels");
            // A crease's wall is steep: where an edge pixel is shaded half a pixel away
            // from the reference's sample centroid it can differ more than smooth skin
            // (creases closer than 8 pixels fade, see `folds::detail`: without that, 62
            // and 115 levels here).
            assert!(
                max < 50 && mean < 0.05 && far * 10000 < (w * h) as usize,
                "{name} {view}: max {max}, mean {mean}, {far} far"
            );
        }
    }
}

#[test]
fn a_sequence_redraws_folds_exactly() {
    let s = setup();
    let opts = with_folds(&s, 256, 256);
    let cam = Camera::preset(View::Front, s.face.skin_bounds, 1.0);
    let mut seq = Renderer::new();
    for k in [0.0, 0.2, 0.5, 0.5, 1.0, 0.4, 0.0] {
        let pose: Vec<(&str, f32)> = RAISED
            .iter()
            .chain(FROWN)
            .map(|&(n, v)| (n, v * k))
            .collect();
        let p = posed(&s, &pose);
        let want = Renderer::new().render(&s.face.mesh, &p, &cam, &opts);
        assert_eq!(
            seq.render_next(&s.face.mesh, &p, &cam, &opts),
            want.as_raw(),
            "frame at {k}"
        );
    }
}
