//! Praat TextGrid: long and short text forms, the chronological form, and the
//! long-form writer.
//!
//! Praat's text reader sees a file as a flat sequence of numbers, quoted
//! strings (`""` inside is a quote) and `<flags>`; everything else (`xmin =`,
//! `item [1]:`, `! comments`) is noise. The long and short forms are the same
//! token sequence, so one reader takes both.

use crate::text::{fmt_time, kind_from_name};
use crate::{Cx, Format, Res, Segment, Tier, Transcript};

#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Tok {
    Num(f64),
    Str(String),
    Flag(String),
}

#[derive(Debug, Clone)]
pub(crate) struct Token {
    pub tok: Tok,
    pub line: usize,
}

/// Split Praat text into tokens; `Err((line, reason))` for an unterminated
/// string or flag, or a malformed number.
pub(crate) fn tokenize(text: &str) -> Result<Vec<Token>, (usize, String)> {
    let chars: Vec<char> = text.chars().collect();
    let mut out = Vec::new();
    let (mut i, mut line) = (0usize, 1usize);
    let mut first_multiline: Option<usize> = None;
    let newline = |chars: &[char], i: &mut usize, line: &mut usize| {
        if chars[*i] == '\r' && chars.get(*i + 1) == Some(&'\n') {
            *i += 1;
        }
        *line += 1;
        *i += 1;
    };
    while i < chars.len() {
        let c = chars[i];
        match c {
            '\n' | '\r' => newline(&chars, &mut i, &mut line),
            '!' => {
                while i < chars.len() && chars[i] != '\n' && chars[i] != '\r' {
                    i += 1;
                }
            }
            '"' => {
                let start_line = line;
                let mut s = String::new();
                i += 1;
                loop {
                    match chars.get(i) {
                        None => {
                            return Err(match first_multiline {
                                Some(m) if m < start_line => (
                                    m,
                                    "a string starting here runs over several lines and the \
                                     quotes never balance (missing '\"'?)"
                                        .into(),
                                ),
                                _ => (
                                    start_line,
                                    "a string starting here never ends (missing '\"')".into(),
                                ),
                            })
                        }
                        Some('"') if chars.get(i + 1) == Some(&'"') => {
                            s.push('"');
                            i += 2;
                        }
                        Some('"') => {
                            i += 1;
                            break;
                        }
                        Some('\r') | Some('\n') => {
                            s.push('\n');
                            newline(&chars, &mut i, &mut line);
                        }
                        Some(&ch) => {
                            s.push(ch);
                            i += 1;
                        }
                    }
                }
                if line != start_line && first_multiline.is_none() {
                    first_multiline = Some(start_line);
                }
                out.push(Token {
                    tok: Tok::Str(s),
                    line: start_line,
                });
            }
            '<' => {
                let mut s = String::new();
                i += 1;
                loop {
                    match chars.get(i) {
                        None | Some('\n') | Some('\r') => {
                            return Err((line, "a <flag> is not closed with '>'".into()))
                        }
                        Some('>') => {
                            i += 1;
                            break;
                        }
                        Some(&ch) => {
                            s.push(ch);
                            i += 1;
                        }
                    }
                }
                out.push(Token {
                    tok: Tok::Flag(s),
                    line,
                });
            }
            '[' => {
                // `item [1]:` — an index, not data.
                while i < chars.len() && chars[i] != ']' && chars[i] != '\n' && chars[i] != '\r' {
                    i += 1;
                }
                if i < chars.len() && chars[i] == ']' {
                    i += 1;
                }
            }
            c if c.is_ascii_digit() || c == '-' || c == '+' || c == '.' => {
                let start = i;
                let mut j = i;
                if chars[j] == '-' || chars[j] == '+' {
                    j += 1;
                }
                let digits_from = j;
                while j < chars.len() && chars[j].is_ascii_digit() {
                    j += 1;
                }
                if j < chars.len() && chars[j] == '.' {
                    j += 1;
                    while j < chars.len() && chars[j].is_ascii_digit() {
                        j += 1;
                    }
                }
                let mantissa: String = chars[digits_from..j].iter().collect();
                if !mantissa.chars().any(|c| c.is_ascii_digit()) {
                    // A lone '-', '+' or '.': punctuation.
                    i = start + 1;
                    continue;
                }
                if j < chars.len() && (chars[j] == 'e' || chars[j] == 'E') {
                    let mut k = j + 1;
                    if k < chars.len() && (chars[k] == '-' || chars[k] == '+') {
                        k += 1;
                    }
                    if k < chars.len() && chars[k].is_ascii_digit() {
                        while k < chars.len() && chars[k].is_ascii_digit() {
                            k += 1;
                        }
                        j = k;
                    }
                }
                let raw: String = chars[start..j].iter().collect();
                match raw.parse::<f64>() {
                    Ok(v) if v.is_finite() => out.push(Token {
                        tok: Tok::Num(v),
                        line,
                    }),
                    _ => return Err((line, format!("{raw:?} is not a usable number"))),
                }
                i = j;
            }
            c if c.is_alphabetic() || c == '_' => {
                while i < chars.len() && (chars[i].is_alphanumeric() || chars[i] == '_') {
                    i += 1;
                }
            }
            _ => i += 1,
        }
    }
    Ok(out)
}

