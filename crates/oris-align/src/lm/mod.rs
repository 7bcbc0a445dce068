//! N-gram language models in CMU Sphinx's binary trie format (`en-us-phone.lm.bin`,
//! `en-us.lm.bin`), read by hand.
//!
//! Contract: [`NgramModel::parse`] reads a file that sphinxbase's `ngram_model_trie_write_bin`
//! wrote (what `sphinx_lm_convert` makes of an ARPA model; Debian's `pocketsphinx-en-us`
//! installs the en-us phone model at [`DEBIAN_PHONE_LM`] and the word trigram model at
//! [`DEBIAN_WORD_LM`]) and gives every n-gram's log-probability and backoff weight in natural
//! log, the word names, and Katz backoff lookups with exactly sphinx's semantics
//! ([`NgramModel::word_log_prob`]). [`PhoneLm`] is such a model bound to an acoustic model's
//! CI phones. The layout, all little-endian as sphinx writes it on x86:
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
//! gives a [`ModelError`] naming the file and the reason, never a panic: the whole trie is
//! walked once when it is read (every record's word, order within its context and quantiser
//! codes), so that lookups afterwards need no checks that could fail. The trie is not
//! decoded: lookups binary-search the bit-packed records in the file's own bytes, which are
//! kept (27 MB for the word model's 72,547 words, 2,051,547 bigrams and 1,669,625 trigrams;
//! a table of every n-gram would take ten times that).

use std::collections::HashMap;
use std::path::Path;

use crate::model::bytes::Reader;
use crate::model::ModelError;

mod phone;
pub use phone::PhoneLm;

/// Where Debian's `pocketsphinx-en-us` package puts the en-us phone language model.
pub const DEBIAN_PHONE_LM: &str = "/usr/share/pocketsphinx/model/en-us/en-us-phone.lm.bin";

/// Where Debian's `pocketsphinx-en-us` package puts the en-us word trigram model.
pub const DEBIAN_WORD_LM: &str = "/usr/share/pocketsphinx/model/en-us/en-us.lm.bin";

/// The file's first bytes.
pub const TRIE_MAGIC: &[u8] = b"Trie Language Model";

/// The longest n-grams this reader takes (sphinxbase's `NGRAM_MAX_ORDER`).
pub const MAX_ORDER: usize = 5;

use crate::model::LN_BASE;

/// Bits of a quantised probability or backoff code.
const QUANT_BITS: usize = 16;
/// Entries in each quantiser table.
const QUANT_BINS: usize = 1 << QUANT_BITS;

/// An n-gram language model read from sphinx's binary trie (see the module contract).
#[derive(Clone, Debug)]
pub struct NgramModel {
    order: usize,
    counts: Vec<usize>,
    words: Vec<String>,
    index: HashMap<String, u32>,
    /// Per unigram: (log-probability, backoff), natural log.
    unigrams: Vec<(f32, f32)>,
    /// Per unigram and one more: the first of its children among the bigrams.
    first_child: Vec<u32>,
    /// The file's bytes: the trie's orders are read from them in place.
    data: Vec<u8>,
    /// Per order 2..=N (index order - 2): where its records are and how they are packed.
    layouts: Vec<Layout>,
    /// Per order 2..=N: the quantiser's probabilities and (middle orders) backoffs, natural log.
    tables: Vec<(Vec<f32>, Vec<f32>)>,
    /// Per order 2..=N: the records of the order below whose children are not in word
    /// order (sphinx's writer leaves a few: 2 contexts of en-us.lm.bin's trigrams), in order;
    /// their children are searched one by one.
    unsorted: Vec<Vec<u32>>,
}

/// Bits needed for values up to `max` (sphinx's `bitarr_required_bits`).
fn required_bits(max: usize) -> usize {
    (usize::BITS - max.leading_zeros()) as usize
}

/// Where one order of the bit-packed trie is in the file and how its records are packed.
#[derive(Clone, Copy, Debug)]
struct Layout {
    at: usize,
    len: usize,
    total_bits: usize,
    word_bits: usize,
    /// Bits of the child pointer (0 for the longest order).
    next_bits: usize,
    /// Whether records carry a backoff code (middle orders).
    middle: bool,
}

/// One order of the bit-packed trie, over the file's bytes.
struct Packed<'a> {
    bytes: &'a [u8],
    layout: Layout,
}

