//! With ORIS_FFMPEG pointing nowhere, encoding refuses clearly and writes nothing. This is
//! its own test binary because it changes the process environment.

use oris_media::{
    find_ffmpeg, find_ffprobe, probe, Audio, FrameSequence, MediaError, VideoEncoder, VideoSpec,
};

#[test]
fn missing_ffmpeg_is_reported_with_the_install_hint_and_leaves_nothing() {
    std::env::set_var("ORIS_FFMPEG", "/nonexistent");
    std::env::set_var("ORIS_FFPROBE", "/nonexistent-probe");
    assert_eq!(find_ffmpeg(), None);
    assert_eq!(find_ffprobe(), None);

    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("talk.mp4");
    let err = VideoEncoder::start(VideoSpec::new(64, 48, 30, 1), &out).unwrap_err();
    assert!(matches!(err, MediaError::FfmpegMissing { .. }), "{err:?}");
    let msg = err.to_string();
    assert!(
        msg.starts_with(
            "ffmpeg was not found on PATH (set ORIS_FFMPEG or install it, e.g. `apt-get install ffmpeg`)"
        ),
        "{msg}"
    );
    assert!(msg.contains("/nonexistent"), "names the override: {msg}");
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        0,
        "no output and no temp file"
    );

    let err = probe(&out).unwrap_err();
    assert!(
        matches!(err, MediaError::FfprobeMissing { .. })
            && err.to_string().contains("apt-get install ffmpeg")
    );

    // What a caller does next: the PNG sequence with the audio beside it.
    let seq_dir = dir.path().join("frames");
    let mut seq = FrameSequence::create(&seq_dir, 64, 48).unwrap();
    seq.push_frame(&vec![128; 64 * 48 * 3]).unwrap();
    let audio = Audio {
        sample_rate: 16000,
        channels: 1,
        samples: vec![0.0; 160],
    };
    let stats = seq.finish(Some(&audio)).unwrap();
    assert_eq!(stats.frames, 1);
    assert!(seq_dir.join("frame_00001.png").is_file() && seq_dir.join("audio.wav").is_file());
}
