//! Outputs against inputs: the same file under any spelling, whether it exists yet or not.
//! A front end refuses an output that would overwrite one of its inputs, two outputs that
//! are one file, or an output path that holds a FIFO or a device, before any work. And text
//! inputs (transcripts, texts to say, data files) are read up to a stated size.

use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

/// The same file, whether it exists yet or not: its canonical path, or its folder's
/// canonical path and its name.
fn identity(p: &Path) -> Option<PathBuf> {
    if let Ok(c) = p.canonicalize() {
        return Some(c);
    }
    let dir = match p.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    Some(dir.canonicalize().ok()?.join(p.file_name()?))
}

/// Refuse an output that would overwrite an input, two outputs that are one file, an
/// output that exists and is not a regular file or a folder (a FIFO or a device), or a
/// file output whose folder does not exist.
pub fn check_outputs(inputs: &[&Path], outputs: &[&Path]) -> Result<()> {
    let ins: Vec<(PathBuf, &Path)> = inputs
        .iter()
        .filter_map(|p| Some((identity(p)?, *p)))
        .collect();
    let mut seen: Vec<(PathBuf, &Path)> = Vec::new();
    for out in outputs {
        crate::error::refuse_special(out)?;
        refuse_missing_folder(out)?;
        let Some(id) = identity(out) else { continue };
        if let Some((_, i)) = ins.iter().find(|(c, _)| *c == id) {
            return Err(Error::input(format!(
                "{}: this output is the input {}; choose another name",
                out.display(),
                i.display()
            )));
        }
        if let Some((_, o)) = seen.iter().find(|(c, _)| *c == id) {
            return Err(Error::input(format!(
                "{} and {} are one file; give each output its own name",
                o.display(),
                out.display()
            )));
        }
        seen.push((id, out));
    }
    Ok(())
}

/// A file output (a name with an extension) goes into a folder that exists: refused before
/// any work (as an output that cannot be written, exit 1, like any other), rather than
/// failing at the end with the temporary file's name. A folder of frames (a name without
/// an extension) is made with its parents, so it is not checked.
pub(crate) fn refuse_missing_folder(out: &Path) -> Result<()> {
    if out.extension().is_none() {
        return Ok(());
    }
    let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) else {
        return Ok(());
    };
    let source = match std::fs::metadata(dir) {
        Ok(m) if m.is_dir() => return Ok(()),
        Ok(_) => std::io::Error::other(format!("{} is not a folder", dir.display())),
        Err(e) => std::io::Error::new(e.kind(), format!("{}: {e}", dir.display())),
    };
    Err(Error::Write {
        path: out.to_path_buf(),
        source,
    })
}

/// The largest text input oris reads (a transcript, a text to say, a data file): 256 MiB,
/// far above a 24-hour phone transcript (about 80 MB as a TextGrid). `/dev/zero` or a
/// runaway pipe given as a file is refused there instead of filling the memory.
pub const MAX_INPUT_BYTES: u64 = 256 << 20;

/// A text input's bytes, at most [`MAX_INPUT_BYTES`]; errors name the file (the user's
/// input: exit 2).
pub fn read_input(path: &Path) -> Result<Vec<u8>> {
    use std::io::Read;
    let cannot = |e: std::io::Error| Error::input(format!("{}: cannot read: {e}", path.display()));
    let file = std::fs::File::open(path).map_err(cannot)?;
    let too_large = || {
        Error::input(format!(
            "{}: larger than {} MiB, the most oris reads of a text input",
            path.display(),
            MAX_INPUT_BYTES >> 20
        ))
    };
    // a regular file says its size; a device or a pipe is read up to the limit
    if file
        .metadata()
        .is_ok_and(|m| m.is_file() && m.len() > MAX_INPUT_BYTES)
    {
        return Err(too_large());
    }
    let mut bytes = Vec::new();
    file.take(MAX_INPUT_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(cannot)?;
    if bytes.len() as u64 > MAX_INPUT_BYTES {
        return Err(too_large());
    }
    Ok(bytes)
}

/// A control character other than white space in a text of words (a NUL: UTF-16 read as
/// UTF-8), as "line L, column C: what" (1-based, in characters); the caller names the text.
/// What `say` speaks and `align` aligns is held to it before any program sees the text.
pub(crate) fn check_characters(text: &str) -> std::result::Result<(), String> {
    for (l, line) in text.lines().enumerate() {
        if let Some((c, ch)) = line
            .chars()
            .enumerate()
            .find(|(_, ch)| ch.is_control() && !ch.is_whitespace())
        {
            let what = if ch == '\0' {
                "a NUL character (is the text UTF-16? oris reads UTF-8)".to_string()
            } else {
                format!("the control character U+{:04X}", ch as u32)
            };
            return Err(format!("line {}, column {}: {what}", l + 1, c + 1));
        }
    }
    Ok(())
}

/// [`read_input`] as UTF-8 text.
pub fn read_input_text(path: &Path) -> Result<String> {
    String::from_utf8(read_input(path)?).map_err(|e| {
        let b = e.as_bytes();
        let utf16 = if b.starts_with(&[0xFF, 0xFE]) || b.starts_with(&[0xFE, 0xFF]) {
            ": it is UTF-16 (save it as UTF-8)"
        } else {
            ""
        };
        Error::input(format!(
            "{}: not UTF-8 text (byte {}){utf16}",
            path.display(),
            e.utf8_error().valid_up_to()
        ))
    })
}
