//! The model reader against Debian's `pocketsphinx-en-us` (skipped when it is not installed):
//! counts, rows of `pocketsphinx_mdef_convert -text`'s output, transition rows, parameter
//! values, and corrupt or truncated copies of every file.

mod common;

use std::path::{Path, PathBuf};

use oris_align::model::{AcousticModel, ModelError, PhoneId, WordPosition, DEBIAN_MODEL_DIR};
use WordPosition::{Begin, End, Internal, Single};

#[test]
fn counts_agree_with_the_model() {
    let Some(m) = common::model() else { return };
    let md = &m.mdef;
    assert_eq!(md.ci_phones().len(), 42);
    assert_eq!(md.n_phones(), 42 + 137_053);
    assert_eq!(md.n_senones(), 5126);
    assert_eq!(md.n_ci_senones(), 126);
    assert_eq!(md.n_transitions(), 42);
    assert_eq!(m.transitions.len(), 42);
    assert_eq!(m.codebooks.n_codebooks(), 42);
    assert_eq!(m.codebooks.n_streams(), 3);
    assert_eq!(m.codebooks.stream_lens(), &[13, 13, 13]);
    assert_eq!(m.codebooks.n_density(), 128);
    assert_eq!(m.mixture_weights.n_streams(), 3);
    assert_eq!(m.mixture_weights.n_density(), 128);
    assert_eq!(m.mixture_weights.n_senones(), 5126);
    let names = md.ci_phones();
    assert_eq!(
        (names[0].as_str(), names[1].as_str(), names[2].as_str()),
        ("+NSN+", "+SPN+", "AA")
    );
    assert_eq!((names[32].as_str(), names[41].as_str()), ("SIL", "ZH"));
    assert_eq!(md.ci_phone("SIL"), Some(32));
    assert_eq!(md.ci_phone("sil"), None);
    assert_eq!(md.silence(), Some(32));
    let fillers: Vec<u16> = (0..42).filter(|&c| md.is_filler(c)).collect();
    assert_eq!(fillers, [0, 1, 32]);
    assert_eq!(
        m.noise_words,
        [
            ("<s>", "SIL"),
            ("</s>", "SIL"),
            ("<sil>", "SIL"),
            ("[NOISE]", "+NSN+"),
            ("[SPEECH]", "+SPN+")
        ]
        .map(|(w, p)| (w.to_string(), p.to_string()))
    );
    assert!(m.feat_params.contains("-svspec 0-12/13-25/26-38"));
}

/// Rows of `pocketsphinx_mdef_convert -text mdef` (phone id = row number among the phones):
/// base, left, right, position, phone id, tmat, senones.
type Row = (
    &'static str,
    &'static str,
    &'static str,
    WordPosition,
    u32,
    usize,
    [u16; 3],
);

const ROWS: &[Row] = &[
    ("AA", "AA", "AH", Begin, 44, 2, [162, 166, 210]),
    ("AA", "AA", "AH", Single, 45, 2, [158, 165, 210]),
    ("AA", "B", "D", Begin, 495, 2, [156, 174, 208]),
    ("AA", "B", "D", End, 496, 2, [156, 174, 208]),
    ("AA", "B", "D", Internal, 497, 2, [156, 174, 208]),
    ("AA", "B", "SIL", End, 574, 2, [156, 174, 203]),
    ("AA", "OY", "SIL", Single, 2763, 2, [127, 165, 203]),
    ("AA", "SIL", "D", Begin, 3327, 2, [149, 167, 208]),
    ("AA", "SIL", "SIL", Single, 3365, 2, [149, 165, 203]),
    ("IY", "TH", "UH", End, 63865, 19, [2517, 2642, 2689]),
    ("M", "R", "AY", Single, 81066, 23, [3154, 3192, 3250]),
    ("OY", "OY", "B", Single, 94541, 27, [3666, 3672, 3676]),
    ("W", "UW", "OW", Begin, 131494, 38, [4849, 4902, 4914]),
    ("Z", "D", "B", Internal, 133790, 40, [5016, 5039, 5098]),
    ("ZH", "ZH", "UW", Begin, 137093, 41, [5119, 5121, 5124]),
];