impl Packed<'_> {
    /// `len` bits at bit `offset`, LSB first; bytes past the end read as 0 (the section's
    /// length was checked to hold every record).
    fn bits(&self, offset: usize, len: usize) -> u32 {
        let byte = offset / 8;
        let v = match self.bytes.get(byte..byte + 8) {
            Some(b) => u64::from_le_bytes([b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]]),
            None => {
                let mut v = 0u64;
                for k in 0..8 {
                    if let Some(&b) = self.bytes.get(byte + k) {
                        v |= u64::from(b) << (8 * k);
                    }
                }
                v
            }
        };
        ((v >> (offset % 8)) & ((1u64 << len) - 1)) as u32
    }
    fn word(&self, i: usize) -> u32 {
        self.bits(i * self.layout.total_bits, self.layout.word_bits)
    }
    /// (probability code, backoff code).
    fn codes(&self, i: usize) -> (usize, usize) {
        let at = i * self.layout.total_bits + self.layout.word_bits;
        if self.layout.middle {
            (
                self.bits(at + QUANT_BITS, QUANT_BITS) as usize,
                self.bits(at, QUANT_BITS) as usize,
            )
        } else {
            (self.bits(at, QUANT_BITS) as usize, 0)
        }
    }
    fn next(&self, i: usize) -> usize {
        let at = i * self.layout.total_bits + self.layout.word_bits + 2 * QUANT_BITS;
        self.bits(at, self.layout.next_bits) as usize
    }
}

impl NgramModel {
    /// Reads the model in `path`.
    pub fn load(path: &Path) -> Result<NgramModel, ModelError> {
        NgramModel::from_bytes(path, crate::model::read(path)?)
    }

    /// Reads the model from the bytes of `file` (see the module contract).
    pub fn parse(file: &Path, data: &[u8]) -> Result<NgramModel, ModelError> {
        NgramModel::from_bytes(file, data.to_vec())
    }

