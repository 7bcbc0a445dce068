//! `oris animate` / `oris demo` end to end: video duration and audio start (ffprobe), the
//! fallback without ffmpeg, curves, determinism and input errors.

mod common;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn data(name: &str) -> PathBuf {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../data/speech")
        .join(name);
    assert!(p.exists(), "{} is missing from the repository", p.display());
    p
}

fn tmp(name: &str) -> PathBuf {
    common::scratch("animate", name)
}

fn oris(args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_oris"));
    c.args(args);
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().expect("run oris")
}

fn err(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn have_ffmpeg() -> bool {
    let ok = Command::new("ffprobe")
        .arg("-version")
        .output()
        .is_ok_and(|o| o.status.success());
    if !ok && std::env::var_os("ORIS_REQUIRE_FFMPEG").is_some() {
        panic!("ffprobe not found and ORIS_REQUIRE_FFMPEG is set (apt-get install ffmpeg)");
    }
    if !ok {
        eprintln!("SKIPPED: ffmpeg/ffprobe not installed");
    }
    ok
}

fn probe(path: &Path) -> serde_json::Value {
    let o = Command::new("ffprobe")
        .args([
            "-v",
            "error",
            "-show_streams",
            "-show_format",
            "-of",
            "json",
        ])
        .arg(path)
        .output()
        .unwrap();
    serde_json::from_slice(&o.stdout).unwrap()
}

fn num(v: &serde_json::Value) -> f64 {
    v.as_str().and_then(|s| s.parse().ok()).unwrap_or(f64::NAN)
}

#[test]
fn video_lasts_as_long_as_the_audio_and_starts_with_it() {
    if !have_ffmpeg() {
        return;
    }
    let out = tmp("bobby.mp4");
    let (tg, wav) = (data("bobby_phones.TextGrid"), data("bobby.wav"));
    for fps in ["30", "25"] {
        let o = oris(
            &[
                "animate",
                "--transcript",
                tg.to_str().unwrap(),
                "--audio",
                wav.to_str().unwrap(),
                "--emotion",
                "happiness:0.6",
                "--fps",
                fps,
                "--size",
                "160x96",
                "-q",
                "-o",
                out.to_str().unwrap(),
            ],
            &[],
        );
        assert!(o.status.success(), "{}", err(&o));
        let p = probe(&out);
        let streams = p["streams"].as_array().unwrap();
        let video = streams.iter().find(|s| s["codec_type"] == "video").unwrap();
        let audio = streams.iter().find(|s| s["codec_type"] == "audio").unwrap();
        assert_eq!(video["codec_name"], "h264");
        assert_eq!(audio["codec_name"], "aac");
        // BT.709 limited range, and tagged so (players need not guess)
        assert_eq!(video["pix_fmt"], "yuv420p");
        assert_eq!(video["color_space"], "bt709");
        assert_eq!(video["color_range"], "tv");
        let fps: f64 = fps.parse().unwrap();
        let (vd, ad) = (num(&video["duration"]), num(&audio["duration"]));
        assert!(
            (vd - ad).abs() <= 1.0 / fps + 1e-6,
            "video {vd} s vs audio {ad} s at {fps} fps"
        );
        assert!((ad - 1.19).abs() < 0.01, "audio {ad}");
        assert!(num(&audio["start_time"]).abs() < 1e-3 && num(&video["start_time"]).abs() < 1e-3);
        let meta = std::fs::metadata(&out).unwrap();
        assert!(meta.len() > 1000);
    }
}

/// The video's frames decode (by the tags ffmpeg reads) to the colours of the PNG frames
/// drawn from the same animation: the YUV conversion, its matrix and range are right.
#[test]
fn video_colours_match_the_rendered_frames() {
    if !have_ffmpeg() {
        return;
    }
    let (tg, wav) = (data("bobby_phones.TextGrid"), data("bobby.wav"));
    let (video, frames) = (tmp("colours.mp4"), tmp("colours_frames"));
    for out in [&video, &frames] {
        let o = oris(
            &[
                "animate",
                "-t",
                tg.to_str().unwrap(),
                "-a",
                wav.to_str().unwrap(),
                "--size",
                "320x192",
                "--crf",
                "12",
                "-q",
                "-o",
                out.to_str().unwrap(),
            ],
            &[],
        );
        assert!(o.status.success(), "{}", err(&o));
    }
    let png = image::open(frames.join("frame_00010.png"))
        .unwrap()
        .to_rgb8();
    let o = Command::new("ffmpeg")
        .args(["-v", "error", "-i"])
        .arg(&video)
        .args([
            "-vf",
            "select=eq(n\\,9)",
            "-frames:v",
            "1",
            "-f",
            "rawvideo",
            "-pix_fmt",
            "rgb24",
            "-",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(o.stdout.len(), png.as_raw().len());
    // mean absolute and signed difference per channel over the face (pixels off the
    // background); chroma subsampling at edges and compression leave about 2 levels, and
    // ffmpeg's converter a bias of about 1
    let bg = *png.get_pixel(0, 0);
    let (mut abs, mut signed) = ([0f64; 3], [0f64; 3]);
    let mut n = 0usize;
    for (p, q) in png.pixels().zip(o.stdout.chunks_exact(3)) {
        if *p == bg {
            continue;
        }
        n += 1;
        for k in 0..3 {
            abs[k] += (q[k] as f64 - p.0[k] as f64).abs();
            signed[k] += q[k] as f64 - p.0[k] as f64;
        }
    }
    assert!(n > 10_000, "{n} face pixels");
    let (abs, signed) = (abs.map(|s| s / n as f64), signed.map(|s| s / n as f64));
    // (decoded as BT.601 instead, red is off by 5.7 on average, with a bias of -5.3)
    assert!(
        abs.iter().all(|&m| m < 3.0),
        "mean |difference| per channel {abs:?}"
    );
    assert!(
        signed.iter().all(|&m| m.abs() < 2.5),
        "mean difference per channel {signed:?}"
    );
}

/// Encoder settings are checked before anything runs: exit 2 naming the setting.
#[test]
fn bad_encoder_settings_are_refused() {
    let tg = data("mary.TextGrid");
    let out = tmp("refused.mp4");
    for (flag, value, says) in [
        ("--x264-params", "subme=1;rm", "key=value"),
        ("--preset", "warp", "unknown x264 preset"),
        ("--crf", "60", "crf 60"),
    ] {
        let o = oris(
            &[
                "animate",
                "-t",
                tg.to_str().unwrap(),
                "--size",
                "64x48",
                "-q",
                flag,
                value,
                "-o",
                out.to_str().unwrap(),
            ],
            &[],
        );
        assert_eq!(o.status.code(), Some(2), "{flag} {value}: {}", err(&o));
        assert!(err(&o).contains(says), "{flag} {value}: {}", err(&o));
        assert!(!out.exists());
    }
    // options x264 cannot use: ffmpeg warns and encodes without them (exit 0), oris refuses
    if !have_ffmpeg() {
        return;
    }
    let curves = tmp("refused.csv");
    for (value, good) in [
        ("subme=abc:me=dia", false),
        ("subm=1", false),
        ("subme=2:ref=2", true),
    ] {
        let o = oris(
            &[
                "animate",
                "-t",
                tg.to_str().unwrap(),
                "--size",
                "64x48",
                "-q",
                "--x264-params",
                value,
                "--curves",
                curves.to_str().unwrap(),
                "-o",
                out.to_str().unwrap(),
            ],
            &[],
        );
        if good {
            assert_eq!(o.status.code(), Some(0), "{value}: {}", err(&o));
            assert!(out.exists() && curves.exists());
        } else {
            assert_eq!(o.status.code(), Some(2), "{value}: {}", err(&o));
            assert!(err(&o).contains("x264 cannot use"), "{value}: {}", err(&o));
            assert!(!out.exists() && !curves.exists(), "{value}: all or nothing");
        }
    }
}

#[test]
fn without_ffmpeg_it_says_so_and_writes_frames_and_audio() {
    let out = tmp("nofmpeg.mp4");
    let (tg, wav) = (data("mary.TextGrid"), data("mary.wav"));
    let o = oris(
        &[
            "animate",
            "-t",
            tg.to_str().unwrap(),
            "-a",
            wav.to_str().unwrap(),
            "--size",
            "64x48",
            "--fps",
            "24",
            "-o",
            out.to_str().unwrap(),
        ],
        &[("ORIS_FFMPEG", "/nonexistent/ffmpeg")],
    );
    assert!(o.status.success(), "{}", err(&o));
    assert!(
        err(&o).contains("ffmpeg was not found") && err(&o).contains("apt-get install ffmpeg"),
        "{}",
        err(&o)
    );
    let dir = tmp("nofmpeg_frames");
    let pngs = std::fs::read_dir(&dir)
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .path()
                .extension()
                .is_some_and(|x| x == "png")
        })
        .count();
    assert_eq!(pngs, (1.87f64 * 24.0).round() as usize);
    assert!(dir.join("audio.wav").exists());
    assert!(!out.exists());
}

#[test]
fn curves_are_reproducible_and_count_the_frames() {
    let tg = data("librivox-0870.phone.json");
    let (a, b) = (tmp("a.csv"), tmp("b.csv"));
    for out in [&a, &b] {
        let o = oris(
            &[
                "animate",
                "-t",
                tg.to_str().unwrap(),
                "--seed",
                "7",
                "--fps",
                "25",
                "-q",
                "--curves",
                out.to_str().unwrap(),
            ],
            &[],
        );
        assert!(o.status.success(), "{}", err(&o));
    }
    let text = std::fs::read_to_string(&a).unwrap();
    assert_eq!(text, std::fs::read_to_string(&b).unwrap());
    let header = text.lines().next().unwrap();
    assert!(
        header.starts_with("time,")
            && header.contains(",jaw,")
            && header.contains("orbicularis_oris")
    );
    let rows = text.lines().count() - 1;
    let end: f64 = text
        .lines()
        .last()
        .unwrap()
        .split(',')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!((end - (rows - 1) as f64 / 25.0).abs() < 1e-5);
    let c = tmp("c.csv");
    assert!(oris(
        &[
            "animate",
            "-t",
            tg.to_str().unwrap(),
            "--seed",
            "8",
            "--fps",
            "25",
            "-q",
            "--curves",
            c.to_str().unwrap()
        ],
        &[]
    )
    .status
    .success());
    assert_ne!(
        text,
        std::fs::read_to_string(&c).unwrap(),
        "another seed, other blinks"
    );
    // JSON holds the same frames
    let j = tmp("a.json");
    assert!(oris(
        &[
            "animate",
            "-t",
            tg.to_str().unwrap(),
            "--seed",
            "7",
            "--fps",
            "25",
            "-q",
            "--curves",
            j.to_str().unwrap()
        ],
        &[]
    )
    .status
    .success());
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&j).unwrap()).unwrap();
    assert_eq!(v["frames"].as_array().unwrap().len(), rows);
}

