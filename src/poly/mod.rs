//! Real polynomials and quasi-polynomials.
//!
//! [`Poly`] stores coefficients in **ascending** order: `c[0] + c[1] s + … + c[n] sⁿ`.
//! Trailing (highest-order) zeros are trimmed, so `degree()` is exact; the zero polynomial
//! has no coefficients.

use crate::error::Param;
use crate::error::{Error, Result};
use num_complex::Complex64;

pub mod bound;
pub mod factored;
pub mod quasi;
pub mod real;

pub use bound::cauchy_bound;

/// A polynomial with real coefficients, ascending order.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Poly {
    c: Vec<f64>,
}

impl Poly {
    /// Polynomial from ascending coefficients `c[0] + c[1] s + …`.
    pub fn new(mut c: Vec<f64>) -> Self {
        while c.last() == Some(&0.0) {
            c.pop();
        }
        Poly { c }
    }

    /// Polynomial from descending coefficients (MATLAB order): `[1, 2, 3]` is `s² + 2s + 3`.
    pub fn from_descending(c: &[f64]) -> Self {
        Poly::new(c.iter().rev().copied().collect())
    }

    /// The constant polynomial `x`.
    pub fn constant(x: f64) -> Self {
        Poly::new(vec![x])
    }

    /// The polynomial `s`.
    pub fn s() -> Self {
        Poly::new(vec![0.0, 1.0])
    }

    /// The zero polynomial.
    pub fn zero() -> Self {
        Poly { c: Vec::new() }
    }

    /// The monic polynomial with the given roots. Complex roots must come in conjugate pairs
    /// (each pair listed once or twice is *not* detected: pass every root).
    pub fn from_roots(roots: &[Complex64]) -> Self {
        let mut p: Vec<Complex64> = vec![Complex64::new(1.0, 0.0)];
        for &r in roots {
            let mut q = vec![Complex64::new(0.0, 0.0); p.len() + 1];
            for (i, &pi) in p.iter().enumerate() {
                q[i + 1] += pi;
                q[i] -= pi * r;
            }
            p = q;
        }
        Poly::new(p.iter().map(|z| z.re).collect())
    }

    /// Ascending coefficients.
    pub fn coeffs(&self) -> &[f64] {
        &self.c
    }

    /// Degree; the zero polynomial has degree 0 (check [`Poly::is_zero`]).
    pub fn degree(&self) -> usize {
        self.c.len().saturating_sub(1)
    }

    /// True for the zero polynomial.
    pub fn is_zero(&self) -> bool {
        self.c.is_empty()
    }

    /// Leading (highest-order) coefficient, 0 for the zero polynomial.
    pub fn leading(&self) -> f64 {
        self.c.last().copied().unwrap_or(0.0)
    }

    /// Coefficient of `sⁱ` (0 beyond the degree).
    pub fn coeff(&self, i: usize) -> f64 {
        self.c.get(i).copied().unwrap_or(0.0)
    }

    /// Value at a real point (Horner).
    pub fn eval(&self, x: f64) -> f64 {
        self.c.iter().rev().fold(0.0, |acc, &ci| acc * x + ci)
    }

    /// Value at a complex point (Horner).
    pub fn eval_c(&self, z: Complex64) -> Complex64 {
        self.c
            .iter()
            .rev()
            .fold(Complex64::new(0.0, 0.0), |acc, &ci| acc * z + ci)
    }

    /// Value and first derivative at a complex point.
    pub fn eval_c_d(&self, z: Complex64) -> (Complex64, Complex64) {
        let mut p = Complex64::new(0.0, 0.0);
        let mut dp = Complex64::new(0.0, 0.0);
        for &ci in self.c.iter().rev() {
            dp = dp * z + p;
            p = p * z + ci;
        }
        (p, dp)
    }

    /// Derivative.
    pub fn derivative(&self) -> Poly {
        Poly::new(
            self.c
                .iter()
                .enumerate()
                .skip(1)
                .map(|(i, &ci)| i as f64 * ci)
                .collect(),
        )
    }

    /// `self · x`.
    pub fn scale(&self, x: f64) -> Poly {
        Poly::new(self.c.iter().map(|&ci| ci * x).collect())
    }

    /// Divides by the leading coefficient; the zero polynomial is returned unchanged.
    pub fn monic(&self) -> Poly {
        let l = self.leading();
        if l == 0.0 {
            self.clone()
        } else {
            self.scale(1.0 / l)
        }
    }

