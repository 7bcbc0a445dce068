//! The prepared canonical face and the default rig, checked with numbers.

use glam::Vec3;
use oris_face::face::Part;
use oris_face::rig::{ControlKind, RigSpec, DEFAULT_RIG};
use oris_face::{pose::evaluate_direct, Face, Pose, PoseField, Rig};
use oris_mesh::Material;
mod common;
use common::{pose, setup};

/// Vertices of lip triangles on one side of the lip line.
fn lip_vertices(face: &Face, upper: bool) -> Vec<usize> {
    let mut v: Vec<usize> = face
        .mesh
        .triangles
        .iter()
        .zip(&face.mesh.materials)
        .filter(|(_, m)| **m == Material::Lips)
        .flat_map(|(t, _)| t.iter().map(|&i| i as usize))
        .filter(|&i| {
            face.parts[i] == Part::Skin
                && if upper {
                    face.lip_side[i] > 0.0
                } else {
                    face.lip_side[i] < 0.0
                }
        })
        .collect();
    v.sort();
    v.dedup();
    v
}

fn inner_gap(face: &Face, p: &[Vec3]) -> f32 {
    let u = p[face.landmark("upper_lip_inner_centre").unwrap() as usize];
    let l = p[face.landmark("lower_lip_inner_centre").unwrap() as usize];
    u.y - l.y
}

#[test]
fn prepared_face_has_the_parts_and_keeps_landmark_ids() {
    let (face, rig, _) = setup();
    let skin = face.skin_vertex_count();
    assert!(
        (3000..20000).contains(&skin),
        "a few thousand skin vertices, got {skin}"
    );
    // landmark ids survive subdivision: the nose tip is still the most forward skin vertex
    let tip = face.landmark_position("nose_tip").unwrap();
    let max_z = face.mesh.positions[..skin]
        .iter()
        .map(|p| p.z)
        .fold(f32::MIN, f32::max);
    assert!((tip.z - max_z).abs() < 0.1, "{} vs {}", tip.z, max_z);
    // chin below mouth below nose below eyes below forehead
    let y = |n: &str| face.landmark_position(n).unwrap().y;
    assert!(y("chin") < y("lower_lip_outer_centre") && y("lower_lip_outer_centre") < y("nose_tip"));
    assert!(
        y("nose_tip") < y("upper_lid_centre_left")
            && y("upper_lid_centre_left") < y("forehead_top")
    );
    // the subject's left is +x
    assert!(face.landmark_position("mouth_corner_left").unwrap().x > 0.0);
    for m in Material::ALL {
        assert!(face.mesh.materials.contains(&m), "{m:?} missing");
    }
    for part in [
        Part::UpperTeeth,
        Part::LowerTeeth,
        Part::Tongue,
        Part::EyeballLeft,
        Part::EyeballRight,
        Part::Attached,
    ] {
        assert!(face.parts.contains(&part), "{part:?} missing");
    }
    // exactly the paper's 25 muscles plus the jaw, and beyond it the procerus and the
    // orbicularis oculi pair (ring muscles)
    assert_eq!(rig.muscle_count(), 25);
    assert_eq!(rig.linear.iter().filter(|m| !m.beyond_paper).count(), 24);
    assert_eq!(rig.linear.iter().filter(|m| m.beyond_paper).count(), 1);
    assert_eq!(rig.rings.len(), 2);
    assert_eq!(
        rig.controls
            .iter()
            .filter(|c| c.kind == ControlKind::Jaw)
            .count(),
        1
    );
    for name in [
        "orbicularis_oris",
        "risorius_left",
        "depressor_labii_inferioris_right",
        "levator_labii_superioris_left",
        "zygomatic_major_right",
        "triangularis_left",
        "jaw",
    ] {
        assert!(rig.control(name).is_some(), "{name}");
    }
    // each linear muscle has a left and a right: the paper's 12 pairs
    let lefts = rig
        .controls
        .iter()
        .filter(|c| c.name.ends_with("_left") && matches!(c.kind, ControlKind::Linear(_)))
        .count();
    let rights = rig
        .controls
        .iter()
        .filter(|c| c.name.ends_with("_right") && matches!(c.kind, ControlKind::Linear(_)))
        .count();
    assert_eq!((lefts, rights), (12, 12));
}

