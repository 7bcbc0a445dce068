//! Phone recognition on a real recording, and the phone language model's reader against the
//! ARPA text sphinxbase's `sphinx_lm_convert` prints of the same file. Needs Debian's
//! pocketsphinx-en-us (SKIPPED without it unless ORIS_REQUIRE_SPHINX_MODEL=1).

mod common;

use std::path::{Path, PathBuf};

use oris_align::align::AlignError;
use oris_align::compare::{compare, Agreement, Interval};
use oris_align::frontend::{FeatParams, FrontEnd};
use oris_align::lm::{PhoneLm, DEBIAN_PHONE_LM};
use oris_align::model::{AcousticModel, ModelError};
use oris_align::recognise::{recognise, RecogniseOptions};

fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(rel)
}

/// The model and the phone LM, or `None` (SKIPPED) when the package is not installed.
fn model_and_lm() -> Option<(&'static AcousticModel, PhoneLm)> {
    let m = common::model()?;
    if !Path::new(DEBIAN_PHONE_LM).exists() {
        if std::env::var("ORIS_REQUIRE_SPHINX_MODEL").as_deref() == Ok("1") {
            panic!("ORIS_REQUIRE_SPHINX_MODEL=1 but {DEBIAN_PHONE_LM} is missing: install pocketsphinx-en-us");
        }
        println!("SKIPPED: install pocketsphinx-en-us");
        return None;
    }
    Some((
        m,
        PhoneLm::load_debian(&m.mdef).expect("the phone LM loads"),
    ))
}

/// log10 (as ARPA files write them) to natural log.
fn ln10(x: f32) -> f32 {
    x * std::f32::consts::LN_10
}

#[test]
#[allow(clippy::approx_constant)] // -1.1284 is the file's, not 2 / sqrt(pi)
fn the_phone_lm_reads_with_arpas_counts_and_values() {
    let Some((m, lm)) = model_and_lm() else {
        return;
    };
    assert_eq!(lm.order(), 3);
    assert_eq!(lm.counts(), &[43, 1509, 21837]);
    assert_eq!(lm.words().len(), 43);
    assert_eq!(&lm.words()[..4], &["<UNK>", "</s>", "<s>", "AA"]);
    let w = |s: &str| lm.word(s).unwrap_or_else(|| panic!("{s}"));
    let close = |got: f32, want_log10: f32| {
        // the binary file holds the original values; ARPA's text rounds them to 1e-4
        assert!(
            (got - ln10(want_log10)).abs() < 2e-4,
            "{got} vs {want_log10} (log10)"
        );
    };
    // \1-grams: "-1.6002 </s> -3.6378", "-1.7292 AA -1.8658", "-2.9875 ZH 0.0000"
    let (p, b) = lm.unigram(w("</s>")).unwrap();
    close(p, -1.6002);
    close(b, -3.6378);
    let (p, b) = lm.unigram(w("AA")).unwrap();
    close(p, -1.7292);
    close(b, -1.8658);
    let (p, b) = lm.unigram(w("ZH")).unwrap();
    close(p, -2.9875);
    close(b, 0.0);
    // \2-grams: "-1.1284 <s> SIL -1.3374", "-0.9552 SIL W 0.5310"
    let (p, b) = lm.ngram(&[w("<s>"), w("SIL")]).unwrap();
    close(p, -1.1284);
    close(b, -1.3374);
    let (p, b) = lm.ngram(&[w("SIL"), w("W")]).unwrap();
    close(p, -0.9552);
    close(b, 0.5310);
    // \3-grams: "-2.1542 <s> SIL AA", "-3.3752 D Z ZH"
    close(lm.ngram(&[w("<s>"), w("SIL"), w("AA")]).unwrap().0, -2.1542);
    close(lm.ngram(&[w("D"), w("Z"), w("ZH")]).unwrap().0, -3.3752);
    assert_eq!(lm.ngram(&[w("D"), w("Z"), w("ZH")]).unwrap().1, 0.0);
    // lookups: a trigram that is there; a missing trigram backs off to its bigram plus the
    // context's backoff; CI ids map to the same words, fillers to SIL
    let ci = |s: &str| m.mdef.ci_phone(s).unwrap();
    close(lm.log_prob(&[ci("D"), ci("Z")], ci("ZH")), -3.3752);
    close(lm.word_log_prob(&[w("D"), w("Z")], w("ZH")), -3.3752);
    let missing = (0..43u32)
        .find(|&x| lm.ngram(&[w("ZH"), w("ZH"), x]).is_none() && lm.ngram(&[w("ZH"), x]).is_some());
    if let Some(x) = missing {
        let (p2, _) = lm.ngram(&[w("ZH"), x]).unwrap();
        let (_, b2) = lm.ngram(&[w("ZH"), w("ZH")]).unwrap_or((0.0, 0.0));
        assert!((lm.word_log_prob(&[w("ZH"), w("ZH")], x) - (p2 + b2)).abs() < 1e-6);
    }
    assert_eq!(
        lm.log_prob(&[ci("+NSN+")], ci("AA")),
        lm.log_prob(&[ci("SIL")], ci("AA"))
    );
    assert_eq!(lm.ci_word(ci("+SPN+")), Some(w("SIL")));
    // every history's distribution sums to about 1 over the words (<s> and <UNK> aside)
    for h in [
        vec![w("<s>")],
        vec![w("SIL"), w("AA")],
        vec![w("K"), w("AE")],
    ] {
        let total: f64 = (0..43u32)
            .filter(|&x| x != w("<s>") && x != w("<UNK>"))
            .map(|x| f64::from(lm.word_log_prob(&h, x)).exp())
            .sum();
        assert!((total - 1.0).abs() < 0.02, "{h:?}: {total}");
    }
}

