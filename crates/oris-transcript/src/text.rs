//! Shared text helpers: decoding, line splitting, strict number parsing,
//! tier-kind guesses from names, choosing one entry of many.

use crate::{Cx, Res, TierKind};

/// Decode bytes to text: BOM-marked UTF-8 / UTF-16 LE / UTF-16 BE, BOM-less
/// UTF-16 (recognised by its zero bytes), UTF-8, else Latin-1.
pub(crate) fn decode(bytes: &[u8]) -> String {
    if let Some(rest) = bytes.strip_prefix(&[0xEF, 0xBB, 0xBF]) {
        return utf8_or_latin1(rest);
    }
    if let Some(rest) = bytes.strip_prefix(&[0xFF, 0xFE]) {
        return utf16(rest, true);
    }
    if let Some(rest) = bytes.strip_prefix(&[0xFE, 0xFF]) {
        return utf16(rest, false);
    }
    if let Some(little) = bomless_utf16(bytes) {
        return utf16(bytes, little);
    }
    utf8_or_latin1(bytes)
}

fn utf8_or_latin1(bytes: &[u8]) -> String {
    match std::str::from_utf8(bytes) {
        Ok(s) => s.to_string(),
        Err(_) => bytes.iter().map(|&b| b as char).collect(),
    }
}

fn utf16(bytes: &[u8], little: bool) -> String {
    let units = bytes.chunks_exact(2).map(|c| {
        if little {
            u16::from_le_bytes([c[0], c[1]])
        } else {
            u16::from_be_bytes([c[0], c[1]])
        }
    });
    char::decode_utf16(units)
        .map(|r| r.unwrap_or(char::REPLACEMENT_CHARACTER))
        .collect()
}

/// ASCII text stored as UTF-16 without a BOM has a zero in every other byte.
fn bomless_utf16(bytes: &[u8]) -> Option<bool> {
    let head = &bytes[..bytes.len().min(200) & !1];
    if head.len() < 8 {
        return None;
    }
    let pairs = head.len() / 2;
    let zero_odd = head.iter().skip(1).step_by(2).filter(|&&b| b == 0).count();
    let zero_even = head.iter().step_by(2).filter(|&&b| b == 0).count();
    if zero_odd * 10 >= pairs * 9 && zero_even == 0 {
        Some(true)
    } else if zero_even * 10 >= pairs * 9 && zero_odd == 0 {
        Some(false)
    } else {
        None
    }
}

/// Lines with their 1-based numbers; `\n`, `\r\n` and lone `\r` all end a line.
pub(crate) fn lines(text: &str) -> Vec<(usize, &str)> {
    let mut out = Vec::new();
    let bytes = text.as_bytes();
    let (mut start, mut i, mut n) = (0, 0, 1);
    while i < bytes.len() {
        match bytes[i] {
            b'\n' => {
                out.push((n, &text[start..i]));
                n += 1;
                i += 1;
                start = i;
            }
            b'\r' => {
                out.push((n, &text[start..i]));
                n += 1;
                i += if bytes.get(i + 1) == Some(&b'\n') {
                    2
                } else {
                    1
                };
                start = i;
            }
            _ => i += 1,
        }
    }
    if start < bytes.len() {
        out.push((n, &text[start..]));
    }
    out
}

/// Non-blank lines, with leading/trailing whitespace removed.
pub(crate) fn data_lines(text: &str) -> Vec<(usize, &str)> {
    lines(text)
        .into_iter()
        .map(|(n, l)| (n, l.trim()))
        .filter(|(_, l)| !l.is_empty())
        .collect()
}

/// A decimal number as people write them (`12`, `-0.5`, `.25`, `1e-3`);
/// rejects `inf`, `nan`, hex and empty strings.
pub(crate) fn parse_num(s: &str) -> Option<f64> {
    let s = s.trim();
    let body = s.strip_prefix(['+', '-']).unwrap_or(s);
    let first = body.chars().next()?;
    if !(first.is_ascii_digit() || first == '.') {
        return None;
    }
    if !body
        .chars()
        .all(|c| c.is_ascii_digit() || matches!(c, '.' | 'e' | 'E' | '+' | '-'))
    {
        return None;
    }
    s.parse::<f64>().ok().filter(|v| v.is_finite())
}