#[test]
fn triphones_match_mdef_convert() {
    let Some(m) = common::model() else { return };
    let md = &m.mdef;
    let id = |n: &str| md.ci_phone(n).unwrap();
    for &(b, l, r, pos, pid, tmat, senones) in ROWS {
        let p = md.exact_unit(id(b), id(l), id(r), pos);
        assert_eq!(p, Some(PhoneId(pid)), "{b} {l} {r} {}", pos.letter());
        assert_eq!(md.unit(id(b), id(l), id(r), pos), PhoneId(pid));
        let p = PhoneId(pid);
        assert_eq!(md.transition(p), tmat, "{b} {l} {r}");
        assert_eq!(md.senones(p), senones, "{b} {l} {r}");
        assert_eq!(md.describe(p), format!("{b} {l} {r} {}", pos.letter()));
        assert_eq!(md.context(p), Some((id(b), id(l), id(r), pos)));
        assert_eq!(md.base(p), id(b));
    }
    // CI phones: `AA - - - n/a 2 6 7 8`, `SIL - - - filler 32 96 97 98`, `ZH ... 41 123 124 125`.
    for (name, ci, tmat, senones) in [
        ("AA", 2u16, 2, [6, 7, 8]),
        ("SIL", 32, 32, [96, 97, 98]),
        ("ZH", 41, 41, [123, 124, 125]),
    ] {
        let p = md.ci_unit(ci);
        assert_eq!(md.describe(p), name);
        assert_eq!(
            (md.transition(p), md.senones(p), md.context(p)),
            (tmat, senones, None)
        );
    }
    // Codebooks: a senone's base phone.
    assert_eq!(
        [
            md.codebook(6),
            md.codebook(156),
            md.codebook(96),
            md.codebook(5124)
        ],
        [2, 2, 32, 41]
    );
    assert_eq!(
        [
            md.ci_senone(156),
            md.ci_senone(174),
            md.ci_senone(208),
            md.ci_senone(97)
        ],
        [6, 7, 8, 97]
    );
}

#[test]
fn lookups_fall_back_as_sphinx_does() {
    let Some(m) = common::model() else { return };
    let md = &m.mdef;
    let id = |n: &str| md.ci_phone(n).unwrap();
    // `AA AA AH` exists only as `b` and `s`: other positions are tried in sphinx's order
    // (internal, begin, end, single), so internal and end find the `b` row.
    assert_eq!(md.exact_unit(id("AA"), id("AA"), id("AH"), Internal), None);
    assert_eq!(md.unit(id("AA"), id("AA"), id("AH"), Internal), PhoneId(44));
    assert_eq!(md.unit(id("AA"), id("AA"), id("AH"), End), PhoneId(44));
    // Filler contexts are looked up as silence: `AA +NSN+ D b` is `AA SIL D b`.
    assert_eq!(
        md.exact_unit(id("AA"), id("+NSN+"), id("D"), Begin),
        Some(PhoneId(3327))
    );
    assert_eq!(
        md.unit(id("AA"), id("+SPN+"), id("D"), Begin),
        PhoneId(3327)
    );
    // No `AE AA AA` at any position, nor with silence: the CI phone.
    assert_eq!(
        md.unit(id("AE"), id("AA"), id("AA"), Single),
        md.ci_unit(id("AE"))
    );
    // Fillers have no triphones.
    assert_eq!(md.unit(id("SIL"), id("AA"), id("B"), Internal), PhoneId(32));
}

