//! The native format, in JSON or TOML: lists of `{start, end, label}` in
//! seconds. See the README for the full description.
//!
//! ```json
//! {
//!   "alphabet": "arpabet",
//!   "phones": [{"start": 0.0, "end": 0.12, "phone": "HH"}],
//!   "words": [{"start": 0.0, "end": 0.12, "word": "hi"}],
//!   "mouth_shapes": [{"start": 0.0, "end": 0.12, "shape": "B"}],
//!   "tiers": [{"name": "stress", "kind": "unknown",
//!              "segments": [{"start": 0.0, "end": 0.12, "label": "1"}]}]
//! }
//! ```
//!
//! Every key but one of `phones` / `words` / `mouth_shapes` / `tiers` is
//! optional; each segment's label key may also be spelled `label`. Other
//! top-level keys are ignored. Tiers are read in the order phones, words,
//! mouth shapes, then `tiers`.

use serde::Deserialize;

use crate::json::{parse_all, quote, J};
use crate::text::fmt_time;
use crate::{Cx, Format, Res, Segment, Tier, TierKind, Transcript};

const LISTS: [(&str, &str, TierKind); 3] = [
    ("phones", "phone", TierKind::Phones),
    ("words", "word", TierKind::Words),
    ("mouth_shapes", "shape", TierKind::MouthShapes),
];

fn kind_name(k: TierKind) -> &'static str {
    match k {
        TierKind::Phones => "phones",
        TierKind::Words => "words",
        TierKind::MouthShapes => "mouth_shapes",
        TierKind::Unknown => "unknown",
    }
}

fn kind_from(s: &str) -> Option<TierKind> {
    [
        TierKind::Phones,
        TierKind::Words,
        TierKind::MouthShapes,
        TierKind::Unknown,
    ]
    .into_iter()
    .find(|k| kind_name(*k) == s)
}

fn json_segments(list: &[J], label_key: &str, cx: &Cx) -> Res<Vec<Segment>> {
    let mut out = Vec::new();
    for item in list {
        if !item.is_obj() {
            return Err(cx.err(
                item.line,
                "each segment should be an object {\"start\", \"end\", label}",
            ));
        }
        let start = item.num("start", cx)?;
        let end = item.num("end", cx)?;
        let key = if item.has(label_key) {
            label_key
        } else {
            "label"
        };
        if !item.has(key) {
            return Err(cx.err(
                item.line,
                format!("this segment has no \"{label_key}\" (or \"label\")"),
            ));
        }
        let label = item.string(key, cx)?;
        let line = item.get(key).map_or(item.line, |v| v.line);
        out.push(Segment {
            start,
            end,
            label,
            line,
        });
    }
    Ok(out)
}

pub(crate) fn parse_json(text: &str, cx: &Cx) -> Res<Transcript> {
    let values = parse_all(text).map_err(|(line, reason)| cx.err(line, reason))?;
    let root = &values[0];
    if !root.is_obj() {
        return Err(cx.err(root.line, "the native format is one JSON object"));
    }
    if values.len() > 1 {
        return Err(cx.err(values[1].line, "text after the end of the JSON object"));
    }
    let mut t = Transcript::new(Format::NativeJson);
    if let Some(a) = root.get("alphabet") {
        t.alphabet = Some(
            a.as_str()
                .ok_or_else(|| cx.err(a.line, "\"alphabet\" should be a string"))?
                .to_string(),
        );
    }
    let mut any = false;
    for (key, label_key, kind) in LISTS {
        if root.has(key) {
            any = true;
            let segments = json_segments(root.arr(key, cx)?, label_key, cx)?;
            t.tiers.push(Tier {
                name: key.to_string(),
                kind,
                segments,
            });
        }
    }
    if root.has("tiers") {
        any = true;
        for tier in root.arr("tiers", cx)? {
            let name = tier.string("name", cx)?;
            let kind = match tier.get("kind") {
                None => TierKind::Unknown,
                Some(k) => k.as_str().and_then(kind_from).ok_or_else(|| {
                    cx.err(
                        k.line,
                        "\"kind\" should be \"phones\", \"words\", \"mouth_shapes\" or \"unknown\"",
                    )
                })?,
            };
            let segments = json_segments(tier.arr("segments", cx)?, "label", cx)?;
            t.tiers.push(Tier {
                name,
                kind,
                segments,
            });
        }
    }
    if !any {
        return Err(cx.err(
            root.line,
            "no \"phones\", \"words\", \"mouth_shapes\" or \"tiers\" list",
        ));
    }
    Ok(t)
}

#[derive(Deserialize)]
struct TomlSeg {
    start: f64,
    end: f64,
    label: Option<String>,
    phone: Option<String>,
    word: Option<String>,
    shape: Option<String>,
}

#[derive(Deserialize)]
struct TomlTier {
    name: String,
    kind: Option<String>,
    #[serde(default)]
    segments: Vec<toml::Spanned<TomlSeg>>,
}

