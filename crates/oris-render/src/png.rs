//! Atomic PNG output: a reader never sees a half-written file.
//!
//! Contract: takes an 8-bit RGB image and a path, and either replaces the file at that
//! path with the complete PNG or leaves it untouched and returns a [`WritePngError`].

use image::codecs::png::PngEncoder;
use image::{ExtendedColorType, ImageEncoder, RgbImage};
use std::fs::{self, File, OpenOptions};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Why [`write_png_atomic`] failed; names the final path.
#[derive(Debug, thiserror::Error)]
pub enum WritePngError {
    /// Creating, writing, syncing or renaming the file failed (also: `path` has no file
    /// name).
    #[error("cannot write {}: {source}", path.display())]
    Io {
        /// The path that was to be written (not the temporary file).
        path: PathBuf,
        /// The operating system's error.
        source: io::Error,
    },
    /// The PNG encoder refused the image.
    #[error("cannot encode PNG for {}: {source}", path.display())]
    Encode {
        /// The path that was to be written.
        path: PathBuf,
        /// The encoder's error.
        source: image::ImageError,
    },
}

static COUNTER: AtomicU64 = AtomicU64::new(0);

/// Write `img` as PNG to `path`: encode into a new temporary file in the same
/// directory (`.<name>.<pid>.<n>.tmp`), flush and sync it, then rename it over
/// `path`. On failure the temporary file is removed and `path` is untouched.
pub fn write_png_atomic(img: &RgbImage, path: impl AsRef<Path>) -> Result<(), WritePngError> {
    let path = path.as_ref();
    let io_err = |source| WritePngError::Io {
        path: path.to_path_buf(),
        source,
    };
    let name = path
        .file_name()
        .ok_or_else(|| io_err(io::Error::new(io::ErrorKind::InvalidInput, "no file name")))?;
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let tmp = dir.join(format!(
        ".{}.{}.{}.tmp",
        name.to_string_lossy(),
        std::process::id(),
        COUNTER.fetch_add(1, Ordering::Relaxed)
    ));
    let file = OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&tmp)
        .map_err(io_err)?;
    let result = encode_into(file, img).and_then(|()| fs::rename(&tmp, path).map_err(Into::into));
    match result {
        Ok(()) => {
            // Make the rename durable where the platform allows it.
            if let Ok(d) = File::open(&dir) {
                let _ = d.sync_all();
            }
            Ok(())
        }
        Err(e) => {
            let _ = fs::remove_file(&tmp);
            Err(match e {
                image::ImageError::IoError(source) => io_err(source),
                source => WritePngError::Encode {
                    path: path.to_path_buf(),
                    source,
                },
            })
        }
    }
}

/// The PNG file of `img`, in memory (what [`write_png_atomic`] writes).
pub fn png_bytes(img: &RgbImage) -> Result<Vec<u8>, image::ImageError> {
    let mut out = Vec::new();
    PngEncoder::new(&mut out).write_image(
        img.as_raw(),
        img.width(),
        img.height(),
        ExtendedColorType::Rgb8,
    )?;
    Ok(out)
}

fn encode_into(file: File, img: &RgbImage) -> Result<(), image::ImageError> {
    let mut w = BufWriter::new(file);
    PngEncoder::new(&mut w).write_image(
        img.as_raw(),
        img.width(),
        img.height(),
        ExtendedColorType::Rgb8,
    )?;
    w.flush()?;
    let file = w.into_inner().map_err(|e| e.into_error())?;
    file.sync_all()?;
    Ok(())
}
