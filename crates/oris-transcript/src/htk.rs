//! HTK / HTS label files (`start end label [score] [aux_label [aux_score]]`,
//! times in 100 ns units), HTK master label files (`#!MLF!#`), and the `.lab`
//! writer.
//!
//! An auxiliary label (the word, in multi-level alignments) starts a word
//! that lasts until the next auxiliary label; such files give a `phones` and a
//! `words` tier. HTS full-context labels (`a^b-c+d=e@...`) give a `phones`
//! tier of the centre phones and a `full_context` tier of the whole labels.

use crate::text::{choose_entry, data_lines, lines, parse_int, parse_num};
use crate::{Cx, Format, Res, Segment, Tier, TierKind, Transcript};

/// Split on whitespace, keeping `"quoted strings"` (with `\"` and `\\`
/// escapes) together and unquoted.
pub(crate) fn fields(line: &str) -> Result<Vec<String>, String> {
    let mut out = Vec::new();
    let mut chars = line.chars().peekable();
    loop {
        while chars.peek().is_some_and(|c| c.is_whitespace()) {
            chars.next();
        }
        let Some(&c) = chars.peek() else { break };
        let mut f = String::new();
        if c == '"' {
            chars.next();
            loop {
                match chars.next() {
                    None => return Err("a quoted label is not closed".into()),
                    Some('"') => break,
                    Some('\\') => match chars.next() {
                        Some(e) => f.push(e),
                        None => return Err("a quoted label is not closed".into()),
                    },
                    Some(ch) => f.push(ch),
                }
            }
        } else {
            while let Some(&ch) = chars.peek() {
                if ch.is_whitespace() {
                    break;
                }
                f.push(ch);
                chars.next();
            }
        }
        out.push(f);
    }
    Ok(out)
}

/// The centre phone of an HTS full-context label `p1^p2-p3+p4=p5...`.
fn hts_centre(label: &str) -> Option<&str> {
    let caret = label.find('^')?;
    let rest = &label[caret + 1..];
    let minus = rest.find('-')?;
    let after = &rest[minus + 1..];
    let plus = after.find('+')?;
    let tail = &after[plus + 1..];
    tail.contains('=').then_some(&after[..plus])
}

struct Line {
    start: f64,
    end: f64,
    label: String,
    aux: Option<String>,
    line: usize,
}

fn parse_line(cx: &Cx, n: usize, l: &str) -> Res<Line> {
    let f = fields(l).map_err(|e| cx.err(n, e))?;
    let time = |i: usize, what: &str| -> Res<f64> {
        let raw = f.get(i).ok_or_else(|| {
            cx.err(
                n,
                format!("expected \"start end label\", this line has no {what} time"),
            )
        })?;
        let v = parse_int(raw).ok_or_else(|| {
            cx.err(
                n,
                format!("expected the {what} time in 100 ns units (a whole number), found {raw:?}"),
            )
        })?;
        Ok(v as f64 / 1e7)
    };
    let start = time(0, "start")?;
    let end = time(1, "end")?;
    if end < start {
        return Err(cx.err(
            n,
            format!("end time {end} s is before start time {start} s"),
        ));
    }
    let label = f
        .get(2)
        .cloned()
        .ok_or_else(|| cx.err(n, "expected \"start end label\", this line has no label"))?;
    let mut rest = &f[3..];
    if rest.first().is_some_and(|s| parse_num(s).is_some()) {
        rest = &rest[1..]; // score
    }
    Ok(Line {
        start,
        end,
        label,
        aux: rest.first().cloned(),
        line: n,
    })
}

fn build(cx: &Cx, body: &[(usize, &str)], format: Format) -> Res<Transcript> {
    let mut rows = Vec::new();
    for &(n, l) in body {
        if l == "///" {
            break; // alternative transcriptions follow: keep the first
        }
        rows.push(parse_line(cx, n, l)?);
    }
    let mut t = Transcript::new(format);
    let hts = !rows.is_empty() && rows.iter().all(|r| hts_centre(&r.label).is_some());
    let has_aux = rows.iter().any(|r| r.aux.is_some());
    let seg = |r: &Line, label: &str| Segment {
        start: r.start,
        end: r.end,
        label: label.to_string(),
        line: r.line,
    };
    if hts {
        let mut phones = Tier::new("phones", TierKind::Phones);
        let mut full = Tier::new("full_context", TierKind::Unknown);
        for r in &rows {
            phones
                .segments
                .push(seg(r, hts_centre(&r.label).unwrap_or(&r.label)));
            full.segments.push(seg(r, &r.label));
        }
        t.tiers = vec![phones, full];
    } else if has_aux {
        let mut phones = Tier::new("phones", TierKind::Phones);
        let mut words = Tier::new("words", TierKind::Words);
        for r in &rows {
            phones.segments.push(seg(r, &r.label));
            if let Some(w) = &r.aux {
                words.segments.push(seg(r, w));
            } else if let Some(last) = words.segments.last_mut() {
                last.end = last.end.max(r.end);
            }
        }
        t.tiers = vec![phones, words];
    } else {
        let mut tier = Tier::new("labels", TierKind::Unknown);
        tier.segments = rows.iter().map(|r| seg(r, &r.label)).collect();
        t.tiers = vec![tier];
    }
    Ok(t)
}

