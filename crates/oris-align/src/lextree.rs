//! The lexical prefix tree a word search runs through: every pronunciation of the vocabulary
//! as a path of phone HMMs from a root, pronunciations that begin alike sharing their first
//! HMMs, and each node's unigram lookahead.
//!
//! Contract: [`LexTree::new`] takes the acoustic model, the language model, the vocabulary
//! (each [`Pronunciation`] a word of the language model and its CI phones, variants as
//! separate entries) and the language weight, and builds the tree once. Every phone inside a
//! word is the triphone of its neighbours within the word, as the model's mdef has it
//! (`unit`, with sphinx's fallbacks). A word's first phone has its left neighbour in another
//! word, unknown to a single tree: each of its states is a *composite senone*, the best
//! (max) of the senones its triphones have over every left context (its right context, the
//! word's second phone, is known), as Sphinx 3's lexical tree does; so the 42 roots become
//! one per first two phones. A word's last phone, and a one-phone word's only one, is the
//! context-independent phone (pocketsphinx's first pass fans a last phone out per right
//! context; composites over every right context were tried and made the recordings' word
//! error worse, 75.2% and 73.1% against 70.1% pooled: the max fits any neighbour and so
//! favours short words). Composites are numbered after the model's senones
//! ([`LexTree::composites`]); a search computes their scores per frame from the senones'.
//! Nodes are shared where the path from the root and the HMM (senones and transition
//! matrix) are the same. A one-phone word ends at its root. A node's lookahead is the language weight times the best unigram log-probability
//! of the words ending at or below it, so a path is charged what the best word it can
//! still become would cost before the word is known. The filler words of the model's
//! `noisedict` (silence, noises) are nodes apart, with no children. The tree holds no
//! per-utterance state; [`crate::words`] searches it.

use std::collections::HashMap;

use crate::lm::NgramModel;
use crate::model::{AcousticModel, WordPosition};

/// A pronunciation of a word of the language model.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Pronunciation {
    /// The word's id in the language model.
    pub word: u32,
    /// Its phones, CI phone ids of the acoustic model.
    pub phones: Vec<u16>,
}

/// A node of the tree: one phone HMM.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Node {
    /// The senones of its three states.
    pub senones: [u16; 3],
    /// Its transition matrix (an index into the model's transitions).
    pub transition: u16,
    /// Its children, a range of [`LexTree::children`].
    pub children: (u32, u32),
    /// The pronunciations that end here, a range of [`LexTree::ends`].
    pub ends: (u32, u32),
}

/// The vocabulary's prefix tree (see the module contract).
#[derive(Clone, Debug)]
pub struct LexTree {
    pub(crate) nodes: Vec<Node>,
    pub(crate) children: Vec<u32>,
    pub(crate) ends: Vec<u32>,
    /// Per node: the language weight times the best unigram log-probability below it.
    pub(crate) lookahead: Vec<f32>,
    /// The roots (first phones), node ids.
    pub(crate) roots: Vec<u32>,
    /// The fillers: node id and CI phone.
    pub(crate) fillers: Vec<(u32, u16)>,
    pub(crate) vocabulary: Vec<Pronunciation>,
    /// The model's senones: composite `k` is senone number `n_senones + k`.
    pub(crate) n_senones: usize,
    /// Per composite: its member senones, a range of [`LexTree::members`].
    pub(crate) composites: Vec<(u32, u32)>,
    pub(crate) members: Vec<u16>,
}

/// The composite senones of a tree being built, each set of member senones once.
#[derive(Default)]
struct Composites {
    index: HashMap<Vec<u16>, u16>,
    ranges: Vec<(u32, u32)>,
    members: Vec<u16>,
}

impl Composites {
    /// The senone id of the composite of `set` (a plain senone when the set has one member).
    fn of(&mut self, mut set: Vec<u16>, n_senones: usize) -> u16 {
        set.sort_unstable();
        set.dedup();
        if set.len() == 1 {
            return set[0];
        }
        if let Some(&id) = self.index.get(&set) {
            return id;
        }
        // (senone ids are 16 bits: a model too big for more composites gets its member)
        let Ok(id) = u16::try_from(n_senones + self.ranges.len()) else {
            return set[0];
        };
        let a = self.members.len() as u32;
        self.members.extend_from_slice(&set);
        self.ranges.push((a, self.members.len() as u32));
        self.index.insert(set, id);
        id
    }
}

