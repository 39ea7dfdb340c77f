//! Positive real roots of real polynomials by derivative splitting (exact sign changes, no
//! eigenvalues): used where a root's position matters to the last bit, e.g. the crossing
//! frequencies of the stabilisability region.
//!
//! ## References
//! - J. M. McNamee, *Numerical Methods for Roots of Polynomials*, Part I, Elsevier, 2007, §2
//!   (bracketing by the roots of the derivative); the Cauchy bound of [`super::bound`].

use crate::num::bracketed_root;

fn peval(c: &[f64], x: f64) -> f64 {
    c.iter().rev().fold(0.0, |acc, &ci| acc * x + ci)
}

/// Positive real roots of a real polynomial, ascending: the roots of the derivative split
/// `(0, B]` (B the Cauchy bound) into monotone pieces, each sign change is refined by the
/// Illinois method. Double roots (no sign change) are not reported.
pub(crate) fn positive_roots_of(c: &[f64]) -> Vec<f64> {
    let mut n = c.len();
    while n > 0 && c[n - 1] == 0.0 {
        n -= 1;
    }
    let c = &c[..n];
    if n <= 1 {
        return vec![];
    }
    let lead = c[n - 1];
    if n == 2 {
        let r = -c[0] / lead;
        return if r > 0.0 { vec![r] } else { vec![] };
    }
    if n == 3 {
        let (a, b, cc) = (c[2], c[1], c[0]);
        let disc = b * b - 4.0 * a * cc;
        if disc < 0.0 {
            return vec![];
        }
        let q = -0.5 * (b + b.signum() * disc.sqrt());
        let mut r: Vec<f64> = [q / a, if q != 0.0 { cc / q } else { f64::NAN }]
            .into_iter()
            .filter(|&x| x.is_finite() && x > 0.0)
            .collect();
        if disc == 0.0 {
            r.clear(); // a double root does not change sign
        }
        r.sort_by(f64::total_cmp);
        r.dedup();
        return r;
    }
    let bound = 1.0
        + c[..n - 1]
            .iter()
            .map(|x| (x / lead).abs())
            .fold(0.0, f64::max);
    let d: Vec<f64> = c
        .iter()
        .enumerate()
        .skip(1)
        .map(|(i, &x)| i as f64 * x)
        .collect();
    let mut cuts = vec![0.0];
    cuts.extend(positive_roots_of(&d).into_iter().filter(|&x| x < bound));
    cuts.push(bound);
    let mut out = Vec::new();
    for w in cuts.windows(2) {
        let (a, b) = (w[0], w[1]);
        let (fa, fb) = (peval(c, a), peval(c, b));
        if fa == 0.0 && a > 0.0 {
            if out.last() != Some(&a) {
                out.push(a);
            }
            continue;
        }
        if fa * fb < 0.0
            && let Ok(r) = bracketed_root(|x| peval(c, x), a, b, 4.0 * f64::EPSILON * b)
        {
            out.push(r);
        }
    }
    out
}

impl super::Poly {
    /// Positive real roots at which the polynomial changes sign, ascending: the roots of the
    /// derivative split `(0, B]` (B the Cauchy bound) into monotone pieces, and each sign
    /// change is refined by the Illinois method. Roots of even multiplicity (no sign change)
    /// are reported only when the polynomial vanishes exactly at a root of its derivative.
    ///
    /// # Example
    /// ```
    /// use delaystab::poly::Poly;
    /// // (x − 1)(x − 2)(x + 3)(x² + 1)
    /// let p = &(&Poly::new(vec![2.0, -3.0, 1.0]) * &Poly::new(vec![3.0, 1.0])) * &Poly::new(vec![1.0, 0.0, 1.0]);
    /// let r = p.positive_roots();
    /// assert!(r.len() == 2 && (r[0] - 1.0).abs() < 1e-14 && (r[1] - 2.0).abs() < 1e-14);
    /// ```
    pub fn positive_roots(&self) -> Vec<f64> {
        positive_roots_of(self.coeffs())
    }
}

#[cfg(test)]
mod tests {
    use super::super::Poly;

    /// Source: closed forms — roots chosen first; a double root (no sign change) is skipped.
    #[test]
    fn positive_roots_closed_forms() {
        let from = |r: &[f64]| {
            r.iter()
                .fold(Poly::constant(1.0), |p, &x| &p * &Poly::new(vec![-x, 1.0]))
        };
        let r = from(&[0.5, 3.0, 7.25, -2.0]).positive_roots();
        assert_eq!(r.len(), 3);
        for (g, w) in r.iter().zip([0.5, 3.0, 7.25]) {
            assert!((g - w).abs() < 1e-12 * w, "{g} vs {w}");
        }
        // (x − 2)² + 1/100 has no real root; x(x + 1)(x + 2) none positive.
        let no =
            &(&Poly::new(vec![-2.0, 1.0]) * &Poly::new(vec![-2.0, 1.0])) + &Poly::constant(0.01);
        assert_eq!(no.positive_roots(), Vec::<f64>::new());
        assert_eq!(from(&[0.0, -1.0, -2.0]).positive_roots(), Vec::<f64>::new());
        let q = Poly::new(vec![-6.0, 1.0, 1.0]); // (x + 3)(x − 2), quadratic branch
        assert!((q.positive_roots()[0] - 2.0).abs() < 1e-15);
    }
}
