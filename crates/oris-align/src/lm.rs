//! The phone language model: CMU Sphinx's binary trie n-gram format (`en-us-phone.lm.bin`),
//! read by hand.
//!
//! Contract: [`PhoneLm::parse`] reads a file that sphinxbase's `ngram_model_trie_write_bin`
//! wrote (what `sphinx_lm_convert` makes of an ARPA model; Debian's `pocketsphinx-en-us`
//! installs the en-us phone model at [`DEBIAN_PHONE_LM`]) and gives every n-gram's
//! log-probability and backoff weight in natural log, the word names, and Katz backoff
//! lookups with exactly sphinx's semantics ([`PhoneLm::word_log_prob`]). The layout, all
//! little-endian as sphinx writes it on x86:
//!
//! - the 19 bytes `Trie Language Model` (no terminator), a `u8` order N (1..=5 here), N `u32`
//!   counts (unigrams, bigrams, ...: the counts stored, which include the "blank" middle
//!   n-grams sphinx inserts so that every longer n-gram's prefix exists);
//! - for N > 1 the quantiser: an `i32` (ignored), then for each middle order 2..N-1 a table of
//!   65536 `f32` probabilities and 65536 `f32` backoffs, then 65536 `f32` probabilities of the
//!   longest order;
//! - N1 + 1 unigrams of 12 bytes: `f32` log-probability, `f32` backoff, `u32` index of its
//!   first child in the next order (the extra unigram holds the end of the last range);
//! - for N > 1 the bit-packed trie, reversed (the root is the predicted word, its children the
//!   word before it, and so on): for each middle order n, `count + 1` records of
//!   `w + 32 + p` bits (word id of `w = bits(N1)` bits, a 16-bit backoff code and a 16-bit
//!   probability code, the child index of `p = bits(count of order n+1)` bits), packed LSB
//!   first, in `((count + 1) * bits + 7) / 8 + 8` bytes; then the longest order's
//!   `count + 1` records of `w + 16` bits (word id, probability code) in the same way;
//! - an `i32` byte length, then the words, each NUL-terminated, in id order.
//!
//! Values are in sphinx's log base 1.0001 (`logmath` with `-logbase 1.0001`, no shift) and
//! are converted here to natural log. Every count, offset, child range and word id is checked
//! against the bytes present before anything is allocated for it; a truncated or corrupt file
//! gives a [`ModelError`] naming the file and the reason, never a panic. The trie is decoded
//! into plain tables once (the phone model has 43 words, 1509 bigrams and 21837 trigrams).

use std::collections::HashMap;
use std::path::Path;

use crate::model::bytes::Reader;
use crate::model::{Mdef, ModelError};

/// Where Debian's `pocketsphinx-en-us` package puts the en-us phone language model.
pub const DEBIAN_PHONE_LM: &str = "/usr/share/pocketsphinx/model/en-us/en-us-phone.lm.bin";

/// The file's first bytes.
pub const TRIE_MAGIC: &[u8] = b"Trie Language Model";

/// The longest n-grams this reader takes (sphinxbase's `NGRAM_MAX_ORDER`).
pub const MAX_ORDER: usize = 5;

use crate::model::LN_BASE;

/// Bits of a quantised probability or backoff code.
const QUANT_BITS: usize = 16;
/// Entries in each quantiser table.
const QUANT_BINS: usize = 1 << QUANT_BITS;

/// An n-gram language model over phone names, bound to an acoustic model's CI phones.
#[derive(Clone, Debug)]
pub struct PhoneLm {
    order: usize,
    counts: Vec<usize>,
    words: Vec<String>,
    index: HashMap<String, u32>,
    /// Per unigram: (log-probability, backoff), natural log.
    unigrams: Vec<(f32, f32)>,
    /// Per order 2..=N (index order - 2): n-gram (oldest word first) to (log-probability,
    /// backoff); the backoff of the longest order is 0.
    ngrams: Vec<HashMap<Vec<u32>, (f32, f32)>>,
    /// Each CI phone's word (fillers and phones the model lacks as `SIL`, as pocketsphinx's
    /// allphone search maps them); `u32::MAX` when neither is there.
    ci_word: Vec<u32>,
}

