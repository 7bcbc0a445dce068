//! The fallback when no ffmpeg is available: numbered PNG frames plus a WAV in one
//! directory. The caller decides to use it (and tells the user why); this module only
//! writes, all or nothing.
//!
//! Frames are written into a hidden staging directory beside the target and appear there
//! only at [`FrameSequence::finish`]: by one rename when the target does not exist or is
//! empty, else file by file under a lock file that a second run writing into the same
//! directory finds. An interrupted or failed run leaves nothing in the target, and two runs
//! never mix their frames.

use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use image::codecs::png::{CompressionType, FilterType, PngEncoder};
use image::{ExtendedColorType, ImageEncoder};

use crate::{write_wav_atomic, Audio, MediaError};

/// File name of the audio written by [`FrameSequence::finish`].
const AUDIO_NAME: &str = "audio.wav";

/// Held in a target directory while a finishing run moves its frames in.
const LOCK_NAME: &str = ".oris-frames.lock";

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
/// If a write fails, or the sequence is dropped without [`finish`](Self::finish), its
/// staging directory goes and the target is as it was.
#[derive(Debug)]
pub struct FrameSequence {
    dir: PathBuf,
    staging: Option<tempfile::TempDir>,
    width: u32,
    height: u32,
    frames: u64,
}

/// A directory that already holds frame PNGs (their name).
fn frames_in(dir: &Path) -> Result<Option<String>, MediaError> {
    if !dir.exists() {
        return Ok(None);
    }
    let entries = std::fs::read_dir(dir).map_err(|e| MediaError::io(dir, "list directory", e))?;
    Ok(entries
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .find(|n| n.starts_with("frame_") && n.ends_with(".png")))
}

fn stale(dir: &Path, name: &str) -> MediaError {
    MediaError::Invalid(format!(
        "{} already holds frame PNGs ({name}); choose an empty directory",
        dir.display()
    ))
}

impl FrameSequence {
    /// Stages frames for `dir` (made at [`finish`](Self::finish) if needed); refuses a
    /// path that is not a directory and one that already holds frame PNGs, whose stale
    /// frames would mix with the new ones.
    pub fn create(dir: &Path, width: u32, height: u32) -> Result<Self, MediaError> {
        if width == 0 || height == 0 {
            return Err(MediaError::Invalid(format!(
                "frame size {width}x{height} is empty"
            )));
        }
        if dir.exists() && !dir.is_dir() {
            return Err(MediaError::Invalid(format!(
                "{} is not a directory; PNG frames need one",
                dir.display()
            )));
        }
        if let Some(name) = frames_in(dir)? {
            return Err(stale(dir, &name));
        }
        let parent = match dir.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
        std::fs::create_dir_all(parent)
            .map_err(|e| MediaError::io(parent, "create directory", e))?;
        let leaf = dir
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "frames".into());
        let staging = tempfile::Builder::new()
            .prefix(&format!(".{leaf}.oris-"))
            .tempdir_in(parent)
            .map_err(|e| MediaError::io(parent, "create staging directory", e))?;
        Ok(FrameSequence {
            dir: dir.to_path_buf(),
            staging: Some(staging),
            width,
            height,
            frames: 0,
        })
    }

    /// Frames written so far.
    pub fn frames(&self) -> u64 {
        self.frames
    }

    /// The directory the frames are for.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    fn staged(&self) -> &Path {
        self.staging
            .as_ref()
            .expect("staging until finished")
            .path()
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
        let name = format!("frame_{index:05}.png");
        let path = self.staged().join(&name);
        write_png(self.staged(), &path, rgb, self.width, self.height).map_err(|e| match e {
            // named as the frame the user asked for, not its hidden staging copy
            MediaError::Io { action, source, .. } => MediaError::Io {
                path: self.dir.join(&name),
                action,
                source,
            },
            other => other,
        })?;
        self.frames += 1;
        Ok(())
    }

    /// Writes the audio (if any) as `audio.wav` beside the frames and puts everything in
    /// the target directory.
    pub fn finish(mut self, audio: Option<&Audio>) -> Result<SequenceStats, MediaError> {
        let audio_path = match audio {
            Some(a) => {
                write_wav_atomic(a, &self.staged().join(AUDIO_NAME))?;
                Some(self.dir.join(AUDIO_NAME))
            }
            None => None,
        };
        let staging = self.staging.take().expect("staging until finished");
        commit(staging, &self.dir)?;
        Ok(SequenceStats {
            dir: self.dir.clone(),
            frames: self.frames(),
            pattern: "frame_%05d.png",
            audio: audio_path,
        })
    }
}

