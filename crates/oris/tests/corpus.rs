//! Real transcriptions written by other tools (crates/oris-transcript/tests/corpus, with
//! SOURCES.md and the licences): each file is read as a user would (format, tier and
//! alphabet detected), must hold what `expected.toml` says (phones, words or mouth shapes,
//! the tier, the alphabet, the segment count, the first and last segment with times), and
//! must become phones that animate.

use oris::reading::{self, Content};
use oris::{Speech, TranscriptOptions};
use oris_speech::phoneme::{Alphabet, Alphabets};
use oris_speech::pronounce::Lexicon;
use std::path::PathBuf;

#[derive(serde::Deserialize)]
struct Expected {
    file: Vec<Entry>,
}

#[derive(serde::Deserialize)]
struct Entry {
    path: String,
    holds: String,
    tier: toml::Value,
    #[serde(default)]
    alphabet: Option<String>,
    count: usize,
    first: (f64, f64, String),
    last: (f64, f64, String),
}

fn corpus() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../oris-transcript/tests/corpus")
}

fn expected() -> Vec<Entry> {
    let text = std::fs::read_to_string(corpus().join("expected.toml")).unwrap();
    toml::from_str::<Expected>(&text).unwrap().file
}

/// Every corpus file is read as expected; the failures are listed together.
#[test]
fn every_real_file_reads_as_expected() {
    let mut wrong = Vec::new();
    let entries = expected();
    assert!(entries.len() >= 40, "{} files", entries.len());
    for e in &entries {
        let path = corpus().join(&e.path);
        let bytes = std::fs::read(&path).unwrap();
        let t = match oris_transcript::parse(&bytes, &e.path, &Default::default()) {
            Ok(t) => t,
            Err(err) => {
                wrong.push(format!("{}: parse: {err}", e.path));
                continue;
            }
        };
        // a file of point labels only (no timing) is refused, naming why
        let points = t
            .tiers
            .iter()
            .all(|x| x.segments.iter().all(|s| s.end <= s.start));
        let r = match reading::read(
            &t,
            &e.path,
            None,
            None,
            Alphabets::dectalk(),
            Lexicon::cmudict(),
        ) {
            Ok(_) if points => {
                wrong.push(format!("{}: points only, yet read", e.path));
                continue;
            }
            Ok(r) => r,
            Err(err) if points && err.to_string().contains("timing") => continue,
            Err(err) => {
                wrong.push(format!("{}: read: {err}", e.path));
                continue;
            }
        };
        let holds = match r.content {
            Content::Phones => "phones",
            Content::Words => "words",
            Content::MouthShapes => "mouth-shapes",
        };
        let want_holds = if e.holds == "words+phones" {
            "phones"
        } else {
            e.holds.as_str()
        };
        if holds != want_holds {
            wrong.push(format!(
                "{}: holds {holds}, expected {}; {}",
                e.path,
                e.holds,
                r.notes.join("; ")
            ));
            continue;
        }
        let tier = &t.tiers[r.tier];
        match &e.tier {
            toml::Value::String(name) if *name != tier.name => wrong.push(format!(
                "{}: tier '{}', expected '{name}'; {}",
                e.path,
                tier.name,
                r.notes.join("; ")
            )),
            _ => {}
        }
        // the corpus names phone sets by their source; which of ours read each
        let accepted: Option<Vec<Alphabet>> = e.alphabet.as_deref().and_then(|a| match a {
            "buckeye" | "timit-folded" | "timit39" => {
                Some(vec![Alphabet::Arpabet, Alphabet::Timit])
            }
            "pinyin" | "kaldi-phone-ids" | "prosodylab-french" => None,
            other => Some(vec![other.parse().unwrap()]),
        });
        if let (Some(want), Some(got)) = (&accepted, r.alphabet) {
            if !want.contains(&got) {
                wrong.push(format!(
                    "{}: alphabet {got}, expected {want:?}; {}",
                    e.path,
                    r.notes.join("; ")
                ));
            }
        }
        let refused = e.alphabet.as_deref() == Some("kaldi-phone-ids");
        if tier.segments.len() != e.count {
            wrong.push(format!(
                "{}: {} segments, expected {}",
                e.path,
                tier.segments.len(),
                e.count
            ));
        }
        let near = |a: f64, b: f64| (a - b).abs() < 1e-5;
        for (what, seg, want) in [
            ("first", tier.segments.first(), &e.first),
            ("last", tier.segments.last(), &e.last),
        ] {
            let Some(s) = seg else { continue };
            if !near(s.start, want.0) || !near(s.end, want.1) || s.label.trim() != want.2.trim() {
                wrong.push(format!(
                    "{}: {what} segment {:.6}-{:.6} '{}', expected {:.6}-{:.6} '{}'",
                    e.path, s.start, s.end, s.label, want.0, want.1, want.2
                ));
            }
        }
        // and it animates: gap-free phones over the whole file
        // and it animates (gap-free phones), or, for integer phone ids without their
        // table, is refused naming the label
        match Speech::from_transcript(&bytes, &e.path, None, &TranscriptOptions::default()) {
            Ok(_) if refused => wrong.push(format!("{}: phone ids were not refused", e.path)),
            Ok(sp) => {
                if sp.phones.iter().all(|p| p.code == "_") {
                    wrong.push(format!("{}: no phone but silence", e.path));
                }
                for w in sp.phones.windows(2) {
                    if (w[0].end - w[1].start).abs() > 1e-6 {
                        wrong.push(format!("{}: a gap at {}", e.path, w[0].end));
                        break;
                    }
                }
            }
            Err(err) if refused && err.to_string().contains("unknown") => {}
            // words in other languages need espeak-ng (CI installs it and says so)
            Err(err)
                if err.to_string().contains("apt-get install espeak-ng")
                    && std::env::var_os("ORIS_REQUIRE_ESPEAK").is_none() =>
            {
                eprintln!("SKIPPED (espeak-ng not installed): {}", e.path)
            }
            Err(err) => wrong.push(format!("{}: animate: {err}", e.path)),
        }
    }
    assert!(
        wrong.is_empty(),
        "{} of {} files read wrong:\n{}",
        wrong.len(),
        entries.len(),
        wrong.join("\n")
    );
}