/// Bits needed for values up to `max` (sphinx's `bitarr_required_bits`).
fn required_bits(max: usize) -> usize {
    (usize::BITS - max.leading_zeros()) as usize
}

/// One order of the bit-packed trie.
struct Packed<'a> {
    bytes: &'a [u8],
    total_bits: usize,
    word_bits: usize,
    /// Bits of the child pointer (0 for the longest order).
    next_bits: usize,
    /// Whether records carry a backoff code (middle orders).
    middle: bool,
}

impl Packed<'_> {
    /// `len` bits at bit `offset`, LSB first; bytes past the end read as 0 (the section's
    /// length was checked to hold every record).
    fn bits(&self, offset: usize, len: usize) -> u32 {
        let byte = offset / 8;
        let mut v = 0u64;
        for k in 0..8 {
            if let Some(&b) = self.bytes.get(byte + k) {
                v |= u64::from(b) << (8 * k);
            }
        }
        ((v >> (offset % 8)) & ((1u64 << len) - 1)) as u32
    }
    fn word(&self, i: usize) -> u32 {
        self.bits(i * self.total_bits, self.word_bits)
    }
    /// (probability code, backoff code).
    fn codes(&self, i: usize) -> (usize, usize) {
        let at = i * self.total_bits + self.word_bits;
        if self.middle {
            (
                self.bits(at + QUANT_BITS, QUANT_BITS) as usize,
                self.bits(at, QUANT_BITS) as usize,
            )
        } else {
            (self.bits(at, QUANT_BITS) as usize, 0)
        }
    }
    fn next(&self, i: usize) -> usize {
        let at = i * self.total_bits + self.word_bits + 2 * QUANT_BITS;
        self.bits(at, self.next_bits) as usize
    }
}

impl PhoneLm {
    /// Reads the model in `path` for the CI phones of `mdef`.
    pub fn load(path: &Path, mdef: &Mdef) -> Result<PhoneLm, ModelError> {
        PhoneLm::parse(path, &crate::model::read(path)?, mdef)
    }

    /// Reads Debian's en-us phone model ([`DEBIAN_PHONE_LM`]).
    pub fn load_debian(mdef: &Mdef) -> Result<PhoneLm, ModelError> {
        PhoneLm::load(Path::new(DEBIAN_PHONE_LM), mdef)
    }