#[test]
fn neutral_mouth_is_sealed_and_the_mouth_is_cut_open() {
    let (face, rig, field) = setup();
    let rest = field.evaluate(rig, &Pose::neutral(rig));
    assert_eq!(rest, face.mesh.positions);
    let g = inner_gap(face, &rest);
    assert!(
        (-0.06..=0.0).contains(&g),
        "closed lips press together slightly: gap {g}"
    );
    // the inner lip centres are different vertices on different chains of one opening
    assert!(face
        .mouth
        .upper
        .contains(&face.landmark("upper_lip_inner_centre").unwrap()));
    assert!(face
        .mouth
        .lower
        .contains(&face.landmark("lower_lip_inner_centre").unwrap()));
    // no triangle joins the upper and lower inner lips
    let up: std::collections::HashSet<u32> = face.mouth.upper[1..face.mouth.upper.len() - 1]
        .iter()
        .copied()
        .collect();
    let lo: std::collections::HashSet<u32> = face.mouth.lower[1..face.mouth.lower.len() - 1]
        .iter()
        .copied()
        .collect();
    for t in &face.mesh.triangles {
        assert!(
            !(t.iter().any(|v| up.contains(v))
                && t.iter().any(|v| lo.contains(v))
                && t.iter().all(|v| up.contains(v) || lo.contains(v)))
        );
    }
}

#[test]
fn jaw_opens_the_lips_and_keeps_the_upper_face() {
    let (face, rig, field) = setup();
    let open = field.evaluate(rig, &pose(rig, &[("jaw", 1.0)]));
    let gap = inner_gap(face, &open);
    assert!(
        gap > 0.12 * face.height,
        "open gap {gap} of face height {}",
        face.height
    );
    let rest = &face.mesh.positions;
    let forehead = face.landmark("forehead_top").unwrap() as usize;
    let nose = face.landmark("nose_tip").unwrap() as usize;
    for i in [
        forehead,
        nose,
        face.landmark("upper_lip_outer_centre").unwrap() as usize,
    ] {
        assert!((open[i] - rest[i]).length() < 1e-6, "vertex {i} moved");
    }
    // every skin vertex above the nose tip stays put, and so do the upper teeth
    let nose_y = rest[nose].y;
    for (i, p) in rest.iter().enumerate() {
        if (face.parts[i] == Part::Skin && p.y > nose_y) || face.parts[i] == Part::UpperTeeth {
            assert!(
                (open[i] - *p).length() < 1e-6,
                "vertex {i} ({:?}) moved",
                face.parts[i]
            );
        }
    }
    // the chin drops; the lower lip centre moves the most of the lip vertices
    let chin = face.landmark("chin").unwrap() as usize;
    assert!(open[chin].y < rest[chin].y - 1.0);
    // lower teeth turn rigidly: distances between them are kept
    let lower: Vec<usize> = (0..rest.len())
        .filter(|&i| face.parts[i] == Part::LowerTeeth)
        .collect();
    let (a, b) = (lower[0], lower[lower.len() - 1]);
    assert!(((open[a] - open[b]).length() - (rest[a] - rest[b]).length()).abs() < 1e-4);
    // smoothly curved: along the lower lip the drop falls from the centre toward the corners
    let drop = |i: u32| rest[i as usize].y - open[i as usize].y;
    let lower_chain = &face.mouth.lower;
    let centre = lower_chain.len() / 2;
    let mid = drop(lower_chain[centre]);
    assert!(
        drop(lower_chain[centre / 2]) < mid && drop(lower_chain[1]) < drop(lower_chain[centre / 2])
    );
}