/// Token cursor with error messages naming what was expected.
struct Reader<'a> {
    toks: &'a [Token],
    i: usize,
    cx: &'a Cx<'a>,
    last_line: usize,
}

impl<'a> Reader<'a> {
    fn new(toks: &'a [Token], cx: &'a Cx<'a>, last_line: usize) -> Self {
        Reader {
            toks,
            i: 0,
            cx,
            last_line,
        }
    }

    fn next(&mut self, what: &str) -> Res<&'a Token> {
        match self.toks.get(self.i) {
            Some(t) => {
                self.i += 1;
                Ok(t)
            }
            None => Err(self.cx.err(
                self.last_line,
                format!("the file ends where {what} was expected"),
            )),
        }
    }

    fn at_end(&self) -> bool {
        self.i >= self.toks.len()
    }

    fn peek(&self) -> Option<&'a Token> {
        self.toks.get(self.i)
    }

    fn num(&mut self, what: &str) -> Res<(f64, usize)> {
        let t = self.next(what)?;
        match &t.tok {
            Tok::Num(v) => Ok((*v, t.line)),
            other => Err(self.cx.err(
                t.line,
                format!("expected {what} (a number), found {}", describe(other)),
            )),
        }
    }

    fn string(&mut self, what: &str) -> Res<(String, usize)> {
        let t = self.next(what)?;
        match &t.tok {
            Tok::Str(s) => Ok((s.clone(), t.line)),
            other => Err(self.cx.err(
                t.line,
                format!(
                    "expected {what} (a quoted string), found {}",
                    describe(other)
                ),
            )),
        }
    }

    fn count(&mut self, what: &str) -> Res<usize> {
        let (v, line) = self.num(what)?;
        if v < 0.0 || v.fract() != 0.0 || v > 1e9 {
            return Err(self
                .cx
                .err(line, format!("{what} must be a whole number, found {v}")));
        }
        Ok(v as usize)
    }
}

fn describe(t: &Tok) -> String {
    match t {
        Tok::Num(v) => format!("the number {v}"),
        Tok::Str(s) => format!("the string {s:?}"),
        Tok::Flag(s) => format!("the flag <{s}>"),
    }
}

fn tokens(text: &str, cx: &Cx) -> Res<(Vec<Token>, usize)> {
    let toks = tokenize(text).map_err(|(line, reason)| cx.err(line, reason))?;
    let last_line = crate::text::lines(text).len().max(1);
    Ok((toks, last_line))
}

/// On an error, point at a string that runs over several lines: a missing
/// quote shifts every later token.
fn with_hint(toks: &[Token], r: Res<Transcript>) -> Res<Transcript> {
    r.map_err(|mut e| {
        let multi = toks
            .iter()
            .find(|t| matches!(&t.tok, Tok::Str(s) if s.contains('\n')));
        if let Some(t) = multi {
            if e.line.is_some_and(|l| l > t.line) {
                e.reason.push_str(&format!(
                    " (the string starting at line {} runs over several lines: is a '\"' missing?)",
                    t.line
                ));
            }
        }
        e
    })
}

/// The long or short text form (`File type = "ooTextFile"`).
pub(crate) fn parse_full(text: &str, cx: &Cx) -> Res<Transcript> {
    let (toks, last_line) = tokens(text, cx)?;
    with_hint(&toks, full(&toks, last_line, cx))
}

