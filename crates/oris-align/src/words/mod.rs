//! Word recognition: the best sequence of words in audio whose words are unknown, by a
//! time-synchronous Viterbi beam search through the vocabulary's lexical tree
//! ([`crate::lextree`]) weighted by a word n-gram model, as pocketsphinx's first pass
//! (`fwdtree`) does.
//!
//! Contract: [`recognise_words`] takes the model, the 39-dimensional feature frames (100 per
//! second), the language model, the tree built over it and [`WordOptions`], and gives every word and filler it heard in order, covering all frames, each
//! with its first and end frame (exclusive) and its acoustic score (the mean per-frame
//! log-likelihood relative to each frame's best senone of the whole model). The search:
//! each frame the tree is entered once, from the best word that ended the frame before
//! (and the fillers, silence at `silence_log_prob` and noises at `filler_log_prob`); a word's
//! first phone scores each state with the senone of its triphone after the last phone of
//! the word that state's path came from (pocketsphinx's multiplexed roots); inside the tree
//! a path carries its node's unigram lookahead; when a word ends, its lookahead is
//! taken off and its language-model score put on exactly, `lm_weight` times the natural-log
//! trigram probability plus `word_insertion`, with the history chosen anew among all the
//! words that ended where it began (pocketsphinx's `last_phone_transition`), so the history
//! of the best path into the tree does not decide the word's trigram. Fillers are
//! transparent to the language model's history. Pruning: `beam` on every state, `phone_beam`
//! on leaving a phone, `word_beam` on word ends, and at most `max_hmms` phone HMMs a frame
//! (the best); one word end per pronunciation and frame is kept. The frames are scored with
//! the speaker's spread moved `spread_strength` toward the model's ([`crate::spread`]), as
//! forced alignment scores them. The result's score includes
//! `</s>`. Word-end records that no live path can reach are dropped as the search goes, so
//! memory does not grow with the length of the audio beyond the words of the result; all
//! senones are scored, in chunks of frames. Same input, same output.

use std::collections::HashMap;
use std::hash::BuildHasherDefault;

mod ends;
use ends::{hist_slice, PairHasher, WordEnd};

use crate::align::AlignError;
use crate::hmm::{self, NEG, NONE};
use crate::lextree::LexTree;
use crate::lm::NgramModel;
use crate::model::AcousticModel;
use crate::score::{RelativeScores, SenoneScorer};
use crate::spread::Normalisation;

/// Frames between sweeps of unreachable word-end records.
const SWEEP: usize = 256;

/// A filler's record: this bit and its CI phone.
const FILLER: u32 = 1 << 31;
/// The record of the utterance's start (`<s>`).
const START: u32 = u32::MAX;

/// Search settings. The language weight, insertion and filler probabilities are
/// pocketsphinx 5's defaults; the beams are narrower than its (`-beam` and `-pbeam` 1e-48,
/// 110.5 nats; `-wbeam` 7e-29, 64.8 nats; no limit on words a frame), which gave the same
/// word error on the reference recordings at about four times the time (docs/alignment.md).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WordOptions {
    /// States more than this far (natural log) below the frame's best are dropped
    /// (`-beam`): 80 (1e-35).
    pub beam: f32,
    /// A phone is left only within this of the frame's best (`-pbeam`): 80.
    pub phone_beam: f32,
    /// Word ends more than this below the frame's best word end are dropped (`-wbeam`): 50
    /// (2e-22).
    pub word_beam: f32,
    /// Weight of the language model's log-probabilities (`-lw` 6.5).
    pub lm_weight: f32,
    /// Natural-log score added for every word (`-wip` 0.65).
    pub word_insertion: f32,
    /// Natural-log score of entering silence (`-silprob` 0.005).
    pub silence_log_prob: f32,
    /// Natural-log score of entering a noise filler (`-fillprob` 1e-8).
    pub filler_log_prob: f32,
    /// The most phone HMMs kept a frame (`-maxhmmpf` 30000).
    pub max_hmms: usize,
    /// The most word ends kept a frame, the best (`-maxwpf`): 20.
    pub max_words: usize,
    /// How far each feature's spread over the recording is moved toward the acoustic
    /// model's before the frames are scored ([`crate::spread`]; 0 leaves them as they
    /// are): [`crate::spread::STRENGTH`], as forced alignment has it.
    pub spread_strength: f32,
}

