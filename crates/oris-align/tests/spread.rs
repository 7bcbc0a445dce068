//! Speaker variance normalisation on real recordings: the model's spread of each feature,
//! and how far from it the two "cold" recordings and a studio one are. Needs Debian's
//! pocketsphinx-en-us (SKIPPED without it unless ORIS_REQUIRE_SPHINX_MODEL=1).

mod common;
use oris_align::frontend::{FeatParams, FrontEnd};
use oris_align::spread::{model_spread, scales, toward_model};

/// The geometric mean over c1..c12 of (model spread / recording spread), and the frames.
fn ratio_of(name: &str) -> Option<f64> {
    let m = common::model()?;
    let (samples, rate) = common::read_wav(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join(format!("../../tests/data/alignment/{name}.wav")),
    );
    let samples: Vec<f32> = samples.iter().map(|s| s / 32768.0).collect();
    let front = FrontEnd::new(&FeatParams::parse(&m.feat_params).unwrap()).unwrap();
    let frames = front.features(&samples, rate);
    let spread = model_spread(m).unwrap();
    let s = scales(&frames, &spread, 1.0);
    // strength 0.35 is the same ratio to the power 0.35, c0 untouched
    let part = scales(&frames, &spread, 0.35);
    assert_eq!(part[0], 1.0);
    assert!((part[1] - s[1].powf(0.35)).abs() < 1e-4);
    // the normalised frames have the spread asked for
    let moved = toward_model(&frames, &spread, 1.0);
    let again = scales(&moved, &spread, 1.0);
    assert!(again.iter().all(|r| (r - 1.0).abs() < 1e-3), "{again:?}");
    Some(
        (1..13)
            .map(|d| f64::from(s[d]).ln())
            .sum::<f64>()
            .exp()
            .powf(1.0 / 12.0),
    )
}

#[test]
fn the_cold_recordings_vary_less_than_the_model_and_a_studio_one_does_not() {
    let Some(m) = common::model() else { return };
    let spread = model_spread(m).unwrap();
    assert!(
        spread.iter().all(|s| s.is_finite() && *s > 0.0),
        "{spread:?}"
    );
    let cold = ratio_of("mfa-cold_corpus").unwrap();
    let cold3 = ratio_of("mfa-cold_corpus3").unwrap();
    let studio = ratio_of("mfa-michael").unwrap();
    for name in [
        "mfa-acoustic_corpus",
        "praatio-bobby",
        "praatio-mary",
        "promo-mary1",
        "phonlab-im_twelve",
    ] {
        eprintln!("{name}: {:.2}", ratio_of(name).unwrap());
    }
    eprintln!("model / recording spread, c1..c12: cold_corpus {cold:.2}, cold_corpus3 {cold3:.2}, michael {studio:.2}");
    assert!(cold > 1.5 && cold3 > 1.4, "{cold} {cold3}");
    assert!(studio < 1.1, "{studio}");
}

#[test]
fn frames_normalised_as_they_are_scored_score_as_the_normalised_copy_does() {
    use oris_align::score::{RelativeScores, SenoneScorer};
    use oris_align::spread::Normalisation;
    let Some(m) = common::model() else { return };
    let (samples, rate) = common::read_wav(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../tests/data/alignment/mfa-cold_corpus3.wav"),
    );
    let samples: Vec<f32> = samples[..3 * rate as usize]
        .iter()
        .map(|s| s / 32768.0)
        .collect();
    let front = FrontEnd::new(&FeatParams::parse(&m.feat_params).unwrap()).unwrap();
    let frames = front.features(&samples, rate);
    let spread = model_spread(m).unwrap();
    let copy = toward_model(&frames, &spread, 0.35);
    assert_ne!(copy, frames);
    let senones: Vec<u16> = (0..m.mdef.n_ci_senones() as u16).collect();
    let scorer = SenoneScorer::new(m, &senones);
    let n = Normalisation::toward_model(&frames, &spread, 0.35);
    let mut on_the_fly = RelativeScores::normalised(&scorer, &frames, Some(n));
    let mut of_copy = RelativeScores::new(&scorer, &copy);
    let mut plain = RelativeScores::new(&scorer, &frames);
    let mut differ = 0;
    for t in 0..frames.len() {
        let a = on_the_fly.frame(t).to_vec();
        assert_eq!(a, of_copy.frame(t), "frame {t}");
        differ += usize::from(a != plain.frame(t));
    }
    // and the normalisation does change the scores
    assert!(differ > frames.len() / 2, "{differ} of {}", frames.len());
}