#[test]
fn lip_trim_keeps_each_muscle_to_its_lip() {
    let (face, rig, field) = setup();
    let rest = &face.mesh.positions;
    let upper = lip_vertices(face, true);
    let lower = lip_vertices(face, false);
    assert!(upper.len() > 50 && lower.len() > 50);
    for side in ["left", "right"] {
        let lls = field.evaluate(
            rig,
            &pose(rig, &[(&format!("levator_labii_superioris_{side}"), 1.0)]),
        );
        assert!(
            lower.iter().all(|&i| lls[i] == rest[i]),
            "LLS moved the lower lip"
        );
        let moved = upper
            .iter()
            .filter(|&&i| (lls[i] - rest[i]).length() > 0.05)
            .count();
        assert!(
            moved > 10,
            "LLS must raise the upper lip ({moved} vertices moved)"
        );
        let dli = field.evaluate(
            rig,
            &pose(rig, &[(&format!("depressor_labii_inferioris_{side}"), 1.0)]),
        );
        assert!(
            upper.iter().all(|&i| dli[i] == rest[i]),
            "DLI moved the upper lip"
        );
        assert!(
            lower
                .iter()
                .filter(|&&i| (dli[i] - rest[i]).length() > 0.05)
                .count()
                > 10
        );
    }
}

#[test]
fn muscles_move_the_way_their_anatomy_says() {
    let (face, rig, field) = setup();
    let rest = &face.mesh.positions;
    let at = |p: &[Vec3], n: &str| p[face.landmark(n).unwrap() as usize];
    let d = |items: &[(&str, f32)], n: &str| {
        let p = field.evaluate(rig, &pose(rig, items));
        at(&p, n) - at(rest, n)
    };
    let zyg = d(&[("zygomatic_major_left", 1.0)], "mouth_corner_left");
    assert!(
        zyg.y > 0.3 && zyg.x > 0.2,
        "zygomatic major raises the corner up and out: {zyg}"
    );
    assert_eq!(
        d(&[("zygomatic_major_left", 1.0)], "mouth_corner_right"),
        Vec3::ZERO,
        "asymmetric"
    );
    let tri = d(&[("triangularis_right", 1.0)], "mouth_corner_right");
    assert!(tri.y < -0.3, "triangularis lowers the corner: {tri}");
    let ris = d(&[("risorius_left", 1.0)], "mouth_corner_left");
    assert!(ris.x > 0.3 && ris.y.abs() < ris.x, "risorius widens: {ris}");
    let fi = d(&[("frontalis_inner_left", 1.0)], "brow_inner_left");
    assert!(fi.y > 0.3, "frontalis inner raises the inner brow: {fi}");
    let fo = d(&[("frontalis_outer_right", 1.0)], "brow_outer_right");
    assert!(fo.y > 0.25, "{fo}");
    let cor = d(&[("corrugator_supercilii_left", 1.0)], "brow_mid_left");
    assert!(
        cor.x < -0.15 && cor.y < 0.0,
        "corrugator draws the brow in and down: {cor}"
    );
    let ment = d(
        &[("mentalis_left", 1.0), ("mentalis_right", 1.0)],
        "chin_front",
    );
    assert!(ment.y > 0.15, "mentalis raises the chin: {ment}");
    let llsan = d(
        &[("levator_labii_superioris_alaeque_nasi_left", 1.0)],
        "nose_ala_left",
    );
    assert!(llsan.y > 0.2, "{llsan}");
    // the sphincter narrows the mouth and pushes the lips forward
    let oo = field.evaluate(rig, &pose(rig, &[("orbicularis_oris", 1.0)]));
    let width = |p: &[Vec3]| at(p, "mouth_corner_left").x - at(p, "mouth_corner_right").x;
    assert!(
        width(&oo) < width(rest) - 0.5,
        "{} vs {}",
        width(&oo),
        width(rest)
    );
    assert!(at(&oo, "upper_lip_outer_centre").z > at(rest, "upper_lip_outer_centre").z + 0.4);
    assert!(at(&oo, "lower_lip_outer_centre").z > at(rest, "lower_lip_outer_centre").z + 0.4);
    // eyelids: -1 shuts the eye, +1 raises the lid
    let shut = field.evaluate(rig, &pose(rig, &[("upper_lid_left", -1.0)]));
    let lid_gap = |p: &[Vec3]| at(p, "upper_lid_centre_left").y - at(p, "lower_lid_centre_left").y;
    assert!(lid_gap(&shut).abs() < 0.06, "shut gap {}", lid_gap(&shut));
    assert!(lid_gap(rest) > 0.5);
    let wide = field.evaluate(rig, &pose(rig, &[("upper_lid_left", 1.0)]));
    assert!(lid_gap(&wide) > lid_gap(rest) + 0.1);
    assert!(
        (lid_gap(&field.evaluate(rig, &pose(rig, &[("upper_lid_right", -1.0)]))) - lid_gap(rest))
            .abs()
            < 1e-6
    );
}

