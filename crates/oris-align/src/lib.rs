//! Speech to timed phones.
//!
//! Contract: audio samples (mono, any rate) and, for forced alignment, the phones that were
//! said (per word, with pronunciation variants) go in; the phones with their start and end
//! times, and a score per phone and word, come out. The acoustic model is CMU Sphinx's
//! en-us continuous model (phonetically tied mixtures) read from its own files
//! ([`model`]); the front end computes the features it was trained on, as sphinxbase does
//! ([`frontend`]); [`score`] gives each frame's senone log-likelihoods. This crate knows no
//! words-to-phones rules (the caller brings pronunciations), no faces, visemes or file
//! formats of transcripts; it reads the model's files and nothing else.

pub mod align;
pub mod closure;
pub mod compare;
pub mod dtw;
pub mod frontend;
pub mod graph;
mod hmm;
pub mod lextree;
pub mod lm;
pub mod model;
pub mod recognise;
pub mod score;
pub mod spread;
pub mod words;