/// A single `.lab` file.
pub(crate) fn parse_lab(text: &str, cx: &Cx) -> Res<Transcript> {
    build(cx, &data_lines(text), Format::HtkLab)
}

/// An MLF block: its name, the line of the name, its lines.
type Block<'a> = (String, (usize, Vec<(usize, &'a str)>));

/// `#!MLF!#` followed by `"*/name.lab"` blocks each ending in `.`; the first
/// block (or the one named by `ParseOptions::entry`) is read.
pub(crate) fn parse_mlf(text: &str, cx: &Cx) -> Res<Transcript> {
    let all = data_lines(text);
    let mut it = all.iter();
    match it.next() {
        Some((_, h)) if *h == "#!MLF!#" => {}
        Some((n, h)) => {
            return Err(cx.err(*n, format!("an MLF must start with #!MLF!#, found {h:?}")))
        }
        None => return Err(cx.err_nl("the file is empty")),
    }
    let mut blocks: Vec<Block> = Vec::new();
    let mut current: Option<Block> = None;
    for &(n, l) in it {
        match &mut current {
            None => {
                if !l.starts_with('"') {
                    return Err(cx.err(
                        n,
                        format!(
                            "expected a quoted label file name such as \"*/name.lab\", found {l:?}"
                        ),
                    ));
                }
                let f = fields(l).map_err(|e| cx.err(n, e))?;
                let name = f.first().cloned().unwrap_or_default();
                if f.len() > 1 {
                    continue; // `"pattern" -> dir` / `=> dir`: a search rule, not a block
                }
                current = Some((name, (n, Vec::new())));
            }
            Some((_, (_, body))) => {
                if l == "." {
                    blocks.extend(current.take());
                } else {
                    body.push((n, l));
                }
            }
        }
    }
    if let Some((name, (n, _))) = current {
        return Err(cx.err(
            n,
            format!("the MLF entry {name:?} is not ended by a line \".\""),
        ));
    }
    let (_, (_, body)) = choose_entry(cx, "MLF entry", blocks)?;
    for &(n, l) in &body {
        let first = l.split_whitespace().next().unwrap_or("");
        if l != "///" && parse_int(first).is_none() {
            return Err(cx.err(n, format!("this MLF entry has labels without times ({l:?}); only time-aligned entries can be read")));
        }
    }
    build(cx, &body, Format::HtkMlf)
}

fn quote_label(s: &str) -> String {
    let plain = !s.is_empty()
        && !s.contains(char::is_whitespace)
        && !s.starts_with(['"', '\''])
        && s != "///"
        && s != ".";
    if plain {
        s.to_string()
    } else {
        format!("\"{}\"", s.replace('\\', "\\\\").replace('"', "\\\""))
    }
}

/// An HTK `.lab` file of one tier: `start end label` per line, times rounded
/// to whole 100 ns units; empty labels or labels with spaces are quoted.
pub fn write_htk_lab(tier: &crate::Tier) -> String {
    let mut o = String::new();
    for s in &tier.segments {
        let a = (s.start * 1e7).round() as i64;
        let b = (s.end * 1e7).round() as i64;
        o.push_str(&format!("{a} {b} {}\n", quote_label(&s.label)));
    }
    o
}

/// Does this text look like an HTK label file (for detection)? The first
/// data line is `int int label ...`.
pub(crate) fn first_row_ints(text: &str) -> Option<Vec<(i64, i64)>> {
    let mut rows = Vec::new();
    for (_, l) in lines(text)
        .into_iter()
        .map(|(n, l)| (n, l.trim()))
        .filter(|(_, l)| !l.is_empty())
        .take(50)
    {
        let f: Vec<&str> = l.split_whitespace().collect();
        if f.len() < 3 {
            break;
        }
        match (parse_int(f[0]), parse_int(f[1])) {
            (Some(a), Some(b)) => rows.push((a, b)),
            _ => break,
        }
    }
    (!rows.is_empty()).then_some(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quoted_fields() {
        assert_eq!(
            fields(r#"0 10 "a b" 3"#).unwrap(),
            vec!["0", "10", "a b", "3"]
        );
        assert_eq!(fields(r#"0 10 "" "#).unwrap(), vec!["0", "10", ""]);
        assert!(fields(r#"0 1 "abc"#).is_err());
        assert_eq!(hts_centre("xx^sil-hh+ax=l@1_2/A:0"), Some("hh"));
        assert_eq!(hts_centre("sil"), None);
    }
}