/// Every row of `pocketsphinx_mdef_convert -text`'s output, when `ORIS_MDEF_TEXT` names it.
#[test]
#[ignore = "needs ORIS_MDEF_TEXT: the output of `pocketsphinx_mdef_convert -text mdef`"]
fn every_row_matches_mdef_convert_when_given() {
    let Some(m) = common::model() else { return };
    let path = std::env::var("ORIS_MDEF_TEXT")
        .expect("ORIS_MDEF_TEXT names the output of `pocketsphinx_mdef_convert -text mdef`");
    let text = std::fs::read_to_string(path).unwrap();
    let md = &m.mdef;
    let rows: Vec<Vec<&str>> = text
        .lines()
        .filter(|l| !l.starts_with('#') && l.split_whitespace().count() >= 9)
        .map(|l| l.split_whitespace().collect())
        .collect();
    assert_eq!(rows.len(), md.n_phones());
    for (p, w) in rows.iter().enumerate() {
        let p = PhoneId(p as u32);
        let name = if w[1] == "-" {
            w[0].to_string()
        } else {
            w[..4].join(" ")
        };
        assert_eq!(md.describe(p), name);
        assert_eq!(md.transition(p).to_string(), w[5]);
        let s = md.senones(p);
        assert_eq!(
            [w[6], w[7], w[8]].map(str::to_string),
            s.map(|x| x.to_string()),
            "{name}"
        );
        if let Some((b, l, r, pos)) = md.context(p) {
            assert_eq!(md.exact_unit(b, l, r, pos), Some(p), "{name}");
        }
    }
    println!("all {} rows agree", rows.len());
}

#[test]
fn transition_rows_are_log_probabilities() {
    let Some(m) = common::model() else { return };
    for (t, tr) in m.transitions.iter().enumerate() {
        for (i, row) in tr.log_prob.iter().enumerate() {
            let sum: f64 = row.iter().map(|&x| f64::from(x).exp()).sum();
            assert!((sum - 1.0).abs() < 1e-5, "matrix {t} row {i} sums to {sum}");
            for (j, &x) in row.iter().enumerate() {
                if j < i || j > i + 1 {
                    assert_eq!(x, f32::NEG_INFINITY, "matrix {t} {i}->{j}");
                } else {
                    assert!(x.is_finite() && x < 0.0, "matrix {t} {i}->{j} = {x}");
                }
            }
        }
    }
    // Matrix 0's first row in the file is the counts 72576.67 and 13716.
    let p = 72576.671875f64 / (72576.671875 + 13716.0);
    assert!((f64::from(m.transitions[0].log_prob[0][0]) - p.ln()).abs() < 1e-6);
    assert!((f64::from(m.transitions[0].log_prob[0][1]) - (1.0 - p).ln()).abs() < 1e-6);
}

#[test]
fn parameters_are_the_files_values() {
    let Some(m) = common::model() else { return };
    // The first floats of `means` and `variances` (codebook 0, stream 0, Gaussian 0).
    assert_eq!(
        &m.codebooks.mean(0, 0, 0)[..3],
        &[-5.786_685_5, -15.786_927, -14.434_172]
    );
    assert_eq!(
        &m.codebooks.variance(0, 0, 0)[..3],
        &[12.937_122, 35.438_362, 86.561_844]
    );
    // Mixture weights of a senone are a distribution over its codebook's Gaussians.
    for s in [0usize, 96, 156, 5125] {
        for f in 0..3 {
            let total: f64 = (0..128)
                .map(|g| f64::from(m.mixture_weights.log_weight(s, f, g)).exp())
                .sum();
            assert!(
                (0.9..1.1).contains(&total),
                "senone {s} stream {f} weights sum to {total}"
            );
        }
    }
}

/// A scratch copy of the model directory (std only), removed on drop.
struct Scratch(PathBuf);

