//! A tiny deterministic pseudo-random generator (SplitMix64), the one of
//! every vservo crate (RANSAC, pixel noise, tests), so that results are
//! reproducible without a `rand` dependency.
//!
//! SplitMix64 is the generator of G. Steele, D. Lea, C. Flood, "Fast
//! splittable pseudorandom number generators", OOPSLA 2014 (the finaliser is
//! the MurmurHash3 mixer variant given there).

/// A seed for stream `stream` of a study seeded by `seed` (sample `i` of a
/// sweep, say): SplitMix64's output for `seed ⊕ mix(stream)`, so nearby
/// seeds and streams give unrelated values.
pub fn derive_seed(seed: u64, stream: u64) -> u64 {
    SplitMix64::new(seed ^ SplitMix64::new(stream).next_u64()).next_u64()
}

/// SplitMix64 generator: 64-bit state, period 2⁶⁴, passes BigCrush. Not
/// cryptographic.
#[derive(Debug, Clone)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// A generator seeded with `seed` (any value, including 0).
    pub fn new(seed: u64) -> Self {
        Self { state: seed }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// A uniform `f64` in `[0, 1)` (53 random bits).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// A uniform `f64` in `[lo, hi)`.
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }

    /// A uniform integer in `0..n` (`n > 0`; returns 0 for `n = 0`), by
    /// Lemire's multiply-shift reduction (bias below 2⁻³² for `n < 2³²`).
    pub fn below(&mut self, n: usize) -> usize {
        ((self.next_u64() >> 32).wrapping_mul(n as u64) >> 32) as usize
    }

    /// A standard normal sample (Box–Muller transform; the second value of
    /// the pair is dropped, see [`Self::gaussian_pair`]).
    pub fn gaussian(&mut self) -> f64 {
        self.gaussian_pair().0
    }

    /// Two independent standard normal samples from two uniforms
    /// `u1 ∈ (0, 1]`, `u2`: `√(−2 ln u1)·(cos 2πu2, sin 2πu2)` (Box & Muller
    /// 1958).
    pub fn gaussian_pair(&mut self) -> (f64, f64) {
        let u1 = 1.0 - self.uniform(); // (0, 1]
        let u2 = self.uniform();
        let r = (-2.0 * u1.ln()).sqrt();
        let (s, c) = (core::f64::consts::TAU * u2).sin_cos();
        (r * c, r * s)
    }

    /// Fills `out` with distinct indices drawn uniformly from `0..n`
    /// (rejection of repeats; meant for small samples, `out.len() ≤ n`).
    pub fn sample_distinct(&mut self, n: usize, out: &mut [usize]) {
        let k = out.len().min(n);
        let mut i = 0;
        while i < k {
            let c = self.below(n);
            if !out[..i].contains(&c) {
                out[i] = c;
                i += 1;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn deterministic_and_roughly_uniform() {
        let mut a = SplitMix64::new(7);
        let mut b = SplitMix64::new(7);
        assert_eq!(a.next_u64(), b.next_u64());
        let n = 20_000;
        let mean: f64 = (0..n).map(|_| a.uniform()).sum::<f64>() / n as f64;
        assert!((mean - 0.5).abs() < 0.01, "mean {mean}");
        let var: f64 = (0..n).map(|_| a.gaussian().powi(2)).sum::<f64>() / n as f64;
        assert!((var - 1.0).abs() < 0.05, "var {var}");
        let mut idx = [0usize; 4];
        a.sample_distinct(5, &mut idx);
        for i in 0..4 {
            assert!(idx[i] < 5);
            for j in 0..i {
                assert_ne!(idx[i], idx[j]);
            }
        }
    }
}