/// A decimal integer (optional sign).
pub(crate) fn parse_int(s: &str) -> Option<i64> {
    let s = s.trim();
    let body = s.strip_prefix(['+', '-']).unwrap_or(s);
    if body.is_empty() || !body.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    s.parse::<i64>().ok()
}

/// Does `s` look like a number (for format sniffing)?
pub(crate) fn is_num(s: &str) -> bool {
    parse_num(s).is_some()
}

/// Whether a tier name says "phones".
pub(crate) fn name_says_phones(name: &str) -> bool {
    let n = name.to_lowercase();
    n.contains("phon") || n.contains("phn") || n.contains("segment")
}

/// The kind a tier's name suggests.
pub(crate) fn kind_from_name(name: &str) -> TierKind {
    let n = name.to_lowercase();
    if name_says_phones(&n) {
        TierKind::Phones
    } else if n.contains("word") || n.contains("wrd") {
        TierKind::Words
    } else if n.contains("mouth") || n.contains("viseme") || n.contains("shape") {
        TierKind::MouthShapes
    } else {
        TierKind::Unknown
    }
}

/// Pick one of several named entries (MLF blocks, CTM recordings, Papagayo
/// voices): the first whose name contains `options.entry`, or the first.
pub(crate) fn choose_entry<T>(cx: &Cx, what: &str, entries: Vec<(String, T)>) -> Res<(String, T)> {
    let names: Vec<String> = entries.iter().map(|(n, _)| n.clone()).collect();
    let wanted = cx.options.entry.as_deref();
    let found = match wanted {
        None => entries.into_iter().next(),
        Some(w) => entries.into_iter().find(|(n, _)| n.contains(w)),
    };
    found.ok_or_else(|| match wanted {
        Some(w) => cx.err_nl(format!(
            "no {what} named like {w:?}; the file has: {}",
            names.join(", ")
        )),
        None => cx.err_nl(format!("the file has no {what}")),
    })
}

/// Shortest text that reads back to exactly `v` (Rust's `Display` for f64
/// never uses an exponent, so every reader here understands it).
pub(crate) fn fmt_time(v: f64) -> String {
    let s = format!("{v}");
    if s == "-0" {
        "0".to_string()
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_endings() {
        let l = lines("a\r\nb\rc\nd");
        assert_eq!(l, vec![(1, "a"), (2, "b"), (3, "c"), (4, "d")]);
        assert_eq!(lines("x\n"), vec![(1, "x")]);
    }

    #[test]
    fn numbers() {
        assert_eq!(parse_num("0.5"), Some(0.5));
        assert_eq!(parse_num(".5"), Some(0.5));
        assert_eq!(parse_num("-1e-3"), Some(-0.001));
        assert_eq!(parse_num("inf"), None);
        assert_eq!(parse_num("NaN"), None);
        assert_eq!(parse_num("1e999"), None);
        assert_eq!(parse_num("abc"), None);
        assert_eq!(parse_int("123"), Some(123));
        assert_eq!(parse_int("1.5"), None);
        assert_eq!(parse_int("99999999999999999999999"), None);
    }

    #[test]
    fn decoding() {
        assert_eq!(decode(b"\xEF\xBB\xBFab"), "ab");
        assert_eq!(decode(&[0xFF, 0xFE, b'a', 0, b'b', 0]), "ab");
        assert_eq!(decode(&[0xFE, 0xFF, 0, b'a', 0, b'b']), "ab");
        assert_eq!(decode(b"caf\xe9"), "café");
        let le: Vec<u8> = "hello world"
            .encode_utf16()
            .flat_map(|u| u.to_le_bytes())
            .collect();
        assert_eq!(decode(&le), "hello world");
    }
}
