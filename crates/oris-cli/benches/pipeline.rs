//! The whole pipeline as a user runs it: a 10-second utterance animated and rendered at
//! 1280x720, 30 fps, and encoded to H.264 + AAC by ffmpeg (`oris animate`). Target: at least
//! 5x faster than real time (under 2 s) on the 2-core machine. The run also prints the split
//! between deformation, rendering and encoding that `oris` reports.
//! Also `oris say` on an 11.37-second sentence (flite included), same target. Needs ffmpeg
//! (and flite for the second) on PATH; without them the benchmark says so and measures nothing.

use criterion::{criterion_group, criterion_main, Criterion};
use std::process::Command;

fn inputs(dir: &std::path::Path) -> (std::path::PathBuf, std::path::PathBuf) {
    // ten seconds of phones (DECtalk inherent durations) and a quiet tone of the same length
    let inv = oris_speech::phoneme::Inventory::dectalk();
    let codes: Vec<_> = inv.iter().filter(|p| !p.is_silence()).collect();
    let (mut t, mut k, mut phones) = (0.0f64, 0usize, Vec::new());
    while t < 10.0 {
        let p = codes[(k * 7) % codes.len()];
        let d = (p.duration.inherent_43.max(40) as f64 / 1000.0).min(10.0 - t);
        phones.push(format!(
            "{{\"start\": {t:.4}, \"end\": {:.4}, \"phone\": \"{}\"}}",
            t + d,
            p.code
        ));
        t += d;
        k += 1;
    }
    let transcript = dir.join("ten.json");
    std::fs::write(
        &transcript,
        format!(
            "{{\"alphabet\": \"dectalk\", \"phones\": [{}]}}",
            phones.join(", ")
        ),
    )
    .unwrap();
    let rate = 16000u32;
    let samples: Vec<f32> = (0..rate * 10)
        .map(|i| 0.1 * (i as f32 * 0.05).sin())
        .collect();
    let audio = oris_media::Audio {
        sample_rate: rate,
        channels: 1,
        samples,
    };
    let wav = dir.join("ten.wav");
    oris_media::write_wav_atomic(&audio, &wav).unwrap();
    (transcript, wav)
}

fn bench(c: &mut Criterion) {
    if oris_media::find_ffmpeg().is_none() {
        eprintln!(
            "pipeline benchmark: ffmpeg not found (apt-get install ffmpeg); nothing measured"
        );
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let (transcript, wav) = inputs(dir.path());
    let out = dir.path().join("ten.mp4");
    let run = |quiet: bool| {
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_oris"));
        cmd.args(["animate", "-t"])
            .arg(&transcript)
            .arg("-a")
            .arg(&wav)
            .args([
                "--emotion",
                "happiness:0.5",
                "--size",
                "1280x720",
                "--fps",
                "30",
                "-o",
            ])
            .arg(&out);
        if quiet {
            cmd.arg("-q");
        }
        let o = cmd.output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stderr).into_owned()
    };
    eprintln!("one run, as oris reports it:\n{}", run(false));
    let mut g = c.benchmark_group("pipeline");
    g.sample_size(10);
    g.bench_function("animate-10s-1280x720-30fps-h264", |b| b.iter(|| run(true)));
    // text to a talking video: flite's synthesis, the performance, rendering and encoding
    let flite = std::process::Command::new("flite")
        .arg("-lv")
        .output()
        .is_ok();
    if flite {
        let say = dir.path().join("say.mp4");
        let text = "[happiness 0.5] The quick brown fox jumps over the lazy dog, and then it \
            runs back across the meadow to the barn, where the farmer is waiting patiently with \
            a basket of apples for everybody who helped him with the harvest this year.";
        g.bench_function("say-11s-1280x720-30fps-h264", |b| {
            b.iter(|| {
                let o = Command::new(env!("CARGO_BIN_EXE_oris"))
                    .args(["say", text, "-q", "-o"])
                    .arg(&say)
                    .output()
                    .unwrap();
                assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
            })
        });
    } else {
        eprintln!("say benchmark: flite not found (apt-get install flite); not measured");
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
