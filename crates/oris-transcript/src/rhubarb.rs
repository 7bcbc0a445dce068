//! Rhubarb Lip Sync output, all three of its formats, each giving one
//! `mouth_shapes` tier (Rhubarb's shapes `A`-`H` and `X`, or whatever names
//! it was told to use):
//!
//! * TSV: `start<TAB>shape` per line; each shape lasts until the next line's
//!   start, the last one (normally the closing `X`) is zero-length;
//! * JSON: `{"metadata": {...}, "mouthCues": [{"start", "end", "value"}]}`;
//! * XML: `<mouthCue start="0.00" end="0.05">X</mouthCue>` elements.

use crate::json::parse_all;
use crate::text::{data_lines, parse_num};
use crate::{Cx, Format, Res, Segment, Tier, TierKind, Transcript};

fn one_tier(format: Format, segments: Vec<Segment>) -> Transcript {
    let mut t = Transcript::new(format);
    t.tiers.push(Tier {
        name: "mouth_shapes".into(),
        kind: TierKind::MouthShapes,
        segments,
    });
    t
}

pub(crate) fn parse_tsv(text: &str, cx: &Cx) -> Res<Transcript> {
    let mut segs: Vec<Segment> = Vec::new();
    for (n, l) in data_lines(text) {
        // Yarn Spinner's .lipsync files start with the audio's hash
        if l.starts_with("audio:") {
            continue;
        }
        let mut f = l.split_whitespace();
        let raw = f.next().unwrap_or("");
        let start = parse_num(raw).ok_or_else(|| {
            cx.err(
                n,
                format!("expected a start time in seconds, found {raw:?}"),
            )
        })?;
        let shape = f
            .next()
            .ok_or_else(|| cx.err(n, "expected \"start<TAB>shape\", this line has no shape"))?;
        if let Some(prev) = segs.last_mut() {
            if start < prev.start {
                return Err(cx.err(
                    n,
                    format!(
                        "start {start} s comes before the previous line's start {} s",
                        prev.start
                    ),
                ));
            }
            prev.end = start;
        }
        segs.push(Segment {
            start,
            end: start,
            label: shape.to_string(),
            line: n,
        });
    }
    Ok(one_tier(Format::RhubarbTsv, segs))
}

pub(crate) fn parse_json(text: &str, cx: &Cx) -> Res<Transcript> {
    let values = parse_all(text).map_err(|(line, reason)| cx.err(line, reason))?;
    let root = &values[0];
    let cues = root
        .get("mouthCues")
        .ok_or_else(|| cx.err(root.line, "no \"mouthCues\" array"))?;
    let cues = cues
        .as_arr()
        .ok_or_else(|| cx.err(cues.line, "\"mouthCues\" should be an array"))?;
    let mut segs = Vec::new();
    for c in cues {
        let start = c.num("start", cx)?;
        let end = c.num("end", cx)?;
        let value = c.string("value", cx)?;
        segs.push(Segment {
            start,
            end,
            label: value,
            line: c.get("value").map_or(c.line, |v| v.line),
        });
    }
    Ok(one_tier(Format::RhubarbJson, segs))
}

fn unescape(s: &str) -> String {
    s.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&apos;", "'")
        .replace("&amp;", "&")
}

fn attr(tag: &str, name: &str) -> Option<String> {
    let mut rest = tag;
    while let Some(i) = rest.find(name) {
        let before_ok = i == 0 || rest[..i].ends_with(char::is_whitespace);
        let after = rest[i + name.len()..].trim_start();
        if before_ok {
            if let Some(v) = after.strip_prefix('=') {
                let v = v.trim_start();
                let q = v.chars().next()?;
                if q == '"' || q == '\'' {
                    let body = &v[1..];
                    return body.find(q).map(|j| unescape(&body[..j]));
                }
            }
        }
        rest = &rest[i + name.len()..];
    }
    None
}

pub(crate) fn parse_xml(text: &str, cx: &Cx) -> Res<Transcript> {
    let (mut counted, mut counted_line) = (0usize, 1usize);
    let mut segs = Vec::new();
    let mut pos = 0;
    while let Some(i) = text[pos..].find("<mouthCue") {
        let at = pos + i;
        let after = &text[at + "<mouthCue".len()..];
        pos = at + "<mouthCue".len();
        if !after.starts_with(|c: char| c.is_whitespace() || c == '>') {
            continue; // <mouthCues>
        }
        counted_line += text[counted..at].matches('\n').count();
        counted = at;
        let line = counted_line;
        let close = after
            .find('>')
            .ok_or_else(|| cx.err(line, "a <mouthCue> tag is not closed"))?;
        let tag = &after[..close];
        let num = |name: &str| -> Res<f64> {
            let raw = attr(tag, name)
                .ok_or_else(|| cx.err(line, format!("a <mouthCue> has no {name}=\"...\"")))?;
            parse_num(&raw)
                .ok_or_else(|| cx.err(line, format!("{name}=\"{raw}\" is not a time in seconds")))
        };
        let (start, end) = (num("start")?, num("end")?);
        let body = &after[close + 1..];
        let stop = body
            .find("</mouthCue>")
            .ok_or_else(|| cx.err(line, "a <mouthCue> has no </mouthCue>"))?;
        segs.push(Segment {
            start,
            end,
            label: unescape(body[..stop].trim()),
            line,
        });
    }
    if segs.is_empty() {
        return Err(cx.err_nl("no <mouthCue> elements found"));
    }
    Ok(one_tier(Format::RhubarbXml, segs))
}
