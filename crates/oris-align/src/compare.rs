//! How far one phone alignment is from another: the phone-boundary error.
//!
//! Contract: [`compare`] takes a reference and a hypothesis, each a list of timed phone
//! labels (silences are empty labels or `sil`/`sp`/`pau` and are left out), matches their
//! phones by edit distance on the labels (stress digits and case ignored), and measures, for
//! every matched phone, the error of its start and of its end boundary in seconds. It
//! reports the median, the 90th percentile and the share within 20 ms, and for p, b and m
//! (whose start is the lips' closure) the share of start errors within 40 ms. Phones it
//! could not match are counted, not measured.

/// Word errors of `hypothesis` against `reference`: the fewest substitutions, deletions and
/// insertions that turn one into the other (their sum over the reference's length is the
/// word error rate).
pub fn word_errors<T: PartialEq>(reference: &[T], hypothesis: &[T]) -> usize {
    let mut row: Vec<usize> = (0..=hypothesis.len()).collect();
    for (i, r) in reference.iter().enumerate() {
        let mut next = vec![i + 1; hypothesis.len() + 1];
        for (j, h) in hypothesis.iter().enumerate() {
            next[j + 1] = (row[j] + usize::from(r != h))
                .min(row[j + 1] + 1)
                .min(next[j] + 1);
        }
        row = next;
    }
    row[hypothesis.len()]
}

/// A timed phone label.
#[derive(Clone, Debug, PartialEq)]
pub struct Interval {
    /// Seconds.
    pub start: f64,
    /// Seconds.
    pub end: f64,
    /// The label (ARPAbet, any case, stress digits allowed).
    pub label: String,
}

/// The agreement of two alignments.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Agreement {
    /// Speech phones in the reference.
    pub reference_phones: usize,
    /// Of them, matched to a hypothesis phone with the same label.
    pub matched: usize,
    /// Every boundary error of the matched phones (start and end), seconds, sorted.
    pub errors: Vec<f64>,
    /// Start errors of matched p, b and m, seconds, sorted.
    pub bilabial_onset_errors: Vec<f64>,
}

impl Agreement {
    /// Median boundary error, seconds.
    pub fn median(&self) -> f64 {
        quantile(&self.errors, 0.5)
    }
    /// 90th percentile of the boundary error, seconds.
    pub fn p90(&self) -> f64 {
        quantile(&self.errors, 0.9)
    }
    /// Share of boundaries within `tolerance` seconds.
    pub fn within(&self, tolerance: f64) -> f64 {
        share(&self.errors, tolerance)
    }
    /// Share of p/b/m onsets within `tolerance` seconds.
    pub fn bilabials_within(&self, tolerance: f64) -> f64 {
        share(&self.bilabial_onset_errors, tolerance)
    }
    /// Pools several agreements (their errors together).
    pub fn pool<'a>(all: impl IntoIterator<Item = &'a Agreement>) -> Agreement {
        let mut p = Agreement::default();
        for a in all {
            p.reference_phones += a.reference_phones;
            p.matched += a.matched;
            p.errors.extend(&a.errors);
            p.bilabial_onset_errors.extend(&a.bilabial_onset_errors);
        }
        p.errors.sort_by(f64::total_cmp);
        p.bilabial_onset_errors.sort_by(f64::total_cmp);
        p
    }
}

fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let k = ((sorted.len() - 1) as f64 * q).round() as usize;
    sorted[k]
}

fn share(sorted: &[f64], tolerance: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    sorted.iter().filter(|&&e| e <= tolerance + 1e-9).count() as f64 / sorted.len() as f64
}

/// The label without stress and case; `None` for silence.
fn base(label: &str) -> Option<String> {
    let b: String = label
        .trim()
        .chars()
        .filter(|c| c.is_ascii_alphabetic())
        .collect::<String>()
        .to_ascii_uppercase();
    match b.as_str() {
        "" | "SIL" | "SP" | "PAU" | "SPN" | "NSN" => None,
        _ => Some(b),
    }
}

