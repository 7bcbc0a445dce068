//! Papagayo / Papagayo-NG projects (`.pgo`) and Moho switch files (`.dat`).
//!
//! A `.pgo` file is, line by line: `lipsync version 1`, the sound path, the
//! frame rate, the length in frames, the number of voices; per voice its name,
//! its text (`|` for line breaks) and its number of phrases; per phrase its
//! text, start frame, end frame and number of words; per word a line
//! `text start_frame end_frame phoneme_count`; per phoneme a line
//! `frame phoneme`. Frames count from 0 at the file's own rate; a word's end
//! frame is inclusive. Each phoneme (a mouth-shape name such as Preston
//! Blair's `AI`, `MBP`, `rest`) lasts until the next phoneme of its word, the
//! last one until the end of the word. One voice is read (the first, or the
//! one named by `ParseOptions::entry`), giving a `words` and a `mouth_shapes`
//! tier.
//!
//! A Moho switch file is `MohoSwitch1` then `frame shape` lines; frames count
//! from 1 at `ParseOptions::fps` (24 by default); each shape lasts until the
//! next line's frame, the last one is a zero-length segment.

use crate::text::{lines, parse_int, parse_num};
use crate::{Cx, Format, Res, Segment, Tier, TierKind, Transcript};

struct Lines<'a> {
    lines: Vec<(usize, &'a str)>,
    i: usize,
    cx: &'a Cx<'a>,
}

impl<'a> Lines<'a> {
    fn next(&mut self, what: &str) -> Res<(usize, &'a str)> {
        match self.lines.get(self.i) {
            Some(&(n, l)) => {
                self.i += 1;
                Ok((n, l.trim()))
            }
            None => {
                let last = self.lines.last().map(|l| l.0).unwrap_or(0);
                Err(self
                    .cx
                    .err(last, format!("the file ends where {what} was expected")))
            }
        }
    }
    fn int(&mut self, what: &str) -> Res<i64> {
        let (n, l) = self.next(what)?;
        parse_int(l).ok_or_else(|| {
            self.cx
                .err(n, format!("expected {what} (a whole number), found {l:?}"))
        })
    }
    fn count(&mut self, what: &str) -> Res<usize> {
        let v = self.int(what)?;
        usize::try_from(v).map_err(|_| {
            self.cx.err(
                self.lines[self.i - 1].0,
                format!("{what} cannot be negative"),
            )
        })
    }
}

struct Word {
    text: String,
    start: i64,
    end: i64,
    line: usize,
    phonemes: Vec<(i64, String, usize)>,
}

