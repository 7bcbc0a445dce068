#![allow(dead_code)]

use oris_transcript::{parse, ParseOptions, Segment, Tier, Transcript, TranscriptError};

/// A hand-made example under tests/data.
pub fn data(name: &str) -> Vec<u8> {
    let path = format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read(&path).unwrap_or_else(|e| panic!("cannot read test file {path}: {e}"))
}

/// A real recording's transcription in the repository's data/speech (see data/README.md).
pub fn shared(name: &str) -> Vec<u8> {
    let path = format!("{}/../../data/speech/{name}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read(&path).unwrap_or_else(|e| panic!("cannot read test file {path}: {e}"))
}

pub fn parse_str(text: &str, name: &str) -> Result<Transcript, TranscriptError> {
    parse(text.as_bytes(), name, &ParseOptions::default())
}

pub fn parse_data(name: &str) -> Transcript {
    let bytes = data(name);
    parse(&bytes, name, &ParseOptions::default()).unwrap_or_else(|e| panic!("{e}"))
}

pub fn labels(t: &Tier) -> Vec<&str> {
    t.segments.iter().map(|s| s.label.as_str()).collect()
}

pub fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

#[track_caller]
pub fn assert_seg(s: &Segment, start: f64, end: f64, label: &str) {
    assert!(
        close(s.start, start, 1e-9) && close(s.end, end, 1e-9) && s.label == label,
        "expected {start}..{end} {label:?}, got {s:?}"
    );
}

/// The hello-world phone timeline all hand-made examples share.
pub const HELLO_PHONES: [(&str, f64, f64); 10] = [
    ("sil", 0.0, 0.1),
    ("HH", 0.1, 0.18),
    ("AH0", 0.18, 0.24),
    ("L", 0.24, 0.31),
    ("OW1", 0.31, 0.45),
    ("W", 0.45, 0.52),
    ("ER1", 0.52, 0.63),
    ("L", 0.63, 0.7),
    ("D", 0.7, 0.78),
    ("sil", 0.78, 0.95),
];

#[track_caller]
pub fn assert_hello_phones(t: &Tier, tol: f64) {
    assert_eq!(
        t.segments.len(),
        HELLO_PHONES.len(),
        "tier {:?}: {:?}",
        t.name,
        labels(t)
    );
    for (s, (label, a, b)) in t.segments.iter().zip(HELLO_PHONES) {
        assert_eq!(s.label, label);
        assert!(
            close(s.start, a, tol) && close(s.end, b, tol),
            "{s:?} vs {a}..{b}"
        );
    }
}
