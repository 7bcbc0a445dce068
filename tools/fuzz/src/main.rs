//! oris-fuzz: every parser of user input, fed mutations of real files, on the stable
//! toolchain (cargo fuzz needs nightly). A deterministic loop: SplitMix64 picks a seed
//! file of the target's corpus and stacks 1-8 mutations on it (bit flips, interesting
//! bytes, deleted, repeated or inserted ranges, splices with another seed, truncation,
//! numbers replaced by extreme ones), then calls the parser. A panic that escapes the
//! product's API is a crash: its input is saved under the output folder and counted.
//! Panics the product itself catches (a decoder's, turned into an error) are counted
//! apart, since they are handled.
//!
//! ```text
//! cargo run --release -p oris-fuzz -- [--target NAME|all] [--iterations N] [--seed S] [--out DIR]
//! ```
//!
//! Exit status 1 when any target crashed. Targets and seeds: see `TARGETS`.

use oris::face::description::FaceDescription;
use oris::face::rig::{RigSpec, DEFAULT_RIG};
use oris::face::Face;
use oris::speech::basis::BasisFile;
use oris::speech::expression::Expressions;
use oris::speech::viseme::Visemes;
use oris::{Character, Speech, TranscriptOptions};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::OnceLock;
use std::time::Instant;

/// Panics seen by the hook, caught or not.
static PANICS: AtomicU64 = AtomicU64::new(0);

struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        if n == 0 {
            0
        } else {
            (self.next() % n as u64) as usize
        }
    }
}

const INTERESTING: &[u8] = b"\x00\xff\x7f\x80\n\r\t \"'=[]{}<>,.:-+0123456789eE#;\\";
const NUMBERS: &[&str] = &[
    "nan",
    "inf",
    "-inf",
    "1e300",
    "-1e300",
    "1e-300",
    "0",
    "-0",
    "-1",
    "4294967295",
    "18446744073709551616",
    "99999999999999999999",
    "0.0000001",
    "1e30",
    "-2147483648",
];

fn mutate(rng: &mut Rng, seeds: &[Vec<u8>], base: &[u8]) -> Vec<u8> {
    let mut v = base.to_vec();
    for _ in 0..1 + rng.below(8) {
        let n = v.len();
        match rng.below(9) {
            0 if n > 0 => {
                let i = rng.below(n);
                v[i] ^= 1 << rng.below(8);
            }
            1 if n > 0 => {
                let i = rng.below(n);
                v[i] = INTERESTING[rng.below(INTERESTING.len())];
            }
            2 if n > 1 => {
                let a = rng.below(n);
                let b = (a + 1 + rng.below(64.min(n - a))).min(n);
                v.drain(a..b);
            }
            3 if n > 1 => {
                let a = rng.below(n);
                let b = (a + 1 + rng.below(256.min(n - a))).min(n);
                let chunk = v[a..b].to_vec();
                let at = rng.below(n);
                for _ in 0..1 + rng.below(4) {
                    v.splice(at..at, chunk.iter().copied());
                }
            }
            4 => {
                let at = rng.below(n + 1);
                let bytes: Vec<u8> = (0..1 + rng.below(16)).map(|_| rng.next() as u8).collect();
                v.splice(at..at, bytes);
            }
            5 if !seeds.is_empty() => {
                let other = &seeds[rng.below(seeds.len())];
                if !other.is_empty() {
                    let a = rng.below(other.len());
                    let b = (a + 1 + rng.below(512)).min(other.len());
                    let at = rng.below(n + 1);
                    v.splice(at..at, other[a..b].iter().copied());
                }
            }
            6 if n > 0 => v.truncate(rng.below(n)),
            7 => {
                // a number-like run of the text replaced by an extreme number
                let starts: Vec<usize> = (0..n)
                    .filter(|&i| v[i].is_ascii_digit() && (i == 0 || !v[i - 1].is_ascii_digit()))
                    .collect();
                if !starts.is_empty() {
                    let a = starts[rng.below(starts.len())];
                    let b = (a..n)
                        .find(|&j| !(v[j].is_ascii_digit() || v[j] == b'.'))
                        .unwrap_or(n);
                    let num = NUMBERS[rng.below(NUMBERS.len())];
                    v.splice(a..b, num.bytes());
                }
            }
            _ if n > 0 => {
                // a line repeated
                let i = rng.below(n);
                let a = v[..i]
                    .iter()
                    .rposition(|&c| c == b'\n')
                    .map_or(0, |p| p + 1);
                let b = v[i..]
                    .iter()
                    .position(|&c| c == b'\n')
                    .map_or(n, |p| i + p + 1);
                let line = v[a..b].to_vec();
                v.splice(b..b, line);
            }
            _ => {}
        }
    }
    v
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn canonical() -> &'static (Face, Character) {
    static F: OnceLock<(Face, Character)> = OnceLock::new();
    F.get_or_init(|| (Face::canonical(), Character::embedded()))
}

