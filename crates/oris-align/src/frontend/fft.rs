//! The power spectrum of a real frame: a complex FFT of half the size on the packed
//! even/odd samples (rustfft's scalar planner: the same algorithm and so the same bits on
//! every machine, where its SIMD planners choose by the CPU), then the split step that turns
//! it into the spectrum of the real input. Double precision throughout, as sphinxbase's
//! float build computes its frames.

use rustfft::num_complex::Complex;
use rustfft::{Fft, FftPlannerScalar};
use std::f64::consts::PI;
use std::sync::Arc;

/// A power-spectrum plan for one FFT size (a power of two, at least 4): the half-size FFT's
/// plan and the split step's twiddles, made once, used for every frame.
#[derive(Clone)]
pub(crate) struct PowerSpectrum {
    n: usize,
    half: Arc<dyn Fft<f64>>,
    /// exp(-2 pi i k / n) for k <= n/2: the split step's twiddles.
    split: Vec<(f64, f64)>,
}

impl std::fmt::Debug for PowerSpectrum {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PowerSpectrum").field("n", &self.n).finish()
    }
}

/// Working memory of [`PowerSpectrum::power`], kept between frames.
#[derive(Clone, Debug, Default)]
pub(crate) struct FftScratch {
    points: Vec<Complex<f64>>,
    scratch: Vec<Complex<f64>>,
}

impl PowerSpectrum {
    /// A plan for `n`-point frames; `n` must be a power of two and at least 4.
    pub(crate) fn new(n: usize) -> PowerSpectrum {
        assert!(
            n >= 4 && n.is_power_of_two(),
            "FFT size {n} is not a power of two >= 4"
        );
        let split = (0..=n / 2)
            .map(|k| {
                let a = -2.0 * PI * k as f64 / n as f64;
                (a.cos(), a.sin())
            })
            .collect();
        PowerSpectrum {
            n,
            half: FftPlannerScalar::new().plan_fft_forward(n / 2),
            split,
        }
    }

    /// |X[k]|^2 for k = 0..=n/2 of the real frame `x` (length n) into `out` (length n/2+1).
    pub(crate) fn power(&self, x: &[f64], work: &mut FftScratch, out: &mut [f64]) {
        let h = self.n / 2;
        debug_assert_eq!(x.len(), self.n);
        debug_assert_eq!(out.len(), h + 1);
        work.points.clear();
        work.points
            .extend(x.chunks_exact(2).map(|p| Complex::new(p[0], p[1])));
        work.scratch
            .resize(self.half.get_inplace_scratch_len(), Complex::new(0.0, 0.0));
        self.half
            .process_with_scratch(&mut work.points, &mut work.scratch);
        let z = &work.points;
        // Split: X[k] = E[k] + W^k O[k], E = (Z[k] + conj Z[h-k]) / 2, O = (Z[k] - conj Z[h-k]) / 2i.
        for (k, (o, &(wr, wi))) in out.iter_mut().zip(&self.split).enumerate() {
            let Complex { re: zr, im: zi } = z[if k == h { 0 } else { k }];
            let Complex { re: cr, im: ci } = z[if k == 0 { 0 } else { h - k }];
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
            plan.power(&x, &mut FftScratch::default(), &mut out);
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
