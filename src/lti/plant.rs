//! The plant `G(s)·e^(−τs)`, eq. (1) of the paper.

use crate::error::Param;
use crate::error::{Error, Result, finite};
use crate::poly::Poly;
use crate::poly::factored::{Factored, RootGroup, root_condition};
use num_complex::Complex64;

/// Largest estimated relative root error `κ·u` (κ the root condition number of
/// [`root_condition`], u the unit roundoff) accepted without a conditioning warning: beyond it
/// fewer than ~8 digits of a pole or zero are trustworthy.
pub const MAX_ROOT_ERROR: f64 = 1e-8;

/// Largest dimensionless loop gain `|k|·|c_m|·ρ^(m−n)` accepted by the static-loop analyses
/// ([`Plant::check_loop_gain`]), and the reciprocal the smallest nonzero one: 160 dB above
/// (below) the plant's own high-frequency gain at its root scale ρ. Beyond it the closed-loop roots leave the plant's scale by a factor
/// `L^(1/(n−m))` (and, with delay, move right by `ln(L)/τ`), where the Chebyshev
/// discretisation (N ≤ 512) and double precision no longer resolve `D + kN e^(−τs)`: the
/// answer would be a numerical failure, not a control result.
pub const MAX_LOOP_GAIN: f64 = 1e8;

/// Largest magnitude of a coefficient of the monic-normalised plant (and the reciprocal the
/// smallest magnitude of its gain, the leading numerator coefficient), checked by
/// [`Plant::new`]. Beyond it the plant's gains and roots leave the range where the analyses
/// (stabilising gains ~ 1/gain, closed-loop roots ~ coefficients^(1/n)) stay in double
/// precision: such a plant is an input error, not a numerical failure.
pub const MAX_COEFFICIENT: f64 = 1e100;

/// A SISO plant `G(s)·e^(−τs)` with `G = N/D` real-rational and strictly proper.
///
/// The denominator is stored **monic**; the numerator is scaled to match, so `G` is unchanged.
/// For the paper's forms the numerator is then the constant α of eqs. (4)–(5).
///
/// When the plant was written in factors (`(s − 1)^60`, `(s² + bs + c)`, constants), the
/// factored form is kept beside the coefficients ([`Plant::factored`]); poles, zeros and
/// `G(s)` are then computed from the factors (exact multiplicities, product-form evaluation).
/// Equality compares the coefficients and the delay only.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Plant {
    num: Poly,
    den: Poly,
    delay: f64,
    #[serde(skip)]
    factored: Option<Factored>,
}

impl PartialEq for Plant {
    fn eq(&self, o: &Plant) -> bool {
        self.num == o.num && self.den == o.den && self.delay == o.delay
    }
}

/// Which representation the poles and zeros were computed from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RootBasis {
    /// The factors the user wrote (each factor's roots separately).
    Factored,
    /// The expanded coefficients of N and D.
    Expanded,
}

/// How trustworthy the poles and zeros are: the largest root condition number of the
/// polynomials they were computed from ([`root_condition`], Wilkinson 1963), and a warning
/// when the estimated relative error `κ·u` exceeds [`MAX_ROOT_ERROR`].
///
/// Serialises as `{"basis", "condition_estimate", "relative_error", "warning"}` (`"inf"` for an
/// infinite estimate, `warning: null` when well conditioned).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Conditioning {
    /// Factored or expanded.
    pub basis: RootBasis,
    /// Largest root condition number κ over the poles and zeros (1 for exact roots).
    #[serde(serialize_with = "ser_inf")]
    pub condition_estimate: f64,
    /// `κ·u`: the estimated relative error of the worst root.
    #[serde(serialize_with = "ser_inf")]
    pub relative_error: f64,
    /// Set when `relative_error > MAX_ROOT_ERROR`.
    pub warning: Option<String>,
}

fn ser_inf<S: serde::Serializer>(x: &f64, s: S) -> std::result::Result<S::Ok, S::Error> {
    if x.is_finite() {
        s.serialize_f64(*x)
    } else {
        s.serialize_str(if *x > 0.0 { "inf" } else { "-inf" })
    }
}

