//! The fallback when no ffmpeg is available: numbered PNG frames plus a WAV in one
//! directory. The caller decides to use it (and tells the user why); this module only
//! writes, all or nothing.

use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use image::codecs::png::{CompressionType, FilterType, PngEncoder};
use image::{ExtendedColorType, ImageEncoder};

use crate::{write_wav_atomic, Audio, MediaError};

/// File name of the audio written by [`FrameSequence::finish`].
const AUDIO_NAME: &str = "audio.wav";

/// What [`FrameSequence::finish`] wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct SequenceStats {
    /// The directory holding everything.
    pub dir: PathBuf,
    /// Frames written, `frame_00001.png` onwards.
    pub frames: u64,
    /// printf-style name of the frames, `frame_%05d.png` (what ffmpeg's `-i` takes later).
    pub pattern: &'static str,
    /// The WAV beside the frames, if audio was given.
    pub audio: Option<PathBuf>,
}

/// Writes `frame_00001.png`, `frame_00002.png`, ... into a directory.
///
/// If a write fails, or the sequence is dropped without [`finish`](Self::finish), every
/// file it wrote is removed again (and the directory, if it created it and it is empty).
#[derive(Debug)]
pub struct FrameSequence {
    dir: PathBuf,
    created_dir: bool,
    width: u32,
    height: u32,
    written: Vec<PathBuf>,
    finished: bool,
}

impl FrameSequence {
    /// Creates the directory if needed; refuses one that already holds frame PNGs, whose
    /// stale frames would mix with the new ones.
    pub fn create(dir: &Path, width: u32, height: u32) -> Result<Self, MediaError> {
        if width == 0 || height == 0 {
            return Err(MediaError::Invalid(format!(
                "frame size {width}x{height} is empty"
            )));
        }
        let created_dir = !dir.exists();
        std::fs::create_dir_all(dir).map_err(|e| MediaError::io(dir, "create directory", e))?;
        let entries =
            std::fs::read_dir(dir).map_err(|e| MediaError::io(dir, "list directory", e))?;
        for entry in entries.flatten() {
            let name = entry.file_name().to_string_lossy().into_owned();
            if name.starts_with("frame_") && name.ends_with(".png") {
                return Err(MediaError::Invalid(format!(
                    "{} already holds frame PNGs ({name}); choose an empty directory",
                    dir.display()
                )));
            }
        }
        Ok(FrameSequence {
            dir: dir.to_path_buf(),
            created_dir,
            width,
            height,
            written: Vec::new(),
            finished: false,
        })
    }

    /// Frames written so far.
    pub fn frames(&self) -> u64 {
        self.written.len() as u64
    }

    /// The directory being written.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Writes the next frame (`width * height * 3` bytes of rgb24) as a PNG.
    pub fn push_frame(&mut self, rgb: &[u8]) -> Result<(), MediaError> {
        let index = self.frames() + 1;
        let expected = self.width as usize * self.height as usize * 3;
        if rgb.len() != expected {
            return Err(MediaError::FrameSize {
                index,
                got: rgb.len(),
                expected,
                width: self.width,
                height: self.height,
            });
        }
        let path = self.dir.join(format!("frame_{index:05}.png"));
        match write_png(&self.dir, &path, rgb, self.width, self.height) {
            Ok(()) => {
                self.written.push(path);
                Ok(())
            }
            Err(e) => {
                self.cleanup();
                Err(e)
            }
        }
    }

    /// Writes the audio (if any) as `audio.wav` beside the frames and keeps everything.
    pub fn finish(mut self, audio: Option<&Audio>) -> Result<SequenceStats, MediaError> {
        let audio_path = match audio {
            Some(a) => {
                let p = self.dir.join(AUDIO_NAME);
                if let Err(e) = write_wav_atomic(a, &p) {
                    self.cleanup();
                    return Err(e);
                }
                Some(p)
            }
            None => None,
        };
        self.finished = true;
        Ok(SequenceStats {
            dir: self.dir.clone(),
            frames: self.frames(),
            pattern: "frame_%05d.png",
            audio: audio_path,
        })
    }

    fn cleanup(&mut self) {
        for p in self.written.drain(..) {
            let _ = std::fs::remove_file(p);
        }
        if self.created_dir {
            let _ = std::fs::remove_dir(&self.dir); // only succeeds when empty
        }
        self.finished = true;
    }
}

