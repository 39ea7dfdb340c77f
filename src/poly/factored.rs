//! Rational functions kept in the factored form the user wrote: `g · Π nᵢ^aᵢ / Π dⱼ^bⱼ`.
//!
//! A [`Factored`] keeps each polynomial factor (monic, degree ≥ 1) with its multiplicity, and
//! one real gain. Roots are then computed factor by factor — `(s − a)^60` has the root `a` of
//! multiplicity 60 *exactly*, where the roots of the expanded polynomial scatter by
//! `ε^(1/60)` — and values are evaluated as products, which is far better conditioned than
//! Horner's rule on expanded coefficients near clustered roots.
//!
//! [`root_condition`] is the condition estimate used to warn when roots are taken from an
//! expanded polynomial: for a simple root r of `p(s) = Σ aᵢ sⁱ` under relative coefficient
//! perturbations `|δaᵢ| ≤ ε|aᵢ|`, `|δr|/|r| ≲ κ(r)·ε` with
//! `κ(r) = Σ |aᵢ||r|ⁱ / (|r|·|p′(r)|)` (Wilkinson 1963; Gautschi 1973). At computed roots of a
//! cluster `p′` is tiny and κ is huge, which is the warning wanted.
//!
//! ## References
//! - J. H. Wilkinson, *Rounding Errors in Algebraic Processes*, Prentice-Hall, 1963, Ch. 2
//!   (sensitivity of polynomial roots to coefficient perturbations).
//! - W. Gautschi, *On the condition of algebraic equations*, Numer. Math. 21 (1973) 405–424.

use crate::error::Result;
use crate::poly::{Poly, sort_roots};
use num_complex::Complex64;

/// One polynomial factor (monic, degree ≥ 1) raised to a positive power.
#[derive(Debug, Clone, PartialEq)]
pub struct Factor {
    /// The monic factor.
    pub poly: Poly,
    /// Its power (≥ 1).
    pub multiplicity: u32,
}

/// A root with its multiplicity. JSON: `{"value": {"re", "im"}, "multiplicity"}`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RootGroup {
    /// Real part.
    pub re: f64,
    /// Imaginary part.
    pub im: f64,
    /// How many times the root is repeated.
    pub multiplicity: usize,
}

impl serde::Serialize for RootGroup {
    fn serialize<S: serde::Serializer>(&self, ser: S) -> std::result::Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let mut st = ser.serialize_struct("RootGroup", 2)?;
        st.serialize_field("value", &crate::num::Complex64Json::from(self.root()))?;
        st.serialize_field("multiplicity", &self.multiplicity)?;
        st.end()
    }
}

impl RootGroup {
    /// The root as a complex number.
    pub fn root(&self) -> Complex64 {
        Complex64::new(self.re, self.im)
    }
}

/// `gain · Π num^a / Π den^b` with monic factors; no cancellation between numerator and
/// denominator is done (a cancelled unstable pole is a hidden mode).
#[derive(Debug, Clone, PartialEq)]
pub struct Factored {
    gain: f64,
    num: Vec<Factor>,
    den: Vec<Factor>,
}

impl Factored {
    /// The constant `x`.
    pub fn constant(x: f64) -> Factored {
        Factored {
            gain: x,
            num: vec![],
            den: vec![],
        }
    }

    /// The polynomial `p` as one factor (its leading coefficient becomes the gain).
    pub fn from_poly(p: &Poly) -> Factored {
        let mut f = Factored::constant(p.leading());
        if p.degree() >= 1 {
            f.num.push(Factor {
                poly: p.monic(),
                multiplicity: 1,
            });
        }
        f
    }

    /// `N/D` as two factors (`None` when `D` is zero).
    pub fn from_ratio(num: &Poly, den: &Poly) -> Option<Factored> {
        (!den.is_zero()).then(|| Factored::from_poly(num).div(&Factored::from_poly(den)))
    }

    /// The gain (ratio of the leading coefficients of the expanded numerator and denominator).
    pub fn gain(&self) -> f64 {
        self.gain
    }

    /// Numerator factors.
    pub fn num_factors(&self) -> &[Factor] {
        &self.num
    }

    /// Denominator factors.
    pub fn den_factors(&self) -> &[Factor] {
        &self.den
    }

    /// Degree of the numerator.
    pub fn num_degree(&self) -> usize {
        degree(&self.num)
    }

    /// Degree of the denominator.
    pub fn den_degree(&self) -> usize {
        degree(&self.den)
    }

    /// `1 / Π den` (gain 1): the denominator factors alone, inverted.
    pub fn reciprocal_denominator(&self) -> Factored {
        Factored {
            gain: 1.0,
            num: vec![],
            den: self.den.clone(),
        }
    }

    /// `−self`.
    pub fn neg(&self) -> Factored {
        Factored {
            gain: -self.gain,
            ..self.clone()
        }
    }