#[test]
fn summation_from_rest_is_order_independent_and_clamps_hold() {
    let (face, rig, field) = setup();
    let rest = &face.mesh.positions;
    let a = [("zygomatic_major_left", 0.7)];
    let b = [("risorius_left", 0.9), ("orbicularis_oris", 0.5)];
    let both = field.evaluate(rig, &pose(rig, &[a[0], b[0], b[1]]));
    let pa = field.evaluate(rig, &pose(rig, &a));
    let pb = field.evaluate(rig, &pose(rig, &b));
    for i in 0..rest.len() {
        let sum = rest[i] + (pa[i] - rest[i]) + (pb[i] - rest[i]);
        assert!((both[i] - sum).length() < 1e-5);
    }
    // the reference path with the muscles listed in reverse order gives the same face
    let mut reversed = rig.clone();
    reversed.linear.reverse();
    for c in &mut reversed.controls {
        if let ControlKind::Linear(k) = c.kind {
            c.kind = ControlKind::Linear(rig.linear.len() - 1 - k);
        }
    }
    let p = pose(rig, &[a[0], b[0], b[1], ("jaw", 0.4)]);
    let direct = evaluate_direct(face, rig, &p);
    let rev = evaluate_direct(face, &reversed, &p);
    for i in 0..rest.len() {
        assert!((direct[i] - rev[i]).length() < 1e-5);
    }
    // a clamp caps the contraction: with clamp 0.6, 1.0 gives what 0.6 gives
    let mut clamped = rig.clone();
    let z = clamped.control("zygomatic_major_left").unwrap();
    clamped.controls[z].clamp = 0.6;
    let full = field.evaluate(&clamped, &pose(&clamped, &[("zygomatic_major_left", 1.0)]));
    let six = field.evaluate(&clamped, &pose(&clamped, &[("zygomatic_major_left", 0.6)]));
    assert_eq!(full, six);
    let unclamped = field.evaluate(rig, &pose(rig, &[("zygomatic_major_left", 1.0)]));
    assert_ne!(full, unclamped);
}

#[test]
fn fast_path_matches_the_formulas() {
    let (face, rig, field) = setup();
    let tol = 1e-5 * face.height;
    let mut poses = vec![Pose::neutral(rig)];
    for i in 0..rig.controls.len() {
        let mut p = Pose::neutral(rig);
        p.values[i] = rig.controls[i].max;
        poses.push(p);
        if rig.controls[i].min < 0.0 {
            let mut p = Pose::neutral(rig);
            p.values[i] = rig.controls[i].min;
            poses.push(p);
        }
    }
    // and everything at once at odd values
    let mut all = Pose::neutral(rig);
    for (i, c) in rig.controls.iter().enumerate() {
        all.values[i] = c.min + (c.max - c.min) * (0.3 + 0.05 * (i % 7) as f32);
    }
    poses.push(all);
    for p in &poses {
        let fast = field.evaluate(rig, p);
        let direct = evaluate_direct(face, rig, p);
        let worst = fast
            .iter()
            .zip(&direct)
            .map(|(a, b)| (*a - *b).length())
            .fold(0.0, f32::max);
        assert!(worst <= tol, "fast vs direct differ by {worst}");
    }
}

#[test]
fn every_control_at_its_clamp_stays_on_the_face() {
    let (face, rig, field) = setup();
    let (lo, hi) = face.skin_bounds;
    let margin = 0.1 * face.height;
    for (i, c) in rig.controls.iter().enumerate() {
        for v in [c.min, c.clamp] {
            let mut p = Pose::neutral(rig);
            p.values[i] = v;
            for (k, q) in field.evaluate(rig, &p).iter().enumerate() {
                assert!(q.is_finite(), "{} = {v}: NaN at {k}", c.name);
                assert!(
                    q.cmpge(lo - margin).all() && q.cmple(hi + margin).all(),
                    "{} = {v}: vertex {k} at {q} leaves the face box",
                    c.name
                );
            }
        }
    }
}

