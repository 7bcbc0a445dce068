//! No input makes the parser panic: mutated and truncated examples, read
//! with detection and with every format forced.

mod common;
use common::*;
use oris_transcript::{parse, Format, ParseOptions};
use std::panic::{catch_unwind, AssertUnwindSafe};

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

const SPICE: &[u8] = b"\"\n\r\t[]{}<>-+.e9 0\\:,=!#\xff\x00\xc3";

fn mutate(rng: &mut Rng, src: &[u8]) -> Vec<u8> {
    let mut v = src.to_vec();
    for _ in 0..1 + rng.below(4) {
        let at = rng.below(v.len() + 1);
        match rng.below(5) {
            0 if at < v.len() => v[at] = SPICE[rng.below(SPICE.len())],
            1 => v.insert(at, SPICE[rng.below(SPICE.len())]),
            2 => v.truncate(at),
            3 if at < v.len() => {
                let end = (at + rng.below(40)).min(v.len());
                v.drain(at..end);
            }
            _ => {
                let end = (at + rng.below(60)).min(v.len());
                let chunk = v[at..end].to_vec();
                let to = rng.below(v.len() + 1);
                v.splice(to..to, chunk);
            }
        }
    }
    v
}

fn try_parse(bytes: &[u8], options: &ParseOptions) {
    let r = catch_unwind(AssertUnwindSafe(|| {
        let _ = parse(bytes, "fuzz", options);
    }));
    if r.is_err() {
        panic!(
            "parse panicked on {:?} with {:?}",
            String::from_utf8_lossy(bytes),
            options.format
        );
    }
}

#[test]
fn mutated_inputs_never_panic() {
    let files = [
        "hello_long.TextGrid",
        "hello_short.TextGrid",
        "hello_chrono.TextGrid",
        "hello.lab",
        "hello_aligned.lab",
        "hello_hts.lab",
        "corpus.mlf",
        "hello_festival.lab",
        "hello.phn",
        "hello_audacity.txt",
        "hello_wavesurfer.lab",
        "hello.ctm",
        "hello.pgo",
        "hello.dat",
        "hello_rhubarb.tsv",
        "hello_rhubarb.json",
        "hello_rhubarb.xml",
        "hello_gentle.json",
        "hello_pocketsphinx.jsonl",
        "hello_native.json",
        "hello_native.toml",
    ];
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let default = ParseOptions::default();
    let forced: Vec<ParseOptions> = Format::ALL
        .iter()
        .map(|f| ParseOptions {
            format: Some(*f),
            ..Default::default()
        })
        .collect();
    // ORIS_FUZZ_ROUNDS=100000 for a longer local run.
    let rounds: usize = std::env::var("ORIS_FUZZ_ROUNDS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(300);
    let mut parsed = 0usize;
    for file in files {
        let src = data(file);
        for o in &forced {
            try_parse(&src, o);
        }
        for k in 0..rounds {
            let m = mutate(&mut rng, &src);
            try_parse(&m, &default);
            parsed += 1;
            if k % 20 == 0 {
                for o in &forced {
                    try_parse(&m, o);
                }
            }
        }
        for cut in (0..src.len()).step_by(7) {
            try_parse(&src[..cut], &default);
        }
    }
    assert!(parsed >= files.len() * rounds);
}

#[test]
fn hostile_inputs_never_panic() {
    let big = "9".repeat(400);
    let cases: Vec<Vec<u8>> = vec![
        b"File type = \"ooTextFile\"\nObject class = \"TextGrid\"\n0 1 <exists> 99999999999999\n".to_vec(),
        b"File type = \"ooTextFile\"\nObject class = \"TextGrid\"\n0 1 <exists> 1 \"IntervalTier\" \"x\" 0 1 4000000000\n".to_vec(),
        format!("0 {big} x\n").into_bytes(),
        b"MohoSwitch1\n-9223372036854775808 X\n9223372036854775807 Y\n".to_vec(),
        b"lipsync version 1\nx\n24\n10\n1\nv\nt\n1\np\n0\n9\n1\nw 9223372036854775807 9223372036854775807 1\n1 E\n".to_vec(),
        "[".repeat(100_000).into_bytes(),
        "{\"phones\":".repeat(50_000).into_bytes(),
        vec![0xFF, 0xFE, 0x00, 0xD8],
        vec![0xFE, 0xFF, 0xD8],
        vec![0u8; 1000],
        b"<mouthCue start=\"\xff".to_vec(),
        b"#!MLF!#\n\"".to_vec(),
        b"\"Praat chronological TextGrid text file\" 0 1 1 \"IntervalTier\" \"a\" 0 1 1 0 1\n".to_vec(),
        b"signal\n#\n\n".to_vec(),
        "0.0\t1e308\tx\n1e308\t1.7976931348623157e308\ty\n".into(),
    ];
    for c in &cases {
        try_parse(c, &ParseOptions::default());
        for f in Format::ALL {
            try_parse(
                c,
                &ParseOptions {
                    format: Some(f),
                    ..Default::default()
                },
            );
        }
    }
    try_parse(
        b"0 100 x\n",
        &ParseOptions {
            sample_rate: Some(0),
            format: Some(Format::Timit),
            ..Default::default()
        },
    );
    try_parse(
        b"MohoSwitch1\n1 X\n",
        &ParseOptions {
            fps: Some(f64::NAN),
            ..Default::default()
        },
    );
    try_parse(
        b"MohoSwitch1\n1 X\n",
        &ParseOptions {
            fps: Some(0.0),
            ..Default::default()
        },
    );
}
