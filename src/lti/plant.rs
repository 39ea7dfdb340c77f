//! The plant `G(s)·e^(−τs)`, eq. (1) of the paper.

use crate::error::{Error, Result, finite};
use crate::poly::Poly;
use num_complex::Complex64;

/// A SISO plant `G(s)·e^(−τs)` with `G = N/D` real-rational and strictly proper.
///
/// The denominator is stored **monic**; the numerator is scaled to match, so `G` is unchanged.
/// For the paper's forms the numerator is then the constant α of eqs. (4)–(5).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Plant {
    num: Poly,
    den: Poly,
    delay: f64,
}

/// The paper's plant classes, recognised from any transfer function by [`Plant::paper_class`].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub enum PaperClass {
    /// `α/(s − a)·e^(−τs)` with `a > 0`, eq. (5).
    FirstOrder {
        /// Numerator gain α.
        alpha: f64,
        /// Unstable pole a.
        a: f64,
    },
    /// `α/((s − a)(s² + 2ζω_n s + ω_n²))·e^(−τs)` with `a > 0` and a stable pair, eq. (4)/(9).
    ThirdOrder {
        /// Numerator gain α.
        alpha: f64,
        /// Unstable pole a.
        a: f64,
        /// Damping ratio ζ of the stable pair (ζ ≥ 1 for two real stable poles).
        zeta: f64,
        /// Natural frequency ω_n of the stable pair.
        wn: f64,
    },
}

impl Plant {
    /// Builds `N(s)/D(s)·e^(−τs)`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for non-finite coefficients, a zero denominator or a
    /// negative / non-finite delay; [`Error::NotStrictlyProper`] when `deg N ≥ deg D`
    /// (a biproper plant with delay is a neutral equation, rejected for now).
    ///
    /// # Example
    /// ```
    /// use delaystab::{poly::Poly, lti::Plant};
    /// let p = Plant::new(Poly::constant(2.0), Poly::from_descending(&[1.0, -1.0]), 0.1).unwrap();
    /// assert_eq!(p.den().coeffs(), &[-1.0, 1.0]);
    /// ```
    pub fn new(num: Poly, den: Poly, delay: f64) -> Result<Plant> {
        for (name, p) in [("numerator", &num), ("denominator", &den)] {
            if p.coeffs().iter().any(|c| !c.is_finite()) {
                return Err(Error::invalid(name, "coefficients must be finite numbers"));
            }
        }
        if den.is_zero() {
            return Err(Error::invalid("denominator", "must not be zero"));
        }
        let delay = finite("delay", delay)?;
        if delay < 0.0 {
            return Err(Error::invalid("delay", format!("must be ≥ 0, got {delay}")));
        }
        if !num.is_zero() && num.degree() >= den.degree() {
            return Err(Error::NotStrictlyProper {
                num_degree: num.degree(),
                den_degree: den.degree(),
            });
        }
        let l = den.leading();
        Ok(Plant {
            num: num.scale(1.0 / l),
            den: den.scale(1.0 / l),
            delay,
        })
    }

    /// `α/(s − a)·e^(−τs)`, eq. (5).
    ///
    /// # Errors
    /// As [`Plant::new`], plus α = 0 is rejected.
    pub fn first_order(alpha: f64, a: f64, tau: f64) -> Result<Plant> {
        nonzero_gain(alpha)?;
        Plant::new(
            Poly::constant(alpha),
            Poly::new(vec![-finite("a", a)?, 1.0]),
            tau,
        )
    }

    /// `α/((s − a)(s² + 2ζω_n s + ω_n²))·e^(−τs)`, eq. (4) with the sign of eq. (9)
    /// (ERRATA 1).
    ///
    /// # Errors
    /// As [`Plant::new`], plus α = 0 or ω_n ≤ 0 is rejected.
    pub fn third_order(alpha: f64, a: f64, zeta: f64, wn: f64, tau: f64) -> Result<Plant> {
        nonzero_gain(alpha)?;
        let (a, zeta, wn) = (finite("a", a)?, finite("zeta", zeta)?, finite("wn", wn)?);
        if wn <= 0.0 {
            return Err(Error::invalid(
                "wn",
                format!("natural frequency must be > 0, got {wn}"),
            ));
        }
        let pair = Poly::new(vec![wn * wn, 2.0 * zeta * wn, 1.0]);
        Plant::new(
            Poly::constant(alpha),
            &Poly::new(vec![-a, 1.0]) * &pair,
            tau,
        )
    }