impl Scratch {
    fn new(name: &str) -> Scratch {
        let dir = std::env::temp_dir().join(format!("oris-align-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        for f in FILES {
            std::fs::copy(Path::new(DEBIAN_MODEL_DIR).join(f), dir.join(f)).unwrap();
        }
        Scratch(dir)
    }

    /// Loads with `file` replaced by `bytes`, then restores it.
    fn load_with(&self, file: &str, bytes: &[u8]) -> Result<AcousticModel, ModelError> {
        std::fs::write(self.0.join(file), bytes).unwrap();
        let r = AcousticModel::load(&self.0);
        std::fs::copy(Path::new(DEBIAN_MODEL_DIR).join(file), self.0.join(file)).unwrap();
        r
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

use oris_align::model::MODEL_FILES as FILES;

#[test]
fn truncated_and_corrupt_files_are_errors_naming_the_file() {
    let Some(_) = common::model() else { return };
    let scratch = Scratch::new("corrupt");
    for file in [
        "mdef",
        "means",
        "variances",
        "sendump",
        "transition_matrices",
    ] {
        let good = std::fs::read(Path::new(DEBIAN_MODEL_DIR).join(file)).unwrap();
        let n = good.len();
        for cut in [
            0,
            1,
            3,
            4,
            7,
            12,
            40,
            200,
            700,
            n / 3,
            n / 2,
            n - 5,
            n - 4,
            n - 1,
        ] {
            let err = scratch
                .load_with(file, &good[..cut])
                .err()
                .unwrap_or_else(|| panic!("{file} cut at {cut} loads"));
            assert_eq!(
                err.file(),
                scratch.0.join(file),
                "{file} cut at {cut}: {err}"
            );
            assert!(err.to_string().contains(file), "{err}");
        }
        // Extra bytes at the end.
        let mut long = good.clone();
        long.extend_from_slice(&[0, 0, 0, 0]);
        let err = scratch.load_with(file, &long).unwrap_err();
        assert_eq!(err.file(), scratch.0.join(file), "{err}");
        // Bytes overwritten throughout (0xff and 0x7f runs): an error or a model, never a panic;
        // the s3 files' checksums catch any change of their data.
        for at in (0..n).step_by(n / 29 + 1) {
            for fill in [0xffu8, 0x7f] {
                let mut bad = good.clone();
                let end = (at + 6).min(n);
                if bad[at..end].iter().all(|&b| b == fill) {
                    continue;
                }
                bad[at..end].fill(fill);
                let r = scratch.load_with(file, &bad);
                if let Err(e) = &r {
                    assert_eq!(e.file(), scratch.0.join(file), "{e}");
                }
                let header = good
                    .windows(7)
                    .position(|w| w == b"endhdr\n")
                    .map_or(0, |p| p + 11);
                if file != "mdef" && file != "sendump" && at >= header {
                    assert!(r.is_err(), "{file} changed at {at} loads");
                }
            }
        }
    }
    // A checksum error, exactly: one float changed.
    let mut bad = std::fs::read(Path::new(DEBIAN_MODEL_DIR).join("means")).unwrap();
    let at = bad.len() - 100;
    bad[at] ^= 1;
    assert!(matches!(
        scratch.load_with("means", &bad),
        Err(ModelError::Checksum { .. })
    ));
    // Text files.
    let err = scratch
        .load_with("noisedict", b"<sil> SIL\n[NOISE] +XYZ+\n")
        .unwrap_err();
    assert!(
        matches!(err, ModelError::Mismatch { .. }) && err.file().ends_with("noisedict"),
        "{err}"
    );
    let err = scratch
        .load_with("noisedict", b"<sil> SIL SIL\n")
        .unwrap_err();
    assert!(matches!(err, ModelError::Malformed { .. }), "{err}");
    let err = scratch.load_with("feat.params", &[0xff, 0xfe]).unwrap_err();
    assert!(err.file().ends_with("feat.params"), "{err}");
    // A missing file.
    std::fs::remove_file(scratch.0.join("sendump")).unwrap();
    let err = AcousticModel::load(&scratch.0).unwrap_err();
    assert!(
        matches!(err, ModelError::Io { .. }) && err.file().ends_with("sendump"),
        "{err}"
    );
}

/// An s3 file with the given integers and floats, checksummed as sphinxbase does.
fn s3_file(ints: &[i32], floats: &[f32], big_endian: bool) -> Vec<u8> {
    let mut out = b"s3\nversion 1.0\nchksum0 yes\nendhdr\n".to_vec();
    let put = |out: &mut Vec<u8>, v: u32| {
        out.extend_from_slice(&if big_endian {
            v.to_be_bytes()
        } else {
            v.to_le_bytes()
        })
    };
    put(&mut out, 0x1122_3344);
    let mut sum = 0u32;
    for v in ints
        .iter()
        .map(|&i| i as u32)
        .chain(floats.iter().map(|f| f.to_bits()))
    {
        sum = sum.rotate_left(20).wrapping_add(v);
        put(&mut out, v);
    }
    put(&mut out, sum);
    out
}

#[test]
fn byte_order_is_swapped_and_counts_are_cross_checked() {
    let Some(m) = common::model() else { return };
    let scratch = Scratch::new("swap");
    // The transition matrices, rewritten big-endian: the same model.
    let rows: Vec<f32> = m
        .transitions
        .iter()
        .flat_map(|t| t.log_prob.iter().flatten().map(|&x| x.exp()))
        .collect();
    let big = scratch
        .load_with(
            "transition_matrices",
            &s3_file(&[42, 3, 4, 504], &rows, true),
        )
        .unwrap();
    for (a, b) in big.transitions.iter().zip(&m.transitions) {
        for (ra, rb) in a.log_prob.iter().zip(&b.log_prob) {
            for (x, y) in ra.iter().zip(rb) {
                assert!(x == y || (x - y).abs() < 1e-6, "{x} {y}");
            }
        }
    }
    // Two matrices where the mdef wants 42.
    let err = scratch
        .load_with(
            "transition_matrices",
            &s3_file(&[2, 3, 4, 24], &rows[..24], false),
        )
        .unwrap_err();
    assert!(
        matches!(err, ModelError::Mismatch { .. }) && err.file().ends_with("transition_matrices"),
        "{err}"
    );
    // A wrong byte-order word.
    let mut bad = s3_file(&[42, 3, 4, 504], &rows, false);
    let at = bad.windows(7).position(|w| w == b"endhdr\n").unwrap() + 7;
    bad[at..at + 4].copy_from_slice(&[1, 2, 3, 4]);
    assert!(matches!(
        scratch.load_with("transition_matrices", &bad),
        Err(ModelError::BadMagic { .. })
    ));
    // A backward arc.
    let mut back = rows.clone();
    back[4] = 0.5; // matrix 0, state 1 -> state 0
    let err = scratch
        .load_with(
            "transition_matrices",
            &s3_file(&[42, 3, 4, 504], &back, false),
        )
        .unwrap_err();
    assert!(matches!(err, ModelError::Malformed { .. }), "{err}");
    // Means with one codebook too few.
    let err = scratch
        .load_with(
            "means",
            &s3_file(
                &[41, 3, 128, 13, 13, 13, 41 * 128 * 39],
                &vec![0.0; 41 * 128 * 39],
                false,
            ),
        )
        .unwrap_err();
    assert!(
        matches!(err, ModelError::Mismatch { .. }) && err.file().ends_with("variances"),
        "{err}"
    );
    // A count promising more than the file holds: an error before any allocation.
    let err = scratch
        .load_with(
            "means",
            &s3_file(&[42, 3, 128, 13, 13, 13, i32::MAX], &[], false),
        )
        .unwrap_err();
    assert!(
        matches!(err, ModelError::Malformed { .. }) && err.file().ends_with("means"),
        "{err}"
    );
    let err = scratch.load_with(
        "means",
        &s3_file(&[10_000_000, 3, 128, 13, 13, 13, 1_000_000_000], &[], false),
    );
    assert!(err.is_err());
}