fn full(toks: &[Token], last_line: usize, cx: &Cx) -> Res<Transcript> {
    let mut r = Reader::new(toks, cx, last_line);
    let (file_type, line) = r.string("the file type \"ooTextFile\"")?;
    if !file_type.starts_with("ooTextFile") {
        return Err(cx.err(
            line,
            format!("file type is {file_type:?}, not \"ooTextFile\""),
        ));
    }
    let (class, line) = r.string("the object class \"TextGrid\"")?;
    if class != "TextGrid" {
        return Err(cx.err(
            line,
            format!("this Praat file holds a {class:?}, not a TextGrid"),
        ));
    }
    let (xmin, _) = r.num("the TextGrid's xmin")?;
    let (xmax, line) = r.num("the TextGrid's xmax")?;
    if xmax < xmin {
        return Err(cx.err(
            line,
            format!("the TextGrid's xmax {xmax} is less than its xmin {xmin}"),
        ));
    }
    let mut transcript = Transcript::new(Format::TextGrid);
    if let Some(Token {
        tok: Tok::Flag(flag),
        line,
    }) = r.peek()
    {
        r.i += 1;
        match flag.as_str() {
            "exists" => {}
            "absent" => return Ok(transcript),
            other => {
                return Err(cx.err(
                    *line,
                    format!("expected <exists> or <absent>, found <{other}>"),
                ))
            }
        }
    }
    let n_tiers = r.count("the number of tiers")?;
    for t in 1..=n_tiers {
        let (class, class_line) = r.string(&format!("the class of tier {t}"))?;
        let (name, _) = r.string(&format!("the name of tier {t}"))?;
        let (txmin, _) = r.num(&format!("the xmin of tier {name:?}"))?;
        let (txmax, line) = r.num(&format!("the xmax of tier {name:?}"))?;
        if txmax < txmin {
            return Err(cx.err(
                line,
                format!("tier {name:?}: xmax {txmax} is less than xmin {txmin}"),
            ));
        }
        let n = r.count(&format!("the number of items in tier {name:?}"))?;
        let mut tier = Tier::new(name.clone(), kind_from_name(&name));
        match class.as_str() {
            "IntervalTier" => {
                for k in 1..=n {
                    let what =
                        |field: &str| format!("the {field} of interval {k} of tier {name:?}");
                    let (a, _) = r.num(&what("xmin"))?;
                    let (b, bline) = r.num(&what("xmax"))?;
                    if b < a {
                        return Err(cx.err(
                            bline,
                            format!(
                                "interval {k} of tier {name:?}: xmax {b} is less than xmin {a}"
                            ),
                        ));
                    }
                    let (label, line) = r.string(&what("text"))?;
                    tier.segments.push(Segment {
                        start: a,
                        end: b,
                        label,
                        line,
                    });
                }
            }
            "TextTier" | "PointTier" => {
                for k in 1..=n {
                    let (time, _) = r.num(&format!("the time of point {k} of tier {name:?}"))?;
                    let (label, line) =
                        r.string(&format!("the mark of point {k} of tier {name:?}"))?;
                    tier.segments.push(Segment {
                        start: time,
                        end: time,
                        label,
                        line,
                    });
                }
            }
            other => {
                return Err(cx.err(
                    class_line,
                    format!(
                        "unknown tier class {other:?} (expected \"IntervalTier\" or \"TextTier\")"
                    ),
                ))
            }
        }
        transcript.tiers.push(tier);
    }
    // more after the last tier: a tier or interval count that is too small, whose
    // intervals would be dropped without a word
    if let Some(t) = r.peek() {
        return Err(cx.err(
            t.line,
            format!(
                "the file goes on past the end of the {n_tiers} tier{} it announces (is a count of tiers, intervals or points too small?)",
                if n_tiers == 1 { "" } else { "s" }
            ),
        ));
    }
    Ok(transcript)
}

/// `"Praat chronological TextGrid text file"`: tier declarations, then
/// entries `tier_number xmin xmax "text"` (or `tier_number time "mark"`).
pub(crate) fn parse_chronological(text: &str, cx: &Cx) -> Res<Transcript> {
    let (toks, last_line) = tokens(text, cx)?;
    with_hint(&toks, chronological(&toks, last_line, cx))
}