#[test]
fn demo_needs_no_input_files() {
    let (svg, csv) = (tmp("demo.svg"), tmp("demo.csv"));
    let o = oris(
        &[
            "demo",
            "-q",
            "--plot",
            svg.to_str().unwrap(),
            "--curves",
            csv.to_str().unwrap(),
        ],
        &[],
    );
    assert!(o.status.success(), "{}", err(&o));
    let s = std::fs::read_to_string(&svg).unwrap();
    assert!(
        s.starts_with("<svg")
            && s.contains(">ay<")
            && s.contains(">ow<")
            && s.contains("inner-lip opening")
    );
    // 3.052 s at 30 fps
    assert_eq!(
        std::fs::read_to_string(&csv).unwrap().lines().count() - 1,
        92
    );
}

#[test]
fn bad_transcripts_are_named() {
    let bad = tmp("bad.TextGrid");
    std::fs::write(
        &bad,
        "File type = \"ooTextFile\"\nObject class = \"TextGrid\"\n\nxmin = 0\nxmax = oops\n",
    )
    .unwrap();
    let o = oris(
        &[
            "animate",
            "-t",
            bad.to_str().unwrap(),
            "-q",
            "--curves",
            tmp("x.csv").to_str().unwrap(),
        ],
        &[],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(
        err(&o).contains(&format!("{}:", bad.display())),
        "{}",
        err(&o)
    );
    let lab = tmp("bad.json");
    std::fs::write(&lab, r#"{"alphabet": "arpabet", "phones": [{"start": 0, "end": 0.1, "phone": "AA1"}, {"start": 0.1, "end": 0.2, "phone": "QQX"}]}"#).unwrap();
    let o = oris(
        &[
            "animate",
            "-t",
            lab.to_str().unwrap(),
            "-q",
            "--curves",
            tmp("y.csv").to_str().unwrap(),
        ],
        &[],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(
        err(&o).contains("QQX") && err(&o).contains("bad.json"),
        "{}",
        err(&o)
    );
    assert!(!tmp("y.csv").exists());
    let o = oris(
        &[
            "animate",
            "-t",
            lab.to_str().unwrap(),
            "--mode",
            "smooth",
            "-q",
        ],
        &[],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(err(&o).contains("linear, coarticulated or dynamic"));
}

/// Column `name` of a curves CSV at the row nearest `t`.
fn curve_at(csv: &str, name: &str, t: f64) -> f32 {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = header
        .iter()
        .position(|h| *h == name)
        .unwrap_or_else(|| panic!("no column {name}"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    let row = rows
        .iter()
        .min_by(|a, b| (a[0] - t).abs().total_cmp(&(b[0] - t).abs()))
        .unwrap();
    row[col] as f32
}

#[test]
fn emotion_tracks_ramp_in_and_out_and_overlap() {
    let tg = data("librivox-0870.phone.json");
    let out = tmp("tracks.csv");
    let o = oris(
        &[
            "animate",
            "-t",
            tg.to_str().unwrap(),
            "-q",
            "--no-blinks",
            "--no-saccades",
            "-e",
            "happiness:0.8@1-3/0.5/0.5",
            "-e",
            "surprise:0.5@2.5-4",
            "--au",
            "4:1@5-6/0.1",
            "--curves",
            out.to_str().unwrap(),
        ],
        &[],
    );
    assert!(o.status.success(), "{}", err(&o));
    let csv = std::fs::read_to_string(&out).unwrap();
    let zyg = |t| curve_at(&csv, "zygomatic_major_left", t);
    assert!(
        zyg(0.5) < 0.3,
        "before the track only speech drives it: {}",
        zyg(0.5)
    );
    assert!(
        zyg(2.0) > zyg(0.5) + 0.5,
        "full weight in the middle: {} vs {}",
        zyg(2.0),
        zyg(0.5)
    );
    assert!(zyg(1.25) > zyg(0.5) && zyg(1.25) < zyg(2.0), "ramping in");
    let brow = |t| curve_at(&csv, "frontalis_inner_left", t);
    assert!(
        brow(3.2) > 0.3 && brow(2.0) < 0.05,
        "surprise from 2.5 s: {} / {}",
        brow(3.2),
        brow(2.0)
    );
    let corr = |t| curve_at(&csv, "corrugator_supercilii_left", t);
    assert!(corr(5.5) > 0.9 && corr(4.5) < 0.05);
    // the same tracks from a file
    let file = tmp("tracks.toml");
    std::fs::write(&file, "[[track]]\nemotion = \"happiness\"\nweight = 0.8\nstart = 1\nend = 3\nonset = 0.5\noffset = 0.5\n\n[[track]]\nemotion = \"surprise\"\nweight = 0.5\nstart = 2.5\nend = 4\nonset = 0.25\noffset = 0.25\n\n[[track]]\naus = \"4:1\"\nstart = 5\nend = 6\nonset = 0.1\noffset = 0.1\n").unwrap();
    let out2 = tmp("tracks2.csv");
    let o = oris(
        &[
            "animate",
            "-t",
            tg.to_str().unwrap(),
            "-q",
            "--no-blinks",
            "--no-saccades",
            "--emotion-tracks",
            file.to_str().unwrap(),
            "--curves",
            out2.to_str().unwrap(),
        ],
        &[],
    );
    assert!(o.status.success(), "{}", err(&o));
    assert_eq!(csv, std::fs::read_to_string(&out2).unwrap());
    let o = oris(
        &[
            "animate",
            "-t",
            tg.to_str().unwrap(),
            "-q",
            "-e",
            "happiness@3-1",
            "--curves",
            out2.to_str().unwrap(),
        ],
        &[],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(err(&o).contains("END must be after START"), "{}", err(&o));
}

/// A transcript that does not fit its audio or --duration is said, not silently cut or
/// padded; a transcript with its own audio says nothing.
#[test]
fn a_transcript_that_does_not_fit_its_audio_is_warned_of() {
    let tg = data("bobby_phones.TextGrid");
    let curves = tmp("fit.csv");
    let run = |extra: &[&str]| {
        let mut args = vec![
            "animate",
            "-t",
            tg.to_str().unwrap(),
            "--curves",
            curves.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        let o = oris(&args, &[]);
        assert!(o.status.success(), "{}", err(&o));
        err(&o)
    };
    let cut = run(&["--duration", "0.5"]);
    assert!(
        cut.contains("warning: the phones run to 1.19 s, past --duration (0.50 s)"),
        "{cut}"
    );
    let long = data("librivox-0870.wav");
    let other = run(&["--audio", long.to_str().unwrap()]);
    assert!(
        other.contains("the audio lasts 7.10 s and the phones end at 1.19 s"),
        "{other}"
    );
    let own = data("bobby.wav");
    let fits = run(&["--audio", own.to_str().unwrap()]);
    assert!(!fits.contains("warning"), "{fits}");
}