    /// `self · o` (identical factors are merged into one with the summed multiplicity).
    pub fn mul(&self, o: &Factored) -> Factored {
        let mut r = self.clone();
        r.gain *= o.gain;
        merge(&mut r.num, &o.num);
        merge(&mut r.den, &o.den);
        r
    }

    /// `self / o` (the caller checks that `o` is not zero).
    pub fn div(&self, o: &Factored) -> Factored {
        let mut r = self.clone();
        r.gain /= o.gain;
        merge(&mut r.num, &o.den);
        merge(&mut r.den, &o.num);
        r
    }

    /// `self^n` for an integer `n` (`n < 0` swaps numerator and denominator).
    pub fn powi(&self, n: i64) -> Factored {
        if n == 0 {
            return Factored::constant(1.0);
        }
        let m = n.unsigned_abs().min(u64::from(u32::MAX)) as u32;
        let raise = |v: &[Factor]| -> Vec<Factor> {
            v.iter()
                .map(|f| Factor {
                    poly: f.poly.clone(),
                    multiplicity: f.multiplicity.saturating_mul(m),
                })
                .collect()
        };
        let g = self.gain.powi(m.min(i32::MAX as u32) as i32);
        let (num, den) = (raise(&self.num), raise(&self.den));
        if n > 0 {
            Factored { gain: g, num, den }
        } else {
            Factored {
                gain: 1.0 / g,
                num: den,
                den: num,
            }
        }
    }

    /// The monic numerator product `Π nᵢ(s)^aᵢ` and its derivative at `s`.
    pub fn eval_num(&self, s: Complex64) -> (Complex64, Complex64) {
        eval_product(&self.num, s)
    }

    /// The monic denominator product `Π dⱼ(s)^bⱼ` and its derivative at `s`.
    pub fn eval_den(&self, s: Complex64) -> (Complex64, Complex64) {
        eval_product(&self.den, s)
    }

    /// `gain · Π num / Π den` at `s`.
    pub fn eval(&self, s: Complex64) -> Complex64 {
        self.gain * self.eval_num(s).0 / self.eval_den(s).0
    }

    /// Roots of the numerator, grouped with multiplicities, by decreasing real part.
    ///
    /// # Errors
    /// Numerical failure of the eigenvalue solver on a factor of degree ≥ 3.
    pub fn zeros(&self) -> Result<Vec<RootGroup>> {
        roots_of(&self.num)
    }

    /// Roots of the denominator, grouped with multiplicities, by decreasing real part.
    ///
    /// # Errors
    /// As [`Factored::zeros`].
    pub fn poles(&self) -> Result<Vec<RootGroup>> {
        roots_of(&self.den)
    }

    /// Largest [`root_condition`] over the roots of every factor (1 when every factor is
    /// linear: those roots are exact).
    ///
    /// # Errors
    /// As [`Factored::zeros`].
    pub fn condition(&self) -> Result<f64> {
        let mut k = 1.0f64;
        for f in self.num.iter().chain(&self.den) {
            if f.poly.degree() >= 2 {
                k = k.max(root_condition(&f.poly, &factor_roots(&f.poly)?));
            }
        }
        Ok(k)
    }
}

fn degree(v: &[Factor]) -> usize {
    v.iter()
        .map(|f| f.poly.degree() * f.multiplicity as usize)
        .sum()
}

fn merge(into: &mut Vec<Factor>, from: &[Factor]) {
    for f in from {
        match into.iter_mut().find(|g| g.poly == f.poly) {
            Some(g) => g.multiplicity = g.multiplicity.saturating_add(f.multiplicity),
            None => into.push(f.clone()),
        }
    }
}

/// `Π fᵢ(s)^mᵢ` and its derivative by the product rule (no division: exact at a root).
fn eval_product(v: &[Factor], s: Complex64) -> (Complex64, Complex64) {
    let one = Complex64::new(1.0, 0.0);
    let (mut p, mut dp) = (one, Complex64::new(0.0, 0.0));
    for f in v {
        let (x, dx) = f.poly.eval_c_d(s);
        let m = f.multiplicity as i32;
        let xm1 = x.powi(m - 1);
        let (val, der) = (xm1 * x, f64::from(f.multiplicity) * xm1 * dx);
        dp = dp * val + p * der;
        p *= val;
    }
    (p, dp)
}

/// The roots of one monic factor: exact for degree 1, the cancellation-free quadratic formula
/// for degree 2, the companion eigenvalues ([`Poly::roots`]) above.
fn factor_roots(p: &Poly) -> Result<Vec<Complex64>> {
    match p.degree() {
        0 => Ok(vec![]),
        1 => Ok(vec![Complex64::new(-p.coeff(0) / p.coeff(1) + 0.0, 0.0)]),
        2 => {
            let (a, b, c) = (p.coeff(2), p.coeff(1), p.coeff(0));
            let disc = b * b - 4.0 * a * c;
            if disc >= 0.0 {
                // q = −(b + sign(b)√disc)/2; roots q/a and c/q (no cancellation).
                let q = -0.5 * (b + b.signum() * disc.sqrt());
                let mut r = if q == 0.0 {
                    vec![Complex64::new(0.0, 0.0); 2]
                } else {
                    vec![Complex64::new(q / a, 0.0), Complex64::new(c / q, 0.0)]
                };
                sort_roots(&mut r);
                Ok(r)
            } else {
                let (re, im) = (-b / (2.0 * a), (-disc).sqrt() / (2.0 * a));
                Ok(vec![Complex64::new(re, im), Complex64::new(re, -im)])
            }
        }
        _ => p.roots(),
    }
}

