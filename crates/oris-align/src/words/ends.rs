//! The word ends of a word search: the records kept for the backtrace and for the trigram
//! histories of the words after them, grouped by the frame they end in, swept of what no
//! live path reaches, and the best path read back at the end.
//!
//! Contract: a [`WordEnd`] is a word (or filler, or the utterance's start) with its first
//! and end frame, the word end before it, the language model's history after it and its
//! path and acoustic scores; [`Search::group`] gives the word ends of one end frame (kept
//! best first), [`Search::sweep`] keeps only those a live state or pending entry reaches,
//! whole groups at a time, and renumbers every token; [`Search::finish`] reads the best path
//! among the last frame's ends, `</s>` scored.

use super::{RecognisedWord, Search, FILLER, START};
use crate::align::AlignError;
use crate::hmm::{NEG, NONE};
use std::hash::Hasher;

/// A word end kept for the backtrace and for the histories of the words after it.
#[derive(Clone, Copy, Debug)]
pub(super) struct WordEnd {
    /// A pronunciation, `FILLER | ci`, or [`START`].
    pub what: u32,
    pub start: u32,
    pub end: u32,
    /// The word end before it, or [`NONE`].
    pub prev: u32,
    /// The language model's history after it: the two last words, older first ([`NONE`]
    /// for none).
    pub hist: [u32; 2],
    /// The path's score at its end (absolute).
    pub score: f64,
    /// Its acoustic part.
    pub acoustic: f32,
}

/// A hasher for pairs of ids (std's SipHash costs more than the lookup it saves).
#[derive(Default)]
pub(super) struct PairHasher(u64);

impl Hasher for PairHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0.rotate_left(8) ^ u64::from(b)).wrapping_mul(0x9e37_79b9_7f4a_7c15);
        }
    }
    fn write_u32(&mut self, v: u32) {
        self.0 = (self.0.rotate_left(32) ^ u64::from(v)).wrapping_mul(0x9e37_79b9_7f4a_7c15);
    }
}

impl Search<'_> {
    /// The word ends that ended in the same frame as `k`.
    pub(super) fn group(&self, k: u32) -> std::ops::Range<usize> {
        let end = self.ends[k as usize].end;
        let g = self.groups.partition_point(|&(e, _)| e < end);
        let first = self.groups[g].1 as usize;
        let last = self
            .groups
            .get(g + 1)
            .map_or(self.ends.len(), |&(_, f)| f as usize);
        first..last
    }

    /// Drops the word ends no live state or pending entry reaches (keeping the whole group
    /// of each one reached, for the histories of the words it starts) and renumbers.
    pub(super) fn sweep(&mut self) {
        let mut keep = vec![false; self.ends.len()];
        keep[0] = true;
        let mut roots: Vec<u32> = Vec::new();
        for &b in &self.next {
            let i = b as usize;
            for j in 0..3 {
                if self.score[i][j] > NEG && self.token[i][j] != NONE {
                    roots.push(self.token[i][j]);
                }
            }
            if self.entry_token[i] != NONE {
                roots.push(self.entry_token[i]);
            }
        }
        roots.sort_unstable();
        roots.dedup();
        for &r in &roots {
            for k in self.group(r) {
                let mut k = k as u32;
                while k != NONE && !keep[k as usize] {
                    keep[k as usize] = true;
                    k = self.ends[k as usize].prev;
                }
            }
        }
        let mut map = vec![NONE; self.ends.len()];
        let mut kept = 0usize;
        for i in 0..self.ends.len() {
            if keep[i] {
                map[i] = kept as u32;
                let mut e = self.ends[i];
                if e.prev != NONE {
                    e.prev = map[e.prev as usize];
                }
                self.ends[kept] = e;
                kept += 1;
            }
        }
        self.ends.truncate(kept);
        self.groups.clear();
        for (i, e) in self.ends.iter().enumerate() {
            if self.groups.last().map_or(true, |&(end, _)| end != e.end) {
                self.groups.push((e.end, i as u32));
            }
        }
        for &b in &self.next {
            let i = b as usize;
            for j in 0..3 {
                let t = self.token[i][j];
                self.token[i][j] = if self.score[i][j] == NEG || t == NONE {
                    NONE
                } else {
                    map[t as usize]
                };
            }
            let t = self.entry_token[i];
            if t != NONE {
                self.entry_token[i] = map[t as usize];
            }
        }
        for slot in self.last_end.iter_mut() {
            *slot = (u32::MAX, NONE);
        }
        self.best_history.clear();
    }

    /// The best path among the words that end at the last frame, `</s>` scored.
    pub(super) fn finish(self, n_frames: usize) -> Result<Vec<RecognisedWord>, AlignError> {
        // the words that end at the last frame (or, when none does, the last that end)
        let last = self.ends.iter().map(|e| e.end).max().unwrap_or(0);
        if last == 0 {
            return Err(AlignError::NoPath);
        }
        let eos = self.lm.end();
        let mut best = (f64::NEG_INFINITY, NONE);
        for (k, e) in self.ends.iter().enumerate() {
            if e.end != last || e.what == START {
                continue;
            }
            let v = e.score
                + eos.map_or(0.0, |w| {
                    let (h, n) = hist_slice(e.hist);
                    f64::from(self.o.lm_weight * self.lm.word_log_prob(&h[..n], w))
                });
            if v > best.0 {
                best = (v, k as u32);
            }
        }
        if best.1 == NONE {
            return Err(AlignError::NoPath);
        }
        let mut path = Vec::new();
        let mut k = best.1;
        while k != NONE {
            let e = self.ends[k as usize];
            if e.what != START {
                let len = (e.end - e.start).max(1) as f32;
                let filler = e.what & FILLER != 0;
                path.push(RecognisedWord {
                    pronunciation: (!filler).then_some(e.what),
                    filler: filler.then_some((e.what & !FILLER) as u16),
                    start: e.start as usize,
                    end: e.end as usize,
                    score: e.acoustic / len,
                });
            }
            k = e.prev;
        }
        path.reverse();
        if let Some(w) = path.last_mut() {
            w.end = n_frames;
        }
        Ok(path)
    }
}

/// The words of a history, older first, and how many there are.
pub(super) fn hist_slice(hist: [u32; 2]) -> ([u32; 2], usize) {
    match hist {
        [NONE, NONE] => ([0, 0], 0),
        [NONE, b] | [b, NONE] => ([b, 0], 1),
        [a, b] => ([a, b], 2),
    }
}