#[test]
fn bad_rigs_and_poses_are_named() {
    let (face, rig, _) = setup();
    let broken = DEFAULT_RIG.replace(
        "insertion = \"upper_lip_left\"",
        "insertion = \"upper_lip_nowhere\"",
    );
    let e = RigSpec::parse(&broken, "mine.toml")
        .unwrap()
        .bind(face, "mine.toml")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("mine.toml")
            && e.contains("levator_labii_superioris_left")
            && e.contains("upper_lip_nowhere"),
        "{e}"
    );
    let e = RigSpec::parse(
        "[[linear]]\nname = \"x\"\nzone_deg = \"wide\"\n",
        "bad.toml",
    )
    .unwrap_err()
    .to_string();
    assert!(e.starts_with("bad.toml: line 3"), "{e}");
    let negative = DEFAULT_RIG.replacen("zone_deg = 30", "zone_deg = -3", 1);
    let e = RigSpec::parse(&negative, "neg.toml")
        .unwrap()
        .bind(face, "neg.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("zone_deg must be a positive number"), "{e}");
    // a bone with no reach, or along a landmark the face lacks
    for (from, to, want) in [
        (
            "reach = 1.0",
            "reach = 0",
            "reach must be a positive number",
        ),
        (
            "\"glabella\", \"brow_inner_low_left\"",
            "\"glabela\", \"brow_inner_low_left\"",
            "along[3]: unknown landmark 'glabela'",
        ),
    ] {
        let bad = DEFAULT_RIG.replacen(from, to, 1);
        assert_ne!(bad, DEFAULT_RIG, "{from}");
        let e = RigSpec::parse(&bad, "bone.toml")
            .unwrap()
            .bind(face, "bone.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("brow_ridge") && e.contains(want), "{e}");
    }
    let mut p = Pose::neutral(rig);
    let e = p
        .set(rig, "zygomatic_major_lft", 0.5)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("unknown control 'zygomatic_major_lft'") && e.contains("zygomatic_major_left"),
        "{e}"
    );
    let e = p.set(rig, "jaw", 1.5).unwrap_err().to_string();
    assert_eq!(e, "jaw = 1.5: out of range, allowed 0 to 1");
    assert!(p.set(rig, "upper_lid_left", -1.0).is_ok());
}

#[test]
fn the_jaw_turns_the_chin_but_not_a_full_heads_neck() {
    use oris_face::description::{FaceDescription, CANONICAL_DESCRIPTION, CANONICAL_OBJ};
    use oris_mesh::TriMesh;
    let mut mesh = TriMesh::from_obj(CANONICAL_OBJ, "canonical").unwrap();
    let n0 = mesh.positions.len();
    let chin = mesh.positions[152];
    // a neck: a 7 x 12 sheet hanging below the chin, 1 to 12 units down, set back
    let (cols, rows) = (7u32, 12u32);
    for r in 0..rows {
        for c in 0..cols {
            let x = (c as f32 - 3.0) * 1.2;
            mesh.positions
                .push(Vec3::new(x, chin.y - 1.0 - r as f32, chin.z - 3.0));
        }
    }
    for r in 0..rows - 1 {
        for c in 0..cols - 1 {
            let v = |r: u32, c: u32| n0 as u32 + r * cols + c;
            mesh.triangles.push([v(r, c), v(r + 1, c), v(r, c + 1)]);
            mesh.triangles
                .push([v(r, c + 1), v(r + 1, c), v(r + 1, c + 1)]);
            mesh.materials.extend([Material::Skin; 2]);
        }
    }
    let desc =
        FaceDescription::parse(CANONICAL_DESCRIPTION, "face.toml", mesh.positions.len()).unwrap();
    let face = Face::prepare(mesh, &desc).unwrap();
    let rig = Rig::default_for(&face);
    let w = rig.jaw.weights(&face);
    let (canonical, crig, _) = setup();
    let w0 = crig.jaw.weights(canonical);
    // the face's own skin turns as on the face mask
    for v in [152usize, 17, 14, 175, 199] {
        assert!(
            (w[v] - w0[v]).abs() < 1e-6,
            "vertex {v}: {} vs {}",
            w[v],
            w0[v]
        );
    }
    assert!(w[152] > 0.8, "the chin turns with the jaw: {}", w[152]);
    // the neck: fading within one reach (2.5 reference cm) below the chin, then still
    let reach = rig.jaw.reach;
    for r in 0..rows {
        let v = n0 + (r * cols + 3) as usize;
        let below = chin.y - face.mesh.positions[v].y;
        if below >= reach {
            assert_eq!(
                w[v], 0.0,
                "neck vertex {below:.1} below the chin turns by {}",
                w[v]
            );
        }
    }
    let first = w[n0 + 3];
    assert!(
        first > 0.0 && first < w[152],
        "the throat just below the chin follows partly"
    );
    // the neck here is a piece of its own: named, with its vertices and where it lies
    assert!(canonical.warnings.is_empty(), "{:?}", canonical.warnings);
    assert_eq!(face.warnings.len(), 1, "{:?}", face.warnings);
    let warning = &face.warnings[0];
    let ids = format!("84 vertices (ids {n0}..{})", n0 + 83);
    assert!(
        warning.contains("1 piece of the mesh is not joined to the face"),
        "{warning}"
    );
    assert!(
        warning.contains(&ids) && warning.contains("nearest chin"),
        "{warning}"
    );
}