impl Drop for FrameSequence {
    fn drop(&mut self) {
        if !self.finished {
            self.cleanup();
        }
    }
}

fn write_png(
    dir: &Path,
    path: &Path,
    rgb: &[u8],
    width: u32,
    height: u32,
) -> Result<(), MediaError> {
    let tmp = crate::output_temp_builder()
        .prefix(".oris-frame-")
        .suffix(".part")
        .tempfile_in(dir)
        .map_err(|e| MediaError::io(dir, "create temp file", e))?;
    {
        let mut w = BufWriter::new(tmp.as_file());
        PngEncoder::new_with_quality(&mut w, CompressionType::Fast, FilterType::Adaptive)
            .write_image(rgb, width, height, ExtendedColorType::Rgb8)
            .map_err(|e| MediaError::io(path, "encode PNG", std::io::Error::other(e)))?;
        w.flush().map_err(|e| MediaError::io(path, "write", e))?;
    }
    crate::tools::make_readable(tmp.path());
    tmp.persist(path)
        .map_err(|e| MediaError::io(path, "rename temp file into place", e.error))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(w: u32, h: u32, v: u8) -> Vec<u8> {
        (0..w * h * 3).map(|i| (i as u8).wrapping_add(v)).collect()
    }

    #[test]
    fn writes_numbered_pngs_and_audio() {
        let root = tempfile::tempdir().unwrap();
        let dir = root.path().join("seq");
        let mut seq = FrameSequence::create(&dir, 6, 4).unwrap();
        for v in 0..3 {
            seq.push_frame(&frame(6, 4, v)).unwrap();
        }
        let audio = Audio {
            sample_rate: 8000,
            channels: 1,
            samples: vec![0.25; 800],
        };
        let stats = seq.finish(Some(&audio)).unwrap();
        assert_eq!(stats.frames, 3);
        let mut names: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        names.sort();
        assert_eq!(
            names,
            [
                "audio.wav",
                "frame_00001.png",
                "frame_00002.png",
                "frame_00003.png"
            ]
        );
        let img = image::open(dir.join("frame_00002.png")).unwrap().to_rgb8();
        assert_eq!((img.width(), img.height()), (6, 4));
        assert_eq!(img.as_raw(), &frame(6, 4, 1));
        let back = crate::read_audio(stats.audio.as_deref().unwrap()).unwrap();
        assert_eq!(back.frames(), 800);
    }

    #[test]
    fn dropped_or_failed_sequences_leave_nothing() {
        let root = tempfile::tempdir().unwrap();
        let dir = root.path().join("seq");
        {
            let mut seq = FrameSequence::create(&dir, 4, 2).unwrap();
            seq.push_frame(&frame(4, 2, 0)).unwrap();
            seq.push_frame(&frame(4, 2, 1)).unwrap();
        }
        assert!(
            !dir.exists(),
            "dropped sequence must remove its frames and directory"
        );

        let mut seq = FrameSequence::create(&dir, 4, 2).unwrap();
        seq.push_frame(&frame(4, 2, 0)).unwrap();
        std::fs::remove_dir_all(&dir).unwrap(); // the next write fails midway
        std::fs::write(&dir, b"now a file").unwrap();
        let err = seq.push_frame(&frame(4, 2, 1)).unwrap_err();
        assert!(err.to_string().contains("seq"), "{err}");
        std::fs::remove_file(&dir).unwrap();

        let mut seq = FrameSequence::create(&dir, 4, 2).unwrap();
        seq.push_frame(&frame(4, 2, 0)).unwrap();
        let bad_audio = Audio {
            sample_rate: 0,
            channels: 1,
            samples: vec![0.0],
        };
        assert!(seq.finish(Some(&bad_audio)).is_err());
        assert!(!dir.exists(), "failed finish must remove the frames");
    }

    #[test]
    fn refuses_wrong_frames_and_stale_directories() {
        let root = tempfile::tempdir().unwrap();
        let mut seq = FrameSequence::create(root.path(), 4, 2).unwrap();
        assert!(matches!(
            seq.push_frame(&[0; 5]),
            Err(MediaError::FrameSize { index: 1, .. })
        ));
        seq.push_frame(&frame(4, 2, 0)).unwrap();
        seq.finish(None).unwrap();
        assert!(FrameSequence::create(root.path(), 4, 2)
            .unwrap_err()
            .to_string()
            .contains("already holds"));
        assert!(
            root.path().exists(),
            "an existing directory is never removed"
        );
    }
}