impl Default for WordOptions {
    fn default() -> Self {
        WordOptions {
            beam: 80.0,
            phone_beam: 80.0,
            word_beam: 50.0,
            lm_weight: 6.5,
            word_insertion: 0.65f32.ln(),
            silence_log_prob: 0.005f32.ln(),
            filler_log_prob: 1e-8f32.ln(),
            max_hmms: 30_000,
            max_words: 20,
            spread_strength: crate::spread::STRENGTH,
        }
    }
}

/// A word or filler the search heard.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RecognisedWord {
    /// The pronunciation, an index into [`LexTree::vocabulary`]; `None` for a filler.
    pub pronunciation: Option<u32>,
    /// The filler's CI phone, for a filler.
    pub filler: Option<u16>,
    /// First frame.
    pub start: usize,
    /// End frame (exclusive).
    pub end: usize,
    /// Mean per-frame acoustic log-likelihood relative to each frame's best senone (<= 0).
    pub score: f32,
}

/// The best word sequence of `frames` (see the module contract).
pub fn recognise_words(
    model: &AcousticModel,
    frames: &[[f32; 39]],
    lm: &NgramModel,
    tree: &LexTree,
    options: &WordOptions,
) -> Result<Vec<RecognisedWord>, AlignError> {
    if frames.is_empty() {
        return Err(AlignError::NoFrames);
    }
    if frames.len() < 3 {
        return Err(AlignError::TooShortToRecognise {
            frames: frames.len(),
        });
    }
    let senones: Vec<u16> = (0..model.mdef.n_senones().min(usize::from(u16::MAX)) as u16).collect();
    let scorer = SenoneScorer::new(model, &senones);
    let normalisation = crate::spread::for_model(model, frames, options.spread_strength);
    let mut result = Err(AlignError::NoPath);
    for beam in hmm::widening(options.beam) {
        let o = WordOptions {
            beam,
            phone_beam: options.phone_beam.max(beam),
            word_beam: options.word_beam * (beam / options.beam),
            ..*options
        };
        result = Search::new(model, lm, tree, &o).run(&scorer, frames, normalisation);
        if result.is_ok() {
            break;
        }
    }
    result
}

/// Per (end frame, word): (score, word end, history), see [`Search::best_history`].
type BestHistory = HashMap<(u32, u32), (f64, u32, [u32; 2]), BuildHasherDefault<PairHasher>>;

/// One search's state.
struct Search<'a> {
    model: &'a AcousticModel,
    lm: &'a NgramModel,
    tree: &'a LexTree,
    o: &'a WordOptions,
    score: Vec<[f32; 3]>,
    token: Vec<[u32; 3]>,
    entry: Vec<f32>,
    entry_token: Vec<u32>,
    listed: Vec<bool>,
    next: Vec<u32>,
    ends: Vec<WordEnd>,
    /// (end frame, first word end with it), in order.
    groups: Vec<(u32, u32)>,
    /// Per pronunciation and filler phone: the frame it last ended in, and the record.
    last_end: Vec<(u32, u32)>,
    offset: f64,
    silence: Option<u16>,
    /// Per (end frame of a group, word): the best word end of the group to follow with the
    /// word, its score with the word's language-model score and the history after it. A
    /// word ends in many frames after the same start, and this is the same each time.
    best_history: BestHistory,
}

impl<'a> Search<'a> {
    fn new(
        model: &'a AcousticModel,
        lm: &'a NgramModel,
        tree: &'a LexTree,
        o: &'a WordOptions,
    ) -> Self {
        let n = tree.nodes.len();
        let bos = lm.start().unwrap_or(NONE);
        Search {
            model,
            lm,
            tree,
            o,
            score: vec![[NEG; 3]; n],
            token: vec![[NONE; 3]; n],
            entry: vec![NEG; n],
            entry_token: vec![NONE; n],
            listed: vec![false; n],
            next: Vec::new(),
            ends: vec![WordEnd {
                what: START,
                start: 0,
                end: 0,
                prev: NONE,
                hist: [NONE, bos],
                score: 0.0,
                acoustic: 0.0,
            }],
            groups: vec![(0, 0)],
            last_end: vec![(u32::MAX, NONE); tree.vocabulary.len() + model.mdef.ci_phones().len()],
            offset: 0.0,
            silence: model.mdef.silence(),
            best_history: HashMap::default(),
        }
    }

    fn list(&mut self, b: u32) {
        if !self.listed[b as usize] {
            self.listed[b as usize] = true;
            self.next.push(b);
        }
    }

