//! Audacity label tracks (`start<TAB>end<TAB>label`, seconds; lines starting
//! with `\` carry a spectral selection and are skipped), WaveSurfer-style
//! `start end label` files in seconds, and the Audacity writer.

use crate::text::{data_lines, fmt_time, parse_num};
use crate::{Cx, Format, Res, Segment, Tier, TierKind, Transcript};

/// A time in seconds; a decimal comma (some locales) is accepted too.
fn seconds(raw: &str) -> Option<f64> {
    parse_num(raw).or_else(|| {
        (raw.matches(',').count() == 1 && !raw.contains('.'))
            .then(|| parse_num(&raw.replace(',', ".")))
            .flatten()
    })
}

fn time(cx: &Cx, n: usize, raw: Option<&str>, what: &str) -> Res<f64> {
    let raw = raw.unwrap_or("").trim();
    seconds(raw).ok_or_else(|| {
        cx.err(
            n,
            format!("expected the {what} time in seconds, found {raw:?}"),
        )
    })
}

pub(crate) fn parse_audacity(text: &str, cx: &Cx) -> Res<Transcript> {
    let mut tier = Tier::new("labels", TierKind::Unknown);
    for (n, l) in crate::text::lines(text) {
        if l.trim().is_empty() || l.starts_with('\\') {
            continue;
        }
        let mut f = l.splitn(3, '\t');
        let start = time(cx, n, f.next(), "start")?;
        let end = time(cx, n, f.next(), "end")?;
        let label = f
            .next()
            .unwrap_or("")
            .trim_end_matches(['\r', '\n'])
            .to_string();
        tier.segments.push(Segment {
            start,
            end,
            label,
            line: n,
        });
    }
    let mut t = Transcript::new(Format::Audacity);
    t.tiers.push(tier);
    Ok(t)
}

pub(crate) fn parse_seconds_lab(text: &str, cx: &Cx) -> Res<Transcript> {
    let mut tier = Tier::new("labels", TierKind::Unknown);
    for (n, l) in data_lines(text) {
        let f: Vec<&str> = l.split_whitespace().collect();
        let start = time(cx, n, f.first().copied(), "start")?;
        let end = time(cx, n, f.get(1).copied(), "end")?;
        let label = f.get(2..).map(|r| r.join(" ")).unwrap_or_default();
        tier.segments.push(Segment {
            start,
            end,
            label,
            line: n,
        });
    }
    let mut t = Transcript::new(Format::SecondsLab);
    t.tiers.push(tier);
    Ok(t)
}

/// An Audacity label track of one tier: `start<TAB>end<TAB>label` per line,
/// times written exactly (shortest form that reads back to the same value);
/// tabs and line breaks in labels become spaces.
pub fn write_audacity(tier: &Tier) -> String {
    let mut o = String::new();
    for s in &tier.segments {
        let label: String = s
            .label
            .chars()
            .map(|c| {
                if matches!(c, '\t' | '\n' | '\r') {
                    ' '
                } else {
                    c
                }
            })
            .collect();
        o.push_str(&format!(
            "{}\t{}\t{}\n",
            fmt_time(s.start),
            fmt_time(s.end),
            label
        ));
    }
    o
}
