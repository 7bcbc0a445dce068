//! Emotions, action units, visemes and their blends, checked through measurements.

use glam::Vec3;
use oris_face::measure::{measure, Measurements};
use oris_face::{Face, Pose, PoseField, Rig};
use oris_speech::expression::{mirror_pose, Expressions, Posture};
use oris_speech::phoneme::Inventory;
use oris_speech::viseme::{blend, BlendMode, BlendRules, Visemes};
use oris_speech::KeepRules;
use std::sync::OnceLock;

struct World {
    face: Face,
    rig: Rig,
    field: PoseField,
    x: Expressions,
    v: Visemes,
    rules: BlendRules,
    keep: KeepRules,
}

/// Every emotion of the embedded set but neutral: speech must stay intact under each.
fn emotions() -> Vec<&'static str> {
    let names: Vec<&str> = world()
        .x
        .emotions
        .keys()
        .map(|n| n.as_str())
        .filter(|n| *n != "neutral")
        .collect();
    assert!(names.len() >= 7, "{names:?}");
    names
}

fn world() -> &'static World {
    static W: OnceLock<World> = OnceLock::new();
    W.get_or_init(|| {
        let face = Face::canonical();
        let rig = Rig::default_for(&face);
        let field = PoseField::new(&face, &rig);
        World {
            face,
            field,
            x: Expressions::embedded(),
            v: Visemes::embedded(),
            rules: BlendRules::embedded(),
            keep: KeepRules::compile(&BlendRules::embedded(), &rig),
            rig,
        }
    })
}

fn m_pose(p: &Pose) -> Measurements {
    let w = world();
    measure(&w.face, &w.rig, &w.field.evaluate(&w.rig, p))
}

fn viseme(code: &str) -> Measurements {
    let w = world();
    m_pose(
        &w.v.get(code)
            .unwrap_or_else(|| panic!("viseme {code}"))
            .at(0.0)
            .to_pose(&w.rig),
    )
}

fn blended(emotion: &str, code: &str, mode: BlendMode) -> Pose {
    let w = world();
    let vis = w.v.get(code).unwrap();
    let keep = w.keep.of(vis.keep.as_deref());
    blend(
        &w.rig,
        &w.x.emotion(emotion, 1.0).unwrap(),
        1.0,
        &vis.at(0.0),
        1.0,
        keep,
        mode,
    )
}

#[test]
fn every_dectalk_phoneme_has_a_viseme_that_names_real_controls() {
    let w = world();
    let inv = Inventory::dectalk();
    assert!(w.v.list.len() >= 56);
    for p in inv.iter() {
        assert!(w.v.get(&p.code).is_some(), "no viseme for /{}/", p.code);
    }
    w.v.check(&w.rig, &w.rules).unwrap();
    // diphthongs are glides with two postures
    for code in ["ey", "ay", "aw", "ow", "oy", "yu"] {
        let v = w.v.get(code).unwrap();
        assert!(v.is_glide(), "{code}");
        assert_ne!(v.at(0.0), v.at(1.0));
    }
    assert!(!w.v.get("aa").unwrap().is_glide());
}

#[test]
fn vowels_open_in_order_and_rounded_ones_protrude() {
    let (aa, eh, ih, iy) = (viseme("aa"), viseme("eh"), viseme("ih"), viseme("iy"));
    assert!(
        aa.lip_opening > eh.lip_opening
            && eh.lip_opening > ih.lip_opening
            && ih.lip_opening > iy.lip_opening,
        "{} {} {} {}",
        aa.lip_opening,
        eh.lip_opening,
        ih.lip_opening,
        iy.lip_opening
    );
    assert!(aa.jaw_deg > eh.jaw_deg && eh.jaw_deg > ih.jaw_deg);
    for code in ["uw", "w"] {
        let r = viseme(code);
        assert!(
            r.protrusion > iy.protrusion + 0.01,
            "{code} protrudes: {} vs {}",
            r.protrusion,
            iy.protrusion
        );
        assert!(
            r.lip_width < iy.lip_width - 0.03,
            "{code} is narrower: {} vs {}",
            r.lip_width,
            iy.lip_width
        );
    }
}