fn roots_of(v: &[Factor]) -> Result<Vec<RootGroup>> {
    let mut all: Vec<(Complex64, usize)> = Vec::new();
    for f in v {
        for r in factor_roots(&f.poly)? {
            match all.iter_mut().find(|(z, _)| *z == r) {
                Some(e) => e.1 += f.multiplicity as usize,
                None => all.push((r, f.multiplicity as usize)),
            }
        }
    }
    let mut roots: Vec<Complex64> = all.iter().map(|e| e.0).collect();
    sort_roots(&mut roots);
    Ok(roots
        .into_iter()
        .map(|r| {
            let m = all.iter().find(|e| e.0 == r).map_or(1, |e| e.1);
            RootGroup {
                re: r.re,
                im: r.im,
                multiplicity: m,
            }
        })
        .collect())
}

/// Wilkinson's/Gautschi's root condition number, the largest over `roots`:
/// `κ(r) = Σ |aᵢ||r|ⁱ / (|r|·|p′(r)|)` (the relative change of r per unit relative change of
/// the coefficients); a root at 0 is measured absolutely (`Σ|aᵢ||r|ⁱ / |p′(r)|`), and
/// `p′(r) = 0` gives `+∞`. See the module docs.
///
/// # Example
/// ```
/// use delaystab::poly::{Poly, factored::root_condition};
/// use num_complex::Complex64;
/// // (s − 1)(s − 2) = s² − 3s + 2: κ(1) = (2 + 3 + 1)/(1·1) = 6, κ(2) = (2 + 6 + 4)/(2·1) = 6.
/// let p = Poly::new(vec![2.0, -3.0, 1.0]);
/// let k = root_condition(&p, &[Complex64::new(1.0, 0.0), Complex64::new(2.0, 0.0)]);
/// assert!((k - 6.0).abs() < 1e-12);
/// ```
pub fn root_condition(p: &Poly, roots: &[Complex64]) -> f64 {
    let dp = p.derivative();
    let mut worst = 0.0f64;
    for &r in roots {
        let m = r.norm();
        let mut sum = 0.0;
        let mut pw = 1.0;
        for &a in p.coeffs() {
            sum += a.abs() * pw;
            pw *= m;
        }
        let d = dp.eval_c(r).norm() * if m > 0.0 { m } else { 1.0 };
        let k = if d > 0.0 { sum / d } else { f64::INFINITY };
        worst = worst.max(if k.is_nan() { f64::INFINITY } else { k });
    }
    worst
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Source: closed form — (s − 1)²(s + 2) has 1 twice and −2 once; the product rule gives
    /// d/ds[(s − 1)²(s + 2)] = 3s² − 3 … checked at s = 2: value 4, derivative 9.
    #[test]
    fn products_and_multiplicities() {
        let a = Factored::from_poly(&Poly::new(vec![-1.0, 1.0]));
        let b = Factored::from_poly(&Poly::new(vec![2.0, 1.0]));
        let f = a.mul(&a).mul(&b);
        assert_eq!(f.num_factors().len(), 2);
        let z = f.zeros().unwrap();
        assert_eq!(
            z[0],
            RootGroup {
                re: 1.0,
                im: 0.0,
                multiplicity: 2
            }
        );
        assert_eq!(
            z[1],
            RootGroup {
                re: -2.0,
                im: 0.0,
                multiplicity: 1
            }
        );
        let (v, d) = f.eval_num(Complex64::new(2.0, 0.0));
        assert_eq!((v.re, d.re), (4.0, 9.0));
        let inv = f.powi(-3);
        assert_eq!(inv.den_degree(), 9);
        assert_eq!(inv.poles().unwrap()[0].multiplicity, 6);
    }

    /// Source: closed form — s² + 2s + 5 = (s + 1)² + 4 has roots −1 ± 2j; s² − 1e8 s + 1 has
    /// roots ≈ 1e8 and 1e−8 (the textbook cancellation case).
    #[test]
    fn quadratic_formula_is_stable() {
        let r = factor_roots(&Poly::new(vec![5.0, 2.0, 1.0])).unwrap();
        assert_eq!(
            r,
            vec![Complex64::new(-1.0, 2.0), Complex64::new(-1.0, -2.0)]
        );
        let r = factor_roots(&Poly::new(vec![1.0, -1e8, 1.0])).unwrap();
        assert!((r[1].re - 1e-8).abs() < 1e-22, "{r:?}");
        assert!((r[0].re - 1e8).abs() < 1e-6, "{r:?}");
    }
}
