//! Forced alignment: the best path of feature frames through a [`Graph`], by beam-pruned
//! Viterbi search, and the phones and words it passes with their frames.
//!
//! Contract: [`align`] takes the model, the 39-dimensional feature frames of the utterance
//! (100 per second, from [`crate::frontend`]) and the words with their pronunciations, and
//! gives every phone and word with its first frame, its end frame (exclusive) and a score:
//! the mean per-frame log-likelihood of its frames relative to the best senone of each frame
//! among the text's and the context-independent ones (0 is a perfect fit), and a confidence
//! in 0..1 derived from it. Frames are scored in
//! fixed chunks, so memory grows with the number of phone entries the search keeps, not with
//! the number of senones times frames. The result is the same on every run and machine
//! (no threads, no randomness). Times in seconds are the caller's business
//! ([`Alignment::boundary_seconds`] gives the convention).

use crate::graph::{Graph, NodeKind, WordModel};
use crate::hmm::{self, NEG, NONE};
use crate::model::AcousticModel;
use crate::score::SenoneScorer;

/// Search settings.
#[derive(Clone, Copy, Debug)]
pub struct Options {
    /// Paths more than this far (natural log) below the best at a frame are dropped.
    pub beam: f32,
    /// Log-probability of entering an optional silence (sphinx's `-silprob`, 0.005).
    pub silence_log_prob: f32,
    /// Log-probability of entering a noise filler (breath, cough; sphinx's `-fillprob`
    /// is 1e-8, which all but forbids them; 1e-4 lets a cough be a cough).
    pub noise_log_prob: f32,
    /// Cost (nats per frame) of silence at a loud frame, per unit of loudness above
    /// [`Options::silence_loudness_floor`]; 0 turns it off. The model's silence fits quiet
    /// vowels and hums (a held "um", the nasal of a drawn-out "and") as well as the words
    /// do, even at the loudness of speech, where it should not: loudness is a frame's c0
    /// placed between the recording's 10th (0) and 90th (1) percentiles.
    pub silence_loudness_cost: f32,
    /// The loudness (0 = the recording's 10th percentile of c0, 1 = its 90th) above which
    /// silence costs [`Options::silence_loudness_cost`] per unit.
    pub silence_loudness_floor: f32,
    /// How far each feature's spread over the recording is moved toward the acoustic
    /// model's ([`crate::spread`]): 0 leaves the features as the front end made them, 1
    /// gives them the model's spread; chosen on the eight reference recordings
    /// (docs/alignment.md).
    pub spread_strength: f32,
    /// The longest silence (frames) right before a word's first "p" or "b" that is taken
    /// for the stop's closure and given to it ([`crate::closure`]); 0 keeps every silence.
    pub closure_max_frames: usize,
    /// Back-pointers kept before the first garbage collection of those no live path
    /// reaches (then twice what survived); it bounds the search's memory, not its result.
    pub collect_after: usize,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            beam: 200.0,
            silence_log_prob: 0.005f32.ln(),
            noise_log_prob: 1e-4f32.ln(),
            // chosen on the six reference recordings (docs/alignment.md)
            silence_loudness_cost: 2.0,
            silence_loudness_floor: 0.2,
            spread_strength: crate::spread::STRENGTH,
            closure_max_frames: crate::closure::MAX_CLOSURE_FRAMES,
            collect_after: 1 << 16,
        }
    }
}

/// Why an alignment has no result.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum AlignError {
    /// There is no audio to align.
    #[error("the audio has no samples")]
    NoFrames,
    /// A word has no pronunciation the model can say.
    #[error("word {0} has no pronunciation")]
    NoPronunciation(usize),
    /// The audio is too short for the phones of the text.
    #[error("the audio ({frames} frames of 10 ms) is too short for the text ({needed} phones need at least {needed_frames} frames)")]
    TooShort {
        /// Frames in the audio.
        frames: usize,
        /// Phones in the shortest pronunciation of the text.
        needed: usize,
        /// Frames they need.
        needed_frames: usize,
    },
    /// Audio too short for recognition: a phone needs three frames.
    #[error("the audio ({frames} frames of 10 ms) is too short to recognise: a phone needs 3")]
    TooShortToRecognise {
        /// Frames in the audio.
        frames: usize,
    },
    /// The model has no `SIL` phone to put between words.
    #[error("the acoustic model has no SIL phone")]
    NoSilence,
    /// No path reached the end of the audio, even without pruning.
    #[error("no path through the model reached the end of the audio, even without pruning")]
    NoPath,
}