    /// Sum of absolute values of the coefficients (a scale for tolerances).
    pub fn norm1(&self) -> f64 {
        self.c.iter().map(|x| x.abs()).sum()
    }

    /// Even and odd parts at `s = jω`: `P(jω) = E(ω) + j·O(ω)` with `E`, `O` real polynomials in ω.
    pub fn jw_parts(&self) -> (Poly, Poly) {
        let mut e = vec![0.0; self.c.len()];
        let mut o = vec![0.0; self.c.len()];
        for (i, &ci) in self.c.iter().enumerate() {
            // j^i = 1, j, -1, -j
            match i % 4 {
                0 => e[i] = ci,
                1 => o[i] = ci,
                2 => e[i] = -ci,
                _ => o[i] = -ci,
            }
        }
        (Poly::new(e), Poly::new(o))
    }

    /// All complex roots: eigenvalues of the companion matrix (faer), each polished by
    /// Newton's method on the polynomial. Returned sorted by decreasing real part, then by
    /// decreasing imaginary part.
    ///
    /// # Errors
    /// [`Error::NoConvergence`] if the eigenvalue solver fails; [`Error::InvalidParameter`] for
    /// the zero polynomial or non-finite coefficients.
    pub fn roots(&self) -> Result<Vec<Complex64>> {
        if self.is_zero() {
            return Err(Error::invalid(
                Param::Polynomial,
                "the zero polynomial has no well-defined roots",
            ));
        }
        if self.c.iter().any(|x| !x.is_finite()) {
            return Err(Error::invalid(
                Param::Polynomial,
                "coefficients must be finite",
            ));
        }
        // Zero roots exactly.
        let nz = self.c.iter().take_while(|&&x| x == 0.0).count();
        let p = Poly::new(self.c[nz..].to_vec());
        let n = p.degree();
        let mut roots: Vec<Complex64> = vec![Complex64::new(0.0, 0.0); nz];
        if n > 0 {
            let lead = p.leading();
            let a = faer::Mat::<f64>::from_fn(n, n, |i, j| {
                if i == 0 {
                    -p.c[n - 1 - j] / lead
                } else if i == j + 1 {
                    1.0
                } else {
                    0.0
                }
            });
            let ev = a.eigenvalues().map_err(|e| Error::NoConvergence {
                method: "QR iteration",
                detail: format!("companion eigenvalues: {e:?}"),
            })?;
            for z in ev {
                roots.push(polish_root(&p, z));
            }
        }
        sort_roots(&mut roots);
        Ok(roots)
    }

    /// Real roots only (imaginary part below a relative tolerance), ascending.
    pub fn real_roots(&self) -> Result<Vec<f64>> {
        let scale = 1.0 + self.roots()?.iter().map(|z| z.norm()).fold(0.0, f64::max);
        let tol = 1e-9 * scale;
        let mut r: Vec<f64> = self
            .roots()?
            .into_iter()
            .filter(|z| z.im.abs() <= tol)
            .map(|z| z.re)
            .collect();
        r.sort_by(|a, b| a.partial_cmp(b).unwrap());
        Ok(r)
    }
}

/// Newton polish of a root estimate; keeps the estimate if Newton does not improve it.
fn polish_root(p: &Poly, z0: Complex64) -> Complex64 {
    let mut z = z0;
    let mut best = z0;
    let mut best_r = p.eval_c(z0).norm();
    for _ in 0..8 {
        let (v, d) = p.eval_c_d(z);
        if d.norm() == 0.0 {
            break;
        }
        z -= v / d;
        let r = p.eval_c(z).norm();
        if r.is_finite() && r < best_r {
            best_r = r;
            best = z;
        } else {
            break;
        }
    }
    // Keep exactly-real roots real.
    if best.im.abs() < 1e-14 * (1.0 + best.re.abs()) {
        best.im = 0.0;
    }
    best
}

/// Sorts by decreasing real part, then decreasing imaginary part.
pub fn sort_roots(r: &mut [Complex64]) {
    r.sort_by(|a, b| {
        b.re.partial_cmp(&a.re)
            .unwrap_or(std::cmp::Ordering::Equal)
            .then(b.im.partial_cmp(&a.im).unwrap_or(std::cmp::Ordering::Equal))
    });
}