#[test]
fn bilabials_close_under_every_emotion() {
    let w = world();
    for code in ["p", "b", "m"] {
        assert_eq!(viseme(code).lip_opening, 0.0, "/{code}/ closes");
        for emotion in emotions() {
            let aware = m_pose(&blended(emotion, code, BlendMode::SpeechAware));
            assert_eq!(
                aware.lip_opening, 0.0,
                "/{code}/ with {emotion} stays closed (speech-aware)"
            );
        }
        // the paper's weighted blend lets surprise's open jaw part the lips
        let weighted = m_pose(&blended("surprise", code, BlendMode::Weighted));
        assert!(weighted.lip_opening > 0.02, "{}", weighted.lip_opening);
    }
    // the emotion still shows: surprise raises the brows over a closed /m/
    let p = w
        .field
        .evaluate(&w.rig, &blended("surprise", "m", BlendMode::SpeechAware));
    let brow = w.face.landmark("brow_inner_left").unwrap() as usize;
    assert!(p[brow].y > w.face.mesh.positions[brow].y + 0.3);
}

#[test]
fn labiodentals_put_the_lower_lip_at_the_upper_teeth() {
    let w = world();
    for code in ["f", "v"] {
        let alone = ("no emotion", w.v.get(code).unwrap().at(0.0).to_pose(&w.rig));
        let under = emotions()
            .into_iter()
            .map(|e| (e, blended(e, code, BlendMode::SpeechAware)));
        for (emotion, pose) in std::iter::once(alone).chain(under) {
            let m = m_pose(&pose);
            // back to face units (cm): the incisal edge rests on the lower lip, the lip's edge
            // at most 2 mm below it and at most 5 mm above it (the lip's front band), just in
            // front of the teeth
            let d = m.lower_lip_to_upper_teeth * w.face.height;
            assert!(
                d.y > -0.2 && d.y < 0.5,
                "/{code}/ ({emotion}): lower lip edge {:.3} cm from the incisal edge height",
                d.y
            );
            assert!(
                d.z > -0.1 && d.z < 0.45,
                "/{code}/ ({emotion}): lower lip {:.3} cm in front of the upper teeth",
                d.z
            );
        }
    }
    // other visemes keep the lower lip well below the upper teeth
    let aa = viseme("aa").lower_lip_to_upper_teeth * w.face.height;
    assert!(aa.y < -0.8);
}

#[test]
fn dentals_show_the_tongue_between_the_teeth_under_every_emotion_and_l_raises_the_tip() {
    let w = world();
    for code in ["th", "dh"] {
        let alone = ("no emotion", viseme(code));
        let under = emotions()
            .into_iter()
            .map(|e| (e, m_pose(&blended(e, code, BlendMode::SpeechAware))));
        for (emotion, m) in std::iter::once(alone).chain(under) {
            let tip = m.tongue_tip * w.face.height;
            assert!(
                tip.z > 0.0,
                "/{code}/ ({emotion}): the tongue tip passes the upper incisors ({:.3} cm)",
                tip.z
            );
            assert!(
                tip.y < 0.05,
                "/{code}/ ({emotion}): below the upper incisal edge ({:.3})",
                tip.y
            );
        }
    }
    let l = viseme("l").tongue_tip * w.face.height;
    let rest = viseme("_").tongue_tip * w.face.height;
    assert!(
        l.y > rest.y + 0.5 && l.y > -0.1,
        "/l/ raises the tip: {:.3} vs rest {:.3}",
        l.y,
        rest.y
    );
}

