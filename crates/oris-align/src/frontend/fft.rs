//! The power spectrum of a real frame: a radix-2 complex FFT of half the size on the packed
//! even/odd samples, then the split step that turns it into the spectrum of the real input.
//! Double precision throughout, as sphinxbase's float build computes its frames.

use std::f64::consts::PI;

/// A power-spectrum plan for one FFT size (a power of two, at least 4): twiddles and the
/// bit-reversal permutation made once, used for every frame.
#[derive(Clone, Debug)]
pub(crate) struct PowerSpectrum {
    n: usize,
    /// The half-size complex FFT's twiddles, exp(-2 pi i k / (n/2)), stage by stage: the
    /// stage of butterflies `m` apart uses those of k = j n/(4m) for j < m, at `m - 1..2m - 1`.
    twiddle: Vec<(f64, f64)>,
    /// exp(-2 pi i k / n) for k <= n/2: the split step's twiddles.
    split: Vec<(f64, f64)>,
    /// Bit-reversed index of each of the n/2 complex points.
    reverse: Vec<usize>,
}

impl PowerSpectrum {
    /// A plan for `n`-point frames; `n` must be a power of two and at least 4.
    pub(crate) fn new(n: usize) -> PowerSpectrum {
        assert!(
            n >= 4 && n.is_power_of_two(),
            "FFT size {n} is not a power of two >= 4"
        );
        let h = n / 2;
        let once: Vec<(f64, f64)> = (0..h / 2)
            .map(|k| {
                let a = -2.0 * PI * k as f64 / h as f64;
                (a.cos(), a.sin())
            })
            .collect();
        let mut twiddle = Vec::with_capacity(h);
        let mut half = 1;
        while half < h {
            twiddle.extend(once.iter().step_by(h / (2 * half)).take(half));
            half *= 2;
        }
        let split = (0..=h)
            .map(|k| {
                let a = -2.0 * PI * k as f64 / n as f64;
                (a.cos(), a.sin())
            })
            .collect();
        let bits = h.trailing_zeros();
        let reverse = (0..h)
            .map(|i| {
                if bits == 0 {
                    0
                } else {
                    i.reverse_bits() >> (usize::BITS - bits)
                }
            })
            .collect();
        PowerSpectrum {
            n,
            twiddle,
            split,
            reverse,
        }
    }

    /// |X[k]|^2 for k = 0..=n/2 of the real frame `x` (length n) into `out` (length n/2+1);
    /// `work` is scratch of n/2 complex points.
    pub(crate) fn power(&self, x: &[f64], work: &mut Vec<(f64, f64)>, out: &mut [f64]) {
        let n = self.n;
        let h = n / 2;
        debug_assert_eq!(x.len(), n);
        debug_assert_eq!(out.len(), h + 1);
        // (every point is written by the permutation: only the length matters)
        work.resize(h, (0.0, 0.0));
        for (&r, pair) in self.reverse.iter().zip(x.chunks_exact(2)) {
            work[r] = (pair[0], pair[1]);
        }
        // Iterative radix-2 butterflies over the h packed points (slices rather than
        // indices, so that no bound is checked in the loop; the arithmetic is the same).
        let mut len = 2;
        while len <= h {
            let half = len / 2;
            let twiddles = &self.twiddle[half - 1..len - 1];
            for group in work.chunks_exact_mut(len) {
                let (low, high) = group.split_at_mut(half);
                for ((a, b), &(wr, wi)) in low.iter_mut().zip(high.iter_mut()).zip(twiddles) {
                    let (br, bi) = *b;
                    let tr = br * wr - bi * wi;
                    let ti = br * wi + bi * wr;
                    let (ar, ai) = *a;
                    *a = (ar + tr, ai + ti);
                    *b = (ar - tr, ai - ti);
                }
            }
            len *= 2;
        }
        // Split: X[k] = E[k] + W^k O[k], E = (Z[k] + conj Z[h-k]) / 2, O = (Z[k] - conj Z[h-k]) / 2i.
        for (k, (o, &(wr, wi))) in out.iter_mut().zip(&self.split).enumerate() {
            let (zr, zi) = work[if k == h { 0 } else { k }];
            let (cr, ci) = work[if k == 0 { 0 } else { h - k }];
            let (er, ei) = (0.5 * (zr + cr), 0.5 * (zi - ci));
            let (or, oi) = (0.5 * (zi + ci), -0.5 * (zr - cr));
            let xr = er + or * wr - oi * wi;
            let xi = ei + or * wi + oi * wr;
            *o = xr * xr + xi * xi;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The plan agrees with a direct DFT on a pseudo-random frame, for several sizes.
    #[test]
    fn matches_direct_dft() {
        for n in [4usize, 8, 64, 512] {
            let x: Vec<f64> = (0..n)
                .map(|i| ((i * 7919 + 13) % 101) as f64 - 50.0 + (i as f64).sin())
                .collect();
            let plan = PowerSpectrum::new(n);
            let mut out = vec![0.0; n / 2 + 1];
            plan.power(&x, &mut Vec::new(), &mut out);
            for (k, &got) in out.iter().enumerate() {
                let (mut re, mut im) = (0.0, 0.0);
                for (t, &v) in x.iter().enumerate() {
                    let a = -2.0 * PI * (k * t) as f64 / n as f64;
                    re += v * a.cos();
                    im += v * a.sin();
                }
                let want = re * re + im * im;
                assert!(
                    (got - want).abs() <= 1e-9 * want.max(1.0),
                    "n {n} k {k}: {got} vs {want}"
                );
            }
        }
    }
}