    fn enter(&mut self, b: u32, score: f32, token: u32) {
        let i = b as usize;
        if score > self.entry[i] {
            self.entry[i] = score;
            self.entry_token[i] = token;
        }
        self.list(b);
    }

    fn filler_penalty(&self, ci: u16) -> f32 {
        if Some(ci) == self.silence {
            self.o.silence_log_prob
        } else {
            self.o.filler_log_prob
        }
    }

    /// The last phone of word end `k` (silence for a filler and the start).
    fn last_phone(&self, k: u32) -> u16 {
        let sil = self.silence.unwrap_or(0);
        match self.ends.get(k as usize).map(|e| e.what) {
            Some(w) if w != START && w & FILLER == 0 => self.tree.vocabulary[w as usize]
                .phones
                .last()
                .copied()
                .unwrap_or(sil),
            _ => sil,
        }
    }

    /// Enters the tree's roots and the fillers from word end `k` (relative score `s`).
    fn enter_all(&mut self, k: u32, s: f32) {
        let tree = self.tree;
        for &r in &tree.roots {
            self.enter(r, s + tree.lookahead[r as usize], k);
        }
        for &(f, ci) in &tree.fillers {
            self.enter(f, s + self.filler_penalty(ci), k);
        }
    }

    /// The weighted language-model score of `word` after the history `hist`.
    fn lm_score(&self, hist: [u32; 2], word: u32) -> f32 {
        let (h, n) = hist_slice(hist);
        self.o.lm_weight * self.lm.word_log_prob(&h[..n], word) + self.o.word_insertion
    }

