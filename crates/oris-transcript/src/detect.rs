//! Recognising the format from the content alone.
//!
//! In order: Praat files by their first quoted string (`"ooTextFile"`,
//! `"Praat chronological TextGrid text file"`); `#!MLF!#`, `lipsync version
//! 1` and `MohoSwitch1` headers; Rhubarb XML by `<mouthCue`; JSON by its
//! keys (`mouthCues` -> Rhubarb, `words` with `case`/`transcript` -> Gentle,
//! `b`/`d`/`w` -> pocketsphinx, `phones`/`words`/`mouth_shapes`/`tiers` ->
//! native); native TOML by `[[phones]]`-style tables; Festival by its `#`
//! header end; then the first data lines: `num<TAB>num<TAB>label` ->
//! Audacity, `num shape` -> Rhubarb TSV, `id chan num num label` -> CTM,
//! `int int label` -> HTK (100 ns units) or TIMIT (samples), told apart by the
//! mean segment length (>= 20000 units, i.e. 2 ms HTK or 1.25 s of samples,
//! means HTK), `num num label` -> seconds lab.

use crate::json::{parse_all, J};
use crate::text::{data_lines, decode, is_num, lines};
use crate::textgrid::{tokenize, Tok};
use crate::Format;

/// The format of raw bytes, as [`crate::parse`] would detect it.
pub fn detect_format(bytes: &[u8]) -> Option<Format> {
    detect(&decode(bytes))
}

pub(crate) fn detect(text: &str) -> Option<Format> {
    let t = text.trim_start_matches('\u{feff}').trim_start();
    if let Some(f) = praat(t) {
        return Some(f);
    }
    let first = t.lines().next().unwrap_or("").trim();
    if first == "#!MLF!#" {
        return Some(Format::HtkMlf);
    }
    if first.eq_ignore_ascii_case("lipsync version 1") {
        return Some(Format::Papagayo);
    }
    if first.starts_with("MohoSwitch1") {
        return Some(Format::MohoSwitch);
    }
    if t.starts_with('<') && t.contains("<mouthCue") {
        return Some(Format::RhubarbXml);
    }
    if native_toml(t) {
        return Some(Format::NativeToml);
    }
    if t.starts_with('{') || t.starts_with('[') {
        return json(t);
    }
    if festival(t) {
        return Some(Format::Festival);
    }
    line_based(t)
}

fn praat(t: &str) -> Option<Format> {
    let head: String = lines(t)
        .into_iter()
        .take(2)
        .map(|(_, l)| l)
        .collect::<Vec<_>>()
        .join("\n");
    let toks = tokenize(&head).ok()?;
    match toks.first().map(|t| &t.tok) {
        Some(Tok::Str(s)) if s.starts_with("ooTextFile") => Some(Format::TextGrid),
        Some(Tok::Str(s)) if s.starts_with("Praat chronological TextGrid") => {
            Some(Format::TextGridChronological)
        }
        _ => None,
    }
}

fn json(t: &str) -> Option<Format> {
    match parse_all(t) {
        Ok(values) => {
            let root = &values[0];
            let first = root.as_arr().and_then(|a| a.first()).unwrap_or(root);
            if root.has("mouthCues") {
                Some(Format::RhubarbJson)
            } else if root.has("words") && (root.has("transcript") || gentle_words(root))
                || root.has("tokens") && root.has("transcript")
                || first.has("k_word")
            {
                // Gentle: `words` today; `tokens` in late 2015; a bare list of
                // `{word, k_word, start, duration}` at first
                Some(Format::GentleJson)
            } else if first.has("b") && first.has("d") && (first.has("w") || first.has("t")) {
                Some(Format::PocketsphinxJson)
            } else if ["phones", "words", "mouth_shapes", "tiers"]
                .iter()
                .any(|k| root.has(k))
            {
                Some(Format::NativeJson)
            } else {
                None
            }
        }
        // Malformed JSON: guess from the keys, so that the error is a JSON one.
        Err(_) => {
            let has = |k: &str| t.contains(&format!("\"{k}\""));
            if has("mouthCues") {
                Some(Format::RhubarbJson)
            } else if has("case") || has("transcript") || has("alignedWord") {
                Some(Format::GentleJson)
            } else if has("b") && has("d") {
                Some(Format::PocketsphinxJson)
            } else if has("phones") || has("words") || has("mouth_shapes") || has("tiers") {
                Some(Format::NativeJson)
            } else {
                None
            }
        }
    }
}

fn gentle_words(root: &J) -> bool {
    root.get("words").and_then(J::as_arr).is_some_and(|w| {
        w.iter()
            .any(|w| w.has("case") || w.has("alignedWord") || w.has("startOffset"))
    })
}

fn native_toml(t: &str) -> bool {
    lines(t).into_iter().take(200).any(|(_, l)| {
        let l = l.trim();
        ["phones", "words", "mouth_shapes", "tiers"]
            .iter()
            .any(|k| {
                l == format!("[[{k}]]")
                    || l.strip_prefix(k).is_some_and(|r| {
                        r.trim_start()
                            .strip_prefix('=')
                            .is_some_and(|r| r.trim_start().starts_with('['))
                    })
            })
    })
}

fn festival(t: &str) -> bool {
    let ls = data_lines(t);
    let Some(hash) = ls.iter().take(40).position(|(_, l)| *l == "#") else {
        return false;
    };
    match ls.get(hash + 1) {
        None => true,
        Some((_, l)) => l.split_whitespace().next().is_some_and(is_num),
    }
}

fn line_based(t: &str) -> Option<Format> {
    let ls: Vec<&str> = data_lines(t)
        .into_iter()
        .map(|(_, l)| l)
        .filter(|l| !l.starts_with('\\') && !l.starts_with(";;") && !l.starts_with("audio:"))
        .collect();
    let first = *ls.first()?;
    // `data_lines` trims, so look at the untrimmed line for tabs.
    let raw_first = lines(t)
        .into_iter()
        .map(|(_, l)| l)
        .find(|l| l.trim() == first)
        .unwrap_or(first);
    if raw_first.contains('\t') {
        let f: Vec<&str> = raw_first.split('\t').map(str::trim).collect();
        if f.len() >= 2 && is_num(f[0]) && is_num(f[1]) {
            return Some(Format::Audacity);
        }
        // Rhubarb's own TSV has two columns; integrations add comment columns after them
        if f.len() >= 2
            && is_num(f[0])
            && !f[1].is_empty()
            && !is_num(f[1])
            && (f.len() == 2 || f[1].chars().count() <= 2)
        {
            return Some(Format::RhubarbTsv);
        }
    }
    let f: Vec<&str> = first.split_whitespace().collect();
    if f.len() == 2 && is_num(f[0]) && !is_num(f[1]) {
        return Some(Format::RhubarbTsv);
    }
    if f.len() >= 5 && !is_num(f[0]) && is_num(f[2]) && is_num(f[3]) {
        return Some(Format::Ctm);
    }
    if let Some(rows) = crate::htk::first_row_ints(t) {
        let mean = rows
            .iter()
            .map(|(a, b)| (*b as f64 - *a as f64).abs())
            .sum::<f64>()
            / rows.len() as f64;
        return Some(if mean >= 20000.0 {
            Format::HtkLab
        } else {
            Format::Timit
        });
    }
    if f.len() >= 2 && is_num(f[0]) && is_num(f[1]) {
        return Some(Format::SecondsLab);
    }
    None
}
