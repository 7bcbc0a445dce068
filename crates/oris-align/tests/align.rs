//! Forced alignment on a real recording: the words in order with exact cross-word contexts,
//! the garbage collection of back-pointers changing nothing, and the errors of too little
//! audio. Needs Debian's pocketsphinx-en-us (SKIPPED without it unless
//! ORIS_REQUIRE_SPHINX_MODEL=1).

mod common;
use oris_align::align::{align, AlignError, Options};
use oris_align::frontend::{FeatParams, FrontEnd};
use oris_align::graph::{Graph, NodeKind, WordModel};
use oris_align::model::{AcousticModel, WordPosition};

fn ids(m: &AcousticModel, phones: &str) -> Vec<u16> {
    phones
        .split_whitespace()
        .map(|p| m.mdef.ci_phone(p).unwrap_or_else(|| panic!("{p}")))
        .collect()
}

fn word(m: &AcousticModel, variants: &[&str]) -> WordModel {
    WordModel::new(variants.iter().map(|v| ids(m, v)).collect())
}

#[test]
fn cross_word_triphones_follow_the_variant_before() {
    let Some(m) = common::model() else { return };
    let sil = m.mdef.ci_phone("SIL").unwrap();
    // "the" (DH AH | DH IY) then "cat": K has a copy for each left context it can have
    let words = [word(m, &["DH AH", "DH IY"]), word(m, &["K AE T"])];
    let g = Graph::forced(&m.mdef, &words, &[sil]);
    let k = m.mdef.ci_phone("K").unwrap();
    let heads: Vec<usize> = (0..g.nodes.len())
        .filter(|&i| {
            g.nodes[i].kind
                == NodeKind::Phone {
                    word: 1,
                    variant: 0,
                    phone: 0,
                }
        })
        .collect();
    assert_eq!(heads.len(), 3, "K after silence, AH and IY");
    for &h in &heads {
        assert_eq!(g.nodes[h].base, k);
    }
    // the tail AH of "the" (right context K) leads to exactly the K whose unit is AH-K-AE
    let ah = m.mdef.ci_phone("AH").unwrap();
    let ae = m.mdef.ci_phone("AE").unwrap();
    let want = m.mdef.senones(m.mdef.unit(k, ah, ae, WordPosition::Begin));
    let tails: Vec<usize> = (0..g.nodes.len())
        .filter(|&i| {
            g.nodes[i].kind
                == NodeKind::Phone {
                    word: 0,
                    variant: 0,
                    phone: 1,
                }
                && g.nodes[i]
                    .successors
                    .iter()
                    .any(|&s| heads.contains(&(s as usize)))
        })
        .collect();
    assert_eq!(tails.len(), 1);
    let next: Vec<u32> = g.nodes[tails[0]].successors.clone();
    assert_eq!(next.len(), 1, "{next:?}");
    assert_eq!(g.nodes[next[0] as usize].senones, want);
}

#[test]
fn a_real_recording_aligns_in_order_and_the_collection_of_back_pointers_changes_nothing() {
    let Some(m) = common::model() else { return };
    let (samples, rate) = common::read_wav(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../tests/data/alignment/mfa-michael.wav"),
    );
    let samples: Vec<f32> = samples.iter().map(|s| s / 32768.0).collect();
    let front = FrontEnd::new(&FeatParams::parse(&m.feat_params).unwrap()).unwrap();
    let frames = front.features(&samples, rate);
    assert_eq!(
        frames.len(),
        1 + (samples.len() * 16000 / rate as usize).saturating_sub(410) / 160 + 1
    );
    // "montreal forced aligner" (aligner is not in CMUdict: spelled here)
    let words = [
        word(m, &["M AA N T R IY AO L", "M AH N T R IY AO L"]),
        word(m, &["F AO R S T"]),
        word(m, &["AH L AY N ER"]),
    ];
    let a = align(m, &frames, &words, &Options::default()).unwrap();
    assert_eq!(
        a.words.iter().map(|w| w.word).collect::<Vec<_>>(),
        vec![0, 1, 2]
    );
    // words follow each other and lie inside the recording; phones cover every frame
    for w in a.words.windows(2) {
        assert!(w[0].end <= w[1].start);
    }
    assert_eq!(a.phones.first().unwrap().start, 0);
    assert_eq!(a.phones.last().unwrap().end, frames.len());
    for p in a.phones.windows(2) {
        assert_eq!(p[0].end, p[1].start);
        assert!(
            p[0].end - p[0].start >= 3,
            "a phone lasts its three states at least"
        );
    }
    // MFA's reference: montreal 0-0.55 s, forced 0.55-0.91, aligner 0.91-1.36
    let starts: Vec<f64> = a.words.iter().map(|w| w.start as f64 / 100.0).collect();
    for (got, want) in starts.iter().zip([0.0, 0.55, 0.91]) {
        assert!((got - want).abs() <= 0.04, "{starts:?}");
    }
    for w in &a.words {
        assert!(w.confidence > 0.2 && w.confidence <= 1.0, "{w:?}");
    }
    let tight = Options {
        collect_after: 8,
        ..Options::default()
    };
    assert_eq!(align(m, &frames, &words, &tight).unwrap(), a);
}

