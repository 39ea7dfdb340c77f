//! Quasi-polynomials `Q(s) = Σ_j p_j(s)·e^(−τ_j s)`, the characteristic functions of
//! retarded delay equations.

use super::Poly;
use num_complex::Complex64;

/// `Σ_j p_j(s) e^(−τ_j s)`; term 0 conventionally has `τ = 0` and carries the principal
/// (highest-degree) polynomial, which makes the equation retarded when every other term has
/// strictly lower degree.
#[derive(Debug, Clone, PartialEq)]
pub struct QuasiPoly {
    /// `(p_j, τ_j)` pairs.
    pub terms: Vec<(Poly, f64)>,
}

impl QuasiPoly {
    /// The closed-loop characteristic function `D(s) + k·N(s)·e^(−τs)` of static output feedback.
    pub fn closed_loop(den: &Poly, num: &Poly, k: f64, tau: f64) -> Self {
        QuasiPoly {
            terms: vec![(den.clone(), 0.0), (num.scale(k), tau)],
        }
    }

    /// Value at `s`.
    pub fn eval(&self, s: Complex64) -> Complex64 {
        self.terms
            .iter()
            .map(|(p, t)| p.eval_c(s) * (-s * *t).exp())
            .sum()
    }

    /// Value and derivative at `s`.
    pub fn eval_d(&self, s: Complex64) -> (Complex64, Complex64) {
        let mut v = Complex64::new(0.0, 0.0);
        let mut d = Complex64::new(0.0, 0.0);
        for (p, t) in &self.terms {
            let e = (-s * *t).exp();
            let (pv, pd) = p.eval_c_d(s);
            v += pv * e;
            d += (pd - pv * *t) * e;
        }
        (v, d)
    }

    /// Largest delay.
    pub fn max_delay(&self) -> f64 {
        self.terms.iter().map(|t| t.1).fold(0.0, f64::max)
    }

    /// A scale for residuals at `s`: `Σ_j Σ_i |c_ij| |s|^i |e^(−τ_j s)|`.
    pub fn scale_at(&self, s: Complex64) -> f64 {
        let r = s.norm();
        self.terms
            .iter()
            .map(|(p, t)| {
                let e = (-s.re * *t).exp();
                p.coeffs()
                    .iter()
                    .rev()
                    .fold(0.0, |acc, c| acc * r + c.abs())
                    * e
            })
            .sum()
    }
}