#[test]
fn a_truncated_or_corrupt_lm_is_an_error_naming_the_file() {
    let Some((m, _)) = model_and_lm() else { return };
    let bytes = std::fs::read(DEBIAN_PHONE_LM).unwrap();
    let file = Path::new("phone.lm.bin");
    for cut in [
        0,
        10,
        19,
        24,
        40,
        786_000,
        bytes.len() - 200,
        bytes.len() - 60,
        bytes.len() - 1,
    ] {
        let e = PhoneLm::parse(file, &bytes[..cut], &m.mdef).unwrap_err();
        assert_eq!(e.file(), file, "{e}");
        assert!(e.to_string().starts_with("phone.lm.bin: "), "{e}");
    }
    let e = PhoneLm::parse(file, &bytes[..bytes.len() - 60], &m.mdef).unwrap_err();
    assert!(
        matches!(
            e,
            ModelError::Truncated { .. } | ModelError::Malformed { .. }
        ),
        "{e}"
    );
    // a count that promises more than the file holds
    let mut big = bytes.clone();
    big[24..28].copy_from_slice(&0x00ff_ffffu32.to_le_bytes());
    assert!(PhoneLm::parse(file, &big, &m.mdef).is_err());
    let mut wrong = bytes.clone();
    wrong[0] = b't';
    assert!(matches!(
        PhoneLm::parse(file, &wrong, &m.mdef),
        Err(ModelError::BadMagic { .. })
    ));
    // every single corrupted byte in the trie and the words gives a model or an error, never
    // a panic
    let unigrams = 19 + 1 + 12 + 4 + 3 * 65536 * 4;
    let spots = (unigrams..unigrams + 12 * 44)
        .step_by(5)
        .chain((unigrams + 12 * 44..bytes.len()).step_by(331))
        .chain(bytes.len() - 124..bytes.len());
    for at in spots {
        let mut b = bytes.clone();
        b[at] ^= 0x5a;
        let _ = PhoneLm::parse(file, &b, &m.mdef);
    }
}

/// The phones tier of a long-format TextGrid.
fn textgrid_phones(path: &Path) -> Vec<Interval> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut out = Vec::new();
    let mut in_phones = false;
    let (mut start, mut end) = (0.0, 0.0);
    for line in text.lines().map(str::trim) {
        if let Some(name) = line.strip_prefix("name = ") {
            in_phones = name.trim_matches('"') == "phones";
        } else if !in_phones {
            continue;
        } else if let Some(v) = line.strip_prefix("xmin = ") {
            start = v.parse().unwrap();
        } else if let Some(v) = line.strip_prefix("xmax = ") {
            end = v.parse().unwrap();
        } else if let Some(v) = line.strip_prefix("text = ") {
            out.push(Interval {
                start,
                end,
                label: v.trim_matches('"').to_string(),
            });
        }
    }
    out
}