#[test]
fn a_blink_moves_the_lid_but_not_the_brow_above_it() {
    let (face, rig, field) = setup();
    let rest = &face.mesh.positions;
    // the vertices of the brow's triangles, left side (+x)
    let mut brow: Vec<usize> = face
        .mesh
        .triangles
        .iter()
        .zip(&face.mesh.materials)
        .filter(|(_, m)| **m == Material::Brow)
        .flat_map(|(t, _)| t.iter().map(|&i| i as usize))
        .filter(|&i| rest[i].x > 0.0)
        .collect();
    brow.sort_unstable();
    brow.dedup();
    assert!(brow.len() > 20, "{} brow vertices", brow.len());
    for value in [-1.0, 1.0] {
        let posed = field.evaluate(rig, &pose(rig, &[("upper_lid_left", value)]));
        let most = brow
            .iter()
            .map(|&i| (posed[i] - rest[i]).length())
            .fold(0.0, f32::max);
        assert!(most < 1e-4, "lid {value}: a brow vertex moves {most}");
        // while the lid margin travels
        let margin = (posed[face.landmark("upper_lid_centre_left").unwrap() as usize]
            - rest[face.landmark("upper_lid_centre_left").unwrap() as usize])
            .length();
        assert!(margin > 0.05, "lid {value}: the margin moves {margin}");
    }
}

/// The left brow's outline: the edges with a brow triangle on one side only, walked as a
/// loop, as x, y points of the rest face.
fn brow_outline(face: &Face) -> Vec<glam::Vec2> {
    let pos = &face.mesh.positions;
    let mut count = std::collections::HashMap::new();
    for (t, m) in face.mesh.triangles.iter().zip(&face.mesh.materials) {
        if *m == Material::Brow && pos[t[0] as usize].x > 0.0 {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                *count.entry((a.min(b), a.max(b))).or_insert(0) += 1;
            }
        }
    }
    let mut next = std::collections::HashMap::<u32, Vec<u32>>::new();
    for (&(a, b), &n) in &count {
        if n == 1 {
            next.entry(a).or_default().push(b);
            next.entry(b).or_default().push(a);
        }
    }
    let start = *next.keys().min().unwrap();
    let (mut loop_, mut prev, mut at) = (vec![start], u32::MAX, start);
    loop {
        let n = next[&at].iter().copied().find(|&v| v != prev).unwrap();
        if n == start {
            break;
        }
        loop_.push(n);
        (prev, at) = (at, n);
        assert!(loop_.len() <= next.len(), "the outline is not one loop");
    }
    loop_.iter().map(|&v| pos[v as usize].truncate()).collect()
}

