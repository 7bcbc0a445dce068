//! The front end against the real thing: cepstra that sphinxbase's `sphinx_fe` wrote for a
//! real recording (tests/data/README.md says how they were made), the delta formula at the
//! utterance's edges, and `feat.params` refusals with their line numbers.

use oris_align::frontend::{features, Cmn, FeatParams, FrontEnd, FrontEndError, FEAT_DIM, N_CEP};
mod common;
use common::read_wav;
use std::path::Path;

/// The en-us model's feat.params, as Debian's pocketsphinx-en-us installs it.
const EN_US: &str = "-lowerf 130
-upperf 6800
-nfilt 25
-transform dct
-lifter 22
-feat 1s_c_d_dd
-svspec 0-12/13-25/26-38
-agc none
-cmn batch
-varnorm no
-model ptm
-cmninit 41.00,-5.29,-0.12,5.09,2.48,-4.07,-1.37,-1.78,-5.08,-2.05,-6.45,-1.42,1.17
";

fn data(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

/// A sphinx cepstrum file (little-endian here): an int32 count of floats, then the floats.
fn read_mfc(path: &Path) -> Vec<[f32; N_CEP]> {
    let b = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let count = i32::from_le_bytes(b[0..4].try_into().unwrap()) as usize;
    assert_eq!(b.len(), 4 + 4 * count, "count header");
    assert_eq!(count % N_CEP, 0);
    let v: Vec<f32> = b[4..]
        .chunks_exact(4)
        .map(|s| f32::from_le_bytes(s.try_into().unwrap()))
        .collect();
    v.chunks_exact(N_CEP)
        .map(|c| c.try_into().unwrap())
        .collect()
}

/// Per coefficient: the largest absolute difference, and the largest relative to that
/// coefficient's range over the utterance.
fn compare(ours: &[[f32; N_CEP]], theirs: &[[f32; N_CEP]]) -> ([f32; N_CEP], [f32; N_CEP]) {
    let mut abs = [0f32; N_CEP];
    let mut rel = [0f32; N_CEP];
    for i in 0..N_CEP {
        let (lo, hi) = theirs
            .iter()
            .fold((f32::MAX, f32::MIN), |(l, h), c| (l.min(c[i]), h.max(c[i])));
        for (a, b) in ours.iter().zip(theirs) {
            abs[i] = abs[i].max((a[i] - b[i]).abs());
        }
        rel[i] = abs[i] / (hi - lo);
    }
    (abs, rel)
}

fn en_us() -> FrontEnd {
    FrontEnd::new(&FeatParams::parse(EN_US).unwrap()).unwrap()
}

/// Our cepstra of tests/data/librivox-0880-excerpt.wav against sphinx_fe's: the same frame
/// count (sphinx's last, partial frame included) and every coefficient within 1e-4 absolute
/// (measured: under 2e-5 for values spanning 40 to 90).
#[test]
fn cepstra_match_sphinx_fe() {
    let (samples, rate) = read_wav(&data("librivox-0880-excerpt.wav"));
    assert_eq!(rate, 16000);
    let theirs = read_mfc(&data("librivox-0880-excerpt.mfc"));
    let fe = en_us();
    let ours = fe.cepstra(&samples);
    assert_eq!(samples.len(), 24000);
    assert_eq!(fe.frame_count(samples.len()), 149);
    assert_eq!(ours.len(), theirs.len(), "frame count");
    let (abs, rel) = compare(&ours, &theirs);
    eprintln!("max |ours - sphinx_fe| per coefficient: {abs:?}\nrelative to range: {rel:?}");
    for (i, a) in abs.iter().enumerate() {
        assert!(*a < 1e-4, "c{i}: max abs difference {a}");
    }
    // The whole way at the model's rate gives the same cepstra, normalised (batch CMN:
    // each coefficient less its mean over the utterance).
    let feats = fe.features(
        &samples.iter().map(|&s| s / 32768.0).collect::<Vec<_>>(),
        16000,
    );
    assert_eq!(feats.len(), ours.len());
    for i in 0..N_CEP {
        let mean = ours.iter().map(|c| c[i] as f64).sum::<f64>() / ours.len() as f64;
        for (f, c) in feats.iter().zip(&ours) {
            let want = c[i] as f64 - mean;
            assert!(
                (f[i] as f64 - want).abs() < 1e-3,
                "c{i}: {} vs {want}",
                f[i]
            );
        }
    }
}

/// 39-dimensional frames as sphinxbase's `feat` wrote them (raw little-endian f32, no header).
fn read_feat(path: &Path) -> Vec<[f32; FEAT_DIM]> {
    let b = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let v: Vec<f32> = b
        .chunks_exact(4)
        .map(|s| f32::from_le_bytes(s.try_into().unwrap()))
        .collect();
    v.chunks_exact(FEAT_DIM)
        .map(|c| c.try_into().unwrap())
        .collect()
}

/// CMN and deltas against libsphinxbase's own (`feat_s2mfc2feat_live` on a whole utterance,
/// `1s_c_d_dd`, batch CMN) on sphinx_fe's cepstra of the excerpt: as written, and with c0 of
/// six frames (0, 1, 2, 50, 51, 148) made negative, which sphinx leaves out of the mean but
/// still normalises. Every value within 1e-4 (measured: under 1e-5; sphinx sums the mean in
/// f32).
#[test]
fn features_match_sphinxbase_feat() {
    let cepstra = read_mfc(&data("librivox-0880-excerpt.mfc"));
    let mut negative = cepstra.clone();
    for t in [0usize, 1, 2, 50, 51, 148] {
        negative[t][0] = -3.0 - t as f32 * 0.01;
    }
    for (mut c, file) in [
        (cepstra, "librivox-0880-excerpt.feat"),
        (negative, "librivox-0880-excerpt-negc0.feat"),
    ] {
        let theirs = read_feat(&data(file));
        features::normalise(&mut c, Cmn::Batch);
        let ours = features::deltas(&c);
        assert_eq!(ours.len(), theirs.len(), "{file}");
        let mut worst = [0f32; 3];
        for (a, b) in ours.iter().zip(&theirs) {
            for k in 0..FEAT_DIM {
                let g = k / N_CEP;
                worst[g] = worst[g].max((a[k] - b[k]).abs());
            }
        }
        eprintln!(
            "{file}: max |ours - sphinxbase| c {:e}, d {:e}, dd {:e}",
            worst[0], worst[1], worst[2]
        );
        assert!(worst.iter().all(|&w| w < 1e-4), "{file}: {worst:?}");
    }
}

/// Cut into chunks of any size, the stream gives the same cepstra, bit for bit.
#[test]
fn streaming_cepstra_are_the_same() {
    let (samples, _) = read_wav(&data("librivox-0880-excerpt.wav"));
    let fe = en_us();
    let whole = fe.cepstra(&samples);
    for chunk in [1usize, 159, 160, 161, 410, 4096] {
        let mut s = fe.stream();
        let mut out = Vec::new();
        for c in samples.chunks(chunk) {
            s.push(c, &mut out);
        }
        out.extend(s.finish());
        assert_eq!(out, whole, "chunks of {chunk}");
    }
}

/// The frame count is sphinxbase's: full frames, then one partial frame of what is left
/// (`fe_end_utt`). sphinx_fe wrote 99 frames for 16000 samples, 12 for 2047, 13 for 2210.
/// (Below 1690 samples, ten frames, Debian's sphinx_fe 5prealpha writes none at all: its
/// voice-activity buffer holds the first ten frames back even with -remove_silence no. The
/// library's own tests expect frames there, and so does this front end.)
#[test]
fn frame_counts() {
    let fe = en_us();
    assert_eq!(fe.frame_size_and_shift(), (410, 160));
    let cases = [
        (0, 0),
        (1, 1),
        (409, 1),
        (410, 2),
        (569, 2),
        (570, 3),
        (2047, 12),
        (2210, 13),
        (16000, 99),
    ];
    for (n, frames) in cases {
        assert_eq!(fe.frame_count(n), frames, "{n} samples");
        assert_eq!(fe.cepstra(&vec![100.0; n]).len(), frames, "{n} samples");
    }
}

/// Features: c is the cepstra less their mean, d[t] = c[t+2] - c[t-2] and
/// dd[t] = d[t+1] - d[t-1] with the ends padded by copies of the first and last frames.
#[test]
fn deltas_follow_the_formula_at_the_edges() {
    let (samples, _) = read_wav(&data("librivox-0880-excerpt.wav"));
    let fe = en_us();
    let mut c = fe.cepstra(&samples);
    let x: Vec<f32> = samples.iter().map(|&s| s / 32768.0).collect();
    let f = fe.features(&x, 16000);
    let n = c.len();
    assert_eq!(f.len(), n);
    // CMN: the mean over frames with c0 >= 0 (all of them here).
    assert!(c.iter().all(|c| c[0] >= 0.0));
    for i in 0..N_CEP {
        let mean = c.iter().map(|c| c[i] as f64).sum::<f64>() / n as f64;
        for frame in c.iter_mut() {
            frame[i] -= mean as f32;
        }
    }
    let at = |t: isize| c[t.clamp(0, n as isize - 1) as usize];
    let delta = |t: isize, i: usize| at(t + 2)[i] - at(t - 2)[i];
    for t in [
        0isize,
        1,
        2,
        3,
        4,
        n as isize / 2,
        n as isize - 4,
        n as isize - 3,
        n as isize - 2,
        n as isize - 1,
    ] {
        let ft = &f[t as usize];
        for i in 0..N_CEP {
            assert!((ft[i] - at(t)[i]).abs() < 1e-5, "c{i} at {t}");
            assert!((ft[N_CEP + i] - delta(t, i)).abs() < 1e-5, "d{i} at {t}");
            assert!(
                (ft[2 * N_CEP + i] - (delta(t + 1, i) - delta(t - 1, i))).abs() < 1e-5,
                "dd{i} at {t}"
            );
        }
    }
    // At the very edges the padding shows: frame 0's delta is c[2] - c[0], its double delta
    // (c[3] - c[0]) - (c[1] - c[0]).
    for i in 0..N_CEP {
        assert!((f[0][N_CEP + i] - (c[2][i] - c[0][i])).abs() < 1e-5);
        assert!((f[0][2 * N_CEP + i] - ((c[3][i] - c[0][i]) - (c[1][i] - c[0][i]))).abs() < 1e-5);
        assert!((f[n - 1][N_CEP + i] - (c[n - 1][i] - c[n - 3][i])).abs() < 1e-5);
    }
}

/// The resampled path lands on the same features as the 16 kHz path: the excerpt taken up
/// to 44.1 kHz and back (our own resampler both ways) keeps every cepstrum within 1% of its
/// range (the model's band, to 6.8 kHz, is inside the pass band). The last frame is left
/// out: the excerpt is cut off mid-word, and the filter's response to that cut reaches into
/// the last 3 ms.
#[test]
fn resampled_path_agrees() {
    let (samples, _) = read_wav(&data("librivox-0880-excerpt.wav"));
    let x: Vec<f32> = samples.iter().map(|&s| s / 32768.0).collect();
    let fe = en_us();
    let direct = fe.features(&x, 16000);
    let up = oris_align::frontend::resample(&x, 16000, 44100);
    let via = fe.features(&up, 44100);
    assert_eq!(via.len(), direct.len());
    let n = direct.len() - 1;
    let a: Vec<[f32; N_CEP]> = direct[..n]
        .iter()
        .map(|f| f[..N_CEP].try_into().unwrap())
        .collect();
    let b: Vec<[f32; N_CEP]> = via[..n]
        .iter()
        .map(|f| f[..N_CEP].try_into().unwrap())
        .collect();
    let (abs, rel) = compare(&b, &a);
    eprintln!("16 kHz -> 44.1 kHz -> 16 kHz: max abs {abs:?}\nrelative {rel:?}");
    for (i, r) in rel.iter().enumerate() {
        assert!(*r < 0.01, "c{i}: {r} of its range");
    }
}

#[test]
fn parse_reads_the_en_us_params() {
    let p = FeatParams::parse(EN_US).unwrap();
    assert_eq!(
        (p.lower_freq, p.upper_freq, p.n_filters, p.lifter),
        (130.0, 6800.0, 25, 22)
    );
    assert_eq!(p.transform, oris_align::frontend::Transform::Dct);
    assert_eq!(p.cmn, oris_align::frontend::Cmn::Batch);
    assert_eq!(p.cmn_init.len(), 13);
    assert_eq!(p.svspec.as_deref(), Some("0-12/13-25/26-38"));
    assert_eq!(
        (p.sample_rate, p.frame_rate, p.nfft, p.window_length),
        (16000.0, 100, 512, 0.025625)
    );
}

#[test]
fn parse_refuses_with_the_line_number() {
    let cases = [
        ("-feat s2_4x", "-feat s2_4x"),
        ("-model cont", "-model cont"),
        ("-agc max", "-agc max"),
        ("-varnorm yes", "variance"),
        ("-cmn live", "-cmn live"),
        ("-ncep 12", "12 cepstra"),
        ("-dither yes", "-dither yes"),
        ("-remove_noise yes", "-remove_noise yes"),
        ("-transform fancy", "unknown transform"),
        ("-nfft 500", "power of two"),
        ("-lowerf abc", "not a number"),
        ("-frobnicate 3", "unknown parameter"),
        ("-lifter", "expected `-name value`"),
        ("-lifter 22 23", "expected `-name value`"),
    ];
    for (bad, why) in cases {
        let text = format!("-lowerf 130\n\n# a comment\n{bad}\n-nfilt 25\n");
        match FeatParams::parse(&text) {
            Err(FrontEndError::Line { line, text, reason }) => {
                assert_eq!(line, 4, "{bad}");
                assert_eq!(text, bad);
                assert!(reason.contains(why), "{bad}: {reason}");
            }
            other => panic!("{bad}: {other:?}"),
        }
    }
    // Settings that read but cannot work together are refused by FrontEnd::new.
    let p = FeatParams::parse("-upperf 9000\n").unwrap();
    assert!(matches!(FrontEnd::new(&p), Err(FrontEndError::Invalid(_))));
    let p = FeatParams::parse("-wlen 0.05\n").unwrap();
    assert!(matches!(FrontEnd::new(&p), Err(FrontEndError::Invalid(_))));
}

/// Ad hoc: compare pairs given as ORIS_FE_PAIRS="a.wav=a.mfc,b.wav=b.mfc" (16 kHz WAVs and
/// the cepstra sphinx_fe wrote for them); prints the differences.
#[test]
#[ignore]
fn compare_pairs() {
    let pairs = std::env::var("ORIS_FE_PAIRS").expect("ORIS_FE_PAIRS");
    let fe = en_us();
    for pair in pairs.split(',') {
        let (wav, mfc) = pair.split_once('=').unwrap();
        let (samples, rate) = read_wav(Path::new(wav));
        assert_eq!(rate, 16000, "{wav}");
        let theirs = read_mfc(Path::new(mfc));
        let ours = fe.cepstra(&samples);
        let (abs, rel) = compare(&ours, &theirs);
        let worst = abs.iter().cloned().fold(0.0, f32::max);
        println!("{wav}: {} samples, frames ours {} sphinx_fe {}; max abs {worst:e}; per coefficient {abs:?}; relative {rel:?}", samples.len(), ours.len(), theirs.len());
    }
}

/// Ad hoc: the whole way from a recording at its own rate (our resampler) against
/// libsphinxbase's features of sphinx_fe's cepstra of another resampling of it, given as
/// ORIS_FE_RESAMPLED="orig.wav=sphinx.feat,..."; prints the differences per group.
#[test]
#[ignore]
fn compare_resampled() {
    let pairs = std::env::var("ORIS_FE_RESAMPLED").expect("ORIS_FE_RESAMPLED");
    let fe = en_us();
    for pair in pairs.split(',') {
        let (wav, feat) = pair.split_once('=').unwrap();
        let (samples, rate) = read_wav(Path::new(wav));
        let x: Vec<f32> = samples.iter().map(|&s| s / 32768.0).collect();
        let ours = fe.features(&x, rate);
        let theirs = read_feat(Path::new(feat));
        let mut worst = [0f32; 3];
        let mut range = [0f32; 3];
        for (a, b) in ours.iter().zip(&theirs) {
            for k in 0..FEAT_DIM {
                worst[k / N_CEP] = worst[k / N_CEP].max((a[k] - b[k]).abs());
                range[k / N_CEP] = range[k / N_CEP].max(b[k].abs());
            }
        }
        let mut sq = 0f64;
        for (t, (a, b)) in ours.iter().zip(&theirs).enumerate() {
            let m = (0..N_CEP).map(|k| (a[k] - b[k]).abs()).fold(0.0, f32::max);
            sq += (0..N_CEP)
                .map(|k| ((a[k] - b[k]) as f64).powi(2))
                .sum::<f64>();
            if m > 0.5 {
                println!(
                    "  frame {t}: c0 {} (sphinx, after CMN), max |diff| over c {m}",
                    b[0]
                );
            }
        }
        println!(
            "  rms diff over c: {}",
            (sq / (ours.len() * N_CEP) as f64).sqrt()
        );
        println!("{wav} at {rate} Hz: frames ours {} sphinx {}; max abs c {} d {} dd {} (max |value| {range:?})", ours.len(), theirs.len(), worst[0], worst[1], worst[2]);
    }
}

/// The feature stream in chunks of awkward sizes gives the features of the whole, at the
/// model's rate and through the resampler.
#[test]
fn streamed_features_are_the_same() {
    let (samples, _) = read_wav(&data("librivox-0880-excerpt.wav"));
    let x: Vec<f32> = samples.iter().map(|s| s / 32768.0).collect();
    let fe = en_us();
    for rate in [16000, 44100] {
        let whole = fe.features(&x, rate);
        for size in [1usize, 159, 4096, 100_000] {
            let mut s = fe.feature_stream(rate);
            for c in x.chunks(size) {
                s.push(c);
            }
            assert_eq!(s.finish(), whole, "rate {rate}, chunks of {size}");
        }
        assert!(whole.len() > 50, "{} frames", whole.len());
    }
}