struct Run {
    agreement: Agreement,
    phones: usize,
    frames: usize,
}

fn run(m: &AcousticModel, lm: Option<&PhoneLm>, name: &str, options: &RecogniseOptions) -> Run {
    let (samples, rate) = common::read_wav(&repo(&format!("tests/data/alignment/{name}.wav")));
    let samples: Vec<f32> = samples.iter().map(|s| s / 32768.0).collect();
    let front = FrontEnd::new(&FeatParams::parse(&m.feat_params).unwrap()).unwrap();
    let frames = front.features(&samples, rate);
    let phones = recognise(m, &frames, lm, options).unwrap();
    // the phones cover the frames, in order, three frames each at least
    assert_eq!(phones.first().unwrap().start, 0);
    assert_eq!(phones.last().unwrap().end, frames.len());
    for p in phones.windows(2) {
        assert_eq!(p[0].end, p[1].start);
    }
    for p in &phones {
        assert!(
            p.end - p.start >= 3 && p.word.is_none() && p.score <= 1e-3,
            "{p:?}"
        );
    }
    let duration = samples.len() as f64 / f64::from(rate);
    let hyp: Vec<Interval> = phones
        .iter()
        .map(|p| Interval {
            start: p.start as f64 / 100.0,
            end: (p.end as f64 / 100.0).min(duration),
            label: m.mdef.ci_phones()[usize::from(p.phone)].clone(),
        })
        .collect();
    let reference = textgrid_phones(&repo(&format!("tests/data/alignment/{name}.TextGrid")));
    Run {
        agreement: compare(&reference, &hyp),
        phones: phones.len(),
        frames: frames.len(),
    }
}

fn report(label: &str, r: &Run) {
    let a = &r.agreement;
    println!(
        "{label}: {} phones for {} frames; accuracy {}/{} = {:.3}; matched boundaries median {:.1} ms, within 20 ms {:.3}, within 50 ms {:.3}",
        r.phones,
        r.frames,
        a.matched,
        a.reference_phones,
        a.matched as f64 / a.reference_phones as f64,
        a.median() * 1000.0,
        a.within(0.02),
        a.within(0.05)
    );
}

#[test]
fn the_acoustic_corpus_is_recognised_with_its_phones_and_boundaries() {
    let Some((m, lm)) = model_and_lm() else {
        return;
    };
    let name = "mfa-acoustic_corpus";
    // measured: 101 of 203 reference phones (0.498), matched boundaries' median error 10 ms,
    // 0.688 within 20 ms (without the speaker's spread normalised: 93, 0.458, 0.677; at
    // forced alignment's strength 0.35: 98, 0.740);
    // pocketsphinx's own allphone search (-allphone_ci yes, -lw 2, beams 1e-20) gives 83
    // (0.409) and 0.53 on this recording
    let r = run(m, Some(&lm), name, &RecogniseOptions::default());
    report("phone trigram", &r);
    let a = &r.agreement;
    assert_eq!(a.reference_phones, 203);
    assert!(a.matched >= 85, "{} of 203", a.matched);
    assert!(a.median() <= 0.015, "{}", a.median());
    assert!(a.within(0.02) >= 0.6, "{}", a.within(0.02));
    assert!((150..=230).contains(&r.phones), "{}", r.phones);
    // without a language model: measured 103 (0.507), median 20 ms, 0.607 within 20 ms
    // (without the speaker's spread: 91, 10 ms, 0.654)
    let r = run(m, None, name, &RecogniseOptions::default());
    report("no language model", &r);
    assert!(r.agreement.matched >= 80, "{}", r.agreement.matched);
    assert!(r.agreement.within(0.02) >= 0.55);
    // the beam prunes nothing the best path needs
    let wide = RecogniseOptions {
        beam: f32::INFINITY,
        ..Default::default()
    };
    let (samples, rate) = common::read_wav(&repo(&format!("tests/data/alignment/{name}.wav")));
    let samples: Vec<f32> = samples.iter().map(|s| s / 32768.0).collect();
    let front = FrontEnd::new(&FeatParams::parse(&m.feat_params).unwrap()).unwrap();
    let frames = front.features(&samples, rate);
    let narrow = recognise(m, &frames, Some(&lm), &RecogniseOptions::default()).unwrap();
    let unpruned = recognise(m, &frames, Some(&lm), &wide).unwrap();
    assert_eq!(narrow, unpruned);
}