#[test]
fn blend_weights_zero_and_one_give_the_pure_postures() {
    let w = world();
    let e = w.x.emotion("happiness", 1.0).unwrap();
    let vis = w.v.get("aa").unwrap();
    let keep = w.keep.of(vis.keep.as_deref());
    for mode in [BlendMode::Weighted, BlendMode::SpeechAware] {
        assert_eq!(
            blend(&w.rig, &e, 1.0, &vis.at(0.0), 0.0, keep, mode),
            e.to_pose(&w.rig)
        );
        assert_eq!(
            blend(&w.rig, &e, 0.0, &vis.at(0.0), 1.0, keep, mode),
            vis.at(0.0).to_pose(&w.rig)
        );
    }
    // the weighted blend of happiness with /aa/ is the clamped sum (figure 6)
    let both = blend(
        &w.rig,
        &e,
        1.0,
        &vis.at(0.0),
        1.0,
        keep,
        BlendMode::Weighted,
    );
    for (i, c) in w.rig.controls.iter().enumerate() {
        let sum = (e.value_for(&c.name) + vis.at(0.0).value_for(&c.name)).clamp(c.min, c.max);
        assert!((both.values[i] - sum).abs() < 1e-6, "{}", c.name);
    }
    // happy /aa/ is open and wider than plain /aa/
    let (plain, happy) = (viseme("aa"), m_pose(&both));
    assert!(happy.lip_opening > 0.5 * plain.lip_opening && happy.lip_width > plain.lip_width);
}

#[test]
fn contempt_is_one_sided_and_mirrors_to_the_other_side() {
    let w = world();
    let contempt = w.x.emotion("contempt", 1.0).unwrap().to_pose(&w.rig);
    let p = w.field.evaluate(&w.rig, &contempt);
    let rest = &w.face.mesh.positions;
    let corner = |n: &str| {
        let i = w.face.landmark(n).unwrap() as usize;
        p[i] - rest[i]
    };
    let (l, r) = (corner("mouth_corner_left"), corner("mouth_corner_right"));
    assert!(
        l.length() > 0.25 && r.length() < 0.1 * l.length(),
        "left {l} right {r}"
    );
    // the mirrored pose is the right-sided contempt written with R action units
    let right =
        w.x.parse_aus(&w.x.emotions["contempt"].aus.replace('L', "R"))
            .unwrap()
            .to_pose(&w.rig);
    assert_eq!(mirror_pose(&w.rig, &contempt), right);
    // and its face is the mirror image: the left corner's travel, reflected in x
    let q = w.field.evaluate(&w.rig, &right);
    let ri = w.face.landmark("mouth_corner_right").unwrap() as usize;
    let mirrored = l * Vec3::new(-1.0, 1.0, 1.0);
    assert!(
        ((q[ri] - rest[ri]) - mirrored).length() < 0.03,
        "{} vs {}",
        q[ri] - rest[ri],
        mirrored
    );
}

#[test]
fn emotions_move_what_their_action_units_say() {
    let w = world();
    let rest = &w.face.mesh.positions;
    let travel = |emotion: &str, n: &str| {
        let p = w
            .field
            .evaluate(&w.rig, &w.x.emotion(emotion, 1.0).unwrap().to_pose(&w.rig));
        let i = w.face.landmark(n).unwrap() as usize;
        p[i] - rest[i]
    };
    assert!(
        travel("happiness", "mouth_corner_left").y > 0.4
            && travel("happiness", "mouth_corner_right").y > 0.4
    );
    assert!(
        travel("sadness", "mouth_corner_left").y < -0.2
            && travel("sadness", "brow_inner_left").y > 0.3
    );
    let (brow, chin) = (
        travel("surprise", "brow_outer_left"),
        travel("surprise", "chin"),
    );
    assert!(
        brow.y > 0.3 && chin.y < -0.5,
        "surprise: brow {brow} chin {chin}"
    );
    assert!(travel("anger", "brow_mid_left").y < -0.05 && travel("anger", "brow_mid_left").x < 0.0);
    assert!(travel("disgust", "nose_ala_left").y > 0.2);
    assert!(travel("fear", "mouth_corner_left").x > 0.2);
    // intensity scales linearly
    let half = w.x.emotion("happiness", 0.5).unwrap();
    let full = w.x.emotion("happiness", 1.0).unwrap();
    assert_eq!(half, full.scaled(0.5));
    // the surprise AU string gives the same posture as the emotion
    let aus = w.x.parse_aus(&w.x.emotions["surprise"].aus).unwrap();
    assert_eq!(
        aus.to_pose(&w.rig),
        w.x.emotion("surprise", 1.0).unwrap().to_pose(&w.rig)
    );
}