impl LexTree {
    /// The tree of `vocabulary` (pronunciations with no phones, or with a phone the model
    /// lacks, are left out) and the model's fillers.
    pub fn new(
        model: &AcousticModel,
        lm: &NgramModel,
        vocabulary: Vec<Pronunciation>,
        lm_weight: f32,
    ) -> LexTree {
        let mdef = &model.mdef;
        let n_ci = mdef.ci_phones().len();
        let vocabulary: Vec<Pronunciation> = vocabulary
            .into_iter()
            .filter(|p| {
                !p.phones.is_empty()
                    && p.phones.iter().all(|&c| usize::from(c) < n_ci)
                    && lm.unigram(p.word).is_some()
            })
            .collect();
        let hmm_of = |unit| {
            let s = mdef.senones(unit);
            (s, mdef.transition(unit) as u16)
        };
        let n_senones = mdef.n_senones();
        // the contexts another word can give: every phone that is not a filler, and silence
        let contexts: Vec<u16> = (0..n_ci as u16)
            .filter(|&c| !mdef.is_filler(c) || Some(c) == mdef.silence())
            .collect();
        let mut composites = Composites::default();
        let mut edge_cache: HashMap<(u16, u16, u16, u8), [u16; 3]> = HashMap::new();
        // the composite states of `base` with left context `left` (or every one, for
        // u16::MAX) and right `right` (likewise) at `pos`
        let mut edge = |base: u16, left: u16, right: u16, pos: WordPosition| -> [u16; 3] {
            *edge_cache
                .entry((base, left, right, pos as u8))
                .or_insert_with(|| {
                    let lefts: &[u16] = if left == u16::MAX { &contexts } else { &[left] };
                    let rights: &[u16] = if right == u16::MAX {
                        &contexts
                    } else {
                        &[right]
                    };
                    let mut sets: [Vec<u16>; 3] = Default::default();
                    for &l in lefts {
                        for &r in rights {
                            let s = mdef.senones(mdef.unit(base, l, r, pos));
                            for j in 0..3 {
                                sets[j].push(s[j]);
                            }
                        }
                    }
                    let [a, b, c] = sets;
                    [
                        composites.of(a, n_senones),
                        composites.of(b, n_senones),
                        composites.of(c, n_senones),
                    ]
                })
        };
        let mut nodes: Vec<Node> = Vec::new();
        let mut parent_of: Vec<u32> = Vec::new();
        let mut key: HashMap<(u32, [u16; 3], u16), u32> = HashMap::new();
        let mut ends_of: Vec<Vec<u32>> = Vec::new();
        let mut roots = Vec::new();
        for (k, p) in vocabulary.iter().enumerate() {
            let ph = &p.phones;
            let mut parent = u32::MAX;
            for i in 0..ph.len() {
                let n = ph.len();
                let (senones, transition) = if i == 0 && n > 1 {
                    let t = hmm_of(mdef.ci_unit(ph[0])).1;
                    (edge(ph[0], u16::MAX, ph[1], WordPosition::Begin), t)
                } else if i + 1 == n {
                    // a last phone, or a word's only one (composites over every right
                    // context made the recordings' word error worse: docs/alignment.md)
                    hmm_of(mdef.ci_unit(ph[i]))
                } else {
                    hmm_of(mdef.unit(ph[i], ph[i - 1], ph[i + 1], WordPosition::Internal))
                };
                let id = *key.entry((parent, senones, transition)).or_insert_with(|| {
                    nodes.push(Node {
                        senones,
                        transition,
                        children: (0, 0),
                        ends: (0, 0),
                    });
                    parent_of.push(parent);
                    ends_of.push(Vec::new());
                    if parent == u32::MAX {
                        roots.push((nodes.len() - 1) as u32);
                    }
                    (nodes.len() - 1) as u32
                });
                parent = id;
            }
            ends_of[parent as usize].push(k as u32);
        }
        // the fillers: each filler phone of the noise dictionary once
        let mut fillers = Vec::new();
        for (_, phone) in &model.noise_words {
            let Some(ci) = mdef.ci_phone(phone) else {
                continue;
            };
            if fillers.iter().any(|&(_, c)| c == ci) {
                continue;
            }
            let (senones, transition) = hmm_of(mdef.ci_unit(ci));
            nodes.push(Node {
                senones,
                transition,
                children: (0, 0),
                ends: (0, 0),
            });
            parent_of.push(u32::MAX);
            ends_of.push(Vec::new());
            fillers.push(((nodes.len() - 1) as u32, ci));
        }
        // children and ends as ranges (a node's children are after it: parents come first)
        let mut kids: Vec<Vec<u32>> = vec![Vec::new(); nodes.len()];
        for (n, &p) in parent_of.iter().enumerate() {
            if p != u32::MAX {
                kids[p as usize].push(n as u32);
            }
        }
        let mut children = Vec::with_capacity(nodes.len());
        let mut ends = Vec::with_capacity(vocabulary.len());
        for (n, node) in nodes.iter_mut().enumerate() {
            let a = children.len() as u32;
            children.extend_from_slice(&kids[n]);
            node.children = (a, children.len() as u32);
            let a = ends.len() as u32;
            ends.extend_from_slice(&ends_of[n]);
            node.ends = (a, ends.len() as u32);
        }
        // lookahead, bottom up (children have higher ids than their parents)
        let mut lookahead = vec![f32::NEG_INFINITY; nodes.len()];
        for n in (0..nodes.len()).rev() {
            let node = nodes[n];
            let mut best = f32::NEG_INFINITY;
            for &k in &ends[node.ends.0 as usize..node.ends.1 as usize] {
                let w = vocabulary[k as usize].word;
                best = best.max(lm.unigram(w).map_or(f32::NEG_INFINITY, |u| u.0));
            }
            best *= lm_weight;
            for &c in &children[node.children.0 as usize..node.children.1 as usize] {
                best = best.max(lookahead[c as usize]);
            }
            lookahead[n] = best;
        }
        for &(n, _) in &fillers {
            lookahead[n as usize] = 0.0;
        }
        let Composites {
            ranges, members, ..
        } = composites;
        LexTree {
            nodes,
            children,
            ends,
            lookahead,
            roots,
            fillers,
            vocabulary,
            n_senones,
            composites: ranges,
            members,
        }
    }

    /// The number of phone HMMs in the tree, fillers included.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// True when the tree has no HMMs.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// The number of composite senones (numbered after the model's senones).
    pub fn composites(&self) -> usize {
        self.composites.len()
    }

    /// The pronunciations in the tree, in the order the search's results name them.
    pub fn vocabulary(&self) -> &[Pronunciation] {
        &self.vocabulary
    }
}