/// A phone of the alignment.
#[derive(Clone, Debug, PartialEq)]
pub struct TimedPhone {
    /// Base (CI) phone id.
    pub phone: u16,
    /// Where in the words it is, or `None` for silence, noise and recognised phones.
    pub word: Option<PhoneOfWord>,
    /// First frame.
    pub start: usize,
    /// End frame, exclusive.
    pub end: usize,
    /// Mean per-frame log-likelihood relative to each frame's best senone (<= 0).
    pub score: f32,
}

/// Which phone of which word a [`TimedPhone`] is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PhoneOfWord {
    /// Index of the word in the input.
    pub word: usize,
    /// Which of its pronunciations was heard.
    pub variant: usize,
    /// Position of the phone in that pronunciation.
    pub position: usize,
}

/// A word of the alignment.
#[derive(Clone, Debug, PartialEq)]
pub struct TimedWord {
    /// Index of the word in the input.
    pub word: usize,
    /// Which of its pronunciations was heard.
    pub variant: usize,
    /// First frame.
    pub start: usize,
    /// End frame, exclusive.
    pub end: usize,
    /// Mean per-frame relative log-likelihood of its phones.
    pub score: f32,
    /// 0..1: how well the audio fits the word (1 when every frame's best senone is on the
    /// path).
    pub confidence: f32,
}

/// The result of an alignment.
#[derive(Clone, Debug, PartialEq)]
pub struct Alignment {
    /// Every phone and silence, in order, covering all frames.
    pub phones: Vec<TimedPhone>,
    /// Every word, in order.
    pub words: Vec<TimedWord>,
    /// Frames in the utterance.
    pub frames: usize,
}

impl Alignment {
    /// The time in seconds of the boundary before `frame`: t x 10 ms, the convention of
    /// pocketsphinx, HTK and the Montreal Forced Aligner (frame t's 25.6 ms window starts
    /// there). The last boundary is the audio's end. (Midway between frame centres,
    /// t x 10 + 7.8 ms, measured 2 ms worse against MFA references.)
    pub fn boundary_seconds(frame: usize, frames: usize, duration: f64) -> f64 {
        if frame == 0 {
            0.0
        } else if frame >= frames {
            duration
        } else {
            // frame / 100 is the nearest double to the time, as a decimal reader expects
            // (0.35, not 0.35000000000000003); the front end refuses other frame rates
            (frame as f64 / 100.0).min(duration)
        }
    }
}

/// Where a recording's quiet and loud frames lie on c0 (the cepstral mean normalised log
/// energy): its 10th and 90th percentiles.
struct Loudness {
    quiet: f32,
    span: f32,
}

impl Loudness {
    fn of(frames: &[[f32; 39]]) -> Loudness {
        let mut c0: Vec<f32> = frames.iter().map(|f| f[0]).collect();
        let mut at = |q: f64| {
            let k = ((c0.len() - 1) as f64 * q).round() as usize;
            *c0.select_nth_unstable_by(k, f32::total_cmp).1
        };
        let (quiet, loud) = (at(0.1), at(0.9));
        Loudness {
            quiet,
            span: (loud - quiet).max(1e-3),
        }
    }

    /// The cost of silence at a frame of this c0 (>= 0).
    fn silence_cost(&self, c0: f32, options: &Options) -> f32 {
        let above = (c0 - self.quiet) / self.span - options.silence_loudness_floor;
        options.silence_loudness_cost * above.max(0.0)
    }
}

/// A node entry kept for the backtrace.
#[derive(Clone, Copy)]
struct Entry {
    node: u32,
    start: u32,
    /// The entry before it, or u32::MAX.
    prev: u32,
    /// Path score (absolute, relative to frame bests) when the node was entered, its entry
    /// cost included.
    score: f64,
    /// The node's entry cost (a filler's silence or noise probability), which belongs to
    /// the choice of entering it, not to the phone before.
    cost: f32,
}

