//! The ring muscle (the orbital orbicularis oculi, beyond the paper) on the default face,
//! checked with numbers: it raises the cheek under the eye, squeezes the skin beside the
//! outer corner up and down (the crow's feet's squeeze), keeps the lids still and mirrors.

use glam::Vec3;
use oris_face::face::Part;
use oris_face::pose::evaluate_direct;
use oris_face::rig::{RigSpec, DEFAULT_RIG};
mod common;
use common::{at, evaluate, pose, setup};

/// Skin vertices beside the outer corner of the left eye: from `near` to `far` face units
/// out from it and within `half` of its height.
fn beside_outer_corner(near: f32, far: f32, half: f32) -> Vec<usize> {
    let face = &setup().0;
    let c = face.mesh.positions[at("eye_outer_corner_left")];
    (0..face.mesh.positions.len())
        .filter(|&i| {
            let p = face.mesh.positions[i];
            face.parts[i] == Part::Skin
                && p.x > c.x + near
                && p.x < c.x + far
                && (p.y - c.y).abs() < half
                && p.z > c.z - 1.5
        })
        .collect()
}

#[test]
fn the_ring_raises_the_cheek_under_the_eye_and_keeps_the_lids_still() {
    let (face, _, _) = setup();
    let rest = &face.mesh.positions;
    let moved = evaluate(&[("orbicularis_oculi_left", 1.0)]);
    let d = |n: &str| moved[at(n)] - rest[at(n)];
    let mm = 0.1 * face.scale;
    // the cheek under the eye rises 3 mm toward it (measured 3.05)
    assert!(
        d("infraorbital_left").y > 2.5 * mm,
        "{}",
        d("infraorbital_left") / mm
    );
    // the brow's tail comes down a little, a fifth as strongly (measured 0.58 mm)
    let tail = d("brow_outer_left").y;
    assert!(tail < -0.3 * mm && tail > -mm, "{}", tail / mm);
    // the lid margins and the eye corners are the shielded opening: the lids have their own
    // controls (MediaPipe vertices of the left eye's margins, face.toml's eye_left_upper and
    // eye_left_lower; the prepared face keeps the landmark ids)
    let margins = [
        263, 466, 388, 387, 386, 385, 384, 398, 362, 249, 390, 373, 374, 380, 381, 382,
    ];
    for v in margins {
        let dv = moved[v] - rest[v];
        assert!(dv.length() < 0.05 * mm, "vertex {v}: {}", dv / mm);
    }
    // one side only
    assert_eq!(d("infraorbital_right"), Vec3::ZERO);
}

#[test]
fn the_ring_squeezes_the_skin_beside_the_outer_corner_up_and_down_only() {
    let (face, _, _) = setup();
    let rest = &face.mesh.positions;
    let moved = evaluate(&[("orbicularis_oculi_left", 1.0)]);
    // the skin from 3 to 15 mm out from the outer corner, within 8 mm of its height
    let vs = beside_outer_corner(0.3 * face.scale, 1.5 * face.scale, 0.8 * face.scale);
    assert!(vs.len() > 40, "{}", vs.len());
    let spread = |p: &[Vec3], f: fn(Vec3) -> f32| {
        let v: Vec<f32> = vs.iter().map(|&i| f(p[i])).collect();
        v.iter().copied().fold(f32::MIN, f32::max) - v.iter().copied().fold(f32::MAX, f32::min)
    };
    // around the eye (up and down here) it loses 15% (measured): above the 4% at which the
    // rig's crow's feet begin to fold; along the radius it is not squeezed (it stretches 8%)
    let up = spread(&moved, |p| p.y) / spread(rest, |p| p.y);
    let across = spread(&moved, |p| p.x) / spread(rest, |p| p.x);
    assert!(up < 0.9, "{up}");
    assert!(across > 1.0, "{across}");
}

#[test]
fn the_rings_mirror_and_the_fast_path_matches_the_formula() {
    let (face, rig, _) = setup();
    let rest = &face.mesh.positions;
    let left = evaluate(&[("orbicularis_oculi_left", 1.0)]);
    let right = evaluate(&[("orbicularis_oculi_right", 1.0)]);
    for n in ["infraorbital", "brow_outer", "cheek", "zygoma"] {
        let (l, r) = (at(&format!("{n}_left")), at(&format!("{n}_right")));
        let (dl, dr) = (left[l] - rest[l], right[r] - rest[r]);
        let mirrored = Vec3::new(-dr.x, dr.y, dr.z);
        assert!(
            (dl - mirrored).length() < 1e-3 * face.scale,
            "{n}: {dl} {dr}"
        );
    }
    let p = pose(
        rig,
        &[
            ("orbicularis_oculi_left", 0.7),
            ("orbicularis_oculi_right", 0.3),
            ("zygomatic_major_left", 0.5),
        ],
    );
    let direct = evaluate_direct(face, rig, &p);
    let fast = setup().2.evaluate(rig, &p);
    let worst = direct
        .iter()
        .zip(&fast)
        .map(|(a, b)| (*a - *b).length())
        .fold(0.0, f32::max);
    assert!(worst < 1e-5 * face.scale, "{worst}");
}

#[test]
fn bad_ring_entries_are_named() {
    let (face, _, _) = setup();
    for (from, to, want) in [
        (
            "upper_weight = 0.2",
            "upper_weight = 2",
            "upper_weight must be in 0..1",
        ),
        (
            "shield_axes = [1.35, 0.38]",
            "shield_axes = [5, 0.38]",
            "the shield must be smaller than semi_axes",
        ),
        (
            "shield_axes = [1.35, 0.38]",
            "shield_axes = [0, 0.38]",
            "shield_axes must be a positive number",
        ),
        (
            "max_displacement = 0.4\nupper_weight",
            "max_displacement = -0.4\nupper_weight",
            "max_displacement must be a positive number",
        ),
        (
            "centre = { between = [\"eye_inner_corner_left\", \"eye_outer_corner_left\"]",
            "centre = { between = [\"eye_inner_corner_left\", \"eye_outer_corner_lft\"]",
            "centre: unknown landmark 'eye_outer_corner_lft'",
        ),
    ] {
        let bad = DEFAULT_RIG.replacen(from, to, 1);
        assert_ne!(bad, DEFAULT_RIG, "{from}");
        let e = RigSpec::parse(&bad, "ring.toml")
            .unwrap()
            .bind(face, "ring.toml")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("ring.toml") && e.contains("orbicularis_oculi_left") && e.contains(want),
            "{e}"
        );
    }
    // a symmetric ring is written for the left side
    let bad = DEFAULT_RIG.replacen(
        "name = \"orbicularis_oculi_left\"",
        "name = \"orbicularis_oculi\"",
        1,
    );
    let e = RigSpec::parse(&bad, "ring.toml")
        .unwrap()
        .bind(face, "ring.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("must end in _left"), "{e}");
    // an unknown field is a syntax error with its line
    let bad = DEFAULT_RIG.replacen("upper_weight = 0.2", "upper_wieght = 0.2", 1);
    let e = RigSpec::parse(&bad, "ring.toml").unwrap_err().to_string();
    assert!(
        e.starts_with("ring.toml: line") && e.contains("upper_wieght"),
        "{e}"
    );
}
