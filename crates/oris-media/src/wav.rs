//! Writing WAV: 16-bit PCM, written to a temp file in the destination directory and renamed
//! into place, so a reader never sees half a file.

use std::io::{BufWriter, Write};
use std::path::Path;

use crate::{Audio, MediaError};

/// Writes `audio` as 16-bit PCM WAV at `path`, atomically (temp file + rename).
///
/// Samples are clamped to `-1..=1` and rounded to the nearest of 32767 steps per unit, so
/// the round-trip error of an in-range sample is at most `0.5 / 32767`.
pub fn write_wav_atomic(audio: &Audio, path: &Path) -> Result<(), MediaError> {
    stage_wav(audio, path)?
        .persist(path)
        .map_err(|e| MediaError::io(path, "rename temp file into place", e.error))?;
    Ok(())
}

/// [`write_wav_atomic`] up to the rename: the whole WAV in a temporary file beside `path`,
/// for the caller to rename into place (`persist`) with its other outputs, or to drop.
pub fn stage_wav(audio: &Audio, path: &Path) -> Result<tempfile::TempPath, MediaError> {
    crate::refuse_special(path)?;
    if audio.channels == 0 || audio.sample_rate == 0 {
        return Err(MediaError::Invalid(format!(
            "{}: cannot write WAV with {} Hz and {} channels",
            path.display(),
            audio.sample_rate,
            audio.channels
        )));
    }
    if audio.samples.len() % audio.channels as usize != 0 {
        return Err(MediaError::Invalid(format!(
            "{}: {} samples is not a whole number of {}-channel frames",
            path.display(),
            audio.samples.len(),
            audio.channels
        )));
    }
    let data_len = audio
        .samples
        .len()
        .checked_mul(2)
        .and_then(|n| u32::try_from(n).ok())
        .filter(|&n| n <= u32::MAX - 36)
        .ok_or_else(|| {
            MediaError::Invalid(format!(
                "{}: audio too long for a WAV file (4 GiB limit)",
                path.display()
            ))
        })?;
    let dir = crate::tools::parent_dir(path);
    let tmp = crate::output_temp_builder()
        .prefix(".oris-wav-")
        .suffix(".part")
        .tempfile_in(dir)
        .map_err(|e| MediaError::io(dir, "create temp file", e))?;
    let io = |e| MediaError::io(tmp.path(), "write", e);
    {
        let mut w = BufWriter::new(tmp.as_file());
        w.write_all(&wav_header(
            audio.sample_rate,
            audio.channels,
            1,
            16,
            data_len,
        ))
        .map_err(io)?;
        for &s in &audio.samples {
            w.write_all(&quantise(s).to_le_bytes()).map_err(io)?;
        }
        w.flush().map_err(io)?;
    }
    tmp.as_file().sync_all().map_err(io)?;
    crate::tools::make_readable(tmp.path());
    Ok(tmp.into_temp_path())
}

fn quantise(s: f32) -> i16 {
    let s = if s.is_nan() { 0.0 } else { s.clamp(-1.0, 1.0) };
    (s * 32767.0).round() as i16
}

