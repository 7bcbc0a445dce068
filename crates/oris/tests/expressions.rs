//! The emotions reach the ranges of published measurements of posed expressions
//! (docs/expressions.md): the face is 176.7 mm chin to hairline at the reference size, so
//! 1% of the face height is 1.77 mm. And the lip margins narrow the red a camera sees.

use oris::face::measure::{measure_expression, ExpressionMeasurements};
use oris::Character;
use std::sync::OnceLock;

fn character() -> &'static Character {
    static C: OnceLock<Character> = OnceLock::new();
    C.get_or_init(Character::embedded)
}

fn emotion(name: &str) -> ExpressionMeasurements {
    let c = character();
    let pose = c.expressions.emotion(name, 1.0).unwrap().to_pose(&c.rig);
    measure_expression(&c.face, &c.field.evaluate(&c.rig, &pose)).unwrap()
}

/// Millimetres at the reference face height.
fn mm(share: f32) -> f32 {
    share * 176.7
}

#[test]
fn surprise_raises_the_whole_brow_in_an_arch_with_white_above_the_iris() {
    let s = emotion("surprise");
    // a maximal posed brow lift is 10.6 +- 2.5 mm, 6.0 to 13.1 (Jorge et al. 2012)
    for (part, v) in [
        ("inner", s.brow_inner),
        ("mid", s.brow_mid),
        ("outer", s.brow_outer),
    ] {
        assert!(
            (6.0..=13.1).contains(&mm(v)),
            "brow {part} rises {:.1} mm",
            mm(v)
        );
    }
    // an arch: the middle at least as high as the head, not the oblique brow of fear
    assert!(s.brow_mid >= s.brow_inner, "{s:?}");
    // the upper lid rests 2-3 mm below the top of the iris: white shows once it rises more
    assert!(mm(s.upper_lid) > 3.0, "upper lid {:.1} mm", mm(s.upper_lid));
    assert!(s.eye_aperture > 1.4, "{s:?}");
}

#[test]
fn anger_lowers_and_draws_the_brows_together_with_a_glare() {
    let a = emotion("anger");
    assert!(
        mm(a.brow_inner) < -4.0,
        "brow heads drop {:.1} mm",
        mm(a.brow_inner)
    );
    assert!(
        mm(a.brow_gap) < -4.0,
        "brows draw together {:.1} mm",
        mm(a.brow_gap)
    );
    // a glare: the upper lid raised, the lower lid tensed up, the eye not narrowed
    assert!(a.upper_lid > 0.0 && a.lower_lid > 0.0, "{a:?}");
    assert!((0.85..=1.2).contains(&a.eye_aperture), "{a:?}");
}

#[test]
fn fear_and_sadness_raise_the_inner_brows_more_than_the_outer() {
    let (f, s) = (emotion("fear"), emotion("sadness"));
    assert!(s.brow_inner > s.brow_outer + 0.02, "sadness {s:?}");
    assert!(
        f.brow_inner > 0.02 && f.brow_gap < s.brow_gap + 0.01,
        "fear {f:?}"
    );
    // sadness lowers the mouth corners; fear widens the eyes
    assert!(mm(s.mouth_corner_down) > 4.0, "{s:?}");
    assert!(f.eye_aperture > 1.3, "{f:?}");
}

#[test]
fn happiness_lifts_the_mouth_corners_as_far_as_a_posed_smile_and_narrows_the_eyes() {
    let h = emotion("happiness");
    // the mouth corner in a posed smile moves 9.3 +- 2.8 mm, 6.5 to 12.1 (Jorge et al. 2012);
    // here the rise alone
    assert!(
        (6.45..=12.11).contains(&mm(-h.mouth_corner_down)),
        "{:.1} mm",
        mm(-h.mouth_corner_down)
    );
    assert!(h.nasolabial > 0.02, "{h:?}");
    // the cheek raiser (the orbicularis oculi, beyond the paper) lifts the cheek under the
    // eye and narrows the eye from below
    assert!(mm(h.cheek) > 1.5, "cheek {:.1} mm", mm(h.cheek));
    assert!(h.eye_aperture < 0.85 && h.lower_lid > 0.0, "{h:?}");
}

/// Pixels of the lips' red a front camera on the mouth sees (320 x 240).
fn red_pixels(controls: &[(&str, f32)], aus: &str) -> usize {
    use oris::face::mesh::Material;
    use oris::render::{triangle_ids, View};
    let c = character();
    let mut pose = if aus.is_empty() {
        oris::face::Pose::neutral(&c.rig)
    } else {
        c.expressions.parse_aus(aus).unwrap().to_pose(&c.rig)
    };
    for (n, v) in controls {
        pose.set(&c.rig, n, *v).unwrap();
    }
    let p = c.field.evaluate(&c.rig, &pose);
    let camera = c.camera(View::Front, 320.0 / 240.0, oris::Framing::Mouth);
    triangle_ids(&c.face.mesh, &p, &camera, 320, 240)
        .into_iter()
        .filter(|&t| t != u32::MAX && c.face.mesh.materials[t as usize] == Material::Lips)
        .count()
}

/// The visible red in pixels, not only at the centre landmarks (`crates/oris-face/tests/
/// lip_margin.rs`): the whole lips, corners included, seen by the renderer's depth test.
#[test]
fn the_lip_margins_narrow_the_red_the_camera_sees() {
    let rest = red_pixels(&[], "") as f32;
    let margins = [
        ("marginalis_upper_left", 1.0),
        ("marginalis_upper_right", 1.0),
        ("marginalis_lower_left", 1.0),
        ("marginalis_lower_right", 1.0),
    ];
    let full = red_pixels(&margins, "") as f32 / rest;
    let press = red_pixels(&[], "24") as f32 / rest;
    let suck = red_pixels(&[], "28") as f32 / rest;
    // the four margins at 1 leave 46% of the red pixels of rest (2772 in the close-up), the
    // lip pressor (AU24) 62%, the lip suck (AU28) 46% (measured); the lips do not vanish
    assert!(full < 0.55 && full > 0.35, "{full}");
    assert!(press < 0.7 && press > full, "{press}");
    assert!(suck < 0.55, "{suck}");
}