/// The paper's plant classes, recognised from any transfer function by [`Plant::paper_class`].
/// JSON: `{"form": "first_order" | "third_order", "alpha", "a", …}`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
#[serde(tag = "form", rename_all = "snake_case")]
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
        for (name, p) in [(Param::Numerator, &num), (Param::Denominator, &den)] {
            if p.coeffs().iter().any(|c| !c.is_finite()) {
                return Err(Error::invalid(name, "coefficients must be finite numbers"));
            }
        }
        if den.is_zero() {
            return Err(Error::invalid(Param::Denominator, "must not be zero"));
        }
        let delay = finite(Param::Delay, delay)?;
        if delay < 0.0 {
            return Err(Error::invalid(
                Param::Delay,
                format!("must be ≥ 0, got {delay}"),
            ));
        }
        if !num.is_zero() && num.degree() >= den.degree() {
            return Err(Error::NotStrictlyProper {
                num_degree: num.degree(),
                den_degree: den.degree(),
            });
        }
        let l = den.leading();
        let (num, den) = (num.scale(1.0 / l), den.scale(1.0 / l));
        for (name, p) in [(Param::Numerator, &num), (Param::Denominator, &den)] {
            if let Some(c) = p.coeffs().iter().find(|c| c.abs() > MAX_COEFFICIENT) {
                return Err(Error::invalid(
                    name,
                    format!(
                        "coefficient {c:e} (denominator made monic) is above the limit \
                         {MAX_COEFFICIENT:e}"
                    ),
                ));
            }
        }
        let gain = num.leading().abs();
        if !num.is_zero() && gain < 1.0 / MAX_COEFFICIENT {
            return Err(Error::invalid(
                Param::Numerator,
                format!(
                    "gain {gain:e} (denominator made monic) is below the limit \
                     {:e}",
                    1.0 / MAX_COEFFICIENT
                ),
            ));
        }
        Ok(Plant {
            num,
            den,
            delay,
            factored: None,
        })
    }

    /// Attaches the factored form of the same `N/D` (the parser's; kept only when its degrees
    /// and gain match the coefficients, so a mismatch can never change a result).
    pub(crate) fn with_factored(mut self, f: Factored) -> Plant {
        let lead = self.num.leading();
        let ok = f.num_degree() == self.num.degree()
            && f.den_degree() == self.den.degree()
            && f.gain().is_finite()
            && (f.gain() - lead).abs() <= 1e-9 * lead.abs();
        self.factored = ok.then_some(f);
        self
    }

    /// The loop transfer `C(s)·G(s)·e^(−τs)` of a controller `C = N_c/D_c` in series with the
    /// plant, as one plant: `N_c·N / (D_c·D)` with the plant's delay, the products taken
    /// exactly and **nothing cancelled** (a controller zero on a plant pole stays a closed-loop
    /// mode: the characteristic function `D_c D + N_c N e^(−τs)` keeps every root).
    ///
    /// # Errors
    /// [`Error::NotStrictlyProper`] when `deg N_c + deg N ≥ deg D_c + deg D` (e.g. an ideal
    /// derivative on a plant of relative degree 1: the loop would be a neutral equation);
    /// otherwise as [`Plant::new`].
    ///
    /// # Example
    /// ```
    /// use delaystab::{poly::Poly, lti::Plant};
    /// // PI 2 + 1/s on 1/(s − 1): L = (2s + 1)/(s(s − 1)).
    /// let g = Plant::first_order(1.0, 1.0, 0.1)?;
    /// let l = g.series(&Poly::new(vec![1.0, 2.0]), &Poly::new(vec![0.0, 1.0]))?;
    /// assert_eq!((l.num().coeffs(), l.den().coeffs()), (&[1.0, 2.0][..], &[0.0, -1.0, 1.0][..]));
    /// # Ok::<(), delaystab::Error>(())
    /// ```
    pub fn series(&self, c_num: &Poly, c_den: &Poly) -> Result<Plant> {
        Plant::new(c_num * &self.num, c_den * &self.den, self.delay)
    }

    /// The factored form the plant was written in, when known (see [`Plant`]).
    pub fn factored(&self) -> Option<&Factored> {
        self.factored.as_ref()
    }

    /// `α/(s − a)·e^(−τs)`, eq. (5).
    ///
    /// # Errors
    /// As [`Plant::new`], plus α = 0 is rejected.
    pub fn first_order(alpha: f64, a: f64, tau: f64) -> Result<Plant> {
        nonzero_gain(alpha)?;
        let den = Poly::new(vec![-finite(Param::PoleA, a)?, 1.0]);
        let f = Factored::constant(alpha).div(&Factored::from_poly(&den));
        Ok(Plant::new(Poly::constant(alpha), den, tau)?.with_factored(f))
    }

    /// `α/((s − a)(s² + 2ζω_n s + ω_n²))·e^(−τs)`, eq. (4) with the sign of eq. (9)
    /// (ERRATA 1).
    ///
    /// # Errors
    /// As [`Plant::new`], plus α = 0 or ω_n ≤ 0 is rejected.
    pub fn third_order(alpha: f64, a: f64, zeta: f64, wn: f64, tau: f64) -> Result<Plant> {
        nonzero_gain(alpha)?;
        let (a, zeta, wn) = (
            finite(Param::PoleA, a)?,
            finite(Param::Zeta, zeta)?,
            finite(Param::Wn, wn)?,
        );
        if wn <= 0.0 {
            return Err(Error::invalid(
                Param::Wn,
                format!("natural frequency must be > 0, got {wn}"),
            ));
        }
        let pair = Poly::new(vec![wn * wn, 2.0 * zeta * wn, 1.0]);
        let real = Poly::new(vec![-a, 1.0]);
        let f = Factored::constant(alpha)
            .div(&Factored::from_poly(&real))
            .div(&Factored::from_poly(&pair));
        Ok(Plant::new(Poly::constant(alpha), &real * &pair, tau)?.with_factored(f))
    }

    /// Note 2's pole form `α/((s − a)(s + b + j b_i)(s + b − j b_i))·e^(−τs)`, so that
    /// `ζω_n = b`, `ω_n² = b² + b_i²`.
    ///
    /// # Errors
    /// As [`Plant::third_order`].
    pub fn pole_form(alpha: f64, a: f64, b: f64, bi: f64, tau: f64) -> Result<Plant> {
        let (b, bi) = (finite(Param::B, b)?, finite(Param::BImag, bi)?);
        let wn = (b * b + bi * bi).sqrt();
        if wn == 0.0 {
            return Err(Error::invalid(Param::B, "b and b_i must not both be zero"));
        }
        Plant::third_order(alpha, a, b / wn, wn, tau)
    }

    /// Same plant with another delay.
    ///
    /// # Errors
    /// Negative or non-finite delay.
    pub fn with_delay(&self, tau: f64) -> Result<Plant> {
        let p = Plant::new(self.num.clone(), self.den.clone(), tau)?;
        Ok(match &self.factored {
            Some(f) => p.with_factored(f.clone()),
            None => p,
        })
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

    /// Poles (roots of D, each repeated by its multiplicity), by decreasing real part; from
    /// the factors when known.
    ///
    /// # Errors
    /// Numerical failure of the eigenvalue solver.
    pub fn poles(&self) -> Result<Vec<Complex64>> {
        Ok(ungroup(&self.pole_groups()?))
    }

    /// Zeros (roots of N, repeated by multiplicity), by decreasing real part; from the
    /// factors when known.
    ///
    /// # Errors
    /// Numerical failure of the eigenvalue solver.
    pub fn zeros(&self) -> Result<Vec<Complex64>> {
        Ok(ungroup(&self.zero_groups()?))
    }

    /// Distinct poles with their multiplicities, by decreasing real part. Multiplicities are
    /// structural (from the factors); without factors every computed root counts once.
    ///
    /// # Errors
    /// Numerical failure of the eigenvalue solver.
    ///
    /// # Example
    /// ```
    /// use delaystab::lti::parse_plant;
    /// let p = parse_plant("1/((s-1)^60*(s+2))*exp(-0.1s)").unwrap();
    /// let g = p.pole_groups().unwrap();
    /// assert_eq!((g[0].re, g[0].multiplicity), (1.0, 60));
    /// assert_eq!((g[1].re, g[1].multiplicity), (-2.0, 1));
    /// ```
    pub fn pole_groups(&self) -> Result<Vec<RootGroup>> {
        match &self.factored {
            Some(f) => f.poles(),
            None => expanded_groups(&self.den),
        }
    }

    /// Distinct zeros with their multiplicities (as [`Plant::pole_groups`]).
    ///
    /// # Errors
    /// Numerical failure of the eigenvalue solver.
    pub fn zero_groups(&self) -> Result<Vec<RootGroup>> {
        match &self.factored {
            Some(f) => f.zeros(),
            None => expanded_groups(&self.num),
        }
    }

    /// The conditioning of the poles and zeros as computed ([`Conditioning`]): the largest
    /// root condition number of the factors (or of the expanded N and D without factors),
    /// with a warning above [`MAX_ROOT_ERROR`].
    ///
    /// # Errors
    /// Numerical failure of the eigenvalue solver.
    ///
    /// # Example
    /// ```
    /// use delaystab::{lti::{Plant, parse_plant}, poly::Poly};
    /// let factored = parse_plant("1/(s-1)^12").unwrap();
    /// assert!(factored.conditioning().unwrap().warning.is_none());
    /// let expanded = Plant::new(Poly::constant(1.0), factored.den().clone(), 0.0).unwrap();
    /// assert!(expanded.conditioning().unwrap().warning.is_some());
    /// ```
    pub fn conditioning(&self) -> Result<Conditioning> {
        let (basis, kappa, degree) = match &self.factored {
            Some(f) => {
                let deg = f
                    .num_factors()
                    .iter()
                    .chain(f.den_factors())
                    .map(|x| x.poly.degree())
                    .max()
                    .unwrap_or(0);
                (RootBasis::Factored, f.condition()?, deg)
            }
            None => {
                let mut k = 1.0f64;
                for p in [&self.num, &self.den] {
                    if p.degree() >= 2 {
                        k = k.max(root_condition(p, &p.roots()?));
                    }
                }
                (
                    RootBasis::Expanded,
                    k,
                    self.num.degree().max(self.den.degree()),
                )
            }
        };
        let err = kappa * 0.5 * f64::EPSILON;
        let warning = (!(err <= MAX_ROOT_ERROR)).then(|| {
            let what = match basis {
                RootBasis::Factored => format!("a factor of degree {degree}"),
                RootBasis::Expanded => format!("the expanded polynomials (degree {degree})"),
            };
            format!(
                "poles/zeros computed from {what} are ill-conditioned: root condition estimate \
                 {kappa:.1e} (Wilkinson), relative error up to ~{err:.0e}; write the plant in \
                 factors such as (s-a)^k and (s^2+b*s+c) to compute them from the factors"
            )
        });
        Ok(Conditioning {
            basis,
            condition_estimate: kappa,
            relative_error: err,
            warning,
        })
    }

    /// N(s) and N′(s) (N scaled so that D is monic), in product form when the factors are
    /// known (better conditioned near clustered roots than Horner's rule on coefficients).
    pub fn eval_num_d(&self, s: Complex64) -> (Complex64, Complex64) {
        match &self.factored {
            Some(f) => {
                let (v, d) = f.eval_num(s);
                (f.gain() * v, f.gain() * d)
            }
            None => self.num.eval_c_d(s),
        }
    }

    /// D(s) and D′(s) (D monic), in product form when the factors are known.
    pub fn eval_den_d(&self, s: Complex64) -> (Complex64, Complex64) {
        match &self.factored {
            Some(f) => f.eval_den(s),
            None => self.den.eval_c_d(s),
        }
    }

    /// `G(s) = N(s)/D(s)` at complex `s`, in product form when the factors are known
    /// (the same as [`Plant::g`]).
    pub fn eval(&self, s: Complex64) -> Complex64 {
        match &self.factored {
            Some(f) => f.eval(s),
            None => self.num.eval_c(s) / self.den.eval_c(s),
        }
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

    /// Delay-free frequency response `G(s)` at complex `s` (product form when factored).
    pub fn g(&self, s: Complex64) -> Complex64 {
        self.eval(s)
    }

    /// The plant's gain scale for [`MAX_LOOP_GAIN`]: `|c_m|·ρ^(m−n)` with `c_m` the leading
    /// numerator coefficient and ρ = max(1, largest pole/zero modulus) — `|G(jω)|` at the
    /// plant's root scale, asymptotically.
    ///
    /// # Errors
    /// Numerical failure of the eigenvalue solver.
    pub fn gain_scale(&self) -> Result<f64> {
        let rho = self
            .poles()?
            .iter()
            .chain(self.zeros()?.iter())
            .map(|p| p.norm())
            .fold(1.0, f64::max);
        let rel = self.num.degree() as f64 - self.den.degree() as f64;
        Ok(self.num.leading().abs() * rho.powf(rel))
    }

    /// Checks a static loop gain `k` of `u = r − k·y`: finite and
    /// `|k|·`[`Plant::gain_scale`]` ≤ `[`MAX_LOOP_GAIN`] (see also [`Plant::check_gain_range`]).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] named `gain`, stating the limit.
    ///
    /// # Example
    /// ```
    /// use delaystab::lti::Plant;
    /// let p = Plant::first_order(1.0, 1.0, 0.1).unwrap();
    /// assert!(p.check_loop_gain(1e6).is_ok());
    /// let e = p.check_loop_gain(1e300).unwrap_err().to_string();
    /// assert!(e.contains("gain") && e.contains("1e8"), "{e}");
    /// ```
    pub fn check_loop_gain(&self, k: f64) -> Result<f64> {
        let k = finite(Param::Gain, k)?;
        let scale = self.gain_scale()?;
        let limit = MAX_LOOP_GAIN / scale;
        if k.abs() * scale > MAX_LOOP_GAIN {
            return Err(Error::invalid(
                Param::Gain,
                format!(
                    "|k| = {:.3e} exceeds the loop-gain limit |k|·|c_m|·ρ^(m−n) ≤ 1e8 \
                     (for this plant |k| ≤ {limit:.3e})",
                    k.abs()
                ),
            ));
        }
        Ok(k)
    }

    /// [`Plant::check_loop_gain`] plus the lower limit for a gain the user asks about: `k = 0`
    /// or `|k|·`[`Plant::gain_scale`]` ≥ 1/`[`MAX_LOOP_GAIN`] (below it the closed-loop roots
    /// other than the open-loop poles leave for `Re s → −∞` as `ln|k|/τ` and cannot be
    /// resolved). Internal searches that pass through small gains use
    /// [`Plant::check_loop_gain`] only.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] named `gain`, stating the limit.
    ///
    /// # Example
    /// ```
    /// use delaystab::lti::Plant;
    /// let p = Plant::first_order(1.0, 1.0, 0.1).unwrap();
    /// assert!(p.check_gain_range(0.0).is_ok() && p.check_gain_range(1e-6).is_ok());
    /// assert!(p.check_gain_range(1e-300).unwrap_err().to_string().contains("≥ 1e-8"));
    /// ```
    pub fn check_gain_range(&self, k: f64) -> Result<f64> {
        let k = self.check_loop_gain(k)?;
        let scale = self.gain_scale()?;
        if k != 0.0 && k.abs() * scale < 1.0 / MAX_LOOP_GAIN {
            return Err(Error::invalid(
                Param::Gain,
                format!(
                    "|k| = {:.3e} is below the loop-gain limit |k|·|c_m|·ρ^(m−n) ≥ 1e-8 \
                     (for this plant |k| ≥ {:.3e}, or k = 0): the closed-loop \
                     roots would leave for Re s → −∞ as ln|k|/τ",
                    k.abs(),
                    1.0 / (MAX_LOOP_GAIN * scale)
                ),
            ));
        }
        Ok(k)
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

fn ungroup(g: &[RootGroup]) -> Vec<Complex64> {
    g.iter()
        .flat_map(|r| std::iter::repeat_n(r.root(), r.multiplicity))
        .collect()
}

/// Roots of an expanded polynomial, exactly equal ones grouped.
fn expanded_groups(p: &Poly) -> Result<Vec<RootGroup>> {
    if p.degree() == 0 {
        return Ok(vec![]);
    }
    let mut out: Vec<RootGroup> = Vec::new();
    for r in p.roots()? {
        match out.last_mut() {
            Some(g) if g.root() == r => g.multiplicity += 1,
            _ => out.push(RootGroup {
                re: r.re,
                im: r.im,
                multiplicity: 1,
            }),
        }
    }
    Ok(out)
}

fn nonzero_gain(alpha: f64) -> Result<()> {
    let alpha = finite(Param::Alpha, alpha)?;
    if alpha == 0.0 {
        return Err(Error::invalid(Param::Alpha, "gain must be nonzero"));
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
    if !(-4..15).contains(&mag) {
        // Scientific notation, never dozens of zeros.
        let d = digits.saturating_sub(1);
        let s = format!("{x:.d$e}");
        let (m, e) = s.split_once('e').unwrap_or((&s, "0"));
        let m = if m.contains('.') {
            m.trim_end_matches('0').trim_end_matches('.')
        } else {
            m
        };
        return format!("{m}e{e}");
    }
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
            write!(f, "*exp(-{}*s)", crate::poly::fmt_real(self.delay))?;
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
