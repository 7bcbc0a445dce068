//! The search graph of a forced alignment: the words in their order, each with its
//! pronunciation variants, optional silence between them, as a network of context-dependent
//! phone HMMs.
//!
//! Contract: [`Graph::forced`] takes the words (each a list of pronunciations of CI phone
//! ids) and the model's definition and gives nodes (one HMM each: its three senones and
//! transition matrix) joined by edges, with the entry and final nodes. Triphones are exact
//! across word boundaries: a word's first phone has a copy per left context that can precede
//! it (silence or the last phone of any variant of the word before), its last phone a copy
//! per right context, and edges join only copies whose contexts agree. Nothing here scores
//! audio or searches; [`crate::align`] does.

use crate::model::{Mdef, WordPosition};

/// What a node stands for in the alignment.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NodeKind {
    /// Phone `phone` (index in the pronunciation) of pronunciation `variant` of word `word`.
    Phone {
        /// Index of the word in the input.
        word: u32,
        /// Which of its pronunciations.
        variant: u32,
        /// Position of the phone in that pronunciation.
        phone: u32,
    },
    /// Silence or a noise (a filler phone) before word `before` (the number of words for
    /// the fillers after the last).
    Silence {
        /// The word that follows.
        before: u32,
    },
}

/// One phone HMM in the graph.
#[derive(Clone, Debug)]
pub struct Node {
    /// What it stands for.
    pub kind: NodeKind,
    /// Its base (CI) phone.
    pub base: u16,
    /// Senone of each emitting state.
    pub senones: [u16; 3],
    /// Index of its transition matrix in the model.
    pub transition: usize,
    /// Nodes that may follow it.
    pub successors: Vec<u32>,
}

/// A network of phone HMMs.
#[derive(Clone, Debug)]
pub struct Graph {
    /// The HMMs.
    pub nodes: Vec<Node>,
    /// Where a path may start.
    pub entries: Vec<u32>,
    /// Where a path may end (its exit at the last frame).
    pub finals: Vec<u32>,
}

/// A word to align: its pronunciations, each a non-empty list of CI phone ids.
#[derive(Clone, Debug)]
pub struct WordModel {
    /// The pronunciations, in the order of preference.
    pub pronunciations: Vec<Vec<u16>>,
    /// HMMs in sequence for each of its phones: 1 for a word (0 counts as 1); more for a
    /// filled pause ("uh", "um"), whose sounds are held: `k` copies of a phone's HMM
    /// make it last at least `3k` frames.
    pub repeat: usize,
}

impl WordModel {
    /// A word said as one of `pronunciations`, each phone one HMM.
    pub fn new(pronunciations: Vec<Vec<u16>>) -> WordModel {
        WordModel {
            pronunciations,
            repeat: 1,
        }
    }
}