#[derive(Deserialize)]
struct TomlDoc {
    alphabet: Option<String>,
    phones: Option<Vec<toml::Spanned<TomlSeg>>>,
    words: Option<Vec<toml::Spanned<TomlSeg>>>,
    mouth_shapes: Option<Vec<toml::Spanned<TomlSeg>>>,
    tiers: Option<Vec<toml::Spanned<TomlTier>>>,
}

pub(crate) fn parse_toml(text: &str, cx: &Cx) -> Res<Transcript> {
    let line_at = |pos: usize| text.get(..pos).map_or(0, |s| s.matches('\n').count() + 1);
    let doc: TomlDoc = toml::from_str(text).map_err(|e| {
        let line = e.span().map_or(0, |s| line_at(s.start));
        cx.err(line, e.message().trim().to_string())
    })?;
    let segs = |list: Vec<toml::Spanned<TomlSeg>>, key: &str| -> Res<Vec<Segment>> {
        let mut out = Vec::new();
        for s in list {
            let line = line_at(s.span().start);
            let s = s.into_inner();
            let given = match key {
                "phone" => s.phone,
                "word" => s.word,
                "shape" => s.shape,
                _ => None,
            };
            let label = given.or(s.label).ok_or_else(|| {
                cx.err(
                    line,
                    format!("this segment has no \"{key}\" (or \"label\")"),
                )
            })?;
            out.push(Segment {
                start: s.start,
                end: s.end,
                label,
                line,
            });
        }
        Ok(out)
    };
    let mut t = Transcript::new(Format::NativeToml);
    t.alphabet = doc.alphabet;
    let lists = [doc.phones, doc.words, doc.mouth_shapes];
    let mut any = false;
    for ((name, key, kind), list) in LISTS.into_iter().zip(lists) {
        if let Some(list) = list {
            any = true;
            t.tiers.push(Tier {
                name: name.to_string(),
                kind,
                segments: segs(list, key)?,
            });
        }
    }
    for tier in doc.tiers.into_iter().flatten() {
        any = true;
        let line = line_at(tier.span().start);
        let tier = tier.into_inner();
        let kind = match tier.kind.as_deref() {
            None => TierKind::Unknown,
            Some(k) => kind_from(k).ok_or_else(|| {
                cx.err(line, format!("kind {k:?} should be \"phones\", \"words\", \"mouth_shapes\" or \"unknown\""))
            })?,
        };
        t.tiers.push(Tier {
            name: tier.name,
            kind,
            segments: segs(tier.segments, "label")?,
        });
    }
    if !any {
        return Err(cx.err_nl("no phones, words, mouth_shapes or tiers list"));
    }
    Ok(t)
}

fn write_list(o: &mut String, segs: &[Segment], key: &str, indent: &str) {
    o.push('[');
    for (i, s) in segs.iter().enumerate() {
        o.push_str(if i == 0 { "\n" } else { ",\n" });
        o.push_str(&format!(
            "{indent}  {{\"start\": {}, \"end\": {}, \"{key}\": {}}}",
            fmt_time(s.start),
            fmt_time(s.end),
            quote(&s.label)
        ));
    }
    if !segs.is_empty() {
        o.push_str(&format!("\n{indent}"));
    }
    o.push(']');
}

/// The native JSON format: the phone tier ([`Transcript::phone_tier`]) as
/// `phones`, the first word tier as `words`, the first mouth-shape tier as
/// `mouth_shapes`, every other tier under `tiers`. Times are written exactly.
pub fn write_native_json(t: &Transcript) -> String {
    let phones = t.phone_tier();
    let words = t.tier_of_kind(TierKind::Words);
    let shapes = t.tier_of_kind(TierKind::MouthShapes);
    let is = |a: Option<&Tier>, b: &Tier| a.is_some_and(|a| std::ptr::eq(a, b));
    let mut parts = Vec::new();
    if let Some(a) = &t.alphabet {
        parts.push(format!("  \"alphabet\": {}", quote(a)));
    }
    for (tier, (key, label_key, _)) in [phones, words, shapes].into_iter().zip(LISTS) {
        if let Some(tier) = tier {
            let mut o = format!("  \"{key}\": ");
            write_list(&mut o, &tier.segments, label_key, "  ");
            parts.push(o);
        }
    }
    let rest: Vec<&Tier> = t
        .tiers
        .iter()
        .filter(|x| !is(phones, x) && !is(words, x) && !is(shapes, x))
        .collect();
    if !rest.is_empty() || parts.iter().all(|p| p.starts_with("  \"alphabet\"")) {
        let mut o = String::from("  \"tiers\": [");
        for (i, tier) in rest.iter().enumerate() {
            o.push_str(if i == 0 { "\n" } else { ",\n" });
            o.push_str(&format!(
                "    {{\"name\": {}, \"kind\": \"{}\", \"segments\": ",
                quote(&tier.name),
                kind_name(tier.kind)
            ));
            write_list(&mut o, &tier.segments, "label", "    ");
            o.push('}');
        }
        o.push_str(if rest.is_empty() { "]" } else { "\n  ]" });
        parts.push(o);
    }
    format!("{{\n{}\n}}\n", parts.join(",\n"))
}