    /// Note 2's pole form `α/((s − a)(s + b + j b_i)(s + b − j b_i))·e^(−τs)`, so that
    /// `ζω_n = b`, `ω_n² = b² + b_i²`.
    ///
    /// # Errors
    /// As [`Plant::third_order`].
    pub fn pole_form(alpha: f64, a: f64, b: f64, bi: f64, tau: f64) -> Result<Plant> {
        let (b, bi) = (finite("b", b)?, finite("b_i", bi)?);
        let wn = (b * b + bi * bi).sqrt();
        if wn == 0.0 {
            return Err(Error::invalid("b", "b and b_i must not both be zero"));
        }
        Plant::third_order(alpha, a, b / wn, wn, tau)
    }

    /// Same plant with another delay.
    ///
    /// # Errors
    /// Negative or non-finite delay.
    pub fn with_delay(&self, tau: f64) -> Result<Plant> {
        Plant::new(self.num.clone(), self.den.clone(), tau)
    }

    /// Numerator N(s) (scaled so that D is monic).
    pub fn num(&self) -> &Poly {
        &self.num
    }

    /// Monic denominator D(s).
    pub fn den(&self) -> &Poly {
        &self.den
    }

    /// Delay τ.
    pub fn delay(&self) -> f64 {
        self.delay
    }

    /// Order (degree of D).
    pub fn order(&self) -> usize {
        self.den.degree()
    }

    /// Poles (roots of D), by decreasing real part.
    ///
    /// # Errors
    /// Numerical failure of the eigenvalue solver.
    pub fn poles(&self) -> Result<Vec<Complex64>> {
        if self.den.degree() == 0 {
            return Ok(vec![]);
        }
        self.den.roots()
    }

    /// Zeros (roots of N), by decreasing real part.
    ///
    /// # Errors
    /// Numerical failure of the eigenvalue solver.
    pub fn zeros(&self) -> Result<Vec<Complex64>> {
        if self.num.degree() == 0 {
            return Ok(vec![]);
        }
        self.num.roots()
    }

    /// DC gain G(0); `None` when G has a pole at the origin.
    pub fn dc_gain(&self) -> Option<f64> {
        let d = self.den.coeff(0);
        if d == 0.0 {
            None
        } else {
            Some(self.num.coeff(0) / d)
        }
    }

    /// Delay-free frequency response `G(s)` at complex `s`.
    pub fn g(&self, s: Complex64) -> Complex64 {
        self.num.eval_c(s) / self.den.eval_c(s)
    }

    /// Full frequency response `G(jω)·e^(−jωτ)`.
    pub fn freq_response(&self, w: f64) -> Complex64 {
        let s = Complex64::new(0.0, w);
        self.g(s) * Complex64::from_polar(1.0, -w * self.delay)
    }

    /// Number of open-loop poles with positive real part.
    ///
    /// # Errors
    /// Numerical failure of the eigenvalue solver.
    pub fn unstable_poles(&self) -> Result<usize> {
        Ok(self.poles()?.iter().filter(|p| p.re > 0.0).count())
    }

    /// Recognises the paper's classes: a constant numerator and either one pole `a > 0`
    /// (eq. 5) or one real pole `a > 0` plus two poles with negative real part (eq. 4).
    pub fn paper_class(&self) -> Option<PaperClass> {
        if self.num.degree() != 0 || self.num.is_zero() {
            return None;
        }
        let alpha = self.num.coeff(0);
        let poles = self.poles().ok()?;
        let scale = 1.0 + poles.iter().map(|p| p.norm()).fold(0.0, f64::max);
        match poles.len() {
            1 if poles[0].re > 0.0 => Some(PaperClass::FirstOrder {
                alpha,
                a: poles[0].re,
            }),
            3 => {
                let unstable: Vec<_> = poles.iter().filter(|p| p.re > 0.0).collect();
                if unstable.len() != 1 || unstable[0].im.abs() > 1e-12 * scale {
                    return None;
                }
                let a = unstable[0].re;
                if poles.iter().filter(|p| p.re < 0.0).count() != 2 {
                    return None;
                }
                // D = (s - a)(s² + c1 s + c0): deflate exactly from the coefficients.
                let c1 = self.den.coeff(2) + a;
                let c0 = self.den.coeff(1) + a * c1;
                if c0 <= 0.0 || c1 <= 0.0 {
                    return None;
                }
                let wn = c0.sqrt();
                Some(PaperClass::ThirdOrder {
                    alpha,
                    a,
                    zeta: c1 / (2.0 * wn),
                    wn,
                })
            }
            _ => None,
        }
    }
}

