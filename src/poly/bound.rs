//! Bounds on the moduli of polynomial roots.
//!
//! ## References
//! - A.-L. Cauchy, *Exercices de mathématiques* 4, 1829 (the bound by the positive root of
//!   `ρⁿ − Σ |c_i| ρⁱ`); M. Marden, *Geometry of Polynomials*, AMS, 1966, §27.

use crate::num::bracketed_root;

/// Cauchy's bound: the unique positive root `R` of `ρⁿ − Σ_{i<n} c_i ρⁱ` for `c_i ≥ 0`
/// (`n = c.len()`), an upper bound on `|z|` for every root of a monic `zⁿ + Σ a_i zⁱ` with
/// `|a_i| ≤ c_i`. Returns `0` when every `c_i` is 0 and `+∞` when one is not finite; the result
/// errs upward by at most `≈ 4ε R` (it is a bound).
///
/// # Example
/// ```
/// use delaystab::poly::bound::cauchy_bound;
/// // ρ² − 2ρ − 3 = (ρ − 3)(ρ + 1)
/// assert!((cauchy_bound(&[3.0, 2.0]) - 3.0).abs() < 1e-13);
/// ```
///
/// ## References
/// Cauchy (1829); Marden (1966), §27.
pub fn cauchy_bound(c: &[f64]) -> f64 {
    let n = c.len();
    let cmax = c.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    if !cmax.is_finite() {
        return f64::INFINITY;
    }
    if cmax == 0.0 {
        return 0.0;
    }
    // g(ρ) = Σ c_i ρ^(i−n) = Σ c_i u^(n−i), u = 1/ρ, decreases in ρ; solve g(ρ) = 1.
    let g = |r: f64| {
        let u = 1.0 / r;
        c.iter().fold(0.0, |acc, ci| (acc + ci.abs()) * u)
    };
    // g(lo) ≥ 1 at lo = max_i c_i^(1/(n−i)); g(hi) ≤ 1 at hi = 1 + max c_i (geometric series).
    let lo = c
        .iter()
        .enumerate()
        .map(|(i, ci)| ci.abs().powf(1.0 / (n - i) as f64))
        .fold(0.0, f64::max);
    let hi = 1.0 + cmax;
    let tol = 2.0 * f64::EPSILON * hi;
    match bracketed_root(|r| 1.0 - g(r), lo, hi, tol) {
        Ok(r) => (r + tol).min(hi),
        Err(_) => hi,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Source: closed forms — ρ³ − ρ² − ρ − 1 has the tribonacci constant 1.839286755214161 as
    /// positive root; ρ − 5 has 5; (ρ − 2)(ρ + 1)(ρ + 3) = ρ³ − 7ρ − 6 has 3.
    #[test]
    fn cauchy_bound_closed_forms() {
        let r = cauchy_bound(&[1.0, 1.0, 1.0]);
        assert!(r >= 1.839_286_755_214_161 && r - 1.839_286_755_214_161 < 1e-14);
        assert!((cauchy_bound(&[5.0]) - 5.0).abs() < 1e-14);
        let r = cauchy_bound(&[6.0, 7.0, 0.0]);
        assert!(r >= 3.0 && r - 3.0 < 1e-14, "{r}");
        assert_eq!(cauchy_bound(&[0.0, 0.0]), 0.0);
        assert_eq!(cauchy_bound(&[f64::INFINITY]), f64::INFINITY);
    }
}