    /// Reads the model from the bytes of `file` (see the module contract).
    pub fn parse(file: &Path, data: &[u8], mdef: &Mdef) -> Result<PhoneLm, ModelError> {
        let malformed = |reason: String| ModelError::Malformed {
            file: file.to_path_buf(),
            reason,
        };
        let mut c = Reader::new(file, data); // little-endian, as sphinxbase writes it
        let magic = c.take(TRIE_MAGIC.len(), "the header")?;
        if magic != TRIE_MAGIC {
            return Err(ModelError::BadMagic {
                file: file.to_path_buf(),
                reason: format!(
                    "starts with {:?}, not {:?} (only sphinx's binary trie format is read; \
                     convert ARPA or DMP files with sphinx_lm_convert)",
                    String::from_utf8_lossy(magic),
                    String::from_utf8_lossy(TRIE_MAGIC)
                ),
            });
        }
        let order = usize::from(c.take(1, "the order")?[0]);
        if !(1..=MAX_ORDER).contains(&order) {
            return Err(ModelError::Unsupported {
                file: file.to_path_buf(),
                reason: format!("order {order} (this reader takes 1 to {MAX_ORDER})"),
            });
        }
        let mut counts = Vec::with_capacity(order);
        for n in 1..=order {
            counts.push(c.u32(&format!("the {n}-gram count"))? as usize);
        }
        let n1 = counts[0];
        if n1 == 0 {
            return Err(malformed("no unigrams".into()));
        }
        // sphinx's bit packing takes word and n-gram indices below 2^25
        if let Some(n) = counts.iter().position(|&k| k + 1 >= 1 << 25) {
            return Err(ModelError::Unsupported {
                file: file.to_path_buf(),
                reason: format!(
                    "{} {}-grams (sphinx's packing takes fewer than 2^25)",
                    counts[n],
                    n + 1
                ),
            });
        }

        // the quantiser: (probabilities, backoffs) per middle order, then the longest's
        let mut tables: Vec<(Vec<f32>, Vec<f32>)> = Vec::new();
        if order > 1 {
            c.u32("the quantiser's header")?;
            let floats = |c: &mut Reader, what: &str| -> Result<Vec<f32>, ModelError> {
                let b = c.take_array(QUANT_BINS, 4, what)?;
                Ok(b.chunks_exact(4)
                    .map(|x| f32::from_le_bytes([x[0], x[1], x[2], x[3]]))
                    .collect())
            };
            for n in 2..order {
                let p = floats(&mut c, &format!("the {n}-gram probability table"))?;
                let b = floats(&mut c, &format!("the {n}-gram backoff table"))?;
                tables.push((p, b));
            }
            let p = floats(&mut c, &format!("the {order}-gram probability table"))?;
            tables.push((p, Vec::new()));
        }

        // unigrams
        let raw = c.take_array(n1 + 1, 12, "the unigrams")?;
        let mut unigrams = Vec::with_capacity(n1);
        let mut first_child = Vec::with_capacity(n1 + 1);
        for (w, r) in raw.chunks_exact(12).enumerate() {
            let f = |k: usize| f32::from_le_bytes([r[k], r[k + 1], r[k + 2], r[k + 3]]);
            let next = u32::from_le_bytes([r[8], r[9], r[10], r[11]]) as usize;
            if w < n1 {
                let (p, b) = (f(0), f(4));
                if !p.is_finite() || !b.is_finite() {
                    return Err(malformed(format!("unigram {w} has a non-finite weight")));
                }
                unigrams.push(to_ln(p, b));
            }
            first_child.push(next);
        }

        // the trie's orders
        let mut packed: Vec<Packed> = Vec::new();
        let word_bits = required_bits(n1);
        for n in 2..=order {
            let middle = n < order;
            let next_bits = if middle { required_bits(counts[n]) } else { 0 };
            let quant = if middle { 2 * QUANT_BITS } else { QUANT_BITS };
            let total_bits = word_bits + quant + next_bits;
            let bytes = ((counts[n - 1] + 1) * total_bits).div_ceil(8) + 8;
            let b = c.take(bytes, &format!("the {n}-gram trie"))?;
            packed.push(Packed {
                bytes: b,
                total_bits,
                word_bits,
                next_bits,
                middle,
            });
        }

        // the words
        let len = c.u32("the length of the words")? as usize;
        let text = c.take(len, "the words")?;
        if c.remaining() != 0 {
            return Err(malformed(format!(
                "{} bytes after the words",
                c.remaining()
            )));
        }
        let Some((&0, body)) = text.split_last() else {
            return Err(malformed("the words do not end with a NUL".into()));
        };
        let names: Vec<&[u8]> = body.split(|&b| b == 0).collect();
        if names.len() != n1 {
            return Err(malformed(format!(
                "{} words, but {n1} unigrams",
                names.len()
            )));
        }
        let mut words = Vec::with_capacity(n1);
        let mut index = HashMap::with_capacity(n1);
        for (w, name) in names.into_iter().enumerate() {
            let name = std::str::from_utf8(name)
                .map_err(|_| malformed(format!("word {w} is not UTF-8")))?
                .to_string();
            if index.insert(name.clone(), w as u32).is_some() {
                return Err(malformed(format!("word {name:?} appears twice")));
            }
            words.push(name);
        }

        // decode the trie: ranges of children, checked, then every n-gram
        let ngrams = if order > 1 {
            decode(&malformed, &counts, &first_child, &packed, &tables)?
        } else {
            Vec::new()
        };

        let sil_word = mdef
            .silence()
            .and_then(|s| index.get(&mdef.ci_phones()[s as usize]).copied());
        let ci_word = mdef
            .ci_phones()
            .iter()
            .enumerate()
            .map(|(ci, name)| {
                let own = index.get(name).copied();
                let filler = mdef.is_filler(ci as u16);
                match (own, filler) {
                    (Some(w), false) => w,
                    _ => own.or(sil_word).unwrap_or(u32::MAX),
                }
            })
            .collect();

        Ok(PhoneLm {
            order,
            counts,
            words,
            index,
            unigrams,
            ngrams,
            ci_word,
        })
    }