type Run = fn(&[u8]);

struct Target {
    name: &'static str,
    /// Seed files or folders (searched recursively), relative to the repository.
    seeds: &'static [&'static str],
    /// Extensions of seed files to take from folders (empty: all).
    ext: &'static [&'static str],
    /// Keep at most this many bytes of each seed.
    max_seed: usize,
    run: Run,
}

const TARGETS: &[Target] = &[
    Target {
        name: "transcript",
        seeds: &[
            "crates/oris-transcript/tests/corpus",
            "crates/oris-transcript/tests/data",
            "data/speech",
        ],
        ext: &[
            "TextGrid", "lab", "json", "phn", "wrd", "txt", "tsv", "xml", "dat", "pgo", "mlf",
            "ctm", "toml", "lipsync", "words", "phones", "rec",
        ],
        max_seed: 64 * 1024,
        run: |b| {
            let _ = oris_transcript::parse(b, "fuzz", &oris_transcript::ParseOptions::default());
        },
    },
    Target {
        name: "transcript-forced",
        seeds: &[
            "crates/oris-transcript/tests/corpus",
            "crates/oris-transcript/tests/data",
        ],
        ext: &[],
        max_seed: 32 * 1024,
        run: |b| {
            // every format's parser on every input, not only the detected one
            let format = oris_transcript::Format::ALL[b.len() % oris_transcript::Format::ALL.len()];
            let o = oris_transcript::ParseOptions {
                format: Some(format),
                ..Default::default()
            };
            let _ = oris_transcript::parse(b, "fuzz", &o);
        },
    },
    Target {
        name: "speech",
        seeds: &[
            "crates/oris-transcript/tests/corpus/textgrid_mfa",
            "crates/oris-transcript/tests/corpus/rhubarb",
            "crates/oris-transcript/tests/corpus/htk_mlf",
            "data/speech",
        ],
        ext: &["TextGrid", "json", "lab", "tsv", "mlf"],
        max_seed: 32 * 1024,
        run: |b| {
            // the whole reading: tiers, alphabets, words through the lexicon, gap filling
            let _ = Speech::from_transcript(b, "fuzz", None, &TranscriptOptions::default());
        },
    },
    Target {
        name: "audio",
        // 0.1-0.15 s of bobby.wav as WAV (16-bit, float), FLAC, OGG Vorbis and MP3, made by
        // ffmpeg (tools/fuzz/seeds/README.md)
        seeds: &["tools/fuzz/seeds/audio"],
        ext: &[],
        max_seed: 64 * 1024,
        run: |b| {
            let _ = oris::media::decode_audio(b.to_vec(), Path::new("fuzz.wav"));
        },
    },
    Target {
        name: "obj",
        seeds: &["crates/oris-face/assets/mediapipe/canonical_face.obj"],
        ext: &[],
        max_seed: 16 * 1024,
        run: |b| {
            let _ = oris::face::mesh::TriMesh::from_obj(&text(b), "fuzz.obj");
        },
    },
    Target {
        name: "rig",
        seeds: &["crates/oris-face/assets/rigs/default.toml"],
        ext: &[],
        max_seed: 1 << 20,
        run: |b| {
            let t = text(b);
            if let Ok(spec) = RigSpec::parse(&t, "fuzz.toml") {
                // binding builds every muscle on the face: one in 16 runs
                if b.len() % 16 == 0 {
                    let _ = spec.bind(&canonical().0, "fuzz.toml");
                }
            }
            let _ = DEFAULT_RIG;
        },
    },
    Target {
        name: "description",
        seeds: &["crates/oris-face/assets/mediapipe/face.toml"],
        ext: &[],
        max_seed: 1 << 20,
        run: |b| {
            let _ = FaceDescription::parse(&text(b), "fuzz.toml", 468);
        },
    },
    Target {
        name: "expressions",
        seeds: &["crates/oris-speech/assets/expressions"],
        ext: &["toml"],
        max_seed: 1 << 20,
        run: |b| {
            let mut x = Expressions::embedded();
            let t = text(b);
            let _ = x.add_facs(&t, "fuzz.toml");
            let _ = x.add_emotions(&t, "fuzz.toml");
            let _ = x.parse_aus(&t.chars().take(80).collect::<String>());
        },
    },
    Target {
        name: "visemes",
        seeds: &["crates/oris-speech/assets/visemes/dectalk.toml"],
        ext: &[],
        max_seed: 1 << 20,
        run: |b| {
            let mut v = Visemes::embedded();
            if v.add(&text(b), "fuzz.toml").is_ok() {
                let c = &canonical().1;
                let _ = v.bind(&c.rig, &c.keep);
            }
        },
    },
    Target {
        name: "basis",
        seeds: &["crates/oris-speech/assets/bases"],
        ext: &["toml"],
        max_seed: 1 << 20,
        run: |b| {
            if let Ok(f) = BasisFile::parse(&text(b), "fuzz.toml") {
                let c = &canonical().1;
                let _ = f.resolve(&c.rig, &c.expressions, &c.visemes);
            }
        },
    },
    Target {
        name: "cue-rules",
        seeds: &["crates/oris/assets/cues/rhubarb.toml"],
        ext: &[],
        max_seed: 1 << 20,
        run: |b| {
            let _ = oris::cues::CueRules::parse(&text(b), "fuzz.toml");
        },
    },
    Target {
        name: "tracks",
        seeds: &["tools/fuzz/seeds/tracks"],
        ext: &[],
        max_seed: 1 << 20,
        run: |b| {
            let c = &canonical().1;
            let t = text(b);
            let _ = oris::tracks::track_text(&t, "fuzz.toml", &c.expressions);
            let line: String = t.lines().next().unwrap_or("").chars().take(120).collect();
            let _ = oris::tracks::emotion_track(&line, &c.expressions);
            let _ = oris::tracks::au_track(&line, &c.expressions);
        },
    },
    Target {
        name: "acoustic-model",
        seeds: &["tools/fuzz/seeds/acoustic"],
        ext: &[],
        max_seed: 64 * 1024,
        run: |b| {
            // every reader of the model's files (`--model DIR` is the user's), chosen by length
            use oris::align::model::{Codebooks, Mdef, MixtureWeights};
            let f = Path::new("fuzz");
            match b.len() % 4 {
                0 => drop(Mdef::parse(f, b)),
                1 => drop(Codebooks::parse(f, b, f, b)),
                2 => drop(MixtureWeights::parse(f, b, 3, 128, 5126)),
                _ => drop(oris::align::frontend::FeatParams::parse(&text(b))),
            }
        },
    },
    Target {
        name: "text-marks",
        seeds: &["tools/fuzz/seeds/marks"],
        ext: &[],
        max_seed: 1 << 20,
        run: |b| {
            let _ = oris::synth::parse_marks(&text(b), &canonical().1.expressions);
            let _ = oris::synth::parse_psdur(&text(b));
        },
    },
];