fn chronological(toks: &[Token], last_line: usize, cx: &Cx) -> Res<Transcript> {
    let mut r = Reader::new(toks, cx, last_line);
    let (head, line) = r.string("the header \"Praat chronological TextGrid text file\"")?;
    if !head.starts_with("Praat chronological TextGrid") {
        return Err(cx.err(
            line,
            format!("header is {head:?}, not a chronological TextGrid"),
        ));
    }
    let (xmin, _) = r.num("the TextGrid's xmin")?;
    let (xmax, line) = r.num("the TextGrid's xmax")?;
    if xmax < xmin {
        return Err(cx.err(
            line,
            format!("the TextGrid's xmax {xmax} is less than its xmin {xmin}"),
        ));
    }
    let n_tiers = r.count("the number of tiers")?;
    let mut transcript = Transcript::new(Format::TextGridChronological);
    let mut points = Vec::new();
    for t in 1..=n_tiers {
        let (class, class_line) = r.string(&format!("the class of tier {t}"))?;
        let (name, _) = r.string(&format!("the name of tier {t}"))?;
        r.num(&format!("the xmin of tier {name:?}"))?;
        r.num(&format!("the xmax of tier {name:?}"))?;
        let is_points = match class.as_str() {
            "IntervalTier" => false,
            "TextTier" | "PointTier" => true,
            other => return Err(cx.err(class_line, format!("unknown tier class {other:?}"))),
        };
        points.push(is_points);
        transcript
            .tiers
            .push(Tier::new(name.clone(), kind_from_name(&name)));
    }
    while !r.at_end() {
        let (tnum, tline) = r.num("a tier number")?;
        if tnum.fract() != 0.0 || tnum < 1.0 || tnum > n_tiers as f64 {
            return Err(cx.err(
                tline,
                format!("tier number {tnum} is not between 1 and {n_tiers}"),
            ));
        }
        let idx = tnum as usize - 1;
        let (a, _) = r.num("a start time")?;
        let b = if points[idx] {
            a
        } else {
            let (b, bline) = r.num("an end time")?;
            if b < a {
                return Err(cx.err(bline, format!("xmax {b} is less than xmin {a}")));
            }
            b
        };
        let (label, line) = r.string("a label")?;
        transcript.tiers[idx].segments.push(Segment {
            start: a,
            end: b,
            label,
            line,
        });
    }
    Ok(transcript)
}

fn quote(s: &str) -> String {
    format!("\"{}\"", s.replace('"', "\"\""))
}

/// Praat long text form. Tiers whose segments are all points become
/// TextTiers; the others IntervalTiers, where Praat's rule that intervals tile
/// the whole time domain is met by adding `""` intervals in gaps (before,
/// between, after) and by cutting an interval short where the next one starts
/// inside it. Times are written exactly, so reading back gives the same
/// segments (plus any filler intervals).
pub fn write_textgrid(t: &Transcript) -> String {
    let (xmin, xmax) = t.span().map(|(a, b)| (a.min(0.0), b)).unwrap_or((0.0, 0.0));
    let mut o = String::new();
    o.push_str("File type = \"ooTextFile\"\nObject class = \"TextGrid\"\n\n");
    o.push_str(&format!(
        "xmin = {}\nxmax = {}\n",
        fmt_time(xmin),
        fmt_time(xmax)
    ));
    if t.tiers.is_empty() {
        o.push_str("tiers? <absent>\n");
        return o;
    }
    o.push_str(&format!(
        "tiers? <exists>\nsize = {}\nitem []:\n",
        t.tiers.len()
    ));
    for (i, tier) in t.tiers.iter().enumerate() {
        o.push_str(&format!("    item [{}]:\n", i + 1));
        let points = tier.is_points();
        let class = if points { "TextTier" } else { "IntervalTier" };
        o.push_str(&format!(
            "        class = \"{class}\"\n        name = {}\n",
            quote(&tier.name)
        ));
        o.push_str(&format!(
            "        xmin = {}\n        xmax = {}\n",
            fmt_time(xmin),
            fmt_time(xmax)
        ));
        if points {
            o.push_str(&format!("        points: size = {}\n", tier.segments.len()));
            for (k, s) in tier.segments.iter().enumerate() {
                o.push_str(&format!(
                    "        points [{}]:\n            number = {}\n            mark = {}\n",
                    k + 1,
                    fmt_time(s.start),
                    quote(&s.label)
                ));
            }
            continue;
        }
        let intervals = tile(&tier.segments, xmin, xmax);
        o.push_str(&format!("        intervals: size = {}\n", intervals.len()));
        for (k, (a, b, label)) in intervals.iter().enumerate() {
            o.push_str(&format!(
                "        intervals [{}]:\n            xmin = {}\n            xmax = {}\n            text = {}\n",
                k + 1,
                fmt_time(*a),
                fmt_time(*b),
                quote(label)
            ));
        }
    }
    o
}

/// Intervals covering `[xmin, xmax]` exactly, from possibly gapped/overlapping
/// segments; zero-length segments cannot be Praat intervals and are dropped.
fn tile(segs: &[Segment], xmin: f64, xmax: f64) -> Vec<(f64, f64, &str)> {
    let mut out: Vec<(f64, f64, &str)> = Vec::new();
    let mut t = xmin;
    for (i, s) in segs.iter().enumerate() {
        let next_start = segs.get(i + 1).map(|n| n.start).unwrap_or(f64::INFINITY);
        let start = s.start.max(t);
        let end = s.end.min(next_start);
        if end <= start {
            continue;
        }
        if start > t {
            out.push((t, start, ""));
        }
        out.push((start, end, &s.label));
        t = end;
    }
    if t < xmax || out.is_empty() {
        out.push((t, xmax.max(t), ""));
    }
    out
}