impl Graph {
    /// The graph of `words` said in order, with optional fillers at the start, between words
    /// and at the end: `fillers[0]` is silence (the context the words see), the others
    /// noises (breath, cough, "um"), which may follow each other in any order. Words with
    /// no pronunciation, and empty pronunciations, are the caller's error: they are
    /// skipped here.
    pub fn forced(mdef: &Mdef, words: &[WordModel], fillers: &[u16]) -> Graph {
        let silence = fillers[0];
        let repeats: Vec<usize> = words.iter().map(|w| w.repeat.max(1)).collect();
        let words: Vec<Vec<&[u16]>> = words
            .iter()
            .map(|w| {
                w.pronunciations
                    .iter()
                    .filter(|p| !p.is_empty())
                    .map(|p| p.as_slice())
                    .collect()
            })
            .collect();
        let mut g = Graph {
            nodes: Vec::new(),
            entries: Vec::new(),
            finals: Vec::new(),
        };
        // silence[i]: the optional silence before word i (i == n: after the last word)
        let n = words.len();
        let slots: Vec<Vec<u32>> = (0..=n)
            .map(|i| {
                let slot: Vec<u32> = fillers
                    .iter()
                    .map(|&f| {
                        g.push(
                            mdef,
                            NodeKind::Silence { before: i as u32 },
                            f,
                            silence,
                            silence,
                            WordPosition::Single,
                        )
                    })
                    .collect();
                for &a in &slot {
                    let others: Vec<u32> = slot.iter().copied().filter(|&b| b != a).collect();
                    g.nodes[a as usize].successors.extend(others);
                }
                slot
            })
            .collect();
        // Per word and variant: its entry copies keyed by left context and its exit copies
        // keyed by right context.
        // (context, first HMM, last HMM): a held phone is a chain of HMMs
        let mut heads: Vec<Vec<Vec<(u16, u32, u32)>>> = Vec::with_capacity(n);
        let mut tails: Vec<Vec<Vec<(u16, u32, u32)>>> = Vec::with_capacity(n);
        for (i, variants) in words.iter().enumerate() {
            let lefts = contexts(silence, i.checked_sub(1).map(|j| &words[j]), |p| {
                *p.last().unwrap()
            });
            let rights = contexts(silence, words.get(i + 1), |p| p[0]);
            let mut word_heads = Vec::new();
            let mut word_tails = Vec::new();
            for (v, phones) in variants.iter().enumerate() {
                let kind = |k: usize| NodeKind::Phone {
                    word: i as u32,
                    variant: v as u32,
                    phone: k as u32,
                };
                let k = phones.len();
                let mut h = Vec::new();
                let mut t = Vec::new();
                let rep = repeats[i];
                if k == 1 {
                    for &l in &lefts {
                        for &r in &rights {
                            let (first, last) = g.push_held(
                                rep,
                                mdef,
                                kind(0),
                                phones[0],
                                l,
                                r,
                                WordPosition::Single,
                            );
                            h.push((l, first, last));
                            t.push((r, first, last));
                        }
                    }
                    // a single-phone copy is both head and tail; its successors depend on its
                    // right context only, so heads and tails pair by construction.
                } else {
                    for &l in &lefts {
                        let (first, last) = g.push_held(
                            rep,
                            mdef,
                            kind(0),
                            phones[0],
                            l,
                            phones[1],
                            WordPosition::Begin,
                        );
                        h.push((l, first, last));
                    }
                    for &r in &rights {
                        let (first, last) = g.push_held(
                            rep,
                            mdef,
                            kind(k - 1),
                            phones[k - 1],
                            phones[k - 2],
                            r,
                            WordPosition::End,
                        );
                        t.push((r, first, last));
                    }
                    let middle: Vec<(u32, u32)> = (1..k - 1)
                        .map(|j| {
                            g.push_held(
                                rep,
                                mdef,
                                kind(j),
                                phones[j],
                                phones[j - 1],
                                phones[j + 1],
                                WordPosition::Internal,
                            )
                        })
                        .collect();
                    let tail_ids: Vec<u32> = t.iter().map(|&(_, first, _)| first).collect();
                    let first_inner: Vec<u32> = match middle.first() {
                        None => tail_ids.clone(),
                        Some(&(first, _)) => vec![first],
                    };
                    for &(_, _, hlast) in &h {
                        g.nodes[hlast as usize].successors.extend(&first_inner);
                    }
                    for w in middle.windows(2) {
                        g.nodes[w[0].1 as usize].successors.push(w[1].0);
                    }
                    if let Some(&(_, last)) = middle.last() {
                        g.nodes[last as usize].successors.extend(&tail_ids);
                    }
                }
                word_heads.push(h);
                word_tails.push(t);
            }
            heads.push(word_heads);
            tails.push(word_tails);
        }
        // Silence i leads to word i's heads whose left context is silence, and silence
        // before word i may be skipped.
        for i in 0..n {
            for &s in &slots[i] {
                for h in &heads[i] {
                    for &(l, id, _) in h {
                        if l == silence {
                            g.nodes[s as usize].successors.push(id);
                        }
                    }
                }
            }
        }
        // Word i's tails: right context silence goes to silence i+1 (or ends the utterance
        // after the last word); a phone context goes straight to the matching heads of i+1.
        for i in 0..n {
            for (v, t) in tails[i].iter().enumerate() {
                let last = *words[i][v].last().unwrap();
                for &(r, _, id) in t {
                    if r == silence {
                        g.nodes[id as usize].successors.extend(&slots[i + 1]);
                        if i + 1 == n {
                            g.finals.push(id);
                        }
                        continue;
                    }
                    for (u, h) in heads[i + 1].iter().enumerate() {
                        if words[i + 1][u][0] != r {
                            continue;
                        }
                        for &(l, hid, _) in h {
                            if l == last {
                                g.nodes[id as usize].successors.push(hid);
                            }
                        }
                    }
                }
            }
        }
        // The silence between two words is also a path from the words before it to the
        // words after it; silence i may stand alone only at the start and end.
        g.entries.extend(&slots[0]);
        if n > 0 {
            for h in &heads[0] {
                g.entries.extend(
                    h.iter()
                        .filter(|&&(l, ..)| l == silence)
                        .map(|&(_, id, _)| id),
                );
            }
        } else {
            g.finals.extend(&slots[0]);
        }
        g.finals.extend(&slots[n]);
        for node in &mut g.nodes {
            node.successors.sort_unstable();
            node.successors.dedup();
        }
        // An unused silence (no word leads to it) has no predecessors and costs nothing.
        g
    }

    /// `repeat` (at least 1) copies of a phone's HMM, each leading to the next: its first
    /// and last.
    #[allow(clippy::too_many_arguments)]
    fn push_held(
        &mut self,
        repeat: usize,
        mdef: &Mdef,
        kind: NodeKind,
        base: u16,
        left: u16,
        right: u16,
        pos: WordPosition,
    ) -> (u32, u32) {
        let first = self.push(mdef, kind, base, left, right, pos);
        let mut last = first;
        for _ in 1..repeat {
            let next = self.push(mdef, kind, base, left, right, pos);
            self.nodes[last as usize].successors.push(next);
            last = next;
        }
        (first, last)
    }

    fn push(
        &mut self,
        mdef: &Mdef,
        kind: NodeKind,
        base: u16,
        left: u16,
        right: u16,
        pos: WordPosition,
    ) -> u32 {
        let unit = mdef.unit(base, left, right, pos);
        self.nodes.push(Node {
            kind,
            base,
            senones: mdef.senones(unit),
            transition: mdef.transition(unit),
            successors: Vec::new(),
        });
        (self.nodes.len() - 1) as u32
    }

    /// Every senone the graph uses, sorted, once each.
    pub fn senones(&self) -> Vec<u16> {
        let mut s: Vec<u16> = self.nodes.iter().flat_map(|n| n.senones).collect();
        s.sort_unstable();
        s.dedup();
        s
    }
}

/// The contexts a neighbouring word can give: silence, and the chosen phone of each of its
/// variants.
fn contexts(
    silence: u16,
    neighbour: Option<&Vec<&[u16]>>,
    pick: impl Fn(&[u16]) -> u16,
) -> Vec<u16> {
    let mut c = vec![silence];
    if let Some(variants) = neighbour {
        c.extend(variants.iter().map(|p| pick(p)));
    }
    c.sort_unstable();
    c.dedup();
    c
}