#[test]
fn too_little_audio_is_an_error_not_a_panic() {
    let Some(m) = common::model() else { return };
    let words = [word(m, &["HH AH L OW"])];
    assert_eq!(
        align(m, &[], &words, &Options::default()),
        Err(AlignError::NoFrames)
    );
    let frames = vec![[0.0f32; 39]; 5];
    assert!(matches!(
        align(m, &frames, &words, &Options::default()),
        Err(AlignError::TooShort {
            frames: 5,
            needed: 4,
            ..
        })
    ));
    let empty = [WordModel::new(vec![vec![]])];
    assert_eq!(
        align(m, &vec![[0.0f32; 39]; 50], &empty, &Options::default()),
        Err(AlignError::NoPronunciation(0))
    );
}

#[test]
fn a_held_phone_is_a_chain_of_hmms_and_comes_out_as_one_phone() {
    let Some(m) = common::model() else { return };
    let sil = m.mdef.ci_phone("SIL").unwrap();
    // "uh" held: two AH HMMs per context copy (silence on both sides: one copy)
    let uh = WordModel {
        repeat: 2,
        ..word(m, &["AH"])
    };
    let g = Graph::forced(&m.mdef, std::slice::from_ref(&uh), &[sil]);
    let ah: Vec<usize> = (0..g.nodes.len())
        .filter(|&i| matches!(g.nodes[i].kind, NodeKind::Phone { .. }))
        .collect();
    assert_eq!(ah.len(), 2);
    assert_eq!(g.nodes[ah[0]].successors, vec![ah[1] as u32]);
    assert_eq!(g.nodes[ah[0]].senones, g.nodes[ah[1]].senones);
    // the first "uh" of mfa-cold_corpus (MFA: 1.24-1.67 s, voiced throughout) is one
    // phone of at least 6 frames (in the whole recording one HMM gave it 3, 1.67-1.70 s)
    let (samples, rate) = common::read_wav(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../tests/data/alignment/mfa-cold_corpus.wav"),
    );
    let samples: Vec<f32> = samples[..(2.0 * rate as f32) as usize]
        .iter()
        .map(|s| s / 32768.0)
        .collect();
    let front = FrontEnd::new(&FeatParams::parse(&m.feat_params).unwrap()).unwrap();
    let frames = front.features(&samples, rate);
    let a = align(m, &frames, &[uh], &Options::default()).unwrap();
    let spoken: Vec<_> = a.phones.iter().filter(|p| p.word.is_some()).collect();
    assert_eq!(spoken.len(), 1, "{:?}", a.phones);
    assert!(spoken[0].end - spoken[0].start >= 6, "{:?}", spoken[0]);
    // audio too short for the held phones aligns them once
    let short = [WordModel {
        repeat: 2,
        ..word(m, &["HH AH L OW"])
    }];
    let a = align(m, &vec![[0.0f32; 39]; 20], &short, &Options::default()).unwrap();
    assert_eq!(a.phones.iter().filter(|p| p.word.is_some()).count(), 4);
}
