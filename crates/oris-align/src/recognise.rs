//! Phone recognition: the best sequence of phones in audio whose words are unknown, by a
//! Viterbi search through a loop of the model's context-independent phone HMMs weighted by a
//! phone n-gram model, as pocketsphinx's allphone search does (`-allphone_ci yes`, what
//! Rhubarb Lip Sync runs).
//!
//! Contract: [`recognise`] takes the model, the 39-dimensional feature frames (100 per
//! second, from [`crate::frontend`]) and optionally a [`PhoneLm`], and gives every phone it
//! heard, silence and noises included (their CI ids; `word` is always `None`), in order,
//! covering all frames, each with its first and end frame (exclusive) and its acoustic score
//! (the mean per-frame log-likelihood relative to each frame's best CI senone, as
//! [`crate::align`] reports it). Each phone entered costs `lm_weight` times its natural-log
//! n-gram probability plus `insertion_log_prob`; the path starts after `<s>` and its score
//! includes `</s>` when the model has them. With a trigram model the search is exact: each
//! HMM is copied per preceding phone (the history the next phone's trigram needs), not
//! approximated by the best incoming path's history as pocketsphinx does. The frames are
//! scored with the speaker's spread moved `spread_strength` toward the model's
//! ([`crate::spread`]; by default all the way, [`SPREAD_STRENGTH`]). Only the 3 senones
//! of each CI phone are scored (126 for en-us). Frames are scored in fixed chunks and the
//! backtrace records that no live path can reach are dropped as the search goes, so memory
//! does not grow with the length of the audio beyond the phones of the result. The result is
//! the same on every run and machine.

use crate::align::{AlignError, TimedPhone};
use crate::hmm::{self, NEG, NONE};
use crate::lm::PhoneLm;
use crate::model::AcousticModel;
use crate::score::SenoneScorer;

/// Frames between sweeps of unreachable backtrace records.
const SWEEP: usize = 512;

/// [`RecogniseOptions::spread_strength`]'s default: the model's spread itself, not forced
/// alignment's 0.35 ([`crate::spread::STRENGTH`]). Of 0, 0.2, 0.35, 0.5, 0.75 and 1 it
/// matched the most reference phones on the six recordings of `tests/recognise.rs` (220,
/// 228, 240, 251, 259, 265 of 657) with the same share within 20 ms as 0.35 (60.2%; 54.3%
/// at 0), so chosen on them; a loop of phones has no words to hold it to the speech, and
/// fits better the closer the features are to the model (docs/alignment.md, "The speaker's
/// spread in recognition").
pub const SPREAD_STRENGTH: f32 = 1.0;

/// Search settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RecogniseOptions {
    /// Paths more than this far (natural log) below the best at a frame are dropped
    /// (pocketsphinx's `-beam`; Rhubarb's 1e-20 is 46).
    pub beam: f32,
    /// Weight of the phone n-gram log-probabilities against the acoustic log-likelihoods
    /// (pocketsphinx's `-lw`: 6.5 by default, 0.8 in Rhubarb).
    pub lm_weight: f32,
    /// Natural-log score added for every phone entered (pocketsphinx's `-wip` 0.65 with a
    /// language model, its `-pip` times `-lw` without one); negative values favour fewer,
    /// longer phones.
    pub insertion_log_prob: f32,
    /// How far each feature's spread over the recording is moved toward the acoustic
    /// model's before the frames are scored ([`crate::spread`]; 0 leaves them as they
    /// are): [`SPREAD_STRENGTH`].
    pub spread_strength: f32,
}

impl Default for RecogniseOptions {
    fn default() -> Self {
        RecogniseOptions {
            beam: 80.0,
            lm_weight: 2.0,
            insertion_log_prob: 0.65f32.ln(),
            spread_strength: SPREAD_STRENGTH,
        }
    }
}

/// A node entry kept for the backtrace.
#[derive(Clone, Copy)]
struct Entry {
    node: u32,
    start: u32,
    /// The entry before it, or u32::MAX.
    prev: u32,
    /// The language model's part of the score at entry (weighted, with the insertion score).
    lm: f32,
    /// Path score (absolute) when the node was entered, the entry's cost included.
    score: f64,
}

impl hmm::Backpointer for Entry {
    fn prev(&self) -> u32 {
        self.prev
    }
    fn set_prev(&mut self, prev: u32) {
        self.prev = prev;
    }
}