#[test]
fn the_brows_edge_is_a_smooth_curve_not_the_triangles_saw_teeth() {
    let (face, _, _) = setup();
    let o = brow_outline(face);
    assert!(o.len() > 30, "{} outline vertices", o.len());
    // total absolute turning along the loop: 2 pi for a convex curve, a little more for
    // the brow's gentle concavities; every saw tooth adds about 2 x 90 degrees
    let n = o.len();
    let turning: f32 = (0..n)
        .map(|i| {
            let (a, b, c) = (o[(i + n - 1) % n], o[i], o[(i + 1) % n]);
            (b - a).angle_to(c - b).abs()
        })
        .sum();
    assert!(
        turning < 3.0 * std::f32::consts::PI,
        "turning {:.1} pi over {n} vertices",
        turning / std::f32::consts::PI
    );
}

#[test]
fn raised_or_lowered_brows_slide_over_the_brow_ridge_instead_of_sinking() {
    let (face, rig, field) = setup();
    let rest = &face.mesh.positions;
    let normals = face.mesh.vertex_normals(rest);
    let slide = oris_face::bone::Slide::of(face, &rig.bones);
    let eye_y = face.landmark_position("upper_lid_centre_left").unwrap().y;
    let over_bone = (0..rest.len()).filter(|&i| slide.weight(i) == 1.0).count();
    assert!(
        over_bone > 200,
        "{over_bone} vertices lie fully over the brow ridge"
    );
    let sets: [&[(&str, f32)]; 3] = [
        &[("frontalis_inner_left", 1.0), ("frontalis_outer_left", 1.0)],
        &[("corrugator_supercilii_left", 1.0), ("procerus", 1.0)],
        &[
            ("frontalis_inner_left", 1.0),
            ("corrugator_supercilii_left", 0.6),
        ],
    ];
    for set in sets {
        let posed = field.evaluate(rig, &pose(rig, set));
        let (mut on_bone, mut near) = (0.0f32, 0.0f32);
        for i in 0..rest.len() {
            let inward = (posed[i] - rest[i]).dot(normals[i]);
            if slide.weight(i) == 1.0 {
                on_bone = on_bone.min(inward);
            } else if rest[i].y > eye_y + 0.3 && face.parts[i] == Part::Skin {
                near = near.min(inward);
            }
        }
        // over the bone no muscle pulls the skin in; around it, far less than the 6.6 mm of
        // raised brows without the bone
        assert!(on_bone > -1e-5, "{set:?}: {on_bone} into the bone");
        assert!(near > -0.25, "{set:?}: {near} in beside the bone");
        // and the brow still moves as much: the insertion's travel is along the skin
    }
    // the brow still rises and falls by its muscles
    let up = field.evaluate(rig, &pose(rig, sets[0]));
    let down = field.evaluate(rig, &pose(rig, sets[1]));
    let i = face.landmark("brow_mid_left").unwrap() as usize;
    assert!(up[i].y - rest[i].y > 0.4, "{}", up[i].y - rest[i].y);
    assert!(down[i].y - rest[i].y < -0.2, "{}", down[i].y - rest[i].y);
}

#[test]
fn inner_lip_contours_deep_behind_the_lips_are_warned_of() {
    use oris_face::description::{FaceDescription, CANONICAL_DESCRIPTION, CANONICAL_OBJ};
    use oris_face::TriMesh;
    // the canonical face with the inner lip edge pushed 1.5 cm into the head, as a contour
    // drawn along a mouth socket's seam would lie
    let mut mesh = TriMesh::from_obj(CANONICAL_OBJ, "canonical").unwrap();
    let desc =
        FaceDescription::parse(CANONICAL_DESCRIPTION, "face.toml", mesh.positions.len()).unwrap();
    let scale = (mesh.positions[10] - mesh.positions[152]).length() / 17.67;
    let inner: std::collections::BTreeSet<u32> = ["inner_lip_upper", "inner_lip_lower"]
        .iter()
        .flat_map(|n| desc.contours[*n].clone())
        .collect();
    for &v in &inner {
        mesh.positions[v as usize].z -= 1.5 * scale;
    }
    let face = Face::prepare(mesh, &desc).unwrap();
    assert_eq!(face.warnings.len(), 1, "{:?}", face.warnings);
    let w = &face.warnings[0];
    assert!(
        w.contains("inner lip contours lie 3") && w.contains("where the lips meet"),
        "{w}"
    );
    // the canonical face itself: 6% of the mouth's width, no warning
    let (canonical, _, _) = setup();
    assert!(canonical.warnings.is_empty(), "{:?}", canonical.warnings);
}

