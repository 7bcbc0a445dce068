//! The library pipeline end to end, without the command line: speech from a real
//! transcription, a performance, and the sinks.

use oris::{
    tracks, Character, Curves, LipPlot, Performance, PerformanceOptions, Sink, Speech,
    TranscriptOptions, Video, VideoSettings,
};
use std::path::PathBuf;
use std::sync::OnceLock;

fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../data/speech")
        .join(name)
}

fn character() -> &'static Character {
    static C: OnceLock<Character> = OnceLock::new();
    C.get_or_init(Character::embedded)
}

fn bobby() -> (Speech, Performance) {
    let speech = Speech::from_transcript_file(
        &data("bobby_phones.TextGrid"),
        Some(&data("bobby.wav")),
        &TranscriptOptions::default(),
    )
    .unwrap();
    let c = character();
    let smile = tracks::emotion_track("happiness:0.6", &c.expressions).unwrap();
    let p = Performance::new(c, &speech, &[smile], &PerformanceOptions::default()).unwrap();
    (speech, p)
}

#[test]
fn a_real_transcription_becomes_timed_phones_and_frames() {
    let (speech, p) = bobby();
    assert_eq!(speech.alphabet.to_string(), "arpabet");
    assert_eq!(speech.phones.len(), 16);
    // the recording sets the length: 1.19 s at 48 kHz, 36 frames at 30 fps
    assert!((speech.duration - 1.19).abs() < 0.01, "{}", speech.duration);
    assert_eq!(p.frames(), 36);
    // gap-free over the whole utterance
    for w in speech.phones.windows(2) {
        assert_eq!(w[0].end, w[1].start);
    }
    assert_eq!(speech.phones[0].start, 0.0);
}

#[test]
fn the_lips_close_at_each_bilabial_of_bobby() {
    let (speech, p) = bobby();
    let c = character();
    let track = oris::plot::LipTrack::of(c, &p);
    let open_max = track.opening.iter().copied().fold(0.0f32, f32::max);
    let bilabials: Vec<_> = speech
        .phones
        .iter()
        .filter(|ph| ["b", "p", "m"].contains(&ph.code.as_str()))
        .collect();
    assert!(bilabials.len() >= 3, "B, B, P in 'Bobby ripped'");
    for ph in bilabials {
        let f = (ph.centre() * 30.0).round() as usize;
        assert!(
            track.opening[f] < 0.1 * open_max,
            "/{}/ at {:.2} s: opening {} of max {open_max}",
            ph.code,
            ph.centre(),
            track.opening[f]
        );
    }
}

#[test]
fn sinks_refuse_bad_outputs_before_any_work_and_write_curves() {
    let (_, p) = bobby();
    let c = character();
    let dir = tempfile::tempdir().unwrap();
    assert!(Curves::new(dir.path().join("c.txt"))
        .check()
        .unwrap_err()
        .is_input());
    assert!(LipPlot::new(dir.path().join("l.gif"))
        .check()
        .unwrap_err()
        .is_input());
    let mut curves = Curves::new(dir.path().join("c.csv"));
    curves.check().unwrap();
    curves.write(c, &p).unwrap();
    let csv = std::fs::read_to_string(dir.path().join("c.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    assert_eq!(header[0], "time");
    assert_eq!(header.len(), 1 + c.rig.controls.len());
    assert_eq!(csv.lines().count(), 1 + 36);
    // nothing else was written: the refused sinks left no file
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}

#[test]
fn the_video_sink_writes_an_mp4_as_long_as_the_audio_or_png_frames() {
    let (speech, p) = bobby();
    let c = character();
    let dir = tempfile::tempdir().unwrap();
    let settings = VideoSettings {
        width: 160,
        height: 120,
        ..VideoSettings::default()
    };
    let audio = speech.audio.as_ref().map(|(a, f)| (a, f.as_path()));
    let mut seen = 0;
    let mut video = Video::new(dir.path().join("b.mp4"), settings, audio).on_progress(|n| seen = n);
    video.write(c, &p).unwrap();
    let report = video.report().unwrap().clone();
    drop(video);
    assert_eq!((report.frames, seen), (36, 36));
    if report.ffmpeg_missing {
        assert!(
            std::env::var_os("ORIS_REQUIRE_FFMPEG").is_none(),
            "ffmpeg is required"
        );
        let files = std::fs::read_dir(&report.output).unwrap().count();
        assert_eq!(files, 36 + 1, "36 frames and the audio as WAV");
        return;
    }
    let o = std::process::Command::new("ffprobe")
        .args([
            "-v",
            "error",
            "-show_entries",
            "format=duration",
            "-of",
            "csv=p=0",
        ])
        .arg(&report.output)
        .output()
        .unwrap();
    let d: f64 = String::from_utf8_lossy(&o.stdout).trim().parse().unwrap();
    assert!(
        (d - speech.duration).abs() < 1.0 / 30.0 + 0.03,
        "{d} vs {}",
        speech.duration
    );
}