    /// Reads the model from the bytes of `file`, keeping them.
    pub fn from_bytes(file: &Path, data: Vec<u8>) -> Result<NgramModel, ModelError> {
        let malformed = |reason: String| ModelError::Malformed {
            file: file.to_path_buf(),
            reason,
        };
        let mut c = Reader::new(file, &data); // little-endian, as sphinxbase writes it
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
                    .map(|v| (f64::from(v) * LN_BASE) as f32)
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
            let next = u32::from_le_bytes([r[8], r[9], r[10], r[11]]);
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
        let mut layouts: Vec<Layout> = Vec::new();
        let word_bits = required_bits(n1);
        for n in 2..=order {
            let middle = n < order;
            let next_bits = if middle { required_bits(counts[n]) } else { 0 };
            let quant = if middle { 2 * QUANT_BITS } else { QUANT_BITS };
            let total_bits = word_bits + quant + next_bits;
            let len = ((counts[n - 1] + 1) * total_bits).div_ceil(8) + 8;
            let at = c.pos();
            c.take(len, &format!("the {n}-gram trie"))?;
            layouts.push(Layout {
                at,
                len,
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

        let model = NgramModel {
            order,
            counts,
            words,
            index,
            unigrams,
            first_child,
            data,
            layouts,
            tables,
            unsorted: Vec::new(),
        };
        let unsorted = model.validate(&malformed)?;
        Ok(NgramModel { unsorted, ..model })
    }

    /// Order `n`'s records (2..=N).
    fn packed(&self, n: usize) -> Packed<'_> {
        let layout = self.layouts[n - 2];
        Packed {
            bytes: &self.data[layout.at..layout.at + layout.len],
            layout,
        }
    }

    /// The children (in order `n + 1`) of record `i` of order `n`.
    fn children(&self, n: usize, i: usize) -> (usize, usize) {
        if n == 1 {
            (
                self.first_child[i] as usize,
                self.first_child[i + 1] as usize,
            )
        } else {
            let p = self.packed(n);
            (p.next(i), p.next(i + 1))
        }
    }

    /// Every child range within the next order and in order (sphinx's writer may leave a few
    /// records past the last range: en-us.lm.bin's unigrams' children end 6 bigrams before
    /// its count; they are never reached); every
    /// record's word a word, the words of a context strictly increasing (so lookups may
    /// binary-search them) and its quantiser codes on filled bins.
    fn validate(
        &self,
        malformed: &dyn Fn(String) -> ModelError,
    ) -> Result<Vec<Vec<u32>>, ModelError> {
        let order = self.order;
        let n1 = self.counts[0];
        // reach[n - 1]: how many records of order n a lookup can reach
        let mut reach = vec![n1];
        for n in 1..order {
            let (len, child) = (reach[n - 1], self.counts[n]);
            let next = |i: usize| {
                if n == 1 {
                    self.first_child[i] as usize
                } else {
                    self.packed(n).next(i)
                }
            };
            let mut prev = 0usize;
            for i in 0..=len {
                let v = next(i);
                if v < prev || v > child {
                    return Err(malformed(format!(
                        "{n}-gram {i}'s children start at {v}, out of order or past the {child} of the next order"
                    )));
                }
                prev = v;
            }
            reach.push(next(len));
        }
        let mut unsorted = vec![Vec::new(); order.saturating_sub(1)];
        for n in 2..=order {
            let p = self.packed(n);
            let (probs, backoffs) = &self.tables[n - 2];
            for parent in 0..reach[n - 2] {
                let (a, b) = self.children(n - 1, parent);
                let mut last: Option<u32> = None;
                for i in a..b {
                    let word = p.word(i);
                    if word as usize >= n1 {
                        return Err(malformed(format!(
                            "{n}-gram {i} has word {word}, past the {n1} words"
                        )));
                    }
                    if last.is_some_and(|l| l >= word)
                        && unsorted[n - 2].last() != Some(&(parent as u32))
                    {
                        unsorted[n - 2].push(parent as u32);
                    }
                    last = Some(word);
                    let (pc, bc) = p.codes(i);
                    let prob = probs[pc];
                    let bo = if p.layout.middle { backoffs[bc] } else { 0.0 };
                    // an unfilled bin holds sphinx's -inf stand-in (about -1e9 nats here)
                    if !prob.is_finite() || !bo.is_finite() || prob < -1e5 || bo < -1e5 {
                        return Err(malformed(format!(
                            "{n}-gram {i} refers to an empty quantiser bin"
                        )));
                    }
                }
            }
        }
        Ok(unsorted)
    }

    /// The longest n-grams (3 for the en-us models).
    pub fn order(&self) -> usize {
        self.order
    }

    /// The number of n-grams of each order, unigrams first, as the file states them.
    pub fn counts(&self) -> &[usize] {
        &self.counts
    }

    /// The words, by word id.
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

    /// A unigram's (log-probability, backoff), natural log.
    pub fn unigram(&self, w: u32) -> Option<(f32, f32)> {
        self.unigrams.get(w as usize).copied()
    }

    /// An n-gram's (log-probability, backoff), natural log, oldest word first (the backoff of
    /// the longest order is 0); `None` when the model does not have it.
    pub fn ngram(&self, words: &[u32]) -> Option<(f32, f32)> {
        let (&last, context) = words.split_last()?;
        if context.is_empty() {
            return self.unigram(last);
        }
        let k = words.len();
        if k > self.order || last as usize >= self.counts[0] {
            return None;
        }
        // the reversed trie: from the predicted word back through its history
        let mut parent = last as usize;
        let mut range = self.children(1, parent);
        let mut i = 0;
        for (depth, &w) in context.iter().rev().enumerate() {
            let n = depth + 2;
            let p = self.packed(n);
            let (mut lo, mut hi) = range;
            let mut found = None;
            if self.unsorted[n - 2].binary_search(&(parent as u32)).is_ok() {
                found = (lo..hi).find(|&k| p.word(k) == w);
                lo = hi;
            }
            while lo < hi {
                let mid = (lo + hi) / 2;
                match p.word(mid).cmp(&w) {
                    std::cmp::Ordering::Less => lo = mid + 1,
                    std::cmp::Ordering::Greater => hi = mid,
                    std::cmp::Ordering::Equal => {
                        found = Some(mid);
                        break;
                    }
                }
            }
            i = found?;
            parent = i;
            if n < k {
                range = self.children(n, i);
            }
        }
        let p = self.packed(k);
        let (pc, bc) = p.codes(i);
        let (probs, backoffs) = &self.tables[k - 2];
        let bo = if p.layout.middle { backoffs[bc] } else { 0.0 };
        Some((probs[pc], bo))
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
        let mut key = [0u32; MAX_ORDER];
        for k in (1..=h.len()).rev() {
            key[..k].copy_from_slice(&h[h.len() - k..]);
            key[k] = w;
            if let Some((p, _)) = self.ngram(&key[..=k]) {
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
}

/// sphinx's log base 1.0001 to natural log.
fn to_ln(p: f32, b: f32) -> (f32, f32) {
    (
        (f64::from(p) * LN_BASE) as f32,
        (f64::from(b) * LN_BASE) as f32,
    )
}
