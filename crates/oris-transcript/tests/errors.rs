//! Malformed input gives errors naming the file, the line and the reason.

mod common;
use common::*;
use oris_transcript::{parse, Format, ParseOptions};

fn err(text: &str, name: &str) -> oris_transcript::TranscriptError {
    match parse_str(text, name) {
        Ok(t) => panic!("{name} should not parse, got {t:?}"),
        Err(e) => e,
    }
}

fn replace_line(text: &str, line: usize, new: &str) -> String {
    let mut ls: Vec<&str> = text.lines().collect();
    ls[line - 1] = new;
    ls.join("\n")
}

#[test]
fn textgrid_xmax_before_xmin_names_the_line() {
    let good = String::from_utf8(data("hello_long.TextGrid")).unwrap();
    assert!(good.lines().nth(46).unwrap().contains("xmax = 0.24"));
    let bad = replace_line(&good, 47, "            xmax = 0.17 ");
    let e = err(&bad, "bad.TextGrid");
    assert_eq!(e.line, Some(47), "{e}");
    assert!(e.reason.contains("xmax 0.17 is less than xmin 0.18"), "{e}");
    assert!(
        e.to_string()
            .starts_with("bad.TextGrid:47: interval 3 of tier \"phones\""),
        "{e}"
    );
}

#[test]
fn textgrid_structural_errors() {
    let good = String::from_utf8(data("hello_short.TextGrid")).unwrap();
    // Line 15 holds the text of interval 1 of "words"; a number there is wrong.
    let lines: Vec<&str> = good.lines().collect();
    assert_eq!(lines[14], "\"\"");
    assert_eq!(lines[17], "\"hello\"");
    let e = err(&replace_line(&good, 15, "0.5"), "s.TextGrid");
    assert_eq!(e.line, Some(15));
    assert!(
        e.reason
            .contains("expected the text of interval 1 of tier \"words\""),
        "{e}"
    );
    // An unterminated string names the line where it starts.
    let e = err(&replace_line(&good, 18, "\"hello"), "s.TextGrid");
    assert_eq!(e.line, Some(18), "{e}");
    assert!(e.reason.contains("missing '\"'"), "{e}");
    // Cut short: the last line, and what was expected.
    let cut: String = good.lines().take(30).collect::<Vec<_>>().join("\n");
    let e = err(&cut, "cut.TextGrid");
    assert_eq!(e.line, Some(30), "{e}");
    assert!(e.reason.contains("the file ends where"), "{e}");
    // A Praat file of another class.
    let e = err(
        "File type = \"ooTextFile\"\nObject class = \"Pitch 1\"\n",
        "p.Pitch",
    );
    assert_eq!(e.line, Some(2));
    // Binary Praat files.
    let e = parse(
        b"ooBinaryFile\x08TextGrid\x00\x01",
        "b.TextGrid",
        &ParseOptions::default(),
    )
    .unwrap_err();
    assert!(e.reason.contains("binary"), "{e}");
}

#[test]
fn htk_non_number_and_reversed_times() {
    let e = err(
        "0 1000000 sil\n1000000 1800000 HH\n1800000 2x00000 AH0\n",
        "a.lab",
    );
    assert_eq!(e.line, Some(3));
    assert!(e.reason.contains("\"2x00000\""), "{e}");
    assert_eq!(e.to_string(), format!("a.lab:3: {}", e.reason));
    let e = err("0 1000000 sil\n1800000 1000000 HH\n", "b.lab");
    assert_eq!(e.line, Some(2));
    assert!(e.reason.contains("before start"), "{e}");
    let e = err("#!MLF!#\n\"*/a.lab\"\n0 100000 sil\n", "c.mlf");
    assert_eq!(e.line, Some(2));
    assert!(e.reason.contains("not ended"), "{e}");
    let e = err("#!MLF!#\n\"*/a.lab\"\nsil\nhh\n.\n", "d.mlf");
    assert_eq!(e.line, Some(3));
}

#[test]
fn empty_and_unrecognised() {
    for text in ["", "   \n\n \t\n"] {
        let e = err(text, "empty.lab");
        assert_eq!(e.line, None);
        assert_eq!(e.to_string(), "empty.lab: the file is empty");
    }
    let e = err("Dear diary,\ntoday I recorded myself.\n", "notes.txt");
    assert_eq!(e.line, None);
    assert!(
        e.reason.starts_with("could not recognise the transcription format of notes.txt (tried: TextGrid, chronological TextGrid, HTK MLF"),
        "{e}"
    );
    assert!(e.reason.ends_with("); use --format"), "{e}");
    let e = err("{\"hello\": 1}", "x.json");
    assert!(e.reason.contains("could not recognise"), "{e}");
}

