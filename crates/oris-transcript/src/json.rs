//! A small JSON reader that remembers the line of every value, so that errors
//! about a segment can name its line. Nesting is limited (no stack overflow on
//! hostile input).

use crate::{Cx, Res};

const MAX_DEPTH: usize = 256;

#[derive(Debug, Clone, PartialEq)]
pub(crate) enum V {
    Null,
    Bool(bool),
    Num(f64),
    Str(String),
    Arr(Vec<J>),
    Obj(Vec<(String, J)>),
}

/// A JSON value and the 1-based line where it starts.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct J {
    pub line: usize,
    pub v: V,
}

impl J {
    pub fn get(&self, key: &str) -> Option<&J> {
        match &self.v {
            V::Obj(fields) => fields.iter().find(|(k, _)| k == key).map(|(_, v)| v),
            _ => None,
        }
    }
    pub fn as_f64(&self) -> Option<f64> {
        match self.v {
            V::Num(n) => Some(n),
            _ => None,
        }
    }
    pub fn as_str(&self) -> Option<&str> {
        match &self.v {
            V::Str(s) => Some(s),
            _ => None,
        }
    }
    pub fn as_arr(&self) -> Option<&[J]> {
        match &self.v {
            V::Arr(a) => Some(a),
            _ => None,
        }
    }
    pub fn is_obj(&self) -> bool {
        matches!(self.v, V::Obj(_))
    }
    pub fn has(&self, key: &str) -> bool {
        self.get(key).is_some()
    }
    fn kind(&self) -> &'static str {
        match self.v {
            V::Null => "null",
            V::Bool(_) => "a boolean",
            V::Num(_) => "a number",
            V::Str(_) => "a string",
            V::Arr(_) => "an array",
            V::Obj(_) => "an object",
        }
    }

    /// A required number field.
    pub fn num(&self, key: &str, cx: &Cx) -> Res<f64> {
        match self.get(key) {
            // some Rhubarb integrations write numbers as strings ("0.40")
            Some(v) => v
                .as_f64()
                .or_else(|| {
                    v.as_str()
                        .and_then(|s| s.trim().parse::<f64>().ok())
                        .filter(|x| x.is_finite())
                })
                .ok_or_else(|| {
                    cx.err(
                        v.line,
                        format!("\"{key}\" should be a number, found {}", v.kind()),
                    )
                }),
            None => Err(cx.err(self.line, format!("this object has no \"{key}\" number"))),
        }
    }
    /// A required string field.
    pub fn string(&self, key: &str, cx: &Cx) -> Res<String> {
        match self.get(key) {
            Some(v) => v.as_str().map(str::to_string).ok_or_else(|| {
                cx.err(
                    v.line,
                    format!("\"{key}\" should be a string, found {}", v.kind()),
                )
            }),
            None => Err(cx.err(self.line, format!("this object has no \"{key}\" string"))),
        }
    }
    /// An optional array field (absent or null gives an empty slice).
    pub fn arr(&self, key: &str, cx: &Cx) -> Res<&[J]> {
        match self.get(key) {
            None => Ok(&[]),
            Some(J { v: V::Null, .. }) => Ok(&[]),
            Some(v) => v.as_arr().ok_or_else(|| {
                cx.err(
                    v.line,
                    format!("\"{key}\" should be an array, found {}", v.kind()),
                )
            }),
        }
    }
}

/// Every JSON value in the text, one after another (a single document, or
/// JSON lines). `Err((line, reason))` on a syntax error.
pub(crate) fn parse_all(text: &str) -> Result<Vec<J>, (usize, String)> {
    let mut p = P {
        b: text.as_bytes(),
        s: text,
        i: 0,
        line: 1,
    };
    let mut out = Vec::new();
    loop {
        p.ws();
        if p.i >= p.b.len() {
            break;
        }
        out.push(p.value(0)?);
    }
    if out.is_empty() {
        return Err((1, "no JSON value".into()));
    }
    Ok(out)
}

