//! Each hand-made example of each format, and detection from content.

mod common;
use common::*;
use oris_transcript::{detect_format, parse, Format, ParseOptions, TierKind};

#[test]
fn detects_every_example_from_content() {
    let cases = [
        ("hello_long.TextGrid", Format::TextGrid),
        ("hello_short.TextGrid", Format::TextGrid),
        ("hello_chrono.TextGrid", Format::TextGridChronological),
        ("hello.lab", Format::HtkLab),
        ("hello_aligned.lab", Format::HtkLab),
        ("hello_hts.lab", Format::HtkLab),
        ("corpus.mlf", Format::HtkMlf),
        ("hello_festival.lab", Format::Festival),
        ("hello.phn", Format::Timit),
        ("hello.wrd", Format::Timit),
        ("hello_audacity.txt", Format::Audacity),
        ("hello_wavesurfer.lab", Format::SecondsLab),
        ("hello.ctm", Format::Ctm),
        ("hello.pgo", Format::Papagayo),
        ("hello.dat", Format::MohoSwitch),
        ("hello_rhubarb.tsv", Format::RhubarbTsv),
        ("hello_rhubarb.json", Format::RhubarbJson),
        ("hello_rhubarb.xml", Format::RhubarbXml),
        ("hello_gentle.json", Format::GentleJson),
        ("hello_pocketsphinx.jsonl", Format::PocketsphinxJson),
        ("hello_native.json", Format::NativeJson),
        ("hello_native.toml", Format::NativeToml),
    ];
    for (file, format) in cases {
        assert_eq!(detect_format(&data(file)), Some(format), "{file}");
        // The name plays no part: the same bytes under a misleading name.
        let t = parse(&data(file), "misleading.TextGrid", &ParseOptions::default()).unwrap();
        assert_eq!(t.format, format, "{file}");
    }
    let mut seen: Vec<Format> = cases.iter().map(|c| c.1).collect();
    seen.dedup();
    assert_eq!(seen.len(), Format::ALL.len(), "every format has an example");
}

#[test]
fn textgrid_long_and_short_agree() {
    let long = parse_data("hello_long.TextGrid");
    let short = parse_data("hello_short.TextGrid");
    assert_eq!(long.tiers.len(), 3);
    for (a, b) in long.tiers.iter().zip(&short.tiers) {
        assert_eq!(a.name, b.name);
        assert_eq!(a.kind, b.kind);
        let strip = |t: &oris_transcript::Tier| {
            t.segments
                .iter()
                .map(|s| (s.start, s.end, s.label.clone()))
                .collect::<Vec<_>>()
        };
        assert_eq!(strip(a), strip(b));
    }
    assert_hello_phones(long.phone_tier().unwrap(), 1e-12);
    let words = long.tier_of_kind(TierKind::Words).unwrap();
    assert_eq!(labels(words), ["", "hello", "world", ""]);
    let notes = long.tier("notes").unwrap();
    assert!(notes.is_points());
    assert_eq!(notes.segments[0].label, "say \"hello\" slowly");
    assert_eq!((notes.segments[0].start, notes.segments[0].end), (0.1, 0.1));
    // Line of the label `text = "HH"`: interval 2 of tier 2.
    let hh = &long.phone_tier().unwrap().segments[1];
    assert_eq!(hh.line, 44);
}

#[test]
fn textgrid_utf16_and_bom() {
    let text = String::from_utf8(data("hello_long.TextGrid"))
        .unwrap()
        .replace("\"creaky\"", "\"knarrend ə\"");
    let mut le = vec![0xFF, 0xFE];
    le.extend(text.encode_utf16().flat_map(u16::to_le_bytes));
    let mut be = vec![0xFE, 0xFF];
    be.extend(text.encode_utf16().flat_map(u16::to_be_bytes));
    let mut bom8 = vec![0xEF, 0xBB, 0xBF];
    bom8.extend(text.as_bytes());
    for (what, bytes) in [("UTF-16 LE", le), ("UTF-16 BE", be), ("UTF-8 BOM", bom8)] {
        let t =
            parse(&bytes, what, &ParseOptions::default()).unwrap_or_else(|e| panic!("{what}: {e}"));
        assert_hello_phones(t.phone_tier().unwrap(), 1e-12);
        assert_eq!(
            t.tier("notes").unwrap().segments[1].label,
            "knarrend ə",
            "{what}"
        );
    }
}

#[test]
fn textgrid_chronological() {
    let t = parse_data("hello_chrono.TextGrid");
    assert_eq!(t.tiers.len(), 2);
    assert_hello_phones(t.phone_tier().unwrap(), 1e-12);
    assert_eq!(labels(t.tier("words").unwrap()), ["", "hello", "world", ""]);
}