pub(crate) fn parse_papagayo(text: &str, cx: &Cx) -> Res<Transcript> {
    let mut r = Lines {
        lines: lines(text),
        i: 0,
        cx,
    };
    let (n, head) = r.next("the header \"lipsync version 1\"")?;
    if !head.eq_ignore_ascii_case("lipsync version 1") {
        return Err(cx.err(
            n,
            format!("expected the header \"lipsync version 1\", found {head:?}"),
        ));
    }
    r.next("the sound file path")?;
    let (n, fps_text) = r.next("the frame rate")?;
    let fps = parse_num(fps_text).filter(|f| *f > 0.0).ok_or_else(|| {
        cx.err(
            n,
            format!("expected the frame rate (a positive number), found {fps_text:?}"),
        )
    })?;
    r.int("the length in frames")?;
    let n_voices = r.count("the number of voices")?;
    let mut voices: Vec<(String, Vec<Word>)> = Vec::new();
    for _ in 0..n_voices {
        let (_, name) = r.next("a voice name")?;
        r.next("the voice's text")?;
        let n_phrases = r.count("the number of phrases")?;
        let mut words = Vec::new();
        for _ in 0..n_phrases {
            r.next("a phrase's text")?;
            r.int("the phrase's start frame")?;
            r.int("the phrase's end frame")?;
            let n_words = r.count("the number of words")?;
            for _ in 0..n_words {
                let (n, l) = r.next("a word line \"text start end phoneme_count\"")?;
                let f: Vec<&str> = l.split_whitespace().collect();
                let bad = || {
                    cx.err(
                        n,
                        format!(
                            "expected a word line \"text start end phoneme_count\", found {l:?}"
                        ),
                    )
                };
                if f.len() < 4 {
                    return Err(bad());
                }
                let k = f.len();
                let (start, end, count) = match (
                    parse_int(f[k - 3]),
                    parse_int(f[k - 2]),
                    parse_int(f[k - 1]),
                ) {
                    (Some(a), Some(b), Some(c)) if c >= 0 => (a, b, c),
                    _ => return Err(bad()),
                };
                if end < start {
                    return Err(cx.err(
                        n,
                        format!(
                            "the word {:?} ends at frame {end}, before its start frame {start}",
                            f[0]
                        ),
                    ));
                }
                let mut word = Word {
                    text: f[..k - 3].join(" "),
                    start,
                    end,
                    line: n,
                    phonemes: Vec::new(),
                };
                for _ in 0..count {
                    let (n, l) = r.next("a phoneme line \"frame phoneme\"")?;
                    let mut pf = l.split_whitespace();
                    let frame = pf.next().and_then(parse_int);
                    let shape = pf.next();
                    match (frame, shape) {
                        (Some(fr), Some(s)) => word.phonemes.push((fr, s.to_string(), n)),
                        _ => {
                            return Err(cx.err(
                                n,
                                format!("expected a phoneme line \"frame phoneme\", found {l:?}"),
                            ))
                        }
                    }
                }
                words.push(word);
            }
        }
        voices.push((name.to_string(), words));
    }
    let (_, words) = crate::text::choose_entry(cx, "voice", voices)?;
    let mut word_tier = Tier::new("words", TierKind::Words);
    let mut shapes = Tier::new("mouth_shapes", TierKind::MouthShapes);
    let time = |frame: i64| frame as f64 / fps;
    for w in &words {
        let word_end = (w.end as f64 + 1.0) / fps;
        word_tier.segments.push(Segment {
            start: time(w.start),
            end: word_end,
            label: w.text.clone(),
            line: w.line,
        });
        for (i, (frame, shape, line)) in w.phonemes.iter().enumerate() {
            let start = time(*frame);
            let end = w
                .phonemes
                .get(i + 1)
                .map(|p| time(p.0))
                .unwrap_or(word_end)
                .max(start);
            shapes.segments.push(Segment {
                start,
                end,
                label: shape.clone(),
                line: *line,
            });
        }
    }
    let mut t = Transcript::new(Format::Papagayo);
    t.tiers = vec![word_tier, shapes];
    Ok(t)
}

pub(crate) fn parse_moho(text: &str, cx: &Cx) -> Res<Transcript> {
    let fps = cx.options.fps();
    if !(fps.is_finite() && fps > 0.0) {
        return Err(cx.err_nl(format!(
            "the frame rate must be a positive number, not {fps}"
        )));
    }
    let mut rows = crate::text::data_lines(text).into_iter();
    match rows.next() {
        Some((_, h)) if h.starts_with("MohoSwitch1") => {}
        Some((n, h)) => {
            return Err(cx.err(
                n,
                format!("expected the header \"MohoSwitch1\", found {h:?}"),
            ))
        }
        None => return Err(cx.err_nl("the file is empty")),
    }
    let mut tier = Tier::new("mouth_shapes", TierKind::MouthShapes);
    for (n, l) in rows {
        let mut f = l.split_whitespace();
        let raw = f.next().unwrap_or("");
        let frame = parse_int(raw)
            .ok_or_else(|| cx.err(n, format!("expected a frame number, found {raw:?}")))?;
        let shape = f
            .next()
            .ok_or_else(|| cx.err(n, "expected \"frame shape\", this line has no shape"))?;
        let start = (frame as f64 - 1.0) / fps;
        if let Some(prev) = tier.segments.last_mut() {
            prev.end = start.max(prev.start);
            if start < prev.start {
                return Err(cx.err(
                    n,
                    format!("frame {frame} comes before the previous line's frame"),
                ));
            }
        }
        tier.segments.push(Segment {
            start,
            end: start,
            label: shape.to_string(),
            line: n,
        });
    }
    let mut t = Transcript::new(Format::MohoSwitch);
    t.tiers.push(tier);
    Ok(t)
}
