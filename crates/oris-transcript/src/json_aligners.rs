//! JSON from forced aligners.
//!
//! * pocketsphinx (`pocketsphinx align --phone_align yes`): one object per
//!   utterance, `{"b": begin_s, "d": duration_s, "p": prob, "t": text, "w":
//!   [words]}`, each word `{"b", "d", "p", "t", "w": [phones]}` (phones may
//!   have state children, which are ignored). One object, several objects
//!   one per line, or an array of them. Word labels lose their pronunciation
//!   variant suffix (`and(2)` -> `and`); `<sil>` / `SIL` are kept.
//! * Gentle: `{"transcript": ..., "words": [{"case": "success", "start",
//!   "end", "word", "phones": [{"phone": "dh_B", "duration"}]}]}`. Words that
//!   were not aligned are skipped; phones run back to back from the word's
//!   start and lose their position suffix (`_B`, `_I`, `_E`, `_S`); Gentle's `oov`
//!   phone (a word outside its lexicon) becomes `spn`. The late-2015 form has the same
//!   words under `tokens`; the first form was a bare list of `{"word", "k_word", "start",
//!   "duration"}` (words only; entries without a start, or with `fail`, were not aligned).

use crate::json::{parse_all, J};
use crate::{Cx, Format, Res, Segment, Tier, TierKind, Transcript};

fn strip_variant(w: &str) -> &str {
    if let Some(open) = w.rfind('(') {
        let inner = &w[open + 1..];
        if open > 0
            && inner.len() > 1
            && inner.ends_with(')')
            && inner[..inner.len() - 1].bytes().all(|b| b.is_ascii_digit())
        {
            return &w[..open];
        }
    }
    w
}

fn strip_position(p: &str) -> &str {
    for suffix in ["_B", "_I", "_E", "_S"] {
        if let Some(base) = p.strip_suffix(suffix) {
            if !base.is_empty() {
                return base;
            }
        }
    }
    p
}

fn ps_segment(node: &J, cx: &Cx, label: &str) -> Res<Segment> {
    let b = node.num("b", cx)?;
    let d = node.num("d", cx)?;
    if d < 0.0 {
        return Err(cx.err(node.line, format!("{label:?} has a negative duration {d}")));
    }
    Ok(Segment {
        start: b,
        end: b + d,
        label: label.to_string(),
        line: node.line,
    })
}

pub(crate) fn parse_pocketsphinx(text: &str, cx: &Cx) -> Res<Transcript> {
    let values = parse_all(text).map_err(|(line, reason)| cx.err(line, reason))?;
    let mut utterances: Vec<&J> = Vec::new();
    for v in &values {
        match v.as_arr() {
            Some(items) => utterances.extend(items.iter()),
            None => utterances.push(v),
        }
    }
    let mut words = Tier::new("words", TierKind::Words);
    let mut phones = Tier::new("phones", TierKind::Phones);
    for u in utterances {
        if !u.is_obj() {
            return Err(cx.err(
                u.line,
                "expected an utterance object {\"b\", \"d\", \"t\", \"w\"}",
            ));
        }
        for w in u.arr("w", cx)? {
            let label = w.string("t", cx)?;
            words
                .segments
                .push(ps_segment(w, cx, strip_variant(&label))?);
            for p in w.arr("w", cx)? {
                let label = p.string("t", cx)?;
                phones.segments.push(ps_segment(p, cx, &label)?);
            }
        }
    }
    let mut t = Transcript::new(Format::PocketsphinxJson);
    t.tiers.push(words);
    if !phones.segments.is_empty() {
        t.tiers.push(phones);
    }
    Ok(t)
}

pub(crate) fn parse_gentle(text: &str, cx: &Cx) -> Res<Transcript> {
    let values = parse_all(text).map_err(|(line, reason)| cx.err(line, reason))?;
    let root = &values[0];
    let mut words = Tier::new("words", TierKind::Words);
    let mut phones = Tier::new("phones", TierKind::Phones);
    if let Some(list) = root.as_arr() {
        // the first form: words only, with start and duration
        for w in list {
            if w.has("fail") || !w.has("start") || !w.has("word") {
                continue;
            }
            let start = w.num("start", cx)?;
            let d = w.num("duration", cx)?;
            if d < 0.0 {
                return Err(cx.err(w.line, format!("a word has a negative duration {d}")));
            }
            words.segments.push(Segment {
                start,
                end: start + d,
                label: w.string("word", cx)?,
                line: w.line,
            });
        }
        let mut t = Transcript::new(Format::GentleJson);
        t.tiers = vec![words];
        return Ok(t);
    }
    let key = if root.has("words") { "words" } else { "tokens" };
    for w in root.arr(key, cx)? {
        let aligned = !matches!(w.get("case").and_then(J::as_str), Some(c) if c != "success");
        if !aligned || !w.has("start") || !w.has("word") {
            continue;
        }
        let start = w.num("start", cx)?;
        let end = w.num("end", cx)?;
        let label = w.string("word", cx)?;
        words.segments.push(Segment {
            start,
            end,
            label,
            line: w.line,
        });
        let mut t = start;
        for p in w.arr("phones", cx)? {
            let d = p.num("duration", cx)?;
            if d < 0.0 {
                return Err(cx.err(p.line, format!("a phone has a negative duration {d}")));
            }
            let label = p.string("phone", cx)?;
            let label = match strip_position(&label) {
                "oov" => "spn",
                other => other,
            };
            phones.segments.push(Segment {
                start: t,
                end: t + d,
                label: label.to_string(),
                line: p.line,
            });
            t += d;
        }
    }
    let mut t = Transcript::new(Format::GentleJson);
    t.tiers = vec![words, phones];
    Ok(t)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn suffixes() {
        assert_eq!(strip_variant("and(2)"), "and");
        assert_eq!(strip_variant("(2)"), "(2)");
        assert_eq!(strip_variant("a(b)"), "a(b)");
        assert_eq!(strip_variant("<sil>"), "<sil>");
        assert_eq!(strip_position("dh_B"), "dh");
        assert_eq!(strip_position("ah_I"), "ah");
        assert_eq!(strip_position("_S"), "_S");
        assert_eq!(strip_position("sil"), "sil");
    }
}