/// A canonical 44-byte RIFF/WAVE header (`fmt ` chunk of 16 bytes, then `data`).
pub(crate) fn wav_header(
    rate: u32,
    channels: u16,
    format_tag: u16,
    bits: u16,
    data_len: u32,
) -> Vec<u8> {
    let block = channels as u32 * (bits as u32 / 8);
    let mut h = Vec::with_capacity(44);
    h.extend_from_slice(b"RIFF");
    h.extend_from_slice(&(36 + data_len).to_le_bytes());
    h.extend_from_slice(b"WAVEfmt ");
    h.extend_from_slice(&16u32.to_le_bytes());
    h.extend_from_slice(&format_tag.to_le_bytes());
    h.extend_from_slice(&channels.to_le_bytes());
    h.extend_from_slice(&rate.to_le_bytes());
    h.extend_from_slice(&(rate * block).to_le_bytes());
    h.extend_from_slice(&(block as u16).to_le_bytes());
    h.extend_from_slice(&bits.to_le_bytes());
    h.extend_from_slice(b"data");
    h.extend_from_slice(&data_len.to_le_bytes());
    h
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::read_audio;

    /// A 0.1 s stereo ramp in `-0.9..0.9` at 8 kHz.
    fn ramp() -> Audio {
        let frames = 800;
        let samples = (0..frames * 2)
            .map(|i| {
                ((i / 2) as f32 / frames as f32 * 1.8 - 0.9) * if i % 2 == 0 { 1.0 } else { -0.5 }
            })
            .collect();
        Audio {
            sample_rate: 8000,
            channels: 2,
            samples,
        }
    }

    /// Encodes `a` in one of the WAV sample layouts, optionally as WAVE_FORMAT_EXTENSIBLE.
    fn encode(a: &Audio, bits: u16, float: bool, extensible: bool) -> Vec<u8> {
        let mut data = Vec::new();
        for &s in &a.samples {
            match (float, bits) {
                (true, 32) => data.extend_from_slice(&s.to_le_bytes()),
                (true, 64) => data.extend_from_slice(&(s as f64).to_le_bytes()),
                (false, 8) => data.push(((s * 127.0).round() as i32 + 128) as u8),
                (false, 16) => {
                    data.extend_from_slice(&((s * 32767.0).round() as i16).to_le_bytes())
                }
                (false, 24) => {
                    data.extend_from_slice(&((s * 8_388_607.0).round() as i32).to_le_bytes()[..3])
                }
                (false, 32) => data.extend_from_slice(
                    &((s as f64 * 2_147_483_647.0).round() as i32).to_le_bytes(),
                ),
                _ => unreachable!(),
            }
        }
        let tag = if float { 3 } else { 1 };
        if !extensible {
            let mut out = wav_header(a.sample_rate, a.channels, tag, bits, data.len() as u32);
            out.extend_from_slice(&data);
            return out;
        }
        let block = a.channels as u32 * bits as u32 / 8;
        let mut fmt = Vec::new();
        fmt.extend_from_slice(&0xFFFEu16.to_le_bytes());
        fmt.extend_from_slice(&a.channels.to_le_bytes());
        fmt.extend_from_slice(&a.sample_rate.to_le_bytes());
        fmt.extend_from_slice(&(a.sample_rate * block).to_le_bytes());
        fmt.extend_from_slice(&(block as u16).to_le_bytes());
        fmt.extend_from_slice(&bits.to_le_bytes());
        fmt.extend_from_slice(&22u16.to_le_bytes());
        fmt.extend_from_slice(&bits.to_le_bytes()); // valid bits
        fmt.extend_from_slice(&3u32.to_le_bytes()); // front left | front right
        fmt.extend_from_slice(&(tag as u32).to_le_bytes()); // sub-format GUID
        fmt.extend_from_slice(&[
            0x00, 0x00, 0x10, 0x00, 0x80, 0x00, 0x00, 0xAA, 0x00, 0x38, 0x9B, 0x71,
        ]);
        let mut out = Vec::new();
        out.extend_from_slice(b"RIFF");
        out.extend_from_slice(&((4 + 8 + fmt.len() + 8 + data.len()) as u32).to_le_bytes());
        out.extend_from_slice(b"WAVEfmt ");
        out.extend_from_slice(&(fmt.len() as u32).to_le_bytes());
        out.extend_from_slice(&fmt);
        out.extend_from_slice(b"data");
        out.extend_from_slice(&(data.len() as u32).to_le_bytes());
        out.extend_from_slice(&data);
        out
    }

    #[test]
    fn reads_every_wav_sample_layout() {
        let a = ramp();
        let dir = tempfile::tempdir().unwrap();
        for (bits, float, tol) in [
            (8, false, 1.5 / 128.0),
            (16, false, 1e-4),
            (24, false, 1e-6),
            (32, false, 1e-6),
            (32, true, 1e-7),
            (64, true, 1e-7),
        ] {
            for ext in [false, true] {
                let p = dir.path().join(format!("b{bits}{float}{ext}.bin"));
                std::fs::write(&p, encode(&a, bits, float, ext)).unwrap();
                let got = read_audio(&p)
                    .unwrap_or_else(|e| panic!("{bits} bit float={float} ext={ext}: {e}"));
                assert_eq!(
                    (got.sample_rate, got.channels, got.frames()),
                    (8000, 2, 800),
                    "{bits} {float} {ext}"
                );
                let err = a
                    .samples
                    .iter()
                    .zip(&got.samples)
                    .map(|(x, y)| (x - y).abs())
                    .fold(0.0, f32::max);
                assert!(
                    err < tol,
                    "{bits} bit float={float} ext={ext}: max error {err}"
                );
            }
        }
    }

    #[test]
    fn round_trip_is_within_16_bit_quantisation() {
        let dir = tempfile::tempdir().unwrap();
        let mut a = ramp();
        a.samples[0] = 1.7; // clamped
        let p = dir.path().join("out.wav");
        write_wav_atomic(&a, &p).unwrap();
        let back = read_audio(&p).unwrap();
        assert_eq!(
            (back.sample_rate, back.channels, back.frames()),
            (8000, 2, 800)
        );
        assert!((back.samples[0] - 1.0).abs() < 1e-4);
        let bound = 0.5 / 32767.0 + 1.0 / 32768.0; // rounding + the decoder's /32768 scale
        for (x, y) in a.samples.iter().zip(&back.samples).skip(1) {
            assert!((x - y).abs() <= bound, "{x} vs {y}");
        }
        let names: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(
            names,
            vec![std::ffi::OsString::from("out.wav")],
            "no temp file left"
        );
    }

    #[test]
    fn failed_write_leaves_nothing_and_names_the_path() {
        let a = ramp();
        let err = write_wav_atomic(&a, Path::new("/nonexistent-dir/x.wav")).unwrap_err();
        assert!(err.to_string().contains("/nonexistent-dir"), "{err}");
        let bad = Audio {
            sample_rate: 8000,
            channels: 2,
            samples: vec![0.0; 3],
        };
        let dir = tempfile::tempdir().unwrap();
        assert!(matches!(
            write_wav_atomic(&bad, &dir.path().join("x.wav")),
            Err(MediaError::Invalid(_))
        ));
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }

    #[test]
    fn bad_files_are_errors_not_panics() {
        let dir = tempfile::tempdir().unwrap();
        let good = encode(&ramp(), 16, false, false);
        let cases: Vec<(&str, Vec<u8>)> = vec![
            ("empty", vec![]),
            (
                "garbage",
                (0..4000u32)
                    .map(|i| (i.wrapping_mul(2_654_435_761) >> 13) as u8)
                    .collect(),
            ),
            ("header-only", good[..44].to_vec()),
            ("truncated", good[..good.len() / 2].to_vec()),
            ("cut-in-header", good[..30].to_vec()),
            ("flac-magic", b"fLaC\0\0\0\x22garbagegarbage".to_vec()),
            ("ogg-magic", b"OggS\0\x02\0\0\0\0\0\0\0\0garbage".to_vec()),
            (
                "mp3-sync",
                [&[0xFFu8, 0xFB, 0x90, 0x64][..], &[0x55; 300]].concat(),
            ),
        ];
        for (name, bytes) in cases {
            let p = dir.path().join(name);
            std::fs::write(&p, &bytes).unwrap();
            let err = read_audio(&p).expect_err(name);
            let msg = err.to_string();
            assert!(
                msg.contains(name),
                "{name}: message must name the file: {msg}"
            );
            match name {
                "empty" => assert!(matches!(err, MediaError::Empty { .. }), "{msg}"),
                "truncated" | "header-only" => {
                    assert!(matches!(err, MediaError::Truncated { .. }), "{name}: {msg}")
                }
                _ => {}
            }
        }
    }
}
