//! A small seeded random source (SplitMix64) for blinks and saccades.
//!
//! Written by hand on purpose: renders must be reproducible from a seed across dependency
//! upgrades, and `rand` does not promise stable value streams for its distributions across
//! versions. SplitMix64 (Steele, Lea & Flood 2014) is 10 lines and passes BigCrush.

/// A SplitMix64 generator: the same seed gives the same stream on every platform and build.
pub struct Rng(u64);

impl Rng {
    /// A generator for `seed` (the seed is mixed with a fixed constant first).
    pub fn new(seed: u64) -> Rng {
        Rng(seed ^ 0x6f72_6973_5f65_7965)
    }
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Standard normal (Box-Muller).
    pub fn normal(&mut self) -> f64 {
        let u1 = self.uniform().max(1e-300);
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
    /// Log-normal with the given median and log standard deviation.
    pub fn log_normal(&mut self, median: f64, sigma: f64) -> f64 {
        median * (sigma * self.normal()).exp()
    }
    /// Exponential with the given mean.
    pub fn exponential(&mut self, mean: f64) -> f64 {
        -mean * (1.0 - self.uniform()).max(1e-300).ln()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reproducible_and_well_spread() {
        let (mut a, mut b) = (Rng::new(7), Rng::new(7));
        let xs: Vec<f64> = (0..2000).map(|_| a.uniform()).collect();
        assert!(xs
            .iter()
            .zip((0..2000).map(|_| b.uniform()))
            .all(|(x, y)| *x == y));
        let mean = xs.iter().sum::<f64>() / 2000.0;
        assert!((mean - 0.5).abs() < 0.03);
        let mut c = Rng::new(1);
        let mut v: Vec<f64> = (0..4001).map(|_| c.log_normal(2.0, 0.5)).collect();
        v.sort_by(f64::total_cmp);
        assert!((v[2000] - 2.0).abs() < 0.1, "median {}", v[2000]);
    }
}
