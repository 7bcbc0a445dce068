//! Senone scoring against a plain f64 reference of pocketsphinx's ptm maths, and sanity checks,
//! on Debian's `pocketsphinx-en-us` (skipped when it is not installed).

mod common;

use oris_align::model::{AcousticModel, LOG_STEP};
use oris_align::score::{ScoreOptions, SenoneScorer, MAX_NEG_ASCR, VAR_FLOOR};

/// A deterministic generator (xorshift).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
    /// Roughly normal (sum of uniforms).
    fn normal(&mut self) -> f32 {
        (0..4)
            .map(|_| (self.next() >> 11) as f32 / (1u64 << 53) as f32)
            .sum::<f32>()
            * 1.732
            - 3.464
    }
}

/// Frames near the model's Gaussians: each stream drawn from a random Gaussian of a random
/// codebook, plus noise of `spread` standard deviations.
fn frames(m: &AcousticModel, n: usize, spread: f32, seed: u64) -> Vec<[f32; 39]> {
    let mut rng = Rng(seed);
    let cb = &m.codebooks;
    (0..n)
        .map(|_| {
            let c = rng.below(cb.n_codebooks());
            let mut x = [0f32; 39];
            for f in 0..3 {
                let g = rng.below(cb.n_density());
                let (mean, var) = (cb.mean(c, f, g), cb.variance(c, f, g));
                for d in 0..13 {
                    x[f * 13 + d] = mean[d] + spread * rng.normal() * var[d].max(VAR_FLOOR).sqrt();
                }
            }
            x
        })
        .collect()
}

/// pocketsphinx's ptm senone score, in f64, the obvious way.
fn reference(m: &AcousticModel, x: &[f32; 39], senones: &[u16]) -> Vec<f64> {
    let cb = &m.codebooks;
    let mut books: Vec<usize> = senones.iter().map(|&s| m.mdef.codebook(s)).collect();
    books.sort();
    books.dedup();
    // top[book][stream] = best 4 (log density, gaussian)
    let mut top = vec![vec![Vec::new(); 3]; cb.n_codebooks()];
    for &c in &books {
        for f in 0..3 {
            let mut d: Vec<(f64, usize)> = (0..cb.n_density())
                .map(|g| {
                    let (mean, var) = (cb.mean(c, f, g), cb.variance(c, f, g));
                    let ll: f64 = (0..13)
                        .map(|k| {
                            let v = f64::from(var[k].max(VAR_FLOOR));
                            let diff = f64::from(x[f * 13 + k]) - f64::from(mean[k]);
                            -0.5 * (2.0 * std::f64::consts::PI * v).ln() - diff * diff / (2.0 * v)
                        })
                        .sum();
                    (ll, g)
                })
                .collect();
            d.sort_by(|a, b| b.0.partial_cmp(&a.0).unwrap());
            d.truncate(4);
            top[c][f] = d;
        }
    }
    let floor: Vec<f64> = (0..3)
        .map(|f| {
            books
                .iter()
                .map(|&c| top[c][f][0].0)
                .fold(f64::NEG_INFINITY, f64::max)
                - f64::from(MAX_NEG_ASCR) * LOG_STEP
        })
        .collect();
    senones
        .iter()
        .map(|&s| {
            let c = m.mdef.codebook(s);
            (0..3)
                .map(|f| {
                    top[c][f]
                        .iter()
                        .map(|&(ll, g)| {
                            (f64::from(m.mixture_weights.log_weight(s as usize, f, g))
                                + ll.max(floor[f]))
                            .exp()
                        })
                        .sum::<f64>()
                        .ln()
                })
                .sum()
        })
        .collect()
}