impl std::ops::Add for &Poly {
    type Output = Poly;
    fn add(self, o: &Poly) -> Poly {
        let n = self.c.len().max(o.c.len());
        Poly::new((0..n).map(|i| self.coeff(i) + o.coeff(i)).collect())
    }
}

impl std::ops::Sub for &Poly {
    type Output = Poly;
    fn sub(self, o: &Poly) -> Poly {
        let n = self.c.len().max(o.c.len());
        Poly::new((0..n).map(|i| self.coeff(i) - o.coeff(i)).collect())
    }
}

impl std::ops::Mul for &Poly {
    type Output = Poly;
    fn mul(self, o: &Poly) -> Poly {
        if self.is_zero() || o.is_zero() {
            return Poly::zero();
        }
        let mut c = vec![0.0; self.c.len() + o.c.len() - 1];
        for (i, &a) in self.c.iter().enumerate() {
            for (j, &b) in o.c.iter().enumerate() {
                c[i + j] += a * b;
            }
        }
        Poly::new(c)
    }
}

impl std::ops::Neg for &Poly {
    type Output = Poly;
    fn neg(self) -> Poly {
        self.scale(-1.0)
    }
}

/// A real as the shortest text that parses back to it, in scientific notation when
/// `|x| < 10⁻⁴` or `|x| ≥ 10¹⁵` (`1e-50`, not fifty zeros; the expression parser reads both).
///
/// # Example
/// ```
/// use delaystab::poly::fmt_real;
/// assert_eq!(fmt_real(10.51), "10.51");
/// assert_eq!(fmt_real(1e-50), "1e-50");
/// assert_eq!(fmt_real(-2.5e48), "-2.5e48");
/// ```
pub fn fmt_real(x: f64) -> String {
    if x == 0.0 || !x.is_finite() || (1e-4..1e15).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

impl std::fmt::Display for Poly {
    /// Descending powers of `s`, e.g. `s^2 + 10.51*s + 29.26`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.is_zero() {
            return write!(f, "0");
        }
        let mut first = true;
        for i in (0..self.c.len()).rev() {
            let ci = self.c[i];
            if ci == 0.0 {
                continue;
            }
            let mag = ci.abs();
            if first {
                if ci < 0.0 {
                    write!(f, "-")?;
                }
            } else {
                write!(f, " {} ", if ci < 0.0 { "-" } else { "+" })?;
            }
            first = false;
            let coef = if mag == 1.0 && i > 0 {
                String::new()
            } else {
                fmt_real(mag)
            };
            match i {
                0 => write!(f, "{coef}")?,
                1 if coef.is_empty() => write!(f, "s")?,
                1 => write!(f, "{coef}*s")?,
                _ if coef.is_empty() => write!(f, "s^{i}")?,
                _ => write!(f, "{coef}*s^{i}")?,
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Source: closed form — (s-1)(s+2)(s²+2s+5) = s⁴+3s³+5s²+s-10 has roots 1, -1±2j, -2.
    #[test]
    fn roots_of_known_product() {
        let p = Poly::from_descending(&[1.0, 3.0, 5.0, 1.0, -10.0]);
        let want = [
            Complex64::new(1.0, 0.0),
            Complex64::new(-1.0, 2.0),
            Complex64::new(-1.0, -2.0),
            Complex64::new(-2.0, 0.0),
        ];
        let r = p.roots().unwrap();
        for (a, b) in r.iter().zip(want.iter()) {
            assert!((a - b).norm() < 1e-12, "{a} vs {b}");
        }
    }

    /// Source: closed form — from_roots inverts roots.
    #[test]
    fn from_roots_round_trip() {
        let rs = [
            Complex64::new(-1.0, 0.0),
            Complex64::new(-3.0, 0.0),
            Complex64::new(-5.0, 0.0),
        ];
        let p = Poly::from_roots(&rs);
        assert_eq!(p.coeffs(), &[15.0, 23.0, 9.0, 1.0]);
    }

    /// Source: closed form — (jω)³ = -jω³, (jω)² = -ω².
    #[test]
    fn jw_parts_cubic() {
        let p = Poly::new(vec![1.0, 2.0, 3.0, 4.0]);
        let (e, o) = p.jw_parts();
        let w = 0.7;
        let z = p.eval_c(Complex64::new(0.0, w));
        assert!((e.eval(w) - z.re).abs() < 1e-15 && (o.eval(w) - z.im).abs() < 1e-15);
    }
}
