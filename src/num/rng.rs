//! Seeded pseudorandom numbers: SplitMix64 (Steele, Lea & Flood 2014) and standard normal
//! deviates by the Box–Muller transform. Implemented here, not taken from a crate, so that a
//! seed gives the same numbers in every version of the program (Monte Carlo sweeps,
//! measurement noise).
//!
//! ## References
//! - G. Steele, D. Lea, C. Flood, "Fast splittable pseudorandom number generators",
//!   *OOPSLA 2014* (SplitMix64).
//! - G. E. P. Box, M. E. Muller, "A note on the generation of random normal deviates",
//!   *Ann. Math. Statist.* 29(2), 610–611, 1958.

/// SplitMix64 (Steele, Lea & Flood 2014).
#[derive(Debug, Clone)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator with the given state.
    pub fn new(state: u64) -> Self {
        SplitMix64(state)
    }

    /// The generator of sample `index` of a stream with `seed`: a pure function of both
    /// (so sample `i` does not depend on how many samples were drawn before it).
    pub fn for_sample(seed: u64, index: u64) -> Self {
        SplitMix64(mix(seed ^ 0x6A09_E667_F3BC_C909) ^ mix(index.wrapping_add(0x9E37_79B9)))
    }

    /// Next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        mix(self.0)
    }

    /// Uniform in `[0, 1)` with 53 random bits.
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// A standard normal deviate (mean 0, variance 1) by Box–Muller from two uniforms:
    /// `√(−2 ln u₁) cos(2π u₂)` with `u₁ ∈ (0, 1]`.
    pub fn next_normal(&mut self) -> f64 {
        let u1 = 1.0 - self.next_f64();
        let u2 = self.next_f64();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}

/// Deviate `index` of the standard normal stream `seed`: a pure function of both.
///
/// # Example
/// ```
/// use delaystab::num::rng::standard_normal;
/// assert_eq!(standard_normal(7, 3), standard_normal(7, 3));
/// assert_ne!(standard_normal(7, 3), standard_normal(8, 3));
/// ```
pub fn standard_normal(seed: u64, index: u64) -> f64 {
    SplitMix64::for_sample(seed, index).next_normal()
}

fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Source: the moments of N(0, 1) — mean 0, variance 1, fourth moment 3 — and its
    /// distribution function Φ(1) = 0.841345 (standard tables); n = 200 000 deviates give
    /// standard errors of about 0.0022 (mean), 0.0032 (variance), 0.0008 (Φ).
    #[test]
    fn normal_moments_and_cdf() {
        let n = 200_000u64;
        let z: Vec<f64> = (0..n).map(|i| standard_normal(42, i)).collect();
        let mean = z.iter().sum::<f64>() / n as f64;
        let var = z.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
        let m4 = z.iter().map(|x| x.powi(4)).sum::<f64>() / n as f64;
        let below1 = z.iter().filter(|&&x| x <= 1.0).count() as f64 / n as f64;
        assert!(mean.abs() < 0.01, "{mean}");
        assert!((var - 1.0).abs() < 0.015, "{var}");
        assert!((m4 - 3.0).abs() < 0.1, "{m4}");
        assert!((below1 - 0.841_345).abs() < 0.004, "{below1}");
    }
}
