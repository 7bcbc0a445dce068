//! Transcriptions to poses over time: closures, vowel targets, determinism, frame counts.

use oris_face::measure::measure;
use oris_face::{Face, PoseField, Rig};
use oris_speech::expression::Expressions;
use oris_speech::phoneme::{Alphabets, Inventory};
use oris_speech::speech::{resolve_phones, Label, Phone};
use oris_speech::timeline::{
    animate, animate_at, AnimationOptions, Coarticulation, EmotionTrack, EyeOptions, Library, Mode,
};
use oris_speech::viseme::BoundVisemes;
use oris_speech::viseme::{BlendMode, BlendRules, Visemes};
use oris_speech::KeepRules;
use std::path::PathBuf;
use std::sync::OnceLock;

fn data(name: &str) -> Vec<u8> {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../data/speech")
        .join(name);
    std::fs::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn phones_of(name: &str) -> Vec<Phone> {
    let t = oris_transcript::parse(&data(name), name, &Default::default()).unwrap();
    let tier = t.phone_tier().unwrap();
    let labels: Vec<Label> = tier
        .segments
        .iter()
        .map(|s| Label {
            start: s.start,
            end: s.end,
            text: s.label.clone(),
            location: format!("{name}:{}", s.line),
        })
        .collect();
    resolve_phones(
        &labels,
        None,
        Alphabets::dectalk(),
        Inventory::dectalk(),
        None,
    )
    .unwrap()
    .0
}

struct W {
    face: Face,
    rig: Rig,
    field: PoseField,
    visemes: BoundVisemes,
    named: Visemes,
    keep: KeepRules,
    co: Coarticulation,
}

fn w() -> &'static W {
    static S: OnceLock<W> = OnceLock::new();
    S.get_or_init(|| {
        let face = Face::canonical();
        let rig = Rig::default_for(&face);
        let field = PoseField::new(&face, &rig);
        let keep = KeepRules::compile(&BlendRules::embedded(), &rig);
        let visemes = Visemes::embedded().bind(&rig, &keep).unwrap();
        W {
            face,
            rig,
            field,
            visemes,
            named: Visemes::embedded(),
            keep,
            co: Coarticulation::embedded(),
        }
    })
}

fn lib(w: &W) -> Library<'_> {
    Library {
        visemes: &w.visemes,
        keep: &w.keep,
        inventory: Inventory::dectalk(),
        coarticulation: &w.co,
    }
}

fn opts(mode: Mode, duration: f64) -> AnimationOptions {
    AnimationOptions {
        fps: 30.0,
        duration,
        mode,
        blend: BlendMode::SpeechAware,
        eyes: EyeOptions::default(),
        seed: 1,
    }
}

fn happy(weight: f32) -> Vec<EmotionTrack> {
    let x = Expressions::embedded();
    vec![EmotionTrack {
        posture: x.emotion("happiness", 1.0).unwrap(),
        weight,
        start: 0.0,
        end: f64::INFINITY,
        onset: 0.2,
        offset: 0.0,
    }]
}

fn gap(w: &W, pose: &oris_face::Pose) -> f32 {
    measure(&w.face, &w.rig, &w.field.evaluate(&w.rig, pose)).lip_opening
}

#[test]
fn bilabials_close_at_their_centres_in_coarticulated_mode() {
    let w = w();
    for (file, emotion) in [
        ("bobby_phones.TextGrid", 0.0),
        ("bobby_phones.TextGrid", 1.0),
        ("mary.TextGrid", 0.8),
        ("librivox-0870.phone.json", 0.6),
    ] {
        let phones = phones_of(file);
        let bilabials: Vec<&Phone> = phones
            .iter()
            .filter(|p| ["p", "b", "m"].contains(&p.code.as_str()))
            .collect();
        assert!(!bilabials.is_empty(), "{file} has bilabials");
        let end = phones.last().unwrap().end;
        let tracks = happy(emotion as f32);
        let centres: Vec<f64> = bilabials.iter().map(|p| p.centre()).collect();
        let a = animate_at(
            &w.rig,
            &lib(w),
            &phones,
            &tracks,
            &opts(Mode::Coarticulated, end),
            centres.clone(),
        )
        .unwrap();
        for (t, pose) in centres.iter().zip(&a.poses) {
            assert_eq!(
                gap(w, pose),
                0.0,
                "{file} (happy {emotion}): lips open at bilabial centre {t:.3}"
            );
        }
        // the rendered frames nearest those centres are closed too
        let frames = animate(
            &w.rig,
            &lib(w),
            &phones,
            &tracks,
            &opts(Mode::Coarticulated, end),
        )
        .unwrap();
        for p in &bilabials {
            let f = (p.centre() * 30.0).round() as usize;
            if (f as f64 / 30.0 - p.centre()).abs() <= 0.3 * p.duration() && f < frames.poses.len()
            {
                assert_eq!(
                    gap(w, &frames.poses[f]),
                    0.0,
                    "{file}: frame {f} near /{}/ at {:.3}",
                    p.code,
                    p.centre()
                );
            }
        }
        // and the mouth does open in between (not a closed mouth throughout)
        let widest = frames.poses.iter().map(|p| gap(w, p)).fold(0.0, f32::max);
        assert!(widest > 0.03, "{file}: widest opening {widest}");
    }
}