#[test]
fn htk_plain_multilevel_and_hts() {
    let plain = parse_data("hello.lab");
    assert_eq!(plain.tiers.len(), 1);
    assert_eq!(plain.tiers[0].kind, TierKind::Unknown);
    assert_hello_phones(plain.phone_tier().unwrap(), 1e-12);
    assert_eq!(plain.tiers[0].segments[3].line, 4);

    let aligned = parse_data("hello_aligned.lab");
    assert_hello_phones(aligned.phone_tier().unwrap(), 1e-12);
    let words = aligned.tier_of_kind(TierKind::Words).unwrap();
    assert_eq!(labels(words), ["SIL", "HELLO", "WORLD", "SIL"]);
    assert_seg(&words.segments[1], 0.1, 0.45, "HELLO");
    assert_seg(&words.segments[2], 0.45, 0.78, "WORLD");

    let hts = parse_data("hello_hts.lab");
    let p = hts.phone_tier().unwrap();
    assert_eq!(
        labels(p),
        ["sil", "hh", "ah", "l", "ow", "w", "er", "l", "d", "sil"]
    );
    assert!(hts.tier("full_context").unwrap().segments[1]
        .label
        .starts_with("xx^sil-hh+ah="));
}

#[test]
fn htk_mlf_first_or_named_entry() {
    let t = parse_data("corpus.mlf");
    assert_eq!(t.format, Format::HtkMlf);
    assert_hello_phones(t.phone_tier().unwrap(), 1e-12);
    assert_eq!(t.tiers[0].segments[0].line, 3);
    let opts = ParseOptions {
        entry: Some("yes".into()),
        ..Default::default()
    };
    let yes = parse(&data("corpus.mlf"), "corpus.mlf", &opts).unwrap();
    assert_eq!(labels(&yes.tiers[0]), ["sil", "y", "eh", "s", "sil"]);
    assert_seg(&yes.tiers[0].segments[2], 0.23, 0.36, "eh");
    let opts = ParseOptions {
        entry: Some("nope".into()),
        ..Default::default()
    };
    let e = parse(&data("corpus.mlf"), "corpus.mlf", &opts).unwrap_err();
    assert!(
        e.reason.contains("*/hello.lab") && e.reason.contains("*/yes.lab"),
        "{e}"
    );
}

#[test]
fn festival_end_times() {
    let t = parse_data("hello_festival.lab");
    assert_hello_phones(t.phone_tier().unwrap(), 1e-12);
    assert_eq!(t.tiers[0].segments[0].line, 8);
}

#[test]
fn timit_samples() {
    let t = parse_data("hello.phn");
    let p = t.phone_tier().unwrap();
    assert_eq!(p.kind, TierKind::Phones);
    assert_eq!(p.segments.len(), 10);
    assert_seg(&p.segments[0], 0.0, 0.1, "h#");
    assert_seg(&p.segments[4], 0.31, 0.45, "ow");
    let w = parse_data("hello.wrd");
    assert_eq!(w.tiers[0].kind, TierKind::Words);
    assert_seg(&w.tiers[0].segments[1], 0.45, 0.78, "world");
    // Another sample rate.
    let opts = ParseOptions {
        sample_rate: Some(8000),
        ..Default::default()
    };
    let t8 = parse(&data("hello.phn"), "hello.phn", &opts).unwrap();
    assert_seg(&t8.tiers[0].segments[1], 0.2, 0.36, "hh");
}

#[test]
fn audacity_skips_spectral_lines() {
    let t = parse_data("hello_audacity.txt");
    let tier = &t.tiers[0];
    assert_eq!(labels(tier), ["hello", "world", "breath"]);
    assert_seg(&tier.segments[1], 0.45, 0.78, "world");
    assert_eq!(tier.segments[1].line, 3);
    assert_seg(&tier.segments[2], 0.85, 0.85, "breath");
}

#[test]
fn seconds_lab_and_ctm() {
    assert_hello_phones(
        parse_data("hello_wavesurfer.lab").phone_tier().unwrap(),
        1e-12,
    );
    let ctm = parse_data("hello.ctm");
    assert_eq!(labels(&ctm.tiers[0]), ["hello", "world"]);
    assert_seg(&ctm.tiers[0].segments[1], 0.45, 0.78, "world");
    let opts = ParseOptions {
        entry: Some("other".into()),
        ..Default::default()
    };
    let other = parse(&data("hello.ctm"), "hello.ctm", &opts).unwrap();
    assert_seg(&other.tiers[0].segments[0], 0.2, 0.5, "yes");
}

#[test]
fn papagayo_project() {
    let t = parse_data("hello.pgo");
    assert!(t.phone_tier().is_none(), "mouth shapes are not phones");
    let w = t.tier_of_kind(TierKind::Words).unwrap();
    assert_seg(&w.segments[0], 2.0 / 24.0, 11.0 / 24.0, "hello");
    assert_seg(&w.segments[1], 11.0 / 24.0, 20.0 / 24.0, "world");
    let m = t.tier_of_kind(TierKind::MouthShapes).unwrap();
    assert_eq!(labels(m), ["etc", "E", "L", "O", "WQ", "E", "L", "etc"]);
    assert_seg(&m.segments[0], 2.0 / 24.0, 4.0 / 24.0, "etc");
    assert_seg(&m.segments[3], 8.0 / 24.0, 11.0 / 24.0, "O");
    assert_seg(&m.segments[7], 18.0 / 24.0, 20.0 / 24.0, "etc");
    assert_eq!(m.segments[0].line, 14);
}

