//! Tests that need the ffmpeg/ffprobe programs. Without them each test prints why it is
//! skipped (CI installs ffmpeg; set ORIS_REQUIRE_FFMPEG=1 to turn skips into failures).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

use oris_media::{
    find_ffmpeg, find_ffprobe, probe, read_audio, Audio, MediaError, VideoEncoder, VideoSpec,
};

fn speech(name: &str) -> PathBuf {
    let p = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/speech/")).join(name);
    assert!(p.is_file(), "missing test input {}", p.display());
    p
}

/// ffmpeg, or `None` after telling the terminal (past libtest's capture) why we skip.
fn ffmpeg(test: &str) -> Option<PathBuf> {
    match (find_ffmpeg(), find_ffprobe()) {
        (Some(f), Some(_)) => Some(f),
        _ if std::env::var_os("ORIS_REQUIRE_FFMPEG").is_some() => {
            panic!("{test}: ffmpeg/ffprobe not found and ORIS_REQUIRE_FFMPEG is set (apt-get install ffmpeg)")
        }
        _ => {
            let _ = writeln!(
                std::io::stderr(),
                "SKIPPED {test}: ffmpeg/ffprobe not found (apt-get install ffmpeg; CI installs it)"
            );
            None
        }
    }
}

fn run(ffmpeg: &Path, args: &[&str]) {
    let out = Command::new(ffmpeg)
        .args(["-v", "error", "-y"])
        .args(args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "ffmpeg {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

fn files_in(dir: &Path) -> Vec<String> {
    let mut v: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    v.sort();
    v
}

#[test]
fn flac_ogg_mp3_made_from_bobby_decode_like_the_wav() {
    let Some(ff) = ffmpeg("flac_ogg_mp3") else {
        return;
    };
    let wav = read_audio(&speech("bobby.wav")).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let src = speech("bobby.wav");
    let src = src.to_str().unwrap();
    // No extensions on purpose: the container must be recognised from the bytes.
    for (name, fmt, codec) in [
        ("flac", "flac", "flac"),
        ("ogg", "ogg", "libvorbis"),
        ("mp3", "mp3", "libmp3lame"),
    ] {
        let out = dir.path().join(format!("bobby-{name}"));
        run(
            &ff,
            &["-i", src, "-c:a", codec, "-f", fmt, out.to_str().unwrap()],
        );
        let a = read_audio(&out).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!((a.sample_rate, a.channels), (48000, 1), "{name}");
        let diff = a.duration() - wav.duration();
        println!(
            "{name}: {} frames, {:.6} s (wav {:.6} s, diff {:+.6} s)",
            a.frames(),
            a.duration(),
            wav.duration(),
            diff
        );
        let tolerance = match name {
            "flac" => 0.0,
            "ogg" => 1e-3,
            _ => 0.060, // MP3 frames are 1152 samples; allow the encoder delay/padding
        };
        assert!(
            diff.abs() <= tolerance,
            "{name}: duration differs by {diff} s"
        );
        if name == "flac" {
            assert_eq!(a.samples, wav.samples, "FLAC is lossless");
        }
        // Truncated and corrupted copies are errors naming the file, never panics.
        let bytes = std::fs::read(&out).unwrap();
        let cut = dir.path().join(format!("cut-{name}"));
        std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
        match read_audio(&cut) {
            Err(e) => {
                println!("  half file: {e}");
                assert!(e.to_string().contains(&format!("cut-{name}")), "{e}");
            }
            Ok(a) => panic!(
                "{name}: half a file decoded as {} s without complaint",
                a.duration()
            ),
        }
        let mut bad = bytes.clone();
        for b in bad.iter_mut().skip(200).step_by(7) {
            *b ^= 0x5A;
        }
        let bad_path = dir.path().join(format!("bad-{name}"));
        std::fs::write(&bad_path, &bad).unwrap();
        // Must return, whatever it says (lossy decoders may resynchronise past the damage).
        println!(
            "  corrupted: {:?}",
            read_audio(&bad_path)
                .map(|a| a.duration())
                .map_err(|e| e.to_string())
        );
    }
}

/// Frame `i` of a test pattern whose mean brightness encodes `i`.
fn pattern(w: u32, h: u32, i: u32) -> Vec<u8> {
    let level = (16 + i * 3) as u8;
    let mut f = vec![level; (w * h * 3) as usize];
    // A moving bar so the encoder sees motion.
    for y in 0..h {
        let x = (i * 4) % w;
        let p = ((y * w + x) * 3) as usize;
        f[p..p + 3].copy_from_slice(&[255, 0, 0]);
    }
    f
}

/// Lag (in samples) that best aligns `b` to `a`, searched within ±`max`.
fn best_lag(a: &[f32], b: &[f32], max: i64) -> i64 {
    let n = a.len().min(b.len()) as i64;
    (-max..=max)
        .max_by(|&x, &y| {
            let score = |lag: i64| -> f64 {
                (0..n)
                    .filter(|&i| (0..n).contains(&(i + lag)))
                    .map(|i| a[i as usize] as f64 * b[(i + lag) as usize] as f64)
                    .sum()
            };
            score(x).partial_cmp(&score(y)).unwrap()
        })
        .unwrap()
}

#[test]
fn two_seconds_at_30fps_with_bobby_audio_start_together_at_zero() {
    let Some(ff) = ffmpeg("encode_av") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("talk.mp4");
    let (w, h, frames) = (320u32, 240u32, 60u32);
    let spec = VideoSpec::new(w, h, 30, 1).with_audio(speech("bobby.wav"));
    let mut enc = VideoEncoder::start(spec, &out).unwrap();
    for i in 0..frames {
        enc.push_frame(&pattern(w, h, i)).unwrap();
        assert!(!out.exists(), "nothing at the destination before finish");
    }
    let stats = enc.finish().unwrap();
    assert_eq!((stats.frames, stats.duration), (60, 2.0));
    assert_eq!(
        files_in(dir.path()),
        ["talk.mp4"],
        "temp file renamed, nothing else left"
    );

    let p = probe(&out).unwrap();
    let v = p.video().expect("video stream");
    let a = p.audio().expect("audio stream");
    println!("probe: {p:#?}");
    assert_eq!(
        (v.codec.as_str(), v.width, v.height),
        ("h264", Some(w), Some(h))
    );
    assert_eq!((v.frames, v.frame_rate), (Some(60), Some((30, 1))));
    let frame = 1.0 / 30.0;
    assert!(
        (v.duration.unwrap() - 2.0).abs() < frame,
        "video duration {:?}",
        v.duration
    );
    assert!(
        (v.duration.unwrap() - 2.0).abs() <= 1e-6,
        "exactly frames/fps: {:?}",
        v.duration
    );
    assert!(
        v.start_time.unwrap().abs() <= 1e-6,
        "video start {:?}",
        v.start_time
    );
    assert_eq!(
        (a.codec.as_str(), a.sample_rate, a.channels),
        ("aac", Some(48000), Some(1))
    );
    // The AAC priming (1024 samples) is hidden by the edit list: the audio starts at 0 and
    // lasts exactly as long as bobby.wav (57342 samples), not cut and not padded.
    assert!(
        a.start_time.unwrap().abs() <= 1e-6,
        "audio start {:?}",
        a.start_time
    );
    let bobby = read_audio(&speech("bobby.wav")).unwrap();
    assert!(
        (a.duration.unwrap() - bobby.duration()).abs() <= 1.0 / 48000.0,
        "audio {:?} vs {}",
        a.duration,
        bobby.duration()
    );
    assert!(
        (p.duration.unwrap() - 2.0).abs() <= 1e-3,
        "file duration {:?}",
        p.duration
    );

    // Every frame survives in order: decode them back and read the brightness code.
    let raw = Command::new(&ff)
        .args([
            "-v",
            "error",
            "-i",
            out.to_str().unwrap(),
            "-f",
            "rawvideo",
            "-pix_fmt",
            "rgb24",
            "-",
        ])
        .output()
        .unwrap();
    assert!(raw.status.success());
    let size = (w * h * 3) as usize;
    assert_eq!(
        raw.stdout.len(),
        size * frames as usize,
        "decoded frame count"
    );
    for (i, f) in raw.stdout.chunks_exact(size).enumerate() {
        let corner = f[(10 * w as usize + w as usize - 10) * 3 + 1] as i32; // green, off the bar
        assert!(
            (corner - (16 + i as i32 * 3)).abs() <= 3,
            "frame {i}: level {corner}"
        );
    }

    // The decoded audio lines up with the source sample for sample (no shift at the start).
    let back_wav = dir.path().join("back.wav");
    run(
        &ff,
        &[
            "-i",
            out.to_str().unwrap(),
            "-map",
            "0:a",
            "-c:a",
            "pcm_s16le",
            back_wav.to_str().unwrap(),
        ],
    );
    let back = read_audio(&back_wav).unwrap();
    let lag = best_lag(
        &bobby.samples[..24000],
        &back.samples[..24000.min(back.samples.len())],
        48,
    );
    println!(
        "decoded AAC: {} samples (source {}), lag {lag}",
        back.frames(),
        bobby.frames()
    );
    assert_eq!(lag, 0, "audio shifted by {lag} samples");
    assert!(
        (back.frames() as i64 - bobby.frames() as i64).abs() <= 1024,
        "{} vs {}",
        back.frames(),
        bobby.frames()
    );
}

#[test]
fn ntsc_rate_and_16k_audio_durations_are_exact() {
    let Some(_) = ffmpeg("ntsc") else { return };
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("ntsc.mp4");
    let spec = VideoSpec::new(64, 48, 30000, 1001).with_audio(speech("librivox-0870.wav"));
    let mut enc = VideoEncoder::start(spec, &out).unwrap();
    for i in 0..50 {
        enc.push_frame(&pattern(64, 48, i)).unwrap();
    }
    let stats = enc.finish().unwrap();
    let p = probe(&out).unwrap();
    let v = p.video().unwrap();
    let a = p.audio().unwrap();
    assert_eq!((v.frames, v.frame_rate), (Some(50), Some((30000, 1001))));
    assert!(
        (v.duration.unwrap() - stats.duration).abs() <= 1e-5,
        "{:?} vs {}",
        v.duration,
        stats.duration
    );
    assert!(v.start_time.unwrap().abs() <= 1e-6 && a.start_time.unwrap().abs() <= 1e-6);
    // Audio longer than the video is kept whole (not cut to 1.67 s).
    assert_eq!(a.sample_rate, Some(16000));
    assert!(
        (a.duration.unwrap() - 7.1).abs() <= 1.0 / 16000.0,
        "{:?}",
        a.duration
    );
}

/// An encoder started before its audio file exists, for the audio's rate or another one
/// (then replaced at the first frame), writes the bytes `start` writes once the file is there.
#[test]
fn an_encoder_started_before_its_audio_writes_what_start_writes() {
    let Some(_) = ffmpeg("early") else { return };
    let dir = tempfile::tempdir().unwrap();
    let encode = |name: &str, early: Option<u32>| -> Vec<u8> {
        let out = dir.path().join(format!("{name}.mp4"));
        let wav = dir.path().join(format!("{name}.wav"));
        let spec = VideoSpec::new(64, 48, 30, 1).with_audio(&wav);
        let mut enc = match early {
            Some(rate) => VideoEncoder::start_early(spec, &out, rate).unwrap(),
            None => {
                std::fs::copy(speech("librivox-0870.wav"), &wav).unwrap();
                VideoEncoder::start(spec, &out).unwrap()
            }
        };
        if early.is_some() {
            // the audio (16 kHz) appears only now, before the first frame
            std::fs::copy(speech("librivox-0870.wav"), &wav).unwrap();
        }
        for i in 0..20 {
            enc.push_frame(&pattern(64, 48, i)).unwrap();
        }
        enc.finish().unwrap();
        std::fs::read(&out).unwrap()
    };
    let started = encode("start", None);
    assert_eq!(
        encode("right", Some(16000)),
        started,
        "timescale made for 16 kHz"
    );
    assert_eq!(
        encode("wrong", Some(22050)),
        started,
        "restarted for 16 kHz"
    );
    // no audio by the first frame: an error, and no file
    let out = dir.path().join("none.mp4");
    let spec = VideoSpec::new(64, 48, 30, 1).with_audio(dir.path().join("never.wav"));
    let mut enc = VideoEncoder::start_early(spec, &out, 16000).unwrap();
    assert!(enc.push_frame(&pattern(64, 48, 0)).is_err());
    assert!(!out.exists());
}

#[test]
fn dropped_encoder_leaves_no_file() {
    let Some(_) = ffmpeg("dropped") else { return };
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("half.mp4");
    let mut enc = VideoEncoder::start(
        VideoSpec::new(64, 48, 30, 1).with_audio(speech("bobby.wav")),
        &out,
    )
    .unwrap();
    for i in 0..10 {
        enc.push_frame(&pattern(64, 48, i)).unwrap();
    }
    assert_eq!(
        files_in(dir.path()).len(),
        1,
        "only the temp file while encoding"
    );
    drop(enc);
    assert_eq!(
        files_in(dir.path()),
        Vec::<String>::new(),
        "no output and no temp file"
    );

    // Finishing with no frames is an error, and leaves nothing either.
    let enc = VideoEncoder::start(VideoSpec::new(64, 48, 30, 1), &out).unwrap();
    assert!(matches!(enc.finish(), Err(MediaError::Invalid(_))));
    assert_eq!(files_in(dir.path()), Vec::<String>::new());
}

#[test]
fn ffmpeg_failures_carry_its_stderr_and_leave_nothing() {
    let Some(_) = ffmpeg("failure") else { return };
    let dir = tempfile::tempdir().unwrap();
    let not_audio = dir.path().join("notes.txt");
    std::fs::write(&not_audio, "these are not samples\n".repeat(50)).unwrap();
    let out = dir.path().join("broken.mp4");
    let mut enc =
        VideoEncoder::start(VideoSpec::new(64, 48, 30, 1).with_audio(&not_audio), &out).unwrap();
    assert!(matches!(
        enc.push_frame(&[0; 10]),
        Err(MediaError::FrameSize {
            index: 1,
            expected: 9216,
            ..
        })
    ));
    let mut result = Ok(());
    for i in 0..200 {
        result = enc.push_frame(&pattern(64, 48, i));
        if result.is_err() {
            break;
        }
    }
    let err = match result {
        Err(e) => e,
        Ok(()) => enc.finish().unwrap_err(),
    };
    let msg = err.to_string();
    println!("{msg}");
    assert!(
        matches!(
            err,
            MediaError::Tool {
                program: "ffmpeg",
                ..
            }
        ),
        "{msg}"
    );
    // ffmpeg reads the text as a "tty" video with no audio stream and says so.
    assert!(
        msg.contains("broken.mp4") && msg.contains("last lines of its stderr"),
        "{msg}"
    );
    assert!(
        msg.contains("matches no streams"),
        "ffmpeg's own complaint is included: {msg}"
    );
    assert_eq!(files_in(dir.path()), ["notes.txt"]);
}

#[test]
fn probe_reports_plain_audio_and_refuses_non_media() {
    let Some(_) = ffmpeg("probe") else { return };
    let p = probe(&speech("mary.wav")).unwrap();
    let a = p.audio().unwrap();
    assert_eq!(
        (a.codec.as_str(), a.sample_rate, a.channels),
        ("pcm_s16le", Some(48000), Some(1))
    );
    let mary = read_audio(&speech("mary.wav")).unwrap();
    assert!((p.duration.unwrap() - mary.duration()).abs() < 1e-3);
    assert!(p.video().is_none());
    let dir = tempfile::tempdir().unwrap();
    let junk = dir.path().join("junk.bin");
    std::fs::write(&junk, [7u8; 100]).unwrap();
    let err = probe(&junk).unwrap_err().to_string();
    assert!(err.contains("ffprobe") && err.contains("junk.bin"), "{err}");
    let _ = Audio {
        sample_rate: 1,
        channels: 1,
        samples: vec![],
    }; // the type is public
}
