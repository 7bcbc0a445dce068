//! Festival / ESPS / xlabel label files: header lines (`signal`, `type`,
//! `color`, `separator`, `nfields`, ...) up to a line `#`, then one line per
//! segment, `end_time colour label`. Times are END times: each segment starts
//! where the previous one ended (the first at 0). With a `separator` (`;` by
//! default) only the first label field is kept.

use crate::text::{lines, parse_num};
use crate::{Cx, Format, Res, Segment, Tier, TierKind, Transcript};

pub(crate) fn parse(text: &str, cx: &Cx) -> Res<Transcript> {
    let all = lines(text);
    let Some(hash) = all.iter().position(|(_, l)| l.trim() == "#") else {
        return Err(cx.err_nl("a Festival/xlabel file needs a header ended by a line \"#\""));
    };
    let mut separator = ';';
    for (_, l) in &all[..hash] {
        let mut f = l.split_whitespace();
        if f.next() == Some("separator") {
            if let Some(c) = f.next().and_then(|s| s.chars().next()) {
                separator = c;
            }
        }
    }
    let mut tier = Tier::new("labels", TierKind::Unknown);
    let mut prev_end = 0.0;
    for &(n, l) in &all[hash + 1..] {
        let l = l.trim();
        if l.is_empty() {
            continue;
        }
        let f: Vec<&str> = l.split_whitespace().collect();
        let end = parse_num(f[0]).ok_or_else(|| {
            cx.err(
                n,
                format!("expected an end time in seconds, found {:?}", f[0]),
            )
        })?;
        // `end colour label...`, or `end label` when the colour is left out.
        let label_fields = if f.len() >= 3 && parse_num(f[1]).is_some() {
            &f[2..]
        } else {
            &f[1..]
        };
        let joined = label_fields.join(" ");
        let label = joined
            .split(separator)
            .next()
            .unwrap_or("")
            .trim()
            .to_string();
        tier.segments.push(Segment {
            start: prev_end,
            end,
            label,
            line: n,
        });
        prev_end = end;
    }
    let mut t = Transcript::new(Format::Festival);
    t.tiers.push(tier);
    Ok(t)
}