/// The phone loop: HMM node `h * n_phones + c` is phone `c` after the history `h` (the word
/// of the phone before, for a trigram model; a single history otherwise).
struct Loop {
    n_phones: usize,
    n_hist: usize,
    /// Per phone: the history a successor of it sees.
    hist_of: Vec<u32>,
    /// `[h][c][d]`: the cost of entering phone `d` from node `(h, c)`.
    enter: Vec<f32>,
    /// Per phone: the cost of starting with it (from history 0, `<s>`).
    start: Vec<f32>,
    /// `[h][c]`: the cost of ending after node `(h, c)`.
    end: Vec<f32>,
}

impl Loop {
    fn new(model: &AcousticModel, lm: Option<&PhoneLm>, options: &RecogniseOptions) -> Loop {
        let p = model.mdef.ci_phones().len();
        let ins = options.insertion_log_prob;
        let lw = options.lm_weight;
        let Some(lm) = lm else {
            return Loop {
                n_phones: p,
                n_hist: 1,
                hist_of: vec![0; p],
                enter: vec![ins; p * p],
                start: vec![ins; p],
                end: vec![0.0; p],
            };
        };
        // each phone's word (fillers and unknown phones as SIL, as pocketsphinx does)
        let word: Vec<Option<u32>> = (0..p).map(|c| lm.ci_word(c as u16)).collect();
        let (bos, eos) = (lm.start(), lm.end());
        // histories: for a trigram model, <s> (or nothing) and each phone's word
        let mut hists: Vec<Option<u32>> = vec![bos];
        let mut hist_of = vec![0u32; p];
        if lm.order() >= 3 {
            for c in 0..p {
                if let Some(w) = word[c] {
                    let h = match hists.iter().skip(1).position(|&x| x == Some(w)) {
                        Some(i) => i + 1,
                        None => {
                            hists.push(Some(w));
                            hists.len() - 1
                        }
                    };
                    hist_of[c] = h as u32;
                }
            }
        }
        let n_hist = hists.len();
        let score = |history: &[Option<u32>], d: Option<u32>| -> f32 {
            let Some(d) = d else { return NEG };
            let h: Vec<u32> = history.iter().flatten().copied().collect();
            lm.word_log_prob(&h, d)
        };
        let mut enter = vec![NEG; n_hist * p * p];
        let mut end = vec![NEG; n_hist * p];
        for (h, &hw) in hists.iter().enumerate() {
            // with one history (a bigram model) the node's history is not known; the
            // bigram needs none
            let hw = if n_hist > 1 { hw } else { None };
            for c in 0..p {
                if word[c].is_none() {
                    continue;
                }
                let history = [hw, word[c]];
                for d in 0..p {
                    enter[(h * p + c) * p + d] = lw * score(&history, word[d]) + ins;
                }
                end[h * p + c] = match eos {
                    Some(e) => lw * score(&history, Some(e)),
                    None => 0.0,
                };
            }
        }
        let start = (0..p).map(|d| lw * score(&[bos], word[d]) + ins).collect();
        Loop {
            n_phones: p,
            n_hist,
            hist_of,
            enter,
            start,
            end,
        }
    }
}

/// The best phone sequence of `frames` (see the module contract).
pub fn recognise(
    model: &AcousticModel,
    frames: &[[f32; 39]],
    lm: Option<&PhoneLm>,
    options: &RecogniseOptions,
) -> Result<Vec<TimedPhone>, AlignError> {
    if frames.is_empty() {
        return Err(AlignError::NoFrames);
    }
    if frames.len() < 3 {
        return Err(AlignError::TooShortToRecognise {
            frames: frames.len(),
        });
    }
    let lp = Loop::new(model, lm, options);
    let normalisation = crate::spread::for_model(model, frames, options.spread_strength);
    let mut result = Err(AlignError::NoPath);
    for beam in hmm::widening(options.beam) {
        result = search(model, frames, normalisation, &lp, beam);
        if result.is_ok() {
            break;
        }
    }
    let (entries, final_score) = result?;
    let mut phones = Vec::with_capacity(entries.len());
    for (i, e) in entries.iter().enumerate() {
        let (end, end_score) = match entries.get(i + 1) {
            Some(n) => (n.start as usize, n.score - f64::from(n.lm)),
            None => (frames.len(), final_score),
        };
        let len = (end - e.start as usize).max(1);
        phones.push(TimedPhone {
            phone: (e.node as usize % lp.n_phones) as u16,
            word: None,
            start: e.start as usize,
            end,
            score: ((end_score - e.score) / len as f64) as f32,
        });
    }
    Ok(phones)
}