    fn run(
        mut self,
        scorer: &SenoneScorer,
        frames: &[[f32; 39]],
        normalisation: Option<Normalisation>,
    ) -> Result<Vec<RecognisedWord>, AlignError> {
        let tree = self.tree;
        let transitions = &self.model.transitions;
        let n_vocab = tree.vocabulary.len();
        let mut scores = RelativeScores::normalised(scorer, frames, normalisation);
        self.enter_all(0, 0.0);
        let mut cur: Vec<u32> = Vec::new();
        let mut tops: Vec<f32> = Vec::new();
        let mut candidates: Vec<(u32, f32, u32)> = Vec::new();
        for t in 0..frames.len() {
            let row = scores.frame(t);
            std::mem::swap(&mut cur, &mut self.next);
            self.next.clear();
            let mut best = NEG;
            for &b in &cur {
                let i = b as usize;
                self.listed[i] = false;
                let node = &tree.nodes[i];
                let tr = &transitions[usize::from(node.transition)].log_prob;
                let s = node.senones;
                let sen = [
                    row[usize::from(s[0])],
                    row[usize::from(s[1])],
                    row[usize::from(s[2])],
                ];
                let et = self.entry_token[i];
                let lcs = tree.left_contexts[i];
                let (ns, nt, top) = if lcs != NONE {
                    // a first phone: each state's senone by the left context its path had
                    let (mut ns, mut nt) = hmm::advance(&self.score[i], &self.token[i], tr);
                    if self.entry[i] > ns[0] {
                        ns[0] = self.entry[i];
                        nt[0] = et;
                    }
                    let mut top = NEG;
                    for j in 0..3 {
                        if ns[j] > NEG {
                            let lc = self.last_phone(nt[j]);
                            let sen = tree.lc_table[lcs as usize + usize::from(lc)][j];
                            ns[j] += row[usize::from(sen)];
                            top = top.max(ns[j]);
                        }
                    }
                    (ns, nt, top)
                } else {
                    hmm::step(
                        &self.score[i],
                        &self.token[i],
                        tr,
                        self.entry[i],
                        sen,
                        || et,
                    )
                };
                self.score[i] = ns;
                self.token[i] = nt;
                self.entry[i] = NEG;
                self.entry_token[i] = NONE;
                best = best.max(top);
            }
            if best == NEG {
                return Err(AlignError::NoPath);
            }
            let mut threshold = best - self.o.beam;
            if cur.len() > self.o.max_hmms {
                tops.clear();
                tops.extend(cur.iter().map(|&b| {
                    let s = self.score[b as usize];
                    s[0].max(s[1]).max(s[2])
                }));
                let k = self.o.max_hmms;
                tops.select_nth_unstable_by(k, |a, b| b.total_cmp(a));
                threshold = threshold.max(tops[k]);
            }
            self.offset += f64::from(best);
            candidates.clear();
            // at the last frame every live phone may end, so that some word does
            let phone_floor = if t + 1 == frames.len() {
                NEG
            } else {
                -self.o.phone_beam
            };
            for &b in &cur {
                let i = b as usize;
                let mut alive = false;
                for v in self.score[i].iter_mut() {
                    if *v >= threshold && *v > NEG {
                        *v -= best;
                        alive = true;
                    } else {
                        *v = NEG;
                    }
                }
                if !alive {
                    continue;
                }
                self.list(b);
                let node = tree.nodes[i];
                let tr = &transitions[usize::from(node.transition)].log_prob;
                let (x, tk) = hmm::exit(&self.score[i], &self.token[i], tr);
                if x < phone_floor || tk == NONE {
                    continue;
                }
                let la = tree.lookahead[i];
                for &c in &tree.children[node.children.0 as usize..node.children.1 as usize] {
                    self.enter(c, x + tree.lookahead[c as usize] - la, tk);
                }
                for &k in &tree.ends[node.ends.0 as usize..node.ends.1 as usize] {
                    candidates.push((k, x - la, tk));
                }
                if let Some(&(_, ci)) = tree.fillers.iter().find(|&&(f, _)| f == b) {
                    candidates.push((FILLER | u32::from(ci), x, tk));
                }
            }
            // word ends after frame t
            let end = (t + 1) as u32;
            let first = self.ends.len();
            let mut best_end = NEG as f64;
            for &(what, x, tk) in &candidates {
                let x = self.offset + f64::from(x);
                let p = self.ends[tk as usize];
                let (score, prev, hist, acoustic) = if what & FILLER != 0 {
                    let pen = self.filler_penalty((what & !FILLER) as u16);
                    let acoustic = x - p.score - f64::from(pen);
                    (x, tk, p.hist, acoustic)
                } else {
                    let w = tree.vocabulary[what as usize].word;
                    let acoustic = x - p.score;
                    let bestp = match self.best_history.get(&(p.end, w)) {
                        Some(&b) => b,
                        None => {
                            let mut bestp = (f64::NEG_INFINITY, NONE, [NONE; 2]);
                            // the group is best first, and no word scores above 0
                            let ceiling = f64::from(self.o.word_insertion);
                            for k in self.group(tk) {
                                let b = &self.ends[k];
                                if b.score + ceiling <= bestp.0 {
                                    break;
                                }
                                let v = b.score + f64::from(self.lm_score(b.hist, w));
                                if v > bestp.0 {
                                    bestp = (v, k as u32, [b.hist[1], w]);
                                }
                            }
                            self.best_history.insert((p.end, w), bestp);
                            bestp
                        }
                    };
                    (acoustic + bestp.0, bestp.1, bestp.2, acoustic)
                };
                if !score.is_finite() {
                    continue;
                }
                let slot = if what & FILLER != 0 {
                    n_vocab + (what & !FILLER) as usize
                } else {
                    what as usize
                };
                let record = WordEnd {
                    what,
                    start: p.end,
                    end,
                    prev,
                    hist,
                    score,
                    acoustic: acoustic as f32,
                };
                match self.last_end[slot] {
                    (e, k) if e == end => {
                        if score > self.ends[k as usize].score {
                            self.ends[k as usize] = record;
                        }
                    }
                    _ => {
                        self.last_end[slot] = (end, self.ends.len() as u32);
                        self.ends.push(record);
                    }
                }
                best_end = best_end.max(score);
            }
            if self.ends.len() > first {
                // the word beam, then the tree entered from the best
                let floor = best_end - f64::from(self.o.word_beam);
                let mut kept = first;
                for k in first..self.ends.len() {
                    if self.ends[k].score >= floor {
                        self.ends[kept] = self.ends[k];
                        kept += 1;
                    }
                }
                self.ends.truncate(kept);
                // best first (ties by pronunciation, so that the order is the same every run)
                self.ends[first..]
                    .sort_by(|a, b| b.score.total_cmp(&a.score).then(a.what.cmp(&b.what)));
                self.ends
                    .truncate(first + (kept - first).min(self.o.max_words.max(1)));
                self.groups.push((end, first as u32));
                let s = (self.ends[first].score - self.offset) as f32;
                self.enter_all(first as u32, s);
            }
            if t % SWEEP == SWEEP - 1 {
                self.sweep();
            }
        }
        self.finish(frames.len())
    }
}