fn nonzero_gain(alpha: f64) -> Result<()> {
    let alpha = finite("alpha", alpha)?;
    if alpha == 0.0 {
        return Err(Error::invalid("alpha", "gain must be nonzero"));
    }
    Ok(())
}

impl Plant {
    /// A readable form with coefficients rounded to `digits` significant digits, factored as
    /// the paper writes it when the plant is in its class (`α/((s − a)(s² + c₁s + c₀))`).
    /// For display only: it does not round-trip exactly (use `Display` for that).
    pub fn pretty(&self, digits: usize) -> String {
        let r = |x: f64| round_sig(x, digits);
        let delay = if self.delay > 0.0 {
            format!("·e^(−{}s)", r(self.delay))
        } else {
            String::new()
        };
        if let Some(PaperClass::ThirdOrder { alpha, a, zeta, wn }) = self.paper_class() {
            return format!(
                "{}/((s − {})(s² + {}s + {})){delay}",
                r(alpha),
                r(a),
                r(2.0 * zeta * wn),
                r(wn * wn)
            );
        }
        let poly = |p: &Poly| {
            Poly::new(
                p.coeffs()
                    .iter()
                    .map(|&c| round_sig(c, digits).parse().unwrap_or(c))
                    .collect(),
            )
            .to_string()
        };
        format!("({})/({}){delay}", poly(&self.num), poly(&self.den))
    }
}

/// `x` rounded to `digits` significant digits, without trailing zeros.
fn round_sig(x: f64, digits: usize) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let mag = x.abs().log10().floor() as i32;
    let dec = (digits as i32 - 1 - mag).max(0) as usize;
    let s = format!("{x:.dec$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

impl std::fmt::Display for Plant {
    /// `(N)/(D)*exp(-τ*s)`, re-parseable by [`crate::lti::parse_plant`].
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "({})/({})", self.num, self.den)?;
        if self.delay > 0.0 {
            write!(f, "*exp(-{}*s)", self.delay)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Source: paper, Section 4 — a = 1.1772, ω_n² = 29.26, 2ζω_n = 10.51.
    #[test]
    fn recognizes_paper_cstr_plant() {
        let d = &Poly::new(vec![-1.1772, 1.0]) * &Poly::new(vec![29.26, 10.51, 1.0]);
        let p = Plant::new(Poly::constant(0.0646), d, 0.25).unwrap();
        match p.paper_class() {
            Some(PaperClass::ThirdOrder { alpha, a, zeta, wn }) => {
                assert!((alpha - 0.0646).abs() < 1e-15);
                assert!((a - 1.1772).abs() < 1e-12);
                assert!((wn - 29.26f64.sqrt()).abs() < 1e-10);
                assert!((2.0 * zeta * wn - 10.51).abs() < 1e-10);
            }
            other => panic!("not recognised: {other:?}"),
        }
    }

    #[test]
    fn pretty_rounds_and_factors() {
        let d = &Poly::new(vec![-1.1772, 1.0]) * &Poly::new(vec![29.26, 10.51, 1.0]);
        let p = Plant::new(Poly::constant(0.0646), d, 0.25).unwrap();
        assert_eq!(
            p.pretty(5),
            "0.0646/((s − 1.1772)(s² + 10.51s + 29.26))·e^(−0.25s)"
        );
        let q = Plant::new(
            Poly::new(vec![1.0, 2.0]),
            Poly::new(vec![3.0, 1.000000001, 1.0]),
            0.0,
        )
        .unwrap();
        assert_eq!(q.pretty(4), "(2*s + 1)/(s^2 + s + 3)");
    }

    #[test]
    fn rejects_bad_parameters() {
        assert!(matches!(
            Plant::first_order(1.0, 1.0, -0.1),
            Err(Error::InvalidParameter { .. })
        ));
        assert!(matches!(
            Plant::first_order(f64::NAN, 1.0, 0.1),
            Err(Error::InvalidParameter { .. })
        ));
        let e = Plant::new(Poly::new(vec![1.0, 1.0]), Poly::new(vec![1.0, 1.0]), 0.1).unwrap_err();
        assert!(matches!(
            e,
            Error::NotStrictlyProper {
                num_degree: 1,
                den_degree: 1
            }
        ));
    }
}