/// The speaker's spread normalised (`RecogniseOptions::spread_strength`) is what makes the
/// phones of the recording with a cold come out better.
#[test]
fn the_cold_recording_has_more_phones_right_with_the_speakers_spread_normalised() {
    let Some((m, lm)) = model_and_lm() else {
        return;
    };
    let r = run(
        m,
        Some(&lm),
        "mfa-cold_corpus",
        &RecogniseOptions::default(),
    );
    report("mfa-cold_corpus", &r);
    let a = &r.agreement;
    // measured: 72 of 215 reference phones (0.335), median 20 ms, 0.528 within 20 ms; with
    // the frames scored as they are (strength 0, the search before): 48 (0.223), median
    // 90 ms, 0.333 within 20 ms; at forced alignment's strength 0.35: 59, 20 ms, 0.508
    assert_eq!(a.reference_phones, 215);
    assert!(a.matched >= 62, "{} of 215", a.matched);
    assert!(a.within(0.02) >= 0.45, "{}", a.within(0.02));
}

#[test]
fn too_little_audio_is_an_error() {
    let Some((m, lm)) = model_and_lm() else {
        return;
    };
    let o = RecogniseOptions::default();
    assert_eq!(recognise(m, &[], Some(&lm), &o), Err(AlignError::NoFrames));
    assert!(matches!(
        recognise(m, &[[0.0; 39]; 2], None, &o),
        Err(AlignError::TooShortToRecognise { frames: 2 })
    ));
    // three frames are one phone
    let p = recognise(m, &[[0.0; 39]; 3], Some(&lm), &o).unwrap();
    assert_eq!(p.len(), 1);
    assert_eq!((p[0].start, p[0].end), (0, 3));
}

/// The options against every recording with a reference (`cargo test --release -p
/// oris-align --test recognise -- --ignored --nocapture`).
#[test]
#[ignore]
fn sweep_options() {
    let Some((m, lm)) = model_and_lm() else {
        return;
    };
    let names = [
        "mfa-acoustic_corpus",
        "mfa-cold_corpus",
        "mfa-cold_corpus3",
        "mfa-michael",
        "praatio-bobby",
        "praatio-mary",
    ];
    // ORIS_RECOGNISE_SPREAD sets the speaker spread's strength; ORIS_RECOGNISE_DEFAULT=1
    // runs the default weight and insertion only, and prints every recording
    let spread = std::env::var("ORIS_RECOGNISE_SPREAD")
        .ok()
        .and_then(|v| v.parse::<f32>().ok())
        .unwrap_or(RecogniseOptions::default().spread_strength);
    let only_default = std::env::var("ORIS_RECOGNISE_DEFAULT").as_deref() == Ok("1");
    let d = RecogniseOptions::default();
    let (lws, inss) = if only_default {
        (vec![d.lm_weight], vec![d.insertion_log_prob])
    } else {
        (
            vec![0.0f32, 0.8, 2.0, 4.0, 6.5],
            vec![0.65f32.ln(), -3.0, -6.0],
        )
    };
    for &lw in &lws {
        for &ins in &inss {
            let o = RecogniseOptions {
                lm_weight: lw,
                insertion_log_prob: ins,
                spread_strength: spread,
                ..Default::default()
            };
            let runs: Vec<Run> = names
                .iter()
                .map(|n| run(m, if lw > 0.0 { Some(&lm) } else { None }, n, &o))
                .collect();
            let pooled = Run {
                agreement: Agreement::pool(runs.iter().map(|r| &r.agreement)),
                phones: runs.iter().map(|r| r.phones).sum(),
                frames: runs.iter().map(|r| r.frames).sum(),
            };
            if only_default {
                for (n, r) in names.iter().zip(&runs) {
                    report(&format!("spread {spread} {n}"), r);
                }
            }
            report(&format!("lw {lw} ins {ins:.2} acoustic"), &runs[0]);
            report(&format!("lw {lw} ins {ins:.2} pooled"), &pooled);
        }
    }
}
