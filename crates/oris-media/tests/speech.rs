//! Decoding the real speech recordings in the repository's data/ (no ffmpeg needed).

use std::path::PathBuf;

use oris_media::{read_audio, read_raw_pcm, RawFormat};

fn speech(name: &str) -> PathBuf {
    let p = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/speech/")).join(name);
    assert!(p.is_file(), "missing test input {}", p.display());
    p
}

/// (sample rate, channels, frames) from the RIFF header's `fmt ` and `data` chunks.
fn header(bytes: &[u8]) -> (u32, u16, u64) {
    let u32_at = |i: usize| u32::from_le_bytes(bytes[i..i + 4].try_into().unwrap());
    let (mut pos, mut fmt) = (12, None);
    while pos + 8 <= bytes.len() {
        let (id, len) = (&bytes[pos..pos + 4], u32_at(pos + 4) as usize);
        if id == b"fmt " {
            let ch = u16::from_le_bytes([bytes[pos + 10], bytes[pos + 11]]);
            let block = u16::from_le_bytes([bytes[pos + 20], bytes[pos + 21]]);
            fmt = Some((u32_at(pos + 12), ch, block));
        } else if id == b"data" {
            let (rate, ch, block) = fmt.expect("fmt before data");
            return (rate, ch, len as u64 / block as u64);
        }
        pos += 8 + len + len % 2;
    }
    panic!("no data chunk");
}

fn check_wav(name: &str, rate: u32, approx_secs: f64) {
    let path = speech(name);
    let (h_rate, h_ch, h_frames) = header(&std::fs::read(&path).unwrap());
    let a = read_audio(&path).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!((a.sample_rate, a.channels), (rate, 1), "{name}");
    assert_eq!((a.sample_rate, a.channels), (h_rate, h_ch), "{name}");
    assert_eq!(
        a.frames() as u64,
        h_frames,
        "{name}: every frame the header announces"
    );
    let header_secs = h_frames as f64 / h_rate as f64;
    assert!(
        (a.duration() - header_secs).abs() < 1e-3,
        "{name}: {} vs {header_secs}",
        a.duration()
    );
    assert!(
        (a.duration() - approx_secs).abs() < 0.01,
        "{name}: {} s",
        a.duration()
    );
    assert!(a.samples.iter().all(|s| (-1.0..=1.0).contains(s)));
    assert!(
        a.samples.iter().any(|&s| s.abs() > 0.05),
        "{name}: should hold speech, not silence"
    );
}

#[test]
fn bobby_wav() {
    check_wav("bobby.wav", 48000, 1.19);
    // Bit-exact against the raw 16-bit data after the 44-byte header.
    let bytes = std::fs::read(speech("bobby.wav")).unwrap();
    let a = read_audio(&speech("bobby.wav")).unwrap();
    for (i, c) in bytes[44..].chunks_exact(2).take(1000).enumerate() {
        assert_eq!(
            a.samples[i],
            i16::from_le_bytes([c[0], c[1]]) as f32 / 32768.0
        );
    }
}

#[test]
fn mary_wav() {
    check_wav("mary.wav", 48000, 1.87);
}

#[test]
fn librivox_wav_16k() {
    check_wav("librivox-0870.wav", 16000, 7.1);
}

#[test]
fn goforward_raw_s16le() {
    let path = speech("goforward.raw");
    let a = read_raw_pcm(&path, 16000, 1, RawFormat::S16Le).unwrap();
    assert_eq!(
        a.frames() as u64,
        std::fs::metadata(&path).unwrap().len() / 2
    );
    assert!((a.duration() - 2.79).abs() < 0.005, "{}", a.duration());
    assert!(a.samples.iter().any(|&s| s.abs() > 0.05));
    // Raw bytes are not a container: read_audio says so instead of guessing.
    let err = read_audio(&path).unwrap_err().to_string();
    assert!(
        err.contains("goforward.raw") && err.contains("read_raw_pcm"),
        "{err}"
    );
    // A layout whose frame size does not divide the file is reported as truncated.
    let err = read_raw_pcm(&path, 16000, 2, RawFormat::F64Le)
        .map(|_| ())
        .unwrap_err()
        .to_string();
    assert!(err.contains("truncated"), "{err}");
}

/// bobby.wav encoded by ffmpeg 5.1 as AAC-LC in M4A (`ffmpeg -i bobby.wav -c:a aac -b:a
/// 96k`): the decoder gives the encoder's 1,024 priming samples first, and the file's edit
/// list says to drop them; dropped, the speech lines up with the WAV's to the sample.
#[test]
fn an_m4a_voice_memo_lines_up_with_its_wav() {
    let wav = read_audio(&speech("bobby.wav")).unwrap();
    let m4a = read_audio(&speech("bobby.m4a")).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!((m4a.sample_rate, m4a.channels), (48_000, 1));
    // the edit's length is in the movie's milliseconds: 1.194 s, 30 samples short
    let (a, b) = (wav.frames() as i64, m4a.frames() as i64);
    assert!((a - b).abs() <= 48, "{a} frames against {b}");
    // the lag with the best correlation, over 0.25 s of speech from 0.3 s
    let (x, y) = (&wav.samples, &m4a.samples);
    let best = (-1500i64..=1500)
        .max_by(|&l, &k| {
            let c = |lag: i64| -> f64 {
                (14_400..26_400)
                    .map(|i: i64| x[i as usize] as f64 * y[(i + lag) as usize] as f64)
                    .sum()
            };
            c(l).total_cmp(&c(k))
        })
        .unwrap();
    assert_eq!(best, 0, "the M4A's speech is {best} samples off the WAV's");
    // streamed, the same samples
    let mut streamed: Vec<f32> = Vec::new();
    let info = oris_media::stream_audio(&speech("bobby.m4a"), &mut |chunk, _, _| {
        streamed.extend_from_slice(chunk);
        Ok(())
    })
    .unwrap();
    assert_eq!(info.frames as usize, m4a.frames());
    assert_eq!(streamed, m4a.samples);
}
