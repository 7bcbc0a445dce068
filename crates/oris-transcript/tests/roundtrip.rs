//! Each writer's output reads back to the same segments.

mod common;
use common::*;
use oris_transcript::{
    parse, write_audacity, write_htk_lab, write_native_json, write_textgrid, Format, ParseOptions,
    Segment, Tier, TierKind, Transcript,
};

fn triples(t: &Tier) -> Vec<(f64, f64, String)> {
    t.segments
        .iter()
        .map(|s| (s.start, s.end, s.label.clone()))
        .collect()
}

fn reparse(text: &str, name: &str, format: Format) -> Transcript {
    let t = parse(text.as_bytes(), name, &ParseOptions::default())
        .unwrap_or_else(|e| panic!("{e}\n{text}"));
    assert_eq!(t.format, format, "{name} detected as {}", t.format);
    t
}

fn odd_labels() -> Tier {
    let mut t = Tier::new("phones", TierKind::Phones);
    let labels = [
        "",
        "a b",
        "say \"hi\"",
        "back\\slash",
        "ə",
        "///",
        ".",
        "'q'",
        "x",
    ];
    let mut time = 0.0;
    for (i, l) in labels.iter().enumerate() {
        let d = 0.0123456789 * (i as f64 + 1.0);
        t.segments.push(Segment::new(time, time + d, *l));
        time += d;
    }
    t
}

fn sources() -> Vec<Transcript> {
    let mut v = vec![
        parse(
            &shared("bobby_phones.TextGrid"),
            "bobby_phones",
            &ParseOptions::default(),
        )
        .unwrap(),
        parse(&shared("mary.TextGrid"), "mary", &ParseOptions::default()).unwrap(),
        parse(
            &shared("librivox-0870.phone.json"),
            "0870",
            &ParseOptions::default(),
        )
        .unwrap(),
    ];
    for f in [
        "hello_long.TextGrid",
        "hello.pgo",
        "hello_rhubarb.json",
        "hello_aligned.lab",
        "hello_native.toml",
    ] {
        v.push(parse_data(f));
    }
    v
}

#[test]
fn native_json_round_trip_is_exact() {
    for t in sources() {
        let text = write_native_json(&t);
        let back = reparse(&text, "rt.json", Format::NativeJson);
        assert_eq!(back.alphabet, t.alphabet);
        assert_eq!(back.tiers.len(), t.tiers.len(), "{text}");
        if let Some(p) = t.phone_tier() {
            assert_eq!(triples(back.phone_tier().unwrap()), triples(p));
        }
        for kind in [TierKind::Words, TierKind::MouthShapes] {
            if let Some(x) = t.tier_of_kind(kind) {
                assert_eq!(
                    triples(back.tier_of_kind(kind).unwrap()),
                    triples(x),
                    "{kind:?}"
                );
            }
        }
        for tier in &t.tiers {
            if let Some(b) = back.tier(&tier.name) {
                assert_eq!(triples(b), triples(tier), "tier {}", tier.name);
            }
        }
    }
    let mut odd = Transcript::new(Format::NativeJson);
    odd.tiers.push(odd_labels());
    let back = reparse(&write_native_json(&odd), "odd.json", Format::NativeJson);
    assert_eq!(triples(&back.tiers[0]), triples(&odd.tiers[0]));
    let empty = Transcript::new(Format::NativeJson);
    let back = reparse(&write_native_json(&empty), "empty.json", Format::NativeJson);
    assert!(back.tiers.is_empty());
}

