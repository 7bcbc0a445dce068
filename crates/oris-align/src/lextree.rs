//! The lexical prefix tree a word search runs through: every pronunciation of the vocabulary
//! as a path of phone HMMs from a root, pronunciations that begin alike sharing their first
//! HMMs, and each node's unigram lookahead.
//!
//! Contract: [`LexTree::new`] takes the acoustic model, the language model, the vocabulary
//! (each [`Pronunciation`] a word of the language model and its CI phones, variants as
//! separate entries) and the language weight, and builds the tree once. Every phone inside a
//! word is the triphone of its neighbours within the word, as the model's mdef has it
//! (`unit`, with sphinx's fallbacks). A word's first phone has its left neighbour in another
//! word, unknown to a single tree: the tree has one first phone per first two phones (its
//! right context), and a table of its triphone's senones for every left context
//! ([`LexTree::lc_table`]), from which the search takes each state's senone by the last phone
//! of the word its path came from (pocketsphinx's multiplexed root HMMs). A word's last
//! phone, and a one-phone word, are the context-independent phone (pocketsphinx's first pass
//! fans a last phone out per right context; oris does not yet). Tried before and dropped:
//! *composite senones* (the best of a state's senones over every left or right context, as
//! Sphinx 3's tree has them), 70.1% word error pooled against 67.9% (docs/alignment.md).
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

/// The pronunciations of a CMU Sphinx dictionary (`cmudict-en-us.dict`: a word, `(2)` and
/// so on for its variants, then its phones) for the words of `lm`, as CI phones of `model`;
/// words the model lacks a phone of, and lines without phones, are left out.
pub fn sphinx_dictionary(text: &str, model: &AcousticModel, lm: &NgramModel) -> Vec<Pronunciation> {
    let mut out = Vec::new();
    for line in text.lines() {
        let mut it = line.split_whitespace();
        let Some(head) = it.next() else { continue };
        let word = head.split('(').next().unwrap_or(head);
        let Some(id) = lm.word(word) else { continue };
        let phones: Option<Vec<u16>> = it.map(|p| model.mdef.ci_phone(p)).collect();
        if let Some(phones) = phones.filter(|p| !p.is_empty()) {
            out.push(Pronunciation { word: id, phones });
        }
    }
    out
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
    /// Per node: for a word's first phone, where its rows of [`LexTree::lc_table`] start
    /// (one per CI phone as the left context); `u32::MAX` for the others.
    pub(crate) left_contexts: Vec<u32>,
    /// The senones of a first phone's triphone after each left context.
    pub(crate) lc_table: Vec<[u16; 3]>,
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
        let mut nodes: Vec<Node> = Vec::new();
        let mut parent_of: Vec<u32> = Vec::new();
        let mut key: HashMap<(u32, [u16; 3], u16), u32> = HashMap::new();
        let mut ends_of: Vec<Vec<u32>> = Vec::new();
        let mut roots = Vec::new();
        let mut left_contexts: Vec<u32> = Vec::new();
        let mut lc_table: Vec<[u16; 3]> = Vec::new();
        for (k, p) in vocabulary.iter().enumerate() {
            let ph = &p.phones;
            let mut parent = u32::MAX;
            for i in 0..ph.len() {
                let n = ph.len();
                let (senones, transition) = if i == 0 || i + 1 == n {
                    // a first phone's senones are looked up per left context
                    // (`lc_table`); a last phone, or a word's only one, is the CI phone
                    hmm_of(mdef.ci_unit(ph[i]))
                } else {
                    hmm_of(mdef.unit(ph[i], ph[i - 1], ph[i + 1], WordPosition::Internal))
                };
                // a first phone: one node per first two phones, its left contexts' senones
                // in a table of its own
                let first = i == 0 && n > 1;
                let k = if first {
                    (u32::MAX - 1, [ph[0], ph[1], u16::MAX], u16::MAX)
                } else {
                    (parent, senones, transition)
                };
                let id = *key.entry(k).or_insert_with(|| {
                    nodes.push(Node {
                        senones,
                        transition,
                        children: (0, 0),
                        ends: (0, 0),
                    });
                    if first {
                        left_contexts.push(lc_table.len() as u32);
                        for lc in 0..n_ci as u16 {
                            lc_table.push(mdef.senones(mdef.unit(
                                ph[0],
                                lc,
                                ph[1],
                                WordPosition::Begin,
                            )));
                        }
                    } else {
                        left_contexts.push(u32::MAX);
                    }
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
            left_contexts.push(u32::MAX);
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
        LexTree {
            nodes,
            children,
            ends,
            lookahead,
            roots,
            fillers,
            vocabulary,
            left_contexts,
            lc_table,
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

    /// The pronunciations in the tree, in the order the search's results name them.
    pub fn vocabulary(&self) -> &[Pronunciation] {
        &self.vocabulary
    }
}
