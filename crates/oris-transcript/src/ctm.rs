//! NIST CTM (Kaldi, Montreal Forced Aligner): `recording channel start
//! duration label [confidence]`, seconds; `;;` lines are comments. A file may
//! hold several recordings: the first (or the one named by
//! `ParseOptions::entry`) is read.

use crate::text::{data_lines, parse_num};
use crate::{Cx, Format, Res, Segment, Tier, TierKind, Transcript};

pub(crate) fn parse(text: &str, cx: &Cx) -> Res<Transcript> {
    let mut entries: Vec<(String, Vec<Segment>)> = Vec::new();
    for (n, l) in data_lines(text) {
        if l.starts_with(";;") {
            continue;
        }
        let f: Vec<&str> = l.split_whitespace().collect();
        if f.len() < 5 {
            return Err(cx.err(
                n,
                format!(
                    "expected \"recording channel start duration label\", found {} fields",
                    f.len()
                ),
            ));
        }
        let num = |i: usize, what: &str| -> Res<f64> {
            parse_num(f[i]).ok_or_else(|| {
                cx.err(
                    n,
                    format!("expected the {what} in seconds, found {:?}", f[i]),
                )
            })
        };
        let start = num(2, "start time")?;
        let dur = num(3, "duration")?;
        if dur < 0.0 {
            return Err(cx.err(n, format!("the duration {dur} is negative")));
        }
        let seg = Segment {
            start,
            end: start + dur,
            label: f[4].to_string(),
            line: n,
        };
        match entries.iter_mut().find(|(name, _)| name == f[0]) {
            Some((_, segs)) => segs.push(seg),
            None => entries.push((f[0].to_string(), vec![seg])),
        }
    }
    let (_, segments) = crate::text::choose_entry(cx, "CTM recording", entries)?;
    let mut t = Transcript::new(Format::Ctm);
    t.tiers.push(Tier {
        name: "labels".into(),
        kind: TierKind::Unknown,
        segments,
    });
    Ok(t)
}