/// Compares `hypothesis` with `reference`.
pub fn compare(reference: &[Interval], hypothesis: &[Interval]) -> Agreement {
    let r: Vec<(&Interval, String)> = reference
        .iter()
        .filter_map(|i| base(&i.label).map(|b| (i, b)))
        .collect();
    let h: Vec<(&Interval, String)> = hypothesis
        .iter()
        .filter_map(|i| base(&i.label).map(|b| (i, b)))
        .collect();
    // edit distance with backtrace; a substitution costs more than an insertion and a
    // deletion together never, so matches are only of equal labels
    let (n, m) = (r.len(), h.len());
    let mut d = vec![0u32; (n + 1) * (m + 1)];
    let at = |i: usize, j: usize| i * (m + 1) + j;
    for i in 0..=n {
        d[at(i, 0)] = i as u32;
    }
    for j in 0..=m {
        d[at(0, j)] = j as u32;
    }
    for i in 1..=n {
        for j in 1..=m {
            let sub = d[at(i - 1, j - 1)] + if r[i - 1].1 == h[j - 1].1 { 0 } else { 2 };
            d[at(i, j)] = sub.min(d[at(i - 1, j)] + 1).min(d[at(i, j - 1)] + 1);
        }
    }
    let mut pairs = Vec::new();
    let (mut i, mut j) = (n, m);
    while i > 0 && j > 0 {
        let same = r[i - 1].1 == h[j - 1].1;
        if same && d[at(i, j)] == d[at(i - 1, j - 1)] {
            pairs.push((i - 1, j - 1));
            i -= 1;
            j -= 1;
        } else if d[at(i, j)] == d[at(i - 1, j)] + 1 {
            i -= 1;
        } else if d[at(i, j)] == d[at(i, j - 1)] + 1 {
            j -= 1;
        } else {
            i -= 1;
            j -= 1;
        }
    }
    let mut a = Agreement {
        reference_phones: n,
        matched: pairs.len(),
        ..Default::default()
    };
    for &(i, j) in &pairs {
        let (ri, hj) = (r[i].0, h[j].0);
        let start = (ri.start - hj.start).abs();
        a.errors.push(start);
        a.errors.push((ri.end - hj.end).abs());
        if matches!(r[i].1.as_str(), "P" | "B" | "M") {
            a.bilabial_onset_errors.push(start);
        }
    }
    a.errors.sort_by(f64::total_cmp);
    a.bilabial_onset_errors.sort_by(f64::total_cmp);
    a
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn word_errors_count_substitutions_deletions_and_insertions() {
        let r = ["the", "cat", "sat", "down"];
        assert_eq!(word_errors(&r, &r), 0);
        assert_eq!(word_errors(&r, &["the", "bat", "sat", "down"]), 1);
        assert_eq!(word_errors(&r, &["the", "sat", "down"]), 1);
        assert_eq!(word_errors(&r, &["the", "cat", "sat", "right", "down"]), 1);
        assert_eq!(word_errors(&r, &[]), 4);
        assert_eq!(word_errors::<&str>(&[], &["a", "b"]), 2);
    }

    fn iv(s: f64, e: f64, l: &str) -> Interval {
        Interval {
            start: s,
            end: e,
            label: l.to_string(),
        }
    }

    #[test]
    fn matched_phones_are_measured_and_silences_left_out() {
        let r = vec![
            iv(0.0, 0.1, ""),
            iv(0.1, 0.2, "B"),
            iv(0.2, 0.35, "AH1"),
            iv(0.35, 0.5, "T"),
            iv(0.5, 0.6, "sil"),
        ];
        // a 10 ms late b, an inserted phone, the t missing
        let h = vec![
            iv(0.0, 0.11, "sil"),
            iv(0.11, 0.2, "b"),
            iv(0.2, 0.3, "AH0"),
            iv(0.3, 0.36, "D"),
        ];
        let a = compare(&r, &h);
        assert_eq!(a.reference_phones, 3);
        assert_eq!(a.matched, 2);
        let e: Vec<i64> = a
            .errors
            .iter()
            .map(|e| (e * 1000.0).round() as i64)
            .collect();
        assert_eq!(e, vec![0, 0, 10, 50]);
        assert_eq!(a.bilabial_onset_errors.len(), 1);
        assert!((a.bilabial_onset_errors[0] - 0.01).abs() < 1e-9);
        assert!((a.within(0.02) - 0.75).abs() < 1e-9);
        assert!((a.bilabials_within(0.04) - 1.0).abs() < 1e-9);
        assert!((a.median() - 0.01).abs() < 1e-9, "{}", a.median());
        let p = Agreement::pool([&a, &a]);
        assert_eq!((p.matched, p.errors.len()), (4, 8));
    }

    #[test]
    fn empty_inputs_give_no_numbers_not_a_panic() {
        let a = compare(&[], &[iv(0.0, 1.0, "AA")]);
        assert_eq!(a.matched, 0);
        assert!(a.median().is_nan());
    }
}