/// Aligns `frames` to `words` said in order.
pub fn align(
    model: &AcousticModel,
    frames: &[[f32; 39]],
    words: &[WordModel],
    options: &Options,
) -> Result<Alignment, AlignError> {
    if frames.is_empty() {
        return Err(AlignError::NoFrames);
    }
    // the speaker's spread of each feature moved part of the way toward the model's, as
    // the frames are scored
    let normalisation = crate::spread::for_model(model, frames, options.spread_strength);
    if let Some(i) = words
        .iter()
        .position(|w| w.pronunciations.iter().all(|p| p.is_empty()))
    {
        return Err(AlignError::NoPronunciation(i));
    }
    // the shortest pronunciation of each word, and its HMMs (a held phone has several)
    let shortest = |w: &WordModel| {
        w.pronunciations
            .iter()
            .map(|p| p.len())
            .filter(|&l| l > 0)
            .min()
            .unwrap_or(0)
    };
    let needed: usize = words.iter().map(shortest).sum();
    // a phone HMM needs a frame per state (the model's matrices have no skips)
    let needed_frames = needed * 3;
    if frames.len() < needed_frames {
        return Err(AlignError::TooShort {
            frames: frames.len(),
            needed,
            needed_frames,
        });
    }
    // held phones (a filled pause's) need more; audio too short for them is aligned with
    // every phone once
    let held_frames: usize = words
        .iter()
        .map(|w| 3 * shortest(w) * w.repeat.max(1))
        .sum();
    let unheld: Vec<WordModel>;
    let words = if frames.len() < held_frames {
        unheld = words
            .iter()
            .map(|w| WordModel::new(w.pronunciations.clone()))
            .collect();
        &unheld[..]
    } else {
        words
    };
    let silence = model.mdef.silence().ok_or(AlignError::NoSilence)?;
    let mut fillers = vec![silence];
    for (_, phone) in &model.noise_words {
        if let Some(f) = model.mdef.ci_phone(phone) {
            if !fillers.contains(&f) {
                fillers.push(f);
            }
        }
    }
    let graph = Graph::forced(&model.mdef, words, &fillers);
    // a recording that strays from its text can fall out of the beam: widen it, then
    // search without pruning
    let mut result = Err(AlignError::NoPath);
    for beam in hmm::widening(options.beam) {
        result = search(
            model,
            frames,
            &graph,
            &Options { beam, ..*options },
            silence,
            normalisation,
        );
        if result.is_ok() {
            break;
        }
    }
    let mut alignment = collect(&graph, &result?, frames.len());
    let stops: Vec<u16> = crate::closure::BILABIAL_STOPS
        .iter()
        .filter_map(|p| model.mdef.ci_phone(p))
        .collect();
    crate::closure::closures_into_stops(
        &mut alignment,
        &stops,
        silence,
        options.closure_max_frames,
    );
    Ok(alignment)
}