#[test]
fn validation_errors_name_lines() {
    // End before start (Audacity).
    let e = err("0.1\t0.3\ta\n0.5\t0.4\tb\n", "a.txt");
    assert_eq!(e.line, Some(2));
    assert!(
        e.reason.contains("ends at 0.4 s, before its start 0.5 s"),
        "{e}"
    );
    // A start before the previous start (seconds lab).
    let e = err("0.0 0.2 a\n0.2 0.4 b\n0.1 0.5 c\n", "w.lab");
    assert_eq!(e.line, Some(3));
    assert!(
        e.reason
            .contains("before the previous segment's start 0.2 s (line 2)"),
        "{e}"
    );
    // Festival end times going backwards.
    let e = err("signal x\n#\n0.2 121 a\n0.1 121 b\n", "f.lab");
    assert_eq!(e.line, Some(4));
    // Overlaps and gaps are fine.
    let t = parse_str("0.0 0.3 a\n0.2 0.4 b\n0.6 0.7 c\n", "ok.lab").unwrap();
    assert_eq!(t.tiers[0].segments.len(), 3);
}

#[test]
fn json_and_toml_errors_name_lines() {
    let e = err("{\n  \"phones\": [\n    {\"start\": 0.0, \"end\": 0.1, \"phone\": \"a\"}\n    {\"start\": 0.1}\n  ]\n}\n", "n.json");
    assert_eq!(e.line, Some(4));
    assert!(e.reason.contains("expected ',' or ']'"), "{e}");
    let e = err("{\"phones\": [\n {\"start\": 0.0, \"end\": 0.1, \"phone\": \"a\"},\n {\"start\": 0.1, \"phone\": \"b\"}\n]}", "n.json");
    assert_eq!(e.line, Some(3));
    assert!(e.reason.contains("\"end\""), "{e}");
    let e = err(
        "{\"phones\": [{\"start\": 0.3, \"end\": 0.1, \"phone\": \"a\"}]}",
        "r.json",
    );
    assert!(e.reason.contains("before its start"), "{e}");
    let e = err(
        "[[phones]]\nstart = 0.0\nend = \"soon\"\nphone = \"a\"\n",
        "n.toml",
    );
    assert_eq!(e.line, Some(3), "{e}");
    let e = err("[[phones]]\nstart = 0.0\nend = 0.1\n", "n.toml");
    assert_eq!(e.line, Some(1), "{e}");
    assert!(e.reason.contains("\"phone\""), "{e}");
    let e = err(
        "{\"mouthCues\": [{\"start\": 0.0, \"end\": 0.1}]}",
        "r.json",
    );
    assert!(e.reason.contains("\"value\""), "{e}");
    let e = err(
        "{\"b\":0.0,\"d\":1.0,\"t\":\"x\",\"w\":[{\"b\":0.0,\"d\":-0.1,\"t\":\"x\"}]}",
        "p.json",
    );
    assert!(e.reason.contains("negative"), "{e}");
}

#[test]
fn lipsync_format_errors() {
    let good = String::from_utf8(data("hello.pgo")).unwrap();
    let e = err(&replace_line(&good, 15, "\t\t\t\tfour E"), "h.pgo");
    assert_eq!(e.line, Some(15));
    let cut: String = good.lines().take(16).collect::<Vec<_>>().join("\n");
    let e = err(&cut, "h.pgo");
    assert_eq!(e.line, Some(16));
    assert!(
        e.reason.contains("the file ends where a phoneme line"),
        "{e}"
    );
    let e = err("MohoSwitch1\n1 rest\nthree E\n", "h.dat");
    assert_eq!(e.line, Some(3));
    let e = err("MohoSwitch1\n5 rest\n3 E\n", "h.dat");
    assert_eq!(e.line, Some(3));
    let e = err("0.00\tX\n0.1O\tB\n", "r.tsv");
    assert_eq!(e.line, Some(2), "{e}");
    assert!(e.reason.contains("\"0.1O\""), "{e}");
    // Forcing a format that does not fit gives that format's error.
    let opts = ParseOptions {
        format: Some(Format::HtkLab),
        ..Default::default()
    };
    let e = parse(b"0.00\tX\n", "r.tsv", &opts).unwrap_err();
    assert_eq!(e.line, Some(1));
    let e = err("<rhubarbResult><mouthCues>\n<mouthCue start=\"0.1\">X</mouthCue>\n</mouthCues></rhubarbResult>", "r.xml");
    assert_eq!(e.line, Some(2));
    assert!(e.reason.contains("end="), "{e}");
}
