//! Standard output that fails as a Unix tool's does: a reader that stops reading (`oris
//! muscles | head -1`) ends the program quietly with success; a full disk or a closed
//! descriptor is an error with the reason (exit 1), never a panic and never output lost
//! without a word.

use std::io::Write;

/// Standard output's reader has gone away.
#[derive(Debug)]
pub struct ClosedPipe;

impl std::fmt::Display for ClosedPipe {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("standard output was closed by its reader")
    }
}

impl std::error::Error for ClosedPipe {}

/// Write to standard output and flush, so that a failure shows here.
pub fn write(args: std::fmt::Arguments) -> anyhow::Result<()> {
    let mut o = std::io::stdout().lock();
    o.write_fmt(args).and_then(|_| o.flush()).map_err(|e| {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            anyhow::Error::new(ClosedPipe)
        } else {
            anyhow::anyhow!("cannot write to standard output: {e}")
        }
    })
}

/// `print!` that returns an error instead of panicking.
macro_rules! out {
    ($($t:tt)*) => { $crate::stdout::write(format_args!($($t)*))? };
}

/// `println!` that returns an error instead of panicking.
macro_rules! outln {
    () => { $crate::stdout::write(format_args!("\n"))? };
    ($($t:tt)*) => { $crate::stdout::write(format_args!("{}\n", format_args!($($t)*)))? };
}
