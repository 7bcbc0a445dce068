//! TIMIT `.phn` / `.wrd`: `start_sample end_sample label`, converted to
//! seconds with `ParseOptions::sample_rate` (16000 by default). The tier is
//! `phones` or `words` when the source name ends in `.phn` / `.wrd`, else
//! `labels` of unknown kind.

use crate::text::{data_lines, parse_int};
use crate::{Cx, Format, Res, Segment, Tier, TierKind, Transcript};

pub(crate) fn parse(text: &str, cx: &Cx) -> Res<Transcript> {
    let (seconds_per_unit, note) = unit(text, cx)?;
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
            Ok(v as f64 * seconds_per_unit)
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
    t.notes.extend(note);
    Ok(t)
}

/// Seconds per number: the frame period or sample rate given, else samples at 16 kHz,
/// unless the segments average under 100 units (8 ms of samples, shorter than any phone):
/// then the numbers are 10 ms frames, as HTK-style feature indices and some TIMIT
/// derivatives write them, and a note says so.
fn unit(text: &str, cx: &Cx) -> Res<(f64, Option<String>)> {
    let o = &cx.options;
    if let Some(p) = o.frame_period {
        if !(p.is_finite() && p > 0.0 && p <= 10.0) {
            return Err(cx.err_nl("the frame period must be a positive number of seconds"));
        }
        return Ok((p, None));
    }
    if o.sample_rate.is_some() {
        let rate = o.sample_rate();
        if rate == 0 {
            return Err(cx.err_nl("the sample rate must be positive"));
        }
        return Ok((1.0 / rate as f64, None));
    }
    let spans: Vec<f64> = data_lines(text)
        .into_iter()
        .filter_map(|(_, l)| {
            let f: Vec<&str> = l.split_whitespace().collect();
            Some((parse_int(f.get(1)?)? - parse_int(f.first()?)?) as f64)
        })
        .collect();
    let mean = spans.iter().sum::<f64>() / spans.len().max(1) as f64;
    if !spans.is_empty() && mean < 100.0 {
        return Ok((
            0.01,
            Some(format!(
                "times are 10 ms frames: segments average {mean:.1} units, which as 16 kHz samples \
                 would be {:.1} ms, shorter than any phone (give --sample-rate or --frame-period \
                 to say otherwise)",
                mean / 16.0
            )),
        ));
    }
    Ok((1.0 / 16000.0, None))
}