struct P<'a> {
    b: &'a [u8],
    s: &'a str,
    i: usize,
    line: usize,
}

impl P<'_> {
    fn ws(&mut self) {
        while let Some(&c) = self.b.get(self.i) {
            match c {
                b'\n' => self.line += 1,
                b'\r' => {
                    if self.b.get(self.i + 1) != Some(&b'\n') {
                        self.line += 1
                    }
                }
                b' ' | b'\t' => {}
                _ => break,
            }
            self.i += 1;
        }
    }

    fn err<T>(&self, reason: impl Into<String>) -> Result<T, (usize, String)> {
        Err((self.line, reason.into()))
    }

    fn value(&mut self, depth: usize) -> Result<J, (usize, String)> {
        if depth > MAX_DEPTH {
            return self.err("JSON nested too deeply");
        }
        self.ws();
        let line = self.line;
        let Some(&c) = self.b.get(self.i) else {
            return self.err("the JSON ends where a value was expected");
        };
        let v = match c {
            b'{' => {
                self.i += 1;
                let mut fields = Vec::new();
                self.ws();
                if self.b.get(self.i) == Some(&b'}') {
                    self.i += 1;
                } else {
                    loop {
                        self.ws();
                        if self.b.get(self.i) != Some(&b'"') {
                            return self.err("expected a quoted key in the JSON object");
                        }
                        let key = self.string()?;
                        self.ws();
                        if self.b.get(self.i) != Some(&b':') {
                            return self.err(format!("expected ':' after the key {key:?}"));
                        }
                        self.i += 1;
                        let val = self.value(depth + 1)?;
                        fields.push((key, val));
                        self.ws();
                        match self.b.get(self.i) {
                            Some(b',') => self.i += 1,
                            Some(b'}') => {
                                self.i += 1;
                                break;
                            }
                            _ => return self.err("expected ',' or '}' in the JSON object"),
                        }
                    }
                }
                V::Obj(fields)
            }
            b'[' => {
                self.i += 1;
                let mut items = Vec::new();
                self.ws();
                if self.b.get(self.i) == Some(&b']') {
                    self.i += 1;
                } else {
                    loop {
                        items.push(self.value(depth + 1)?);
                        self.ws();
                        match self.b.get(self.i) {
                            Some(b',') => self.i += 1,
                            Some(b']') => {
                                self.i += 1;
                                break;
                            }
                            _ => return self.err("expected ',' or ']' in the JSON array"),
                        }
                    }
                }
                V::Arr(items)
            }
            b'"' => V::Str(self.string()?),
            b't' => self.word("true", V::Bool(true))?,
            b'f' => self.word("false", V::Bool(false))?,
            b'n' => self.word("null", V::Null)?,
            b'-' | b'0'..=b'9' => V::Num(self.number()?),
            _ => {
                let ch = self.s[self.i..].chars().next().unwrap_or('?');
                return self.err(format!("unexpected {ch:?} in JSON"));
            }
        };
        Ok(J { line, v })
    }

    fn word(&mut self, w: &str, v: V) -> Result<V, (usize, String)> {
        if self.b[self.i..].starts_with(w.as_bytes()) {
            self.i += w.len();
            Ok(v)
        } else {
            self.err("unexpected word in JSON")
        }
    }

    fn number(&mut self) -> Result<f64, (usize, String)> {
        let start = self.i;
        while let Some(&c) = self.b.get(self.i) {
            if c.is_ascii_digit() || matches!(c, b'-' | b'+' | b'.' | b'e' | b'E') {
                self.i += 1;
            } else {
                break;
            }
        }
        let raw = &self.s[start..self.i];
        match raw.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => self.err(format!("{raw:?} is not a usable JSON number")),
        }
    }

    fn hex4(&mut self) -> Result<u32, (usize, String)> {
        let h = self
            .b
            .get(self.i..self.i + 4)
            .ok_or((self.line, "short \\u escape".to_string()))?;
        let h = std::str::from_utf8(h)
            .ok()
            .and_then(|h| u32::from_str_radix(h, 16).ok());
        self.i += 4;
        h.ok_or((self.line, "bad \\u escape".to_string()))
    }

    fn string(&mut self) -> Result<String, (usize, String)> {
        self.i += 1; // opening quote
        let mut out = String::new();
        loop {
            let Some(&c) = self.b.get(self.i) else {
                return self.err("a JSON string never ends");
            };
            match c {
                b'"' => {
                    self.i += 1;
                    return Ok(out);
                }
                b'\\' => {
                    let Some(&e) = self.b.get(self.i + 1) else {
                        return self.err("a JSON string never ends");
                    };
                    self.i += 2;
                    match e {
                        b'"' => out.push('"'),
                        b'\\' => out.push('\\'),
                        b'/' => out.push('/'),
                        b'b' => out.push('\u{8}'),
                        b'f' => out.push('\u{c}'),
                        b'n' => out.push('\n'),
                        b'r' => out.push('\r'),
                        b't' => out.push('\t'),
                        b'u' => {
                            let hi = self.hex4()?;
                            let code = if (0xD800..0xDC00).contains(&hi)
                                && self.b[self.i..].starts_with(b"\\u")
                            {
                                self.i += 2;
                                let lo = self.hex4()?;
                                if (0xDC00..0xE000).contains(&lo) {
                                    0x10000 + ((hi - 0xD800) << 10) + (lo - 0xDC00)
                                } else {
                                    0xFFFD
                                }
                            } else {
                                hi
                            };
                            out.push(char::from_u32(code).unwrap_or(char::REPLACEMENT_CHARACTER));
                        }
                        _ => {
                            return self
                                .err(format!("unknown escape \\{} in a JSON string", e as char))
                        }
                    }
                }
                b'\n' | b'\r' => return self.err("a JSON string runs past the end of the line"),
                _ => {
                    // Copy one whole UTF-8 character.
                    let ch = self.s[self.i..].chars().next().unwrap_or('\u{FFFD}');
                    out.push(ch);
                    self.i += ch.len_utf8().max(1);
                }
            }
        }
    }
}