    /// The longest n-grams (3 for the en-us phone model).
    pub fn order(&self) -> usize {
        self.order
    }

    /// The number of n-grams of each order, unigrams first, as the file states them.
    pub fn counts(&self) -> &[usize] {
        &self.counts
    }

    /// The words (phone names, `<s>`, `</s>`, `<UNK>`), by word id.
    pub fn words(&self) -> &[String] {
        &self.words
    }

    /// A word's id by name (exact).
    pub fn word(&self, name: &str) -> Option<u32> {
        self.index.get(name).copied()
    }

    /// The sentence-start word `<s>`, if the model has it.
    pub fn start(&self) -> Option<u32> {
        self.word("<s>")
    }

    /// The sentence-end word `</s>`, if the model has it.
    pub fn end(&self) -> Option<u32> {
        self.word("</s>")
    }

    /// The word a CI phone is scored as: its own name, or `SIL` for fillers (`+NSN+`,
    /// `+SPN+`) and phones the model lacks, as pocketsphinx's allphone search does; `None`
    /// when neither is there or `ci` is not a phone of the acoustic model it was read for.
    pub fn ci_word(&self, ci: u16) -> Option<u32> {
        self.ci_word
            .get(usize::from(ci))
            .copied()
            .filter(|&w| w != u32::MAX)
    }

    /// A unigram's (log-probability, backoff), natural log.
    pub fn unigram(&self, w: u32) -> Option<(f32, f32)> {
        self.unigrams.get(w as usize).copied()
    }

    /// An n-gram's (log-probability, backoff), natural log, oldest word first (the backoff of
    /// the longest order is 0); `None` when the model does not have it.
    pub fn ngram(&self, words: &[u32]) -> Option<(f32, f32)> {
        match words.len() {
            0 => None,
            1 => self.unigram(words[0]),
            n => self.ngrams.get(n - 2)?.get(words).copied(),
        }
    }

    /// The natural-log probability of word `w` after `history` (oldest first; only its last
    /// `order - 1` words count), with Katz backoff as sphinx computes it: the longest n-gram
    /// of the history's tail and `w` that the model has, plus the backoffs of the longer
    /// contexts. An unknown word id gives `-inf`.
    pub fn word_log_prob(&self, history: &[u32], w: u32) -> f32 {
        let Some((p1, _)) = self.unigram(w) else {
            return f32::NEG_INFINITY;
        };
        let h = &history[history.len().saturating_sub(self.order - 1)..];
        let mut key: Vec<u32> = Vec::with_capacity(h.len() + 1);
        for k in (1..=h.len()).rev() {
            key.clear();
            key.extend_from_slice(&h[h.len() - k..]);
            key.push(w);
            if let Some((p, _)) = self.ngram(&key) {
                return p + self.backoff(h, k);
            }
        }
        p1 + self.backoff(h, 0)
    }

    /// The backoff weights of the contexts of `h`'s tail longer than `k` words.
    fn backoff(&self, h: &[u32], k: usize) -> f32 {
        (k + 1..=h.len())
            .map(|j| self.ngram(&h[h.len() - j..]).map_or(0.0, |(_, b)| b))
            .sum()
    }

    /// The natural-log probability of CI phone `phone` after the CI phones `history` (oldest
    /// first), the phones scored as [`PhoneLm::ci_word`] says: a trigram model uses the last
    /// two phones. A phone with no word gives `-inf`; one in the history ends it there.
    pub fn log_prob(&self, history: &[u16], phone: u16) -> f32 {
        let Some(w) = self.ci_word(phone) else {
            return f32::NEG_INFINITY;
        };
        let mut h: Vec<u32> = Vec::with_capacity(history.len());
        for &p in history.iter().rev().take(self.order - 1) {
            match self.ci_word(p) {
                Some(x) => h.push(x),
                None => break,
            }
        }
        h.reverse();
        self.word_log_prob(&h, w)
    }
}

