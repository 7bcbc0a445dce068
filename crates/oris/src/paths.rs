//! Outputs against inputs: the same file under any spelling, whether it exists yet or not.
//! A front end refuses an output that would overwrite one of its inputs, two outputs that
//! are one file, or an output path that holds a FIFO or a device, before any work.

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

/// Refuse an output that would overwrite an input, two outputs that are one file, or an
/// output that exists and is not a regular file or a folder (a FIFO or a device).
pub fn check_outputs(inputs: &[&Path], outputs: &[&Path]) -> Result<()> {
    let ins: Vec<(PathBuf, &Path)> = inputs
        .iter()
        .filter_map(|p| Some((identity(p)?, *p)))
        .collect();
    let mut seen: Vec<(PathBuf, &Path)> = Vec::new();
    for out in outputs {
        crate::error::refuse_special(out)?;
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