#[test]
fn a_frown_bunches_the_skin_between_the_brows_outward_and_raised_brows_do_not() {
    let (face, rig, field) = setup();
    let rest = &face.mesh.positions;
    let normals = face.mesh.vertex_normals(rest);
    assert!(rig.skin_thickness > 0.0, "the default rig bunches");
    // the same rig with flat skin
    let flat_spec = DEFAULT_RIG
        .to_string()
        .replace("[skin]\nthickness = 0.3", "[skin]\nthickness = 0");
    assert_ne!(
        flat_spec, DEFAULT_RIG,
        "the default rig's [skin] section moved"
    );
    let flat = RigSpec::parse(&flat_spec, "flat")
        .unwrap()
        .bind(face, "flat")
        .unwrap();
    let flat_field = PoseField::new(face, &flat);
    let glabella = face.landmark_position("glabella").unwrap();
    let mm = face.scale / 10.0;
    // the most any skin vertex within 1.5 cm of the glabella rises out of the face
    let outward = |posed: &[Vec3]| {
        (0..rest.len())
            .filter(|&i| {
                face.parts[i] == Part::Skin && (rest[i] - glabella).length() < 1.5 * face.scale
            })
            .map(|i| (posed[i] - rest[i]).dot(normals[i]))
            .fold(0.0f32, f32::max)
            / mm
    };
    let frown = [
        ("corrugator_supercilii_left", 1.0),
        ("corrugator_supercilii_right", 1.0),
        ("procerus", 1.0),
    ];
    let bunched = outward(&field.evaluate(rig, &pose(rig, &frown)));
    let smooth = outward(&flat_field.evaluate(&flat, &pose(&flat, &frown)));
    // the squeezed skin rises by a millimetre or more, never more than the tissue is thick
    assert!(
        bunched - smooth > 1.0,
        "bunched {bunched:.2} mm, flat {smooth:.2} mm"
    );
    assert!(bunched < 3.0 + smooth, "bunched {bunched:.2} mm");
    // the frontalis' squeeze is the scalp's (bunching 0): raised brows move exactly as flat
    let raise = [("frontalis_inner_left", 1.0), ("frontalis_outer_left", 1.0)];
    let a = field.evaluate(rig, &pose(rig, &raise));
    let b = flat_field.evaluate(&flat, &pose(&flat, &raise));
    assert_eq!(a, b);
    // the bunching moves no vertex the muscle does not already move
    let f = &field.linear[rig.linear.iter().position(|m| m.bunching > 0.0).unwrap()];
    let g = &flat_field.linear[rig.linear.iter().position(|m| m.bunching > 0.0).unwrap()];
    assert_eq!(f.vertices, g.vertices);
}

#[test]
fn the_chin_raiser_bunches_the_chin_boss_over_its_bone_instead_of_sinking_it() {
    let (face, rig, field) = setup();
    let rest = &face.mesh.positions;
    let normals = face.mesh.vertex_normals(rest);
    let chin = rig
        .bones
        .iter()
        .position(|b| b.name == "mental_protuberance")
        .expect("the default rig has a chin bone");
    let slide = oris_face::bone::Slide::of(face, &rig.bones[chin..=chin]);
    let over: Vec<usize> = (0..rest.len())
        .filter(|&i| slide.weight(i) == 1.0)
        .collect();
    assert!(
        over.len() > 30,
        "{} vertices over the chin bone",
        over.len()
    );
    let posed = field.evaluate(
        rig,
        &pose(rig, &[("mentalis_left", 1.0), ("mentalis_right", 1.0)]),
    );
    let mm = face.scale / 10.0;
    let out: Vec<f32> = over
        .iter()
        .map(|&i| (posed[i] - rest[i]).dot(normals[i]) / mm)
        .collect();
    let (inward, outward) = out
        .iter()
        .fold((0.0f32, 0.0f32), |(a, b), &d| (a.min(d), b.max(d)));
    // without the bone the chin sank 2.7 mm; over it nothing sinks, and the boss rises
    assert!(inward > -0.05, "{inward:.2} mm into the chin");
    assert!(outward > 0.8, "the chin boss rises {outward:.2} mm");
}