fn collect(root: &Path, rel: &str, ext: &[&str], out: &mut Vec<PathBuf>) {
    let p = root.join(rel);
    if p.is_file() {
        out.push(p);
        return;
    }
    let Ok(rd) = std::fs::read_dir(&p) else {
        return;
    };
    let mut entries: Vec<PathBuf> = rd.flatten().map(|e| e.path()).collect();
    entries.sort();
    for e in entries {
        if e.is_dir() {
            collect(
                root,
                &e.strip_prefix(root).unwrap().display().to_string(),
                ext,
                out,
            );
        } else if ext.is_empty()
            || e.extension()
                .and_then(|x| x.to_str())
                .is_some_and(|x| ext.contains(&x))
        {
            out.push(e);
        }
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let get = |flag: &str| {
        args.iter()
            .position(|a| a == flag)
            .and_then(|i| args.get(i + 1))
            .cloned()
    };
    let which = get("--target").unwrap_or_else(|| "all".into());
    let iterations: u64 = get("--iterations")
        .and_then(|s| s.parse().ok())
        .unwrap_or(100_000);
    let seed: u64 = get("--seed").and_then(|s| s.parse().ok()).unwrap_or(1);
    let out = PathBuf::from(get("--out").unwrap_or_else(|| "target/fuzz-crashes".into()));
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    if which != "all" && !TARGETS.iter().any(|t| t.name == which) {
        eprintln!(
            "unknown target '{which}': {}",
            TARGETS
                .iter()
                .map(|t| t.name)
                .collect::<Vec<_>>()
                .join(", ")
        );
        std::process::exit(2);
    }
    // no program lookups while fuzzing: espeak-ng would be started for unknown words
    std::env::set_var("ORIS_ESPEAK", "/nonexistent/espeak-ng");
    // ORIS_FUZZ_SHOW_PANICS=1 prints where each panic (caught or not) came from
    let show = std::env::var_os("ORIS_FUZZ_SHOW_PANICS").is_some();
    std::panic::set_hook(Box::new(move |info| {
        PANICS.fetch_add(1, Ordering::Relaxed);
        if show {
            eprintln!("panic: {info}");
        }
    }));
    let _ = canonical();
    let mut crashed = false;
    println!("target,iterations,seconds,execs_per_second,seeds,caught_panics,crashes");
    for t in TARGETS.iter().filter(|t| which == "all" || t.name == which) {
        let mut files = Vec::new();
        for s in t.seeds {
            collect(&root, s, t.ext, &mut files);
        }
        let seeds: Vec<Vec<u8>> = files
            .iter()
            .filter_map(|f| std::fs::read(f).ok())
            .map(|mut b| {
                b.truncate(t.max_seed);
                b
            })
            .collect();
        if seeds.is_empty() {
            eprintln!("{}: no seed files found", t.name);
            crashed = true;
            continue;
        }
        let mut rng = Rng(seed ^ (t.name.len() as u64).wrapping_mul(0x1234_5678_9ABC_DEF1));
        let before = PANICS.load(Ordering::Relaxed);
        let mut crashes = 0u64;
        let start = Instant::now();
        for i in 0..iterations {
            let base = &seeds[rng.below(seeds.len())];
            // one in 16 runs takes the seed unchanged
            let input = if i % 16 == 0 {
                base.clone()
            } else {
                mutate(&mut rng, &seeds, base)
            };
            let seen = PANICS.load(Ordering::Relaxed);
            if catch_unwind(AssertUnwindSafe(|| (t.run)(&input))).is_err() {
                crashes += 1;
                crashed = true;
                let dir = out.join(t.name);
                let _ = std::fs::create_dir_all(&dir);
                let _ = std::fs::write(dir.join(format!("crash-{i}")), &input);
                if crashes <= 3 {
                    eprintln!(
                        "{}: crash at iteration {i}, saved under {}",
                        t.name,
                        dir.display()
                    );
                }
            } else {
                let _ = seen;
            }
        }
        let secs = start.elapsed().as_secs_f64();
        let caught = PANICS.load(Ordering::Relaxed) - before - crashes;
        println!(
            "{},{iterations},{secs:.1},{:.0},{},{caught},{crashes}",
            t.name,
            iterations as f64 / secs.max(1e-9),
            seeds.len()
        );
    }
    std::process::exit(if crashed { 1 } else { 0 });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mutations_are_deterministic_and_change_the_input() {
        let seeds = vec![b"start = 0.5\nend = 1.25\nlabel = \"aa\"\n".to_vec()];
        let run = |s: u64| {
            let mut rng = Rng(s);
            (0..200)
                .map(|_| mutate(&mut rng, &seeds, &seeds[0]))
                .collect::<Vec<_>>()
        };
        assert_eq!(run(7), run(7));
        assert_ne!(run(7), run(8));
        let changed = run(7).iter().filter(|m| **m != seeds[0]).count();
        assert!(changed > 180, "{changed} of 200 mutated");
        // the extreme numbers do appear
        assert!(run(7).iter().any(|m| NUMBERS
            .iter()
            .any(|n| m.windows(n.len()).any(|w| w == n.as_bytes()))));
    }

    #[test]
    fn every_target_finds_its_seeds_in_the_repository() {
        let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
        for t in TARGETS {
            let mut files = Vec::new();
            for s in t.seeds {
                collect(&root, s, t.ext, &mut files);
            }
            assert!(!files.is_empty(), "{} has no seeds", t.name);
        }
    }
}
