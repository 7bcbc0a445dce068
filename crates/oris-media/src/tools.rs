//! Finding the `ffmpeg` and `ffprobe` programs at run time (nothing is linked).
//!
//! Contract: from the environment (`ORIS_FFMPEG`, `ORIS_FFPROBE`) and `PATH`, give the
//! executable to run, or nothing; it never runs them.

use std::path::{Path, PathBuf};

/// Environment variable naming the ffmpeg executable; overrides the PATH lookup.
pub const FFMPEG_ENV: &str = "ORIS_FFMPEG";
/// Environment variable naming the ffprobe executable; overrides the PATH lookup.
pub const FFPROBE_ENV: &str = "ORIS_FFPROBE";

/// The ffmpeg to run: `$ORIS_FFMPEG` if set (and then only that), else `ffmpeg` on PATH.
pub fn find_ffmpeg() -> Option<PathBuf> {
    locate(FFMPEG_ENV, "ffmpeg", None).ok()
}

/// The ffprobe to run: `$ORIS_FFPROBE` if set; else, when `$ORIS_FFMPEG` is set, the
/// `ffprobe` beside it; else `ffprobe` on PATH.
pub fn find_ffprobe() -> Option<PathBuf> {
    locate(FFPROBE_ENV, "ffprobe", Some(FFMPEG_ENV)).ok()
}

/// Environment variable naming the espeak-ng executable; overrides the PATH lookup.
pub const ESPEAK_ENV: &str = "ORIS_ESPEAK";

/// The espeak-ng to run (a grapheme-to-phoneme converter and synthesizer, GPL-3.0, run as
/// a program and never linked): `$ORIS_ESPEAK` if set (and then only that), else
/// `espeak-ng` on PATH.
pub fn find_espeak() -> Option<PathBuf> {
    locate(ESPEAK_ENV, "espeak-ng", None).ok()
}

/// Any program oris runs: `$ENV` if set (and then only that), else `name` on PATH.
pub fn find_program(env: &str, name: &str) -> Option<PathBuf> {
    locate(env, name, None).ok()
}

/// The Debian package that brings a program oris runs, for "install ..." messages.
pub fn package_of(program: &str) -> &'static str {
    match program {
        "ffmpeg" | "ffprobe" => "ffmpeg",
        "espeak-ng" => "espeak-ng",
        "flite" => "flite",
        _ => "the program's package",
    }
}

/// `Err(Some(value))` when the override is set but unusable, `Err(None)` when not found.
pub(crate) fn locate(
    env: &str,
    name: &str,
    sibling_of: Option<&str>,
) -> Result<PathBuf, Option<PathBuf>> {
    if let Some(value) = std::env::var_os(env).filter(|v| !v.is_empty()) {
        let value = PathBuf::from(value);
        return resolve(&value).ok_or(Some(value));
    }
    if let Some(other) = sibling_of
        .and_then(std::env::var_os)
        .filter(|v| !v.is_empty())
    {
        if let Some(dir) = Path::new(&other).parent() {
            let candidate = dir.join(name);
            if is_executable(&candidate) {
                return Ok(candidate);
            }
        }
    }
    on_path(Path::new(name)).ok_or(None)
}

/// A path with a directory part is taken as is; a bare name is looked up on PATH.
fn resolve(value: &Path) -> Option<PathBuf> {
    if value.components().count() > 1 || value.is_absolute() {
        is_executable(value).then(|| value.to_path_buf())
    } else {
        on_path(value)
    }
}

fn on_path(name: &Path) -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path).find_map(|dir| {
        let candidate = dir.join(name);
        if is_executable(&candidate) {
            return Some(candidate);
        }
        let exe = candidate.with_extension(std::env::consts::EXE_EXTENSION);
        (!std::env::consts::EXE_EXTENSION.is_empty() && is_executable(&exe)).then_some(exe)
    })
}

fn is_executable(p: &Path) -> bool {
    let Ok(meta) = std::fs::metadata(p) else {
        return false;
    };
    if !meta.is_file() {
        return false;
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        meta.permissions().mode() & 0o111 != 0
    }
    #[cfg(not(unix))]
    {
        true
    }
}

/// The directory a file will be created in (`.` for a bare file name).
pub(crate) fn parent_dir(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// Temp files are created private (0600); a finished output gets ordinary file rights.
pub(crate) fn make_readable(path: &Path) {
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let _ = std::fs::set_permissions(path, std::fs::Permissions::from_mode(0o644));
    }
    #[cfg(not(unix))]
    let _ = path;
}

/// Keeps the last `max` lines of a child's stderr while it runs.
pub(crate) fn tail_lines(
    reader: impl std::io::Read + Send + 'static,
    max: usize,
) -> std::thread::JoinHandle<String> {
    std::thread::spawn(move || {
        use std::io::BufRead;
        let mut lines = std::collections::VecDeque::with_capacity(max);
        let mut r = std::io::BufReader::new(reader);
        let mut buf = Vec::new();
        while matches!(r.read_until(b'\n', &mut buf), Ok(n) if n > 0) {
            // ffmpeg ends progress lines with \r; keep only the last piece of each.
            let text = String::from_utf8_lossy(&buf);
            let line = text
                .trim_end()
                .rsplit('\r')
                .next()
                .unwrap_or("")
                .trim_end()
                .to_string();
            buf.clear();
            if line.is_empty() {
                continue;
            }
            if lines.len() == max {
                lines.pop_front();
            }
            lines.push_back(line);
        }
        lines.into_iter().collect::<Vec<_>>().join("\n")
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn explicit_paths_must_be_executable_files() {
        assert_eq!(resolve(Path::new("/nonexistent/ffmpeg")), None);
        assert_eq!(resolve(Path::new("/")), None);
        let dir = tempfile::tempdir().unwrap();
        let plain = dir.path().join("not-exec");
        std::fs::write(&plain, "x").unwrap();
        #[cfg(unix)]
        assert_eq!(resolve(&plain), None);
        // `sh` exists on every unix machine this builds on.
        #[cfg(unix)]
        assert!(resolve(Path::new("sh")).is_some());
    }

    #[test]
    fn tail_keeps_last_lines() {
        let text = b"one\ntwo\rtwo-final\n\nthree\nfour\n".to_vec();
        let tail = tail_lines(std::io::Cursor::new(text), 2).join().unwrap();
        assert_eq!(tail, "three\nfour");
    }

    #[test]
    fn parent_of_bare_name_is_cwd() {
        assert_eq!(parent_dir(Path::new("a.mp4")), Path::new("."));
        assert_eq!(parent_dir(Path::new("/x/a.mp4")), Path::new("/x"));
    }
}