#[test]
fn au_strings_and_user_files_are_checked() {
    let w = world();
    let p = w.x.parse_aus("AU12:0.5 L14").unwrap();
    assert_eq!(p.value_for("zygomatic_major_left"), 0.5);
    assert_eq!(p.value_for("buccinator_left"), 1.0);
    assert_eq!(p.value_for("buccinator_right"), 0.0);
    assert!(w
        .x
        .parse_aus("99")
        .unwrap_err()
        .to_string()
        .contains("AU 99 is not defined"));
    assert!(w
        .x
        .parse_aus("12:1.5")
        .unwrap_err()
        .to_string()
        .contains("intensity must be 0 to 1"));
    assert!(w
        .x
        .parse_aus("smile")
        .unwrap_err()
        .to_string()
        .contains("is not an action unit"));
    let mut x = Expressions::embedded();
    x.add_emotions("[emotion.smirk]\naus = \"L12:0.6\"\n", "mine.toml")
        .unwrap();
    assert!(x.emotions.contains_key("smirk") && x.emotions.contains_key("happiness"));
    let e = x
        .add_emotions("[emotion.bad]\naus = \"12:x\"\n", "mine.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("mine.toml") && e.contains("emotion.bad"), "{e}");
    let e = x
        .add_emotions("[emotion.bad]\nauz = \"12\"\n", "mine.toml")
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("mine.toml: line 2"), "{e}");
    // a user viseme overrides by code
    let mut v = Visemes::embedded();
    let n = v.list.len();
    v.add("[viseme.aa]\nmuscles = { jaw = 0.9 }\n", "mine.toml")
        .unwrap();
    assert_eq!(v.list.len(), n);
    assert_eq!(v.get("aa").unwrap().start.value_for("jaw"), 0.9);
    assert!(v
        .add(
            "[viseme.zz]\nmuscles = { jaw = 0.9 }\nstart = {}\n",
            "mine.toml"
        )
        .is_err());
    let bad = Posture {
        values: [("zygomatic_mayor".to_string(), 1.0)].into(),
    };
    assert!(bad
        .check(&w.rig)
        .unwrap_err()
        .to_string()
        .contains("zygomatic_mayor"));
}

#[test]
fn a_replaced_action_unit_changes_the_emotions_built_on_it() {
    let mut x = Expressions::embedded();
    let before = x.emotions["happiness"].posture.clone();
    let at = |p: &Posture, n: &str| p.values.get(n).copied().unwrap_or(0.0);
    // happiness is "6:0.8 12 ...": AU 6 at 0.8 gives the lower lid 0.8 x 0.5
    assert!((at(&before, "lower_lid") - 0.4).abs() < 1e-6, "{before:?}");
    x.add_facs(
        "[au.6]\nname = \"cheek raiser\"\nmuscles = { orbicularis_oculi = 0.5, lower_lid = 1.0 }\n",
        "mine.toml",
    )
    .unwrap();
    let after = &x.emotions["happiness"].posture;
    assert!((at(after, "lower_lid") - 0.8).abs() < 1e-6, "{after:?}");
    assert!(
        (at(after, "orbicularis_oculi") - 0.4).abs() < 1e-6,
        "{after:?}"
    );
    // what AU 6 does not touch stays as it was (AU 12's zygomatic major, AU 6 took its 0.15)
    assert!((at(after, "zygomatic_major") - (at(&before, "zygomatic_major") - 0.12)).abs() < 1e-6);
    // an emotion without AU 6 is unchanged
    assert_eq!(
        x.emotions["surprise"].posture,
        Expressions::embedded().emotions["surprise"].posture
    );
}