/// The best path: each node entered, with its first frame and the path score at entry, and
/// the final score.
fn search(
    model: &AcousticModel,
    frames: &[[f32; 39]],
    graph: &Graph,
    options: &Options,
    silence: u16,
    normalisation: Option<crate::spread::Normalisation>,
) -> Result<(Vec<Entry>, f64), AlignError> {
    // the utterance's senones, and the context-independent ones: every frame's scores are
    // relative to the best of them all, so a word's score says how far its triphones are
    // from the best any phone does there (not just the best of the text's own phones,
    // which flatters a wrong text). It costs the codebooks of the phones the text lacks:
    // 10% more instructions for a 180-word text; only the CI senones of codebooks the
    // text uses cost nothing but flag fewer words of a wrong short text (1 of 4, not 2)
    let mut senones = graph.senones();
    senones.extend(0..model.mdef.n_ci_senones() as u16);
    senones.sort_unstable();
    senones.dedup();
    let mut column = vec![u32::MAX; model.mdef.n_senones()];
    for (i, &s) in senones.iter().enumerate() {
        column[s as usize] = i as u32;
    }
    let scorer = SenoneScorer::new(model, &senones);
    let nodes = &graph.nodes;
    let n = nodes.len();
    let state_senone: Vec<[u32; 3]> = nodes
        .iter()
        .map(|nd| nd.senones.map(|s| column[s as usize]))
        .collect();
    let trans: Vec<[[f32; 4]; 3]> = nodes
        .iter()
        .map(|nd| model.transitions[nd.transition].log_prob)
        .collect();
    // the cost of entering each node: nothing for a word's phone
    let entry_cost: Vec<f32> = nodes
        .iter()
        .map(|nd| match nd.kind {
            NodeKind::Silence { .. } if nd.base == silence => options.silence_log_prob,
            NodeKind::Silence { .. } => options.noise_log_prob,
            NodeKind::Phone { .. } => 0.0,
        })
        .collect();

    // silence may not be loud: each frame's cost of being silence (see Options)
    let loudness = Loudness::of(frames);
    let is_silence: Vec<bool> = nodes
        .iter()
        .map(|nd| matches!(nd.kind, NodeKind::Silence { .. }) && nd.base == silence)
        .collect();
    // per node: state scores and the entry (backtrace record) each state's path came through
    let mut score = vec![[NEG; 3]; n];
    let mut token = vec![[NONE; 3]; n];
    let mut entry_score = vec![NEG; n];
    let mut entry_from = vec![NONE; n];
    let mut active: Vec<u32> = Vec::new();
    let mut is_active = vec![false; n];
    let mut next_active: Vec<u32> = Vec::new();
    let mut entered: Vec<u32> = Vec::new();
    let mut entries: Vec<Entry> = Vec::new();
    let mut collect_at = options.collect_after;
    // the absolute score of the relative 0 at the current frame
    let mut offset = 0.0f64;

    let mut scores = crate::score::RelativeScores::normalised(&scorer, frames, normalisation);
    for (t, frame) in frames.iter().enumerate() {
        let row = scores.frame(t);
        // entries into state 0 at frame t: the start, or a predecessor's exit at t-1
        next_active.clear();
        entered.clear();
        if t == 0 {
            for &e in &graph.entries {
                entry_score[e as usize] = 0.0;
                entry_from[e as usize] = NONE;
                entered.push(e);
            }
        } else {
            for &a in &active {
                let a = a as usize;
                let (exit, exit_token) = hmm::exit(&score[a], &token[a], &trans[a]);
                if exit == NEG {
                    continue;
                }
                for &b in &nodes[a].successors {
                    let b = b as usize;
                    let e = exit + entry_cost[b];
                    if e > entry_score[b] {
                        if entry_score[b] == NEG {
                            entered.push(b as u32);
                        }
                        entry_score[b] = e;
                        entry_from[b] = exit_token;
                    }
                }
            }
        }
        // emit: new state scores at frame t for active nodes and entered nodes
        let mut best = NEG;
        for &b in active.iter().chain(entered.iter()) {
            if !is_active[b as usize] {
                is_active[b as usize] = true;
                next_active.push(b);
            }
        }
        for &b in &next_active {
            let b = b as usize;
            let ss = &state_senone[b];
            let cost = if is_silence[b] {
                loudness.silence_cost(frame[0], options)
            } else {
                0.0
            };
            let senones = [
                row[ss[0] as usize] - cost,
                row[ss[1] as usize] - cost,
                row[ss[2] as usize] - cost,
            ];
            let (ns, nt, top) = hmm::step(
                &score[b],
                &token[b],
                &trans[b],
                entry_score[b],
                senones,
                || {
                    entries.push(Entry {
                        node: b as u32,
                        start: t as u32,
                        prev: entry_from[b],
                        score: offset + entry_score[b] as f64,
                        cost: entry_cost[b],
                    });
                    (entries.len() - 1) as u32
                },
            );
            best = best.max(top);
            score[b] = ns;
            token[b] = nt;
            entry_score[b] = NEG;
            entry_from[b] = NONE;
        }
        if best == NEG {
            return Err(AlignError::NoPath);
        }
        // prune and renormalise, so scores stay near 0 however long the audio
        active.clear();
        for &b in &next_active {
            let b = b as usize;
            is_active[b] = false;
            let mut live = false;
            for v in &mut score[b] {
                if *v >= best - options.beam {
                    *v -= best;
                    live = true;
                } else {
                    *v = NEG;
                }
            }
            if live {
                active.push(b as u32);
            }
        }
        offset += best as f64;
        // the back-pointers of paths the beam dropped are garbage: collect them when they
        // pile up, so an hour of speech keeps only what the live paths can reach
        if entries.len() > collect_at {
            let live = active.iter().map(|&b| b as usize);
            hmm::compact(&mut entries, &score, &mut token, live);
            collect_at = (2 * entries.len()).max(options.collect_after);
        }
    }
    // the best exit of a final node at the last frame
    let mut end = (NEG, NONE);
    for &f in &graph.finals {
        let f = f as usize;
        let e = hmm::exit(&score[f], &token[f], &trans[f]);
        if e.0 > end.0 {
            end = e;
        }
    }
    if end.0 == NEG || end.1 == NONE {
        return Err(AlignError::NoPath);
    }
    let final_score = offset + end.0 as f64;
    let path = hmm::backtrace(&entries, end.1);
    Ok((path, final_score))
}

