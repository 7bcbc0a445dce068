//! Text to visual speech through flite (found at run time; CI installs it): phone times
//! from the synthesizer to the sample, bilabials closed at their centres, emotion marks at
//! the marked word, and a clear error without flite.

use oris::synth::{parse_marks, Piece};
use oris::{Character, Flite, Performance, PerformanceOptions, Speech, TextOptions};
use std::sync::OnceLock;

fn character() -> &'static Character {
    static C: OnceLock<Character> = OnceLock::new();
    C.get_or_init(Character::embedded)
}

fn flite() -> Option<Flite> {
    match Flite::find() {
        Ok(f) => Some(f),
        Err(e) => {
            if std::env::var_os("ORIS_REQUIRE_FLITE").is_some() {
                panic!("{e} (ORIS_REQUIRE_FLITE is set)");
            }
            eprintln!("SKIPPED: {e}");
            None
        }
    }
}

#[test]
fn marks_parse_and_bad_marks_name_their_column() {
    let x = &character().expressions;
    let p = parse_marks(
        "[happiness 0.6] Hello there. [pause 300ms] [sadness] I'm sorry.",
        x,
    )
    .unwrap();
    assert_eq!(
        p,
        vec![
            Piece::Emotion("happiness".into(), 0.6),
            Piece::Text("Hello there.".into()),
            Piece::Pause(0.3),
            Piece::Emotion("sadness".into(), 1.0),
            Piece::Text("I'm sorry.".into()),
        ]
    );
    let e = parse_marks("Hi [glee] you", x).unwrap_err().to_string();
    assert!(
        e.contains("column 4") && e.contains("unknown mark 'glee'"),
        "{e}"
    );
    let e = parse_marks("Hi [pause soon] you", x)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("column 4") && e.contains("not a duration"),
        "{e}"
    );
    let e = parse_marks("Hi [happiness 2] you", x)
        .unwrap_err()
        .to_string();
    assert!(e.contains("not a weight"), "{e}");
    assert!(parse_marks("Hi [happiness", x).is_err());
    assert!(parse_marks("[pause 1s]", x).is_err(), "no words to say");
}

#[test]
fn flite_phone_times_are_exact_and_bilabials_close() {
    let Some(flite) = flite() else { return };
    let c = character();
    let dir = tempfile::tempdir().unwrap();
    let wav = dir.path().join("s.wav");
    let (speech, tracks) = Speech::from_text(
        "Bobby ripped the map. [pause 250ms] [happiness 0.7] Maybe a pumpkin pie.",
        &TextOptions::default(),
        &flite,
        &c.expressions,
        &wav,
    )
    .unwrap();
    // the last phone ends where the audio ends, to the sample
    let audio = &speech.audio.as_ref().unwrap().0;
    let samples = audio.samples.len() / audio.channels as usize;
    assert_eq!(speech.duration, audio.duration());
    let last = speech.phones.last().unwrap();
    assert!(
        ((last.end * audio.sample_rate as f64) - samples as f64).abs() < 1e-6,
        "{} vs {samples} samples",
        last.end * audio.sample_rate as f64
    );
    let written = oris_media::read_audio(&wav).unwrap();
    assert_eq!(written.samples.len(), audio.samples.len());
    // the emotion starts with the first word after its mark, i.e. after the pause
    assert_eq!(tracks.len(), 1);
    let maybe = speech.words.iter().find(|w| w.text == "Maybe").unwrap();
    assert!(
        (tracks[0].start - maybe.start).abs() < 1e-9,
        "{} vs {}",
        tracks[0].start,
        maybe.start
    );
    assert!(maybe.start > 0.25);
    // every p, b, m is closed at its centre
    let p = Performance::new(c, &speech, &tracks, &PerformanceOptions::default()).unwrap();
    let lips = oris::plot::LipTrack::of(c, &p);
    let max = lips.opening.iter().copied().fold(0.0f32, f32::max);
    let bilabials: Vec<_> = speech
        .phones
        .iter()
        .filter(|ph| ["p", "b", "m"].contains(&ph.code.as_str()))
        .collect();
    assert!(bilabials.len() >= 8, "{}", bilabials.len());
    for ph in bilabials {
        let at = oris_speech_at(&p, ph.centre());
        assert!(
            lips.opening[at] < 0.12 * max,
            "/{}/ at {:.3} s: opening {} of {max}",
            ph.code,
            ph.centre(),
            lips.opening[at]
        );
    }
}

/// The frame index nearest to `t`.
fn oris_speech_at(p: &Performance, t: f64) -> usize {
    ((t * p.animation.fps).round() as usize).min(p.frames() - 1)
}

#[test]
fn without_flite_the_error_names_the_package() {
    // the environment variable wins over PATH; a missing program is named
    std::env::set_var(oris::synth::FLITE_ENV, "/nonexistent/flite");
    let e = Flite::find().err().map(|e| e.to_string());
    std::env::remove_var(oris::synth::FLITE_ENV);
    let e = e.unwrap();
    assert!(e.contains("apt-get install flite"), "{e}");
}
