//! The real transcriptions in the repository's data/speech (see data/README.md).

mod common;
use common::*;
use oris_transcript::{parse, Format, ParseOptions, TierKind};

#[test]
fn bobby_phones_textgrid() {
    let t = parse(
        &shared("bobby_phones.TextGrid"),
        "bobby_phones.TextGrid",
        &ParseOptions::default(),
    )
    .unwrap();
    assert_eq!(t.format, Format::TextGrid);
    assert_eq!(t.tiers.len(), 1);
    let p = t.phone_tier().expect("phone tier");
    assert_eq!(p.name, "phone");
    assert_eq!(p.kind, TierKind::Phones);
    assert_eq!(p.segments.len(), 15);
    assert_eq!(
        labels(p),
        ["", "B", "AA1", "B", "IY0", "R", "IH1", "PT", "DH", "AH0", "L", "EH1", "JH", "ER0", ""]
    );
    // The first interval starts after the tier's xmin (0.0): the grid does not tile its domain.
    assert_seg(&p.segments[0], 0.0124716553288, 0.06469123242311078, "");
    assert_seg(
        &p.segments[1],
        0.06469123242311078,
        0.08438971390281873,
        "B",
    );
    assert_seg(&p.segments[14], 1.1171482864527198, 1.194625, "");
    assert_eq!(p.segments[1].line, 22, "label line of interval 2");
}

#[test]
fn bobby_words_textgrid() {
    let t = parse(
        &shared("bobby_words.TextGrid"),
        "bobby_words.TextGrid",
        &ParseOptions::default(),
    )
    .unwrap();
    assert_eq!(t.tiers.len(), 2);
    let w = t.tier_of_kind(TierKind::Words).unwrap();
    assert_eq!(w.name, "word");
    assert_eq!(labels(w), ["", "BOBBY", "RIPPED", "THE", "LEDGER", ""]);
    assert_seg(&w.segments[2], 0.41156462585, 0.6576881808447274, "RIPPED");
    let phrase = t.tier("phrase").unwrap();
    assert_eq!(phrase.kind, TierKind::Unknown);
    assert_eq!(labels(phrase), ["", "BOBBY RIPPED THE LEDGER", ""]);
    // No phone tier by kind or name; the fallback picks the unknown-kind tier.
    assert_eq!(t.phone_tier().unwrap().name, "phrase");
}

#[test]
fn mary_short_textgrid_crlf_utf8() {
    let t = parse(
        &shared("mary.TextGrid"),
        "mary.TextGrid",
        &ParseOptions::default(),
    )
    .unwrap();
    assert_eq!(t.format, Format::TextGrid);
    assert_eq!(t.tiers.len(), 3);
    let p = t.phone_tier().unwrap();
    assert_eq!(p.name, "phone");
    assert_eq!(p.segments.len(), 16);
    assert_eq!(
        labels(p),
        ["", "m", "ə", "r", "i", "r", "o", "l", "d", "θ", "ə", "b", "œ", "r", "l", ""]
    );
    assert_seg(&p.segments[0], 0.0, 0.3154201182247563, "");
    assert_seg(&p.segments[15], 1.5182538944627297, 1.869687, "");
    let w = t.tier_of_kind(TierKind::Words).unwrap();
    assert_eq!(labels(w), ["", "mary", "rolled", "the", "barrel", ""]);
    let pitch = t.tier("pitch").unwrap();
    assert!(pitch.is_points());
    assert_eq!(labels(pitch), ["120", "85", "97", "104"]);
    assert_eq!(pitch.segments[0].start, 0.5978689404359245);
}

#[test]
fn librivox_0870_pocketsphinx() {
    let t = parse(
        &shared("librivox-0870.phone.json"),
        "librivox-0870.phone.json",
        &ParseOptions::default(),
    )
    .unwrap();
    assert_eq!(t.format, Format::PocketsphinxJson);
    let w = t.tier_of_kind(TierKind::Words).unwrap();
    let p = t.phone_tier().unwrap();
    assert_eq!(w.segments.len(), 26);
    assert_eq!(p.segments.len(), 80);
    assert_seg(&p.segments[0], 0.0, 0.2, "SIL");
    assert_seg(&p.segments[1], 0.2, 0.31, "AE");
    // "and(2)" loses its pronunciation-variant suffix.
    assert_eq!(w.segments[1].label, "and");
    assert_eq!(w.segments[8].label, "leisure");
    assert_eq!(w.segments[0].label, "<sil>");
    let last = p.segments.last().unwrap();
    assert!(
        close(last.start, 6.79, 1e-9) && close(last.end, 7.09, 1e-9),
        "{last:?}"
    );
}

#[test]
fn librivox_0880_pocketsphinx() {
    let t = parse(
        &shared("librivox-0880.phone.json"),
        "librivox-0880.phone.json",
        &ParseOptions::default(),
    )
    .unwrap();
    let w = t.tier_of_kind(TierKind::Words).unwrap();
    assert_eq!(w.segments.len(), 11);
    assert_eq!(t.phone_tier().unwrap().segments.len(), 28);
    let words: Vec<&str> = labels(w);
    assert_eq!(
        words,
        ["<sil>", "he", "was", "not", "<sil>", "an", "ill", "disposed", "young", "man", "<sil>"]
    );
}
