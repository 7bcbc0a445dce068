//! Curves alone: a 10-minute transcription animated at 30 fps (18,000 poses), per mode.
//! Target: under one second for the default (coarticulated) mode.

use criterion::{criterion_group, criterion_main, Criterion};
use oris_face::{Face, Rig};
use oris_speech::phoneme::Inventory;
use oris_speech::speech::Phone;
use oris_speech::timeline::{animate, AnimationOptions, Coarticulation, EyeOptions, Library, Mode};
use oris_speech::viseme::{BlendMode, BlendRules, Visemes};
use oris_speech::{expression::Expressions, timeline::EmotionTrack};
use std::hint::black_box;

/// Ten minutes of phones cycling through the inventory with DECtalk's inherent durations,
/// a short pause every eight phones.
pub fn ten_minutes(inv: &Inventory) -> Vec<Phone> {
    let codes: Vec<&oris_speech::phoneme::Phoneme> =
        inv.iter().filter(|p| !p.is_silence()).collect();
    let (mut t, mut out, mut k) = (0.0, Vec::new(), 0usize);
    while t < 600.0 {
        let p = codes[(k * 7) % codes.len()];
        let d = p.duration.inherent_43.max(40) as f64 / 1000.0;
        out.push(Phone {
            start: t,
            end: t + d,
            code: p.code.clone(),
        });
        t += d;
        k += 1;
        if k % 8 == 0 {
            out.push(Phone {
                start: t,
                end: t + 0.15,
                code: "_".into(),
            });
            t += 0.15;
        }
    }
    out
}

fn bench(c: &mut Criterion) {
    let face = Face::canonical();
    let rig = Rig::default_for(&face);
    let keep = oris_speech::KeepRules::compile(&BlendRules::embedded(), &rig);
    let visemes = Visemes::embedded().bind(&rig, &keep).unwrap();
    let co = Coarticulation::embedded();
    let inv = Inventory::dectalk();
    let lib = Library {
        visemes: &visemes,
        keep: &keep,
        inventory: inv,
        coarticulation: &co,
    };
    let phones = ten_minutes(inv);
    let happy = vec![EmotionTrack {
        posture: Expressions::embedded().emotion("happiness", 1.0).unwrap(),
        weight: 0.6,
        start: 0.0,
        end: f64::INFINITY,
        onset: 0.3,
        offset: 0.0,
    }];
    let mut g = c.benchmark_group("curves-10min-30fps");
    g.sample_size(10);
    for mode in [Mode::Coarticulated, Mode::Linear, Mode::Dynamic] {
        let opts = AnimationOptions {
            fps: 30.0,
            duration: 600.0,
            mode,
            blend: BlendMode::SpeechAware,
            eyes: EyeOptions::default(),
            seed: 1,
        };
        g.bench_function(format!("{mode:?}"), |b| {
            b.iter(|| black_box(animate(&rig, &lib, &phones, &happy, &opts).unwrap()))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