impl hmm::Backpointer for Entry {
    fn prev(&self) -> u32 {
        self.prev
    }
    fn set_prev(&mut self, prev: u32) {
        self.prev = prev;
    }
}

/// A word's confidence (0..1) from its score (mean nats a frame below each frame's best
/// senone): a mean of -2 nats halves it. On the six reference recordings the words of the
/// right text have median scores of -1.5 to -4.3, those of a wrong text -5.4 to -9.4, so
/// 0.2 (-4.6) lies between (docs/alignment.md).
pub(crate) fn confidence(score: f32) -> f32 {
    (0.5 * score * std::f32::consts::LN_2).exp().clamp(0.0, 1.0)
}

/// Phones and words from the entries of the best path.
fn collect(graph: &Graph, path: &(Vec<Entry>, f64), frames: usize) -> Alignment {
    let (entries, final_score) = path;
    // a held phone's chain of HMMs is one phone
    let mut merged: Vec<Entry> = Vec::with_capacity(entries.len());
    for e in entries {
        let kind = graph.nodes[e.node as usize].kind;
        match merged.last() {
            Some(m)
                if matches!(kind, NodeKind::Phone { .. })
                    && graph.nodes[m.node as usize].kind == kind => {}
            _ => merged.push(*e),
        }
    }
    let entries = &merged;
    let mut phones = Vec::with_capacity(entries.len());
    for (i, e) in entries.iter().enumerate() {
        let (end, end_score) = match entries.get(i + 1) {
            Some(n) => (n.start as usize, n.score - f64::from(n.cost)),
            None => (frames, *final_score),
        };
        let node = &graph.nodes[e.node as usize];
        let len = (end - e.start as usize).max(1);
        phones.push(TimedPhone {
            phone: node.base,
            word: match node.kind {
                NodeKind::Phone {
                    word,
                    variant,
                    phone,
                } => Some(PhoneOfWord {
                    word: word as usize,
                    variant: variant as usize,
                    position: phone as usize,
                }),
                NodeKind::Silence { .. } => None,
            },
            start: e.start as usize,
            end,
            score: ((end_score - e.score) / len as f64) as f32,
        });
    }
    let mut words: Vec<TimedWord> = Vec::new();
    for (i, e) in entries.iter().enumerate() {
        if let NodeKind::Phone {
            word,
            variant,
            phone,
        } = graph.nodes[e.node as usize].kind
        {
            let p = &phones[i];
            let frames = (p.end - p.start) as f32;
            match words.last_mut() {
                Some(w) if w.word == word as usize && phone > 0 => {
                    w.score += p.score * frames;
                    w.end = p.end;
                }
                _ => words.push(TimedWord {
                    word: word as usize,
                    variant: variant as usize,
                    start: p.start,
                    end: p.end,
                    score: p.score * frames,
                    confidence: 0.0,
                }),
            }
        }
    }
    for w in &mut words {
        w.score /= (w.end - w.start).max(1) as f32;
        w.confidence = confidence(w.score);
    }
    Alignment {
        phones,
        words,
        frames,
    }
}