/// sphinx's log base 1.0001 to natural log.
fn to_ln(p: f32, b: f32) -> (f32, f32) {
    (
        (f64::from(p) * LN_BASE) as f32,
        (f64::from(b) * LN_BASE) as f32,
    )
}

type Ngrams = Vec<HashMap<Vec<u32>, (f32, f32)>>;

/// Every n-gram of the trie, its child ranges checked (each within the next order, in
/// order, the last ending at its count) and its words and codes looked up.
fn decode(
    malformed: &dyn Fn(String) -> ModelError,
    counts: &[usize],
    first_child: &[usize],
    packed: &[Packed],
    tables: &[(Vec<f32>, Vec<f32>)],
) -> Result<Ngrams, ModelError> {
    let order = counts.len();
    let n1 = counts[0];
    let check_ranges = |what: &str, next: &dyn Fn(usize) -> usize, len: usize, child: usize| {
        let mut prev = 0usize;
        for i in 0..=len {
            let v = next(i);
            if v < prev || v > child {
                return Err(malformed(format!(
                    "{what} {i}'s children start at {v}, out of order or past the {child} of the next order"
                )));
            }
            prev = v;
        }
        if next(len) != child {
            return Err(malformed(format!(
                "{what}s' children end at {}, not at the {child} of the next order",
                next(len)
            )));
        }
        Ok(())
    };
    check_ranges("unigram", &|i| first_child[i], n1, counts[1])?;
    for n in 2..order {
        let p = &packed[n - 2];
        check_ranges(
            &format!("{n}-gram"),
            &|i| p.next(i),
            counts[n - 1],
            counts[n],
        )?;
    }
    let mut ngrams: Ngrams = (2..=order)
        .map(|n| HashMap::with_capacity(counts[n - 1]))
        .collect();
    // depth-first over the reversed trie: path[0] is the predicted word, path[k] the k-th
    // word before it
    let mut path = Vec::with_capacity(order);
    for w in 0..n1 {
        path.clear();
        path.push(w as u32);
        walk(
            malformed,
            packed,
            tables,
            &mut ngrams,
            &mut path,
            (first_child[w], first_child[w + 1]),
            n1,
        )?;
    }
    for (k, m) in ngrams.iter().enumerate() {
        if m.len() != counts[k + 1] {
            return Err(malformed(format!(
                "{} distinct {}-grams, the header says {}",
                m.len(),
                k + 2,
                counts[k + 1]
            )));
        }
    }
    Ok(ngrams)
}

fn walk(
    malformed: &dyn Fn(String) -> ModelError,
    packed: &[Packed],
    tables: &[(Vec<f32>, Vec<f32>)],
    ngrams: &mut Ngrams,
    path: &mut Vec<u32>,
    range: (usize, usize),
    n1: usize,
) -> Result<(), ModelError> {
    let depth = path.len(); // the order of the children is depth + 1
    let p = &packed[depth - 1];
    let (probs, backoffs) = &tables[depth - 1];
    let mut last: Option<u32> = None;
    for i in range.0..range.1 {
        let word = p.word(i);
        if word as usize >= n1 {
            return Err(malformed(format!(
                "{}-gram {i} has word {word}, past the {n1} words",
                depth + 1
            )));
        }
        if last.is_some_and(|l| l >= word) {
            return Err(malformed(format!(
                "{}-gram {i}: words of a context out of order",
                depth + 1
            )));
        }
        last = Some(word);
        let (pc, bc) = p.codes(i);
        let prob = probs[pc];
        let bo = if p.middle { backoffs[bc] } else { 0.0 };
        if !prob.is_finite() || !bo.is_finite() || prob < -1e9 || bo < -1e9 {
            return Err(malformed(format!(
                "{}-gram {i} refers to an empty quantiser bin",
                depth + 1
            )));
        }
        path.push(word);
        let key: Vec<u32> = path.iter().rev().copied().collect();
        ngrams[depth - 1].insert(key, to_ln(prob, bo));
        if p.middle {
            walk(
                malformed,
                packed,
                tables,
                ngrams,
                path,
                (p.next(i), p.next(i + 1)),
                n1,
            )?;
        }
        path.pop();
    }
    Ok(())
}