/// Quote a string for JSON output.
pub(crate) fn quote(s: &str) -> String {
    let mut o = String::with_capacity(s.len() + 2);
    o.push('"');
    for c in s.chars() {
        match c {
            '"' => o.push_str("\\\""),
            '\\' => o.push_str("\\\\"),
            '\n' => o.push_str("\\n"),
            '\r' => o.push_str("\\r"),
            '\t' => o.push_str("\\t"),
            c if (c as u32) < 0x20 => o.push_str(&format!("\\u{:04x}", c as u32)),
            c => o.push(c),
        }
    }
    o.push('"');
    o
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_and_lines() {
        let v =
            parse_all("{\"a\": [1, 2.5e1],\n \"b\": \"x\\u00e9\\ud83d\\ude00\"}\n{\"c\": null}")
                .unwrap();
        assert_eq!(v.len(), 2);
        assert_eq!(v[0].get("b").unwrap().as_str(), Some("xé😀"));
        assert_eq!(v[0].get("b").unwrap().line, 2);
        assert_eq!(
            v[0].get("a").unwrap().as_arr().unwrap()[1].as_f64(),
            Some(25.0)
        );
        assert_eq!(v[1].line, 3);
    }

    #[test]
    fn errors_do_not_panic() {
        for bad in [
            "{",
            "[1,",
            "\"abc",
            "{\"a\" 1}",
            "[1e999]",
            "\"\\u12\"",
            "[tru]",
            "\"\\ud800\\u",
        ] {
            assert!(parse_all(bad).is_err(), "{bad}");
        }
        let deep = "[".repeat(10_000);
        assert!(parse_all(&deep).is_err());
    }
}
