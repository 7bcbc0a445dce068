//! TIMIT `.phn` / `.wrd`: `start_sample end_sample label`, converted to
//! seconds with `ParseOptions::sample_rate` (16000 by default). The tier is
//! `phones` or `words` when the source name ends in `.phn` / `.wrd`, else
//! `labels` of unknown kind.

use crate::text::{data_lines, parse_int};
use crate::{Cx, Format, Res, Segment, Tier, TierKind, Transcript};

pub(crate) fn parse(text: &str, cx: &Cx) -> Res<Transcript> {
    let rate = cx.options.sample_rate();
    if rate == 0 {
        return Err(cx.err_nl("the sample rate must be positive"));
    }
    let lower = cx.name.to_ascii_lowercase();
    let mut tier = if lower.ends_with(".phn") {
        Tier::new("phones", TierKind::Phones)
    } else if lower.ends_with(".wrd") {
        Tier::new("words", TierKind::Words)
    } else {
        Tier::new("labels", TierKind::Unknown)
    };
    for (n, l) in data_lines(text) {
        let f: Vec<&str> = l.split_whitespace().collect();
        let sample = |i: usize, what: &str| -> Res<f64> {
            let raw = f.get(i).copied().unwrap_or("");
            let v = parse_int(raw).ok_or_else(|| {
                cx.err(
                    n,
                    format!("expected the {what} sample number (a whole number), found {raw:?}"),
                )
            })?;
            Ok(v as f64 / rate as f64)
        };
        let start = sample(0, "start")?;
        let end = sample(1, "end")?;
        if f.len() < 3 {
            return Err(cx.err(
                n,
                "expected \"start_sample end_sample label\", this line has no label",
            ));
        }
        tier.segments.push(Segment {
            start,
            end,
            label: f[2..].join(" "),
            line: n,
        });
    }
    let mut t = Transcript::new(Format::Timit);
    t.tiers.push(tier);
    Ok(t)
}
