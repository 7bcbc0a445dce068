//! What every CLI test file shares.

use std::path::PathBuf;
use std::sync::Once;

/// A path in this test file's own scratch folder, under cargo's `target/tmp` (so `cargo clean`
/// removes it and nothing piles up in the system's temporary folder). The folder is emptied
/// the first time a test process asks for it, so each run starts clean and leaves only its
/// own last files behind for a look. Each test file is its own process and passes its name.
#[allow(dead_code)] // not every test file uses its own scratch folder
pub fn scratch(file: &str, name: &str) -> PathBuf {
    static CLEARED: Once = Once::new();
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("oris-cli-{file}"));
    CLEARED.call_once(|| {
        let _ = std::fs::remove_dir_all(&dir);
    });
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// A mono WAV header: format code 1 (PCM) or 3 (float), `bits` per sample, announcing
/// `data` bytes of samples (which may be a lie).
#[allow(dead_code)] // not every test file writes WAVs
pub fn wav_header(rate: u32, format: u16, bits: u16, data: u32) -> Vec<u8> {
    let mut b = Vec::new();
    b.extend_from_slice(b"RIFF");
    b.extend_from_slice(&data.wrapping_add(36).to_le_bytes());
    b.extend_from_slice(b"WAVEfmt ");
    b.extend_from_slice(&16u32.to_le_bytes());
    b.extend_from_slice(&format.to_le_bytes());
    b.extend_from_slice(&1u16.to_le_bytes());
    b.extend_from_slice(&rate.to_le_bytes());
    b.extend_from_slice(&rate.wrapping_mul(bits as u32 / 8).to_le_bytes());
    b.extend_from_slice(&(bits / 8).to_le_bytes());
    b.extend_from_slice(&bits.to_le_bytes());
    b.extend_from_slice(b"data");
    b.extend_from_slice(&data.to_le_bytes());
    b
}

/// Run the `oris` binary with `args`.
#[allow(dead_code)] // not every test file uses it yet
pub fn oris(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_oris"))
        .args(args)
        .output()
        .expect("run oris")
}

/// A finished command's standard error, as text.
#[allow(dead_code)]
pub fn stderr(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Whether Debian's acoustic model is installed; with `ORIS_REQUIRE_SPHINX_MODEL=1` (CI) its
/// absence is a failure, not a skip.
#[allow(dead_code)] // (not every test file aligns)
pub fn have_model() -> bool {
    let ok = std::path::Path::new(oris::recording::DEBIAN_MODEL)
        .join("mdef")
        .is_file();
    if !ok && std::env::var("ORIS_REQUIRE_SPHINX_MODEL").as_deref() == Ok("1") {
        panic!("the acoustic model is missing and ORIS_REQUIRE_SPHINX_MODEL=1 (apt-get install pocketsphinx-en-us)");
    }
    if !ok {
        eprintln!("SKIPPED: install pocketsphinx-en-us");
    }
    ok
}