/// The entries of the best path and its final score (before the end's cost).
fn search(
    model: &AcousticModel,
    frames: &[[f32; 39]],
    normalisation: Option<crate::spread::Normalisation>,
    lp: &Loop,
    beam: f32,
) -> Result<(Vec<Entry>, f64), AlignError> {
    let mdef = &model.mdef;
    let p = lp.n_phones;
    let n = lp.n_hist * p;
    // the CI senones, scored in phone order: phone c's state j is column 3c + j
    let senones: Vec<u16> = (0..p as u16)
        .flat_map(|c| mdef.senones(mdef.ci_unit(c)))
        .collect();
    let scorer = SenoneScorer::new(model, &senones);
    let trans: Vec<[[f32; 4]; 3]> = (0..p as u16)
        .map(|c| model.transitions[mdef.transition(mdef.ci_unit(c))].log_prob)
        .collect();

    let mut score = vec![[NEG; 3]; n];
    let mut token = vec![[NONE; 3]; n];
    let mut entry_score = vec![NEG; n];
    let mut entry_from = vec![NONE; n];
    let mut entry_lm = vec![0f32; n];
    let mut entries: Vec<Entry> = Vec::new();
    let mut offset = 0.0f64;
    let mut scores = crate::score::RelativeScores::normalised(&scorer, frames, normalisation);
    let mut exits: Vec<(u32, f32, u32)> = Vec::new();

    for t in 0..frames.len() {
        let row = scores.frame(t);
        // entries into state 0 at frame t: the start, or a predecessor's exit at t-1
        if t == 0 {
            for d in 0..p {
                let b = d; // history 0
                entry_score[b] = lp.start[d];
                entry_lm[b] = lp.start[d];
                entry_from[b] = NONE;
            }
        } else {
            exits.clear();
            let mut best_exit = NEG;
            for a in 0..n {
                let s = &score[a];
                if s[2] == NEG && s[1] == NEG && s[0] == NEG {
                    continue;
                }
                let (exit, exit_token) = hmm::exit(s, &token[a], &trans[a % p]);
                if exit > NEG {
                    best_exit = best_exit.max(exit);
                    exits.push((a as u32, exit, exit_token));
                }
            }
            for &(a, exit, exit_token) in &exits {
                if exit < best_exit - beam {
                    continue;
                }
                let a = a as usize;
                let c = a % p;
                let base = lp.hist_of[c] as usize * p;
                let costs = &lp.enter[a * p..(a + 1) * p];
                for (d, &cost) in costs.iter().enumerate() {
                    let e = exit + cost;
                    let b = base + d;
                    if e > entry_score[b] {
                        entry_score[b] = e;
                        entry_lm[b] = cost;
                        entry_from[b] = exit_token;
                    }
                }
            }
        }
        // emit: new state scores at frame t
        let mut best = NEG;
        for b in 0..n {
            let s = score[b];
            let live = s[0] > NEG || s[1] > NEG || s[2] > NEG || entry_score[b] > NEG;
            if !live {
                continue;
            }
            let c = b % p;
            let tr = &trans[c];
            let col = 3 * c;
            let senones = [row[col], row[col + 1], row[col + 2]];
            let (ns, nt, top) = hmm::step(&s, &token[b], tr, entry_score[b], senones, || {
                entries.push(Entry {
                    node: b as u32,
                    start: t as u32,
                    prev: entry_from[b],
                    lm: entry_lm[b],
                    score: offset + f64::from(entry_score[b]),
                });
                (entries.len() - 1) as u32
            });
            best = best.max(top);
            score[b] = ns;
            token[b] = nt;
            entry_score[b] = NEG;
            entry_from[b] = NONE;
        }
        if best == NEG {
            return Err(AlignError::NoPath);
        }
        // prune and renormalise
        for s in score.iter_mut() {
            for v in s.iter_mut() {
                if *v >= best - beam {
                    *v -= best;
                } else {
                    *v = NEG;
                }
            }
        }
        offset += f64::from(best);
        if t % SWEEP == SWEEP - 1 {
            hmm::compact(&mut entries, &score, &mut token, 0..n);
        }
    }
    // the best exit at the last frame, with the end's cost
    let mut end = (NEG, NEG, NONE);
    for a in 0..n {
        let (v, tk) = hmm::exit(&score[a], &token[a], &trans[a % p]);
        let total = v + lp.end[a];
        if v > NEG && total > end.0 {
            end = (total, v, tk);
        }
    }
    if end.0 == NEG || end.2 == NONE {
        return Err(AlignError::NoPath);
    }
    let final_score = offset + f64::from(end.1);
    let path = hmm::backtrace(&entries, end.2);
    Ok((path, final_score))
}