#[test]
fn scores_match_the_reference() {
    let Some(m) = common::model() else { return };
    // Every senone, and a subset (fewer codebooks, so a different floor), in a scrambled order.
    let all: Vec<u16> = (0..5126).collect();
    let mut rng = Rng(7);
    let some: Vec<u16> = (0..300).map(|_| rng.below(5126) as u16).collect();
    for senones in [&all[..], &some[..]] {
        let scorer = SenoneScorer::new(m, senones);
        assert_eq!(scorer.n_senones(), senones.len());
        for (spread, seed) in [(0.5, 1), (1.0, 2), (3.0, 3)] {
            let fr = frames(m, 5, spread, seed);
            let got = scorer.score(&fr);
            assert_eq!(got.len(), fr.len() * senones.len());
            let mut worst = 0f64;
            for (t, x) in fr.iter().enumerate() {
                let want = reference(m, x, senones);
                for (i, w) in want.iter().enumerate() {
                    let g = f64::from(got[t * senones.len() + i]);
                    assert!(g.is_finite());
                    worst = worst.max((g - w).abs());
                }
            }
            assert!(
                worst < 2e-3,
                "largest difference from the reference: {worst}"
            );
            println!(
                "{} senones, spread {spread}: largest difference {worst:.2e}",
                senones.len()
            );
        }
    }
}

#[test]
fn silence_scores_silence_best() {
    let Some(m) = common::model() else { return };
    let (sil, aa) = (32usize, 2usize);
    // For each stream, the mean of the heaviest Gaussian of SIL's middle senone (97).
    let mut x = [0f32; 39];
    for f in 0..3 {
        let g = (0..128)
            .max_by(|&a, &b| {
                m.mixture_weights
                    .log_weight(97, f, a)
                    .total_cmp(&m.mixture_weights.log_weight(97, f, b))
            })
            .unwrap();
        x[f * 13..f * 13 + 13].copy_from_slice(m.codebooks.mean(sil, f, g));
    }
    let aa_senones: Vec<u16> = (0..5126).filter(|&s| m.mdef.codebook(s) == aa).collect();
    let mut senones = vec![96u16, 97, 98];
    senones.extend(&aa_senones);
    let scores = SenoneScorer::new(m, &senones).score(&[x]);
    assert!(scores.iter().all(|s| s.is_finite()));
    let best_aa = scores[3..]
        .iter()
        .copied()
        .fold(f32::NEG_INFINITY, f32::max);
    assert!(
        scores[1] > best_aa + 5.0,
        "SIL {} vs best AA {best_aa}",
        scores[1]
    );
    println!(
        "SIL senone 97 {:.2}, best of {} AA senones {best_aa:.2}",
        scores[1],
        aa_senones.len()
    );
}

#[test]
fn order_blocks_and_options() {
    let Some(m) = common::model() else { return };
    let fr = frames(m, 70, 1.0, 11);
    let senones = [6u16, 96, 6, 5125, 156];
    let scorer = SenoneScorer::new(m, &senones);
    let all = scorer.score(&fr);
    assert_eq!(scorer.n_codebooks(), 3);
    // Repeats get the same score; each frame scores the same alone as in a batch (frames 31,
    // 32 and 65 sit on either side of the internal blocks).
    for t in [0usize, 31, 32, 65, 69] {
        let row = &all[t * 5..t * 5 + 5];
        assert_eq!(row[0], row[2]);
        assert_eq!(row, &scorer.score(&fr[t..t + 1])[..]);
    }
    assert!(scorer.score(&[]).is_empty());
    assert!(SenoneScorer::new(m, &[]).score(&fr).is_empty());
    // More Gaussians can only raise a score (more terms); no floor can only lower it.
    let more = SenoneScorer::with_options(
        m,
        &senones,
        ScoreOptions {
            top_n: 16,
            ..Default::default()
        },
    );
    for (a, b) in more.score(&fr).iter().zip(&all) {
        assert!(*a >= *b - 1e-4, "{a} < {b}");
    }
    let unfloored = SenoneScorer::with_options(
        m,
        &senones,
        ScoreOptions {
            score_range: f32::INFINITY,
            ..Default::default()
        },
    );
    let (mut lower, mut n) = (0usize, 0usize);
    for (a, b) in unfloored.score(&fr).iter().zip(&all) {
        assert!(*a <= *b + 1e-4, "{a} > {b}");
        lower += usize::from(*a < *b - 1e-3);
        n += 1;
    }
    // the floor does something on real frames (63 of 350 measured), not everything
    assert!(
        lower > 0 && lower < n,
        "the floor raised {lower} of {n} scores"
    );
    // A frame far from everything still scores finitely.
    let far = SenoneScorer::new(m, &senones).score(&[[1e3f32; 39]]);
    assert!(far.iter().all(|s| s.is_finite()), "{far:?}");
}