#[test]
fn moho_switch() {
    let t = parse_data("hello.dat");
    let m = &t.tiers[0];
    assert_eq!(m.kind, TierKind::MouthShapes);
    assert_eq!(m.segments.len(), 10);
    assert_seg(&m.segments[0], 0.0, 2.0 / 24.0, "rest");
    assert_seg(&m.segments[1], 2.0 / 24.0, 4.0 / 24.0, "etc");
    assert_seg(&m.segments[9], 20.0 / 24.0, 20.0 / 24.0, "rest");
    let opts = ParseOptions {
        fps: Some(30.0),
        ..Default::default()
    };
    let t30 = parse(&data("hello.dat"), "hello.dat", &opts).unwrap();
    assert_seg(&t30.tiers[0].segments[1], 2.0 / 30.0, 4.0 / 30.0, "etc");
}

#[test]
fn rhubarb_tsv_json_xml_agree() {
    let tsv = parse_data("hello_rhubarb.tsv");
    let json = parse_data("hello_rhubarb.json");
    let xml = parse_data("hello_rhubarb.xml");
    let expect = ["X", "C", "B", "H", "E", "F", "E", "H", "B", "X"];
    for t in [&json, &xml] {
        let m = t.tier_of_kind(TierKind::MouthShapes).unwrap();
        assert_eq!(labels(m), expect);
        assert_seg(&m.segments[4], 0.31, 0.45, "E");
        assert_seg(&m.segments[9], 0.78, 0.95, "X");
    }
    let m = &tsv.tiers[0];
    assert_eq!(m.segments.len(), 11);
    assert_eq!(labels(m)[..10], expect);
    assert_seg(&m.segments[4], 0.31, 0.45, "E");
    assert_seg(&m.segments[10], 0.95, 0.95, "X");
    assert_eq!(json.tiers[0].segments[1].line, 8);
    assert_eq!(xml.tiers[0].segments[1].line, 9);
}

#[test]
fn gentle_words_and_phones() {
    let t = parse_data("hello_gentle.json");
    let w = t.tier_of_kind(TierKind::Words).unwrap();
    assert_eq!(labels(w), ["Hello", "world"], "unaligned words are skipped");
    let p = t.phone_tier().unwrap();
    assert_eq!(labels(p), ["hh", "ah", "l", "ow", "w", "er", "l", "d"]);
    assert_seg(&p.segments[0], 0.1, 0.18, "hh");
    assert!(close(p.segments[3].end, 0.45, 1e-9));
    assert!(close(p.segments[4].start, 0.45, 1e-9) && close(p.segments[7].end, 0.78, 1e-9));
}

#[test]
fn pocketsphinx_json_lines() {
    let t = parse_data("hello_pocketsphinx.jsonl");
    let w = t.tier_of_kind(TierKind::Words).unwrap();
    assert_eq!(
        labels(w),
        ["<sil>", "hello", "world", "<sil>", "yes", "<sil>"]
    );
    let p = t.phone_tier().unwrap();
    assert_eq!(p.segments.len(), 14);
    assert_seg(&p.segments[11], 1.28, 1.41, "EH");
    assert_eq!(p.segments[13].line, 2);
}

#[test]
fn native_json_and_toml_agree() {
    let j = parse_data("hello_native.json");
    let t = parse_data("hello_native.toml");
    for x in [&j, &t] {
        assert_eq!(x.alphabet.as_deref(), Some("arpabet"));
        assert_hello_phones(x.phone_tier().unwrap(), 0.0);
        assert_eq!(
            labels(x.tier_of_kind(TierKind::Words).unwrap()),
            ["hello", "world"]
        );
    }
    assert_eq!(j.phone_tier().unwrap().segments[1].line, 5);
    assert_eq!(t.phone_tier().unwrap().segments[1].line, 9);
}

#[test]
fn forced_format_overrides_detection() {
    // Integer triples read as TIMIT although detection says HTK.
    let opts = ParseOptions {
        format: Some(Format::Timit),
        ..Default::default()
    };
    let t = parse(&data("hello.lab"), "hello.lab", &opts).unwrap();
    assert_eq!(t.format, Format::Timit);
    assert_seg(
        &t.tiers[0].segments[1],
        1000000.0 / 16000.0,
        1800000.0 / 16000.0,
        "HH",
    );
    for f in Format::ALL {
        assert_eq!(Format::from_name(f.name()), Some(f));
    }
    assert_eq!(Format::from_name("Praat"), Some(Format::TextGrid));
}