#[test]
fn linear_mode_reaches_each_vowel_at_its_centre() {
    let w = w();
    let phones = phones_of("bobby_phones.TextGrid");
    let inv = Inventory::dectalk();
    let end = phones.last().unwrap().end;
    let a = animate(
        &w.rig,
        &lib(w),
        &phones,
        &[],
        &AnimationOptions {
            eyes: EyeOptions {
                blinks: false,
                saccades: false,
                ..Default::default()
            },
            ..opts(Mode::Linear, end)
        },
    )
    .unwrap();
    let posture = |code: &str| w.named.get(code).unwrap().at(0.0).to_pose(&w.rig);
    let dist = |a: &oris_face::Pose, b: &oris_face::Pose| {
        a.values
            .iter()
            .zip(&b.values)
            .map(|(x, y)| (x - y).powi(2))
            .sum::<f32>()
    };
    let mut checked = 0;
    for (i, p) in phones.iter().enumerate() {
        let ph = inv.get(&p.code).unwrap();
        if ph.class.as_str() != "vowel" || i == 0 || i + 1 == phones.len() {
            continue;
        }
        let f = ((p.centre() * 30.0).round() as usize).min(a.poses.len() - 1);
        let own = dist(&a.poses[f], &posture(&p.code));
        for n in [&phones[i - 1], &phones[i + 1]] {
            if n.code != p.code {
                assert!(
                    own < dist(&a.poses[f], &posture(&n.code)),
                    "/{}/ at {:.3} is nearer /{}/",
                    p.code,
                    p.centre(),
                    n.code
                );
            }
        }
        checked += 1;
    }
    assert!(checked >= 3, "{checked} vowels checked");
}

#[test]
fn same_inputs_same_poses_and_the_frame_count_matches_the_duration() {
    let w = w();
    let phones = phones_of("mary.TextGrid");
    let o = opts(Mode::Coarticulated, 1.87);
    let a = animate(&w.rig, &lib(w), &phones, &happy(0.5), &o).unwrap();
    let b = animate(&w.rig, &lib(w), &phones, &happy(0.5), &o).unwrap();
    assert_eq!(a, b);
    assert_eq!(a.poses.len(), 56); // round(1.87 * 30)
    for fps in [24.0, 25.0, 60.0] {
        let n = animate(
            &w.rig,
            &lib(w),
            &phones,
            &[],
            &AnimationOptions { fps, ..o.clone() },
        )
        .unwrap()
        .poses
        .len();
        assert_eq!(n, (1.87f64 * fps).round() as usize);
    }
    let c = animate(
        &w.rig,
        &lib(w),
        &phones,
        &happy(0.5),
        &AnimationOptions {
            seed: 2,
            ..o.clone()
        },
    )
    .unwrap();
    assert_ne!(a.eyes, c.eyes, "another seed, other blinks");
    // a blink shuts the upper lids
    let long = animate(
        &w.rig,
        &lib(w),
        &phones,
        &[],
        &AnimationOptions {
            duration: 20.0,
            ..o
        },
    )
    .unwrap();
    let lid = w.rig.control("upper_lid_left").unwrap();
    let shut = long.poses.iter().filter(|p| p.values[lid] < -0.95).count();
    assert!(shut >= 3, "{shut} frames with the eyes shut in 20 s");
}

#[test]
fn dynamic_mode_is_smooth_and_lags_its_targets() {
    let w = w();
    let phones = phones_of("bobby_phones.TextGrid");
    let end = phones.last().unwrap().end;
    let no_eyes = EyeOptions {
        blinks: false,
        saccades: false,
        ..Default::default()
    };
    let lin = animate(
        &w.rig,
        &lib(w),
        &phones,
        &[],
        &AnimationOptions {
            eyes: no_eyes,
            ..opts(Mode::Linear, end)
        },
    )
    .unwrap();
    let dynm = animate(
        &w.rig,
        &lib(w),
        &phones,
        &[],
        &AnimationOptions {
            eyes: no_eyes,
            ..opts(Mode::Dynamic, end)
        },
    )
    .unwrap();
    let jaw = w.rig.control("jaw").unwrap();
    let step = |a: &oris_speech::timeline::Animation| {
        a.poses
            .windows(2)
            .map(|p| (p[1].values[jaw] - p[0].values[jaw]).abs())
            .fold(0.0, f32::max)
    };
    let (sl, sd) = (step(&lin), step(&dynm));
    // at most 0.25 of the jaw's range a frame (5.5 degrees, 165 degrees/s: the top of human
    // jaw speeds in speech), and smoother than the linear track's corners
    assert!(sd < 0.25, "dynamic jaw moves at most {sd} a frame");
    let accel = |a: &oris_speech::timeline::Animation| {
        a.poses
            .windows(3)
            .map(|p| (p[2].values[jaw] - 2.0 * p[1].values[jaw] + p[0].values[jaw]).abs())
            .fold(0.0, f32::max)
    };
    assert!(
        accel(&dynm) < accel(&lin),
        "dynamic {} vs linear {}",
        accel(&dynm),
        accel(&lin)
    );
    let peak = dynm.poses.iter().map(|p| p.values[jaw]).fold(0.0, f32::max);
    assert!(
        peak > 0.1,
        "the jaw still opens ({peak}); linear max step {sl}"
    );
}