#[test]
fn textgrid_round_trip_is_exact_for_tiling_tiers() {
    for name in ["mary.TextGrid"] {
        let t = parse(&shared(name), name, &ParseOptions::default()).unwrap();
        let back = reparse(&write_textgrid(&t), "rt.TextGrid", Format::TextGrid);
        assert_eq!(back.tiers.len(), t.tiers.len());
        for (a, b) in t.tiers.iter().zip(&back.tiers) {
            assert_eq!((&a.name, a.kind), (&b.name, b.kind));
            assert_eq!(triples(a), triples(b), "tier {}", a.name);
        }
    }
    let t = parse_data("hello_long.TextGrid");
    let back = reparse(&write_textgrid(&t), "rt.TextGrid", Format::TextGrid);
    assert_eq!(
        back.tiers.iter().map(triples).collect::<Vec<_>>(),
        t.tiers.iter().map(triples).collect::<Vec<_>>()
    );
    let mut odd = Transcript::new(Format::TextGrid);
    let mut tier = odd_labels();
    tier.segments[4].label = "two\nlines".into();
    odd.tiers.push(tier);
    let back = reparse(&write_textgrid(&odd), "odd.TextGrid", Format::TextGrid);
    assert_eq!(triples(&back.tiers[0]), triples(&odd.tiers[0]));
}

#[test]
fn textgrid_writer_tiles_gaps_and_overlaps() {
    // bobby_phones starts 12 ms after its domain: the writer adds a "" interval there.
    let t = parse(
        &shared("bobby_phones.TextGrid"),
        "bobby",
        &ParseOptions::default(),
    )
    .unwrap();
    let back = reparse(&write_textgrid(&t), "rt.TextGrid", Format::TextGrid);
    let p = back.phone_tier().unwrap();
    assert_eq!(p.segments.len(), 16);
    assert_seg(&p.segments[0], 0.0, 0.0124716553288, "");
    assert_eq!(triples(p)[1..], triples(t.phone_tier().unwrap())[..]);

    let mut gapped = Transcript::new(Format::NativeJson);
    let mut tier = Tier::new("phones", TierKind::Phones);
    tier.segments = vec![
        Segment::new(0.1, 0.3, "a"),
        Segment::new(0.25, 0.4, "b"),
        Segment::new(0.5, 0.6, "c"),
    ];
    gapped.tiers.push(tier);
    let back = reparse(&write_textgrid(&gapped), "gap.TextGrid", Format::TextGrid);
    let got: Vec<(f64, f64, String)> = triples(&back.tiers[0]);
    let want = [
        (0.0, 0.1, ""),
        (0.1, 0.25, "a"),
        (0.25, 0.4, "b"),
        (0.4, 0.5, ""),
        (0.5, 0.6, "c"),
    ];
    assert_eq!(got, want.map(|(a, b, l)| (a, b, l.to_string())));
}

#[test]
fn htk_round_trip_to_100_ns() {
    let mut tiers: Vec<Tier> = sources()
        .iter()
        .filter_map(|t| t.phone_tier().cloned())
        .collect();
    tiers.push(odd_labels());
    for tier in tiers {
        let text = write_htk_lab(&tier);
        let back = reparse(&text, "rt.lab", Format::HtkLab);
        let b = back.phone_tier().unwrap();
        assert_eq!(b.segments.len(), tier.segments.len());
        for (x, y) in tier.segments.iter().zip(&b.segments) {
            assert_eq!(x.label, y.label);
            assert!(
                close(x.start, y.start, 1e-7) && close(x.end, y.end, 1e-7),
                "{x:?} vs {y:?}"
            );
        }
        // Writing again gives the same text.
        assert_eq!(write_htk_lab(b), text);
    }
}

#[test]
fn audacity_round_trip_is_exact() {
    let mut tiers: Vec<Tier> = sources().iter().flat_map(|t| t.tiers.clone()).collect();
    tiers.push(odd_labels());
    for tier in tiers {
        let text = write_audacity(&tier);
        let back = reparse(&text, "rt.txt", Format::Audacity);
        let want: Vec<(f64, f64, String)> = triples(&tier)
            .into_iter()
            .map(|(a, b, l)| (a, b, l.replace('\n', " ")))
            .collect();
        assert_eq!(triples(&back.tiers[0]), want, "tier {}", tier.name);
    }
}
