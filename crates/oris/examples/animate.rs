//! The library pipeline without the command line: a real transcription and its recording
//! (from the repository's data/speech) to muscle curves, a lip plot and a talking MP4.
//!
//! ```sh
//! cargo run --release -p oris --example animate -- [OUT_DIR]
//! ```
//!
//! Without ffmpeg the video sink writes PNG frames and the audio as WAV instead, and says so.

use oris::{
    tracks, Character, Curves, LipPlot, Performance, PerformanceOptions, Sink, Speech,
    TranscriptOptions, Video, VideoSettings,
};
use std::path::PathBuf;

fn main() -> Result<(), oris::Error> {
    let data = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../data/speech");
    let out = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| ".".into()));
    std::fs::create_dir_all(&out).map_err(|e| oris::Error::Write {
        path: out.clone(),
        source: e,
    })?;

    // speech: timed phones (and the recording they were spoken in)
    let speech = Speech::from_transcript_file(
        &data.join("bobby_phones.TextGrid"),
        Some(&data.join("bobby.wav")),
        &TranscriptOptions::default(),
    )?;
    // the embedded face, rig and expression library
    let character = Character::embedded();
    // a performance: coarticulated speech, a smile that ramps in over the first word
    let smile = tracks::emotion_track("happiness:0.6@0.0-1.19/0.3", &character.expressions)?;
    let performance = Performance::new(
        &character,
        &speech,
        &[smile],
        &PerformanceOptions::default(),
    )?;
    println!(
        "{}: {} phones, {:.2} s, {} frames",
        speech.name,
        speech.phones.len(),
        speech.duration,
        performance.frames()
    );

    // sinks: checked first, then written
    let audio = speech.audio.as_ref().map(|(a, p)| (a, p.as_path()));
    let mut video = Video::new(out.join("bobby.mp4"), VideoSettings::default(), audio);
    let mut sinks: Vec<&mut dyn Sink> = vec![];
    let mut curves = Curves::new(out.join("bobby.csv"));
    let mut plot = LipPlot::new(out.join("bobby_lips.svg"));
    sinks.push(&mut curves);
    sinks.push(&mut plot);
    sinks.push(&mut video);
    for s in &sinks {
        s.check()?;
    }
    for s in &mut sinks {
        s.write(&character, &performance)?;
        println!("wrote {}", s.path().display());
    }
    if let Some(r) = video.report() {
        if r.ffmpeg_missing {
            println!(
                "(ffmpeg not found: PNG frames and a WAV in {})",
                r.output.display()
            );
        }
    }
    Ok(())
}