/// Put the staged files in `dir`: one rename when it is absent or empty, else file by file
/// under the lock, after checking again that no other run put frames there.
fn commit(staging: tempfile::TempDir, dir: &Path) -> Result<(), MediaError> {
    if std::fs::rename(staging.path(), dir).is_ok() {
        let _ = staging.keep(); // moved: nothing left to remove
        return Ok(());
    }
    if !dir.is_dir() {
        return Err(MediaError::Invalid(format!(
            "{} is not a directory; PNG frames need one",
            dir.display()
        )));
    }
    let lock = dir.join(LOCK_NAME);
    let held = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&lock);
    if let Err(e) = held {
        return Err(if e.kind() == std::io::ErrorKind::AlreadyExists {
            MediaError::Invalid(format!(
                "another run is writing frames into {} ({} is there); wait for it or choose \
                 another directory",
                dir.display(),
                lock.display()
            ))
        } else {
            MediaError::io(&lock, "create lock file", e)
        });
    }
    let result = (|| {
        if let Some(name) = frames_in(dir)? {
            return Err(stale(dir, &name));
        }
        let entries = std::fs::read_dir(staging.path())
            .map_err(|e| MediaError::io(staging.path(), "list directory", e))?;
        let mut moved = Vec::new();
        for entry in entries.flatten() {
            let to = dir.join(entry.file_name());
            if let Err(e) = std::fs::rename(entry.path(), &to) {
                for m in &moved {
                    let _ = std::fs::remove_file(m);
                }
                return Err(MediaError::io(&to, "move frame into place", e));
            }
            moved.push(to);
        }
        Ok(())
    })();
    let _ = std::fs::remove_file(&lock);
    result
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
        assert!(!dir.exists(), "nothing in the target before finish");
        let staged = seq.staged().to_path_buf();
        std::fs::remove_dir_all(&staged).unwrap(); // the next write fails midway
        let err = seq.push_frame(&frame(4, 2, 1)).unwrap_err();
        assert!(err.to_string().contains("seq/frame_00002.png"), "{err}");
        drop(seq);
        assert_eq!(std::fs::read_dir(root.path()).unwrap().count(), 0);

        let mut seq = FrameSequence::create(&dir, 4, 2).unwrap();
        seq.push_frame(&frame(4, 2, 0)).unwrap();
        let bad_audio = Audio {
            sample_rate: 0,
            channels: 1,
            samples: vec![0.0],
        };
        assert!(seq.finish(Some(&bad_audio)).is_err());
        assert!(!dir.exists(), "failed finish must remove the frames");
        assert_eq!(
            std::fs::read_dir(root.path()).unwrap().count(),
            0,
            "nor staging"
        );
    }

    #[test]
    fn two_runs_into_one_directory_never_mix_their_frames() {
        let root = tempfile::tempdir().unwrap();
        let dir = root.path().join("seq");
        let mut a = FrameSequence::create(&dir, 4, 2).unwrap();
        let mut b = FrameSequence::create(&dir, 4, 2).unwrap();
        for v in 0..3 {
            a.push_frame(&frame(4, 2, v)).unwrap();
        }
        for v in 10..12 {
            b.push_frame(&frame(4, 2, v)).unwrap();
        }
        assert!(!dir.exists());
        b.finish(None).unwrap();
        let err = a.finish(None).unwrap_err().to_string();
        assert!(err.contains("already holds frame PNGs"), "{err}");
        let names: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        assert_eq!(names.len(), 2, "{names:?}");
        let img = image::open(dir.join("frame_00001.png")).unwrap().to_rgb8();
        assert_eq!(
            img.as_raw(),
            &frame(4, 2, 10),
            "the frames of the run that finished"
        );
        // the loser's staging is gone; an existing non-empty directory takes frames under
        // the lock, and the lock of a run still moving its frames in is respected
        assert_eq!(std::fs::read_dir(root.path()).unwrap().count(), 1);
        let other = root.path().join("other");
        std::fs::create_dir(&other).unwrap();
        std::fs::write(other.join("notes.txt"), b"mine").unwrap();
        std::fs::write(other.join(LOCK_NAME), b"").unwrap();
        let mut c = FrameSequence::create(&other, 4, 2).unwrap();
        c.push_frame(&frame(4, 2, 0)).unwrap();
        assert!(c
            .finish(None)
            .unwrap_err()
            .to_string()
            .contains("another run"));
        std::fs::remove_file(other.join(LOCK_NAME)).unwrap();
        let mut c = FrameSequence::create(&other, 4, 2).unwrap();
        c.push_frame(&frame(4, 2, 0)).unwrap();
        c.finish(None).unwrap();
        let mut names: Vec<String> = std::fs::read_dir(&other)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        names.sort();
        assert_eq!(names, ["frame_00001.png", "notes.txt"]);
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
