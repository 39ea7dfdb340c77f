//! The paper's closed-form stabilisation conditions, each citing its equation.
//!
//! Márquez-Martínez et al. give, for static output feedback `u = r − k·y` (eqs. 6, 8):
//! - **Lemma 1** (first order, eq. 5): a stabilising `k` exists iff `τ < 1/a`
//!   ([`lemma1_tau_bound`]); the interval of gains is `a/α < k < √(a²+ω²)/α` with `ω > 0`
//!   solving `ωτ = arctan(ω/a)` ([`first_order_interval`], the classical result of Silva &
//!   Bhattacharyya).
//! - **Lemma 2 / Theorem 1** (third order, eq. 4 with the sign of eq. 9, ERRATA 1): a
//!   stabilising `k` exists iff `τ < τ* = 1/a − 2ζ/ω_n` ([`lemma2_tau_bound`]).
//! - **Note 2**: the same bound in pole form; the printed `b² − b_i²` is a typo for
//!   `b² + b_i²` (ERRATA 3): [`note2_tau_bound`] is corrected, [`note2_tau_bound_as_printed`]
//!   is what the paper prints. Likewise for the `ω²` coefficient of `k(ω)`
//!   ([`note2_k_magnitude`], [`note2_k_magnitude_as_printed`]).
//! - **Corollary 1**: `k₁ < k < k₂` with `k_{1,2} = |D(jω_{c1,2})|`, `ω_{c1} = 0` and `ω_{c2}`
//!   the first positive root of `arctan(ω/a) − ωτ − β(ω) = 0`. The paper omits the division
//!   by α (ERRATA 2): [`corollary1_interval`] divides by α. β is evaluated with `atan2` so it
//!   is continuous through `ω = ω_n` (the printed `tan⁻¹` jumps by π there).
//!
//! Lemma 2's proof is heuristic (ERRATA 4): it linearises the phase at `ω = 0`. The exact
//! answer is [`crate::stability::gains::stabilizing_gains`]; this module only evaluates what
//! the paper says, and [`PaperCondition`] is reported beside the exact set.
//!
//! ## References
//! - L. A. Márquez-Martínez et al., *Stabilization of third-order systems with possible complex
//!   conjugate poles and time delay*, Lemmas 1–2, Corollary 1, Note 2 (see
//!   `/work/shared/paper/` and its `ERRATA.md`).
//! - G. J. Silva, A. Datta, S. P. Bhattacharyya, *PID Controllers for Time-Delay Systems*,
//!   Birkhäuser, 2005 (first-order plants with delay, Ch. 5).
//! - M. Dowell, P. Jarratt, *A modified regula falsi method for computing the root of an
//!   equation*, BIT 11 (1971) 168–174 (the Illinois method used by [`crate::num::bracketed_root`]).

use crate::error::Param;
use crate::error::{Error, Result};
use crate::lti::{PaperClass, Plant};
use crate::num::bracketed_root;

/// Lemma 1: the first-order plant `α/(s − a)·e^(−τs)` is stabilisable iff `τ < 1/a`.
pub fn lemma1_tau_bound(a: f64) -> f64 {
    1.0 / a
}

/// Lemma 2 / Theorem 1: the paper's bound `τ* = 1/a − 2ζ/ω_n` for eq. (4)/(9).
pub fn lemma2_tau_bound(a: f64, zeta: f64, wn: f64) -> f64 {
    1.0 / a - 2.0 * zeta / wn
}

/// Note 2, corrected (ERRATA 3): `τ < 1/a − 2b/(b² + b_i²)` with `ζω_n = b`,
/// `ω_n² = b² + b_i²`. Equals [`lemma2_tau_bound`].
pub fn note2_tau_bound(a: f64, b: f64, bi: f64) -> f64 {
    1.0 / a - 2.0 * b / (b * b + bi * bi)
}

/// Note 2 as printed: `τ < 1/a − 2b/(b² − b_i²)` (a typo, ERRATA 3; kept to show the
/// difference in the report).
pub fn note2_tau_bound_as_printed(a: f64, b: f64, bi: f64) -> f64 {
    1.0 / a - 2.0 * b / (b * b - bi * bi)
}

/// Note 2's `k(ω) = √((ω² + a²)(ω⁴ + 2(b² − b_i²)ω² + (b² + b_i²)²))`, corrected
/// (ERRATA 3); equals `|D(jω)|` for `D = (s − a)(s + b ± j b_i)`.
pub fn note2_k_magnitude(a: f64, b: f64, bi: f64, w: f64) -> f64 {
    let w2 = w * w;
    let wn2 = b * b + bi * bi;
    ((w2 + a * a) * (w2 * w2 + 2.0 * (b * b - bi * bi) * w2 + wn2 * wn2)).sqrt()
}

/// Note 2's `k(ω)` as printed, with the `ω²` coefficient `2(2b² − b_i²)` (ERRATA 3).
pub fn note2_k_magnitude_as_printed(a: f64, b: f64, bi: f64, w: f64) -> f64 {
    let w2 = w * w;
    let wn2 = b * b + bi * bi;
    ((w2 + a * a) * (w2 * w2 + 2.0 * (2.0 * b * b - bi * bi) * w2 + wn2 * wn2)).sqrt()
}

/// Corollary 1's `k_{1,2}(ω) = √((ω² + a²)(ω⁴ + 2ω_n²ω²(2ζ² − 1) + ω_n⁴))`, which is
/// `|D(jω)|` of eq. (9)'s denominator (the paper's gain before the division by α, ERRATA 2).
pub fn corollary1_magnitude(a: f64, zeta: f64, wn: f64, w: f64) -> f64 {
    let w2 = w * w;
    let wn2 = wn * wn;
    ((w2 + a * a) * (w2 * w2 + 2.0 * wn2 * w2 * (2.0 * zeta * zeta - 1.0) + wn2 * wn2)).sqrt()
}

/// β(ω) of Lemma 2's proof, `arg(ω_n² − ω² + 2jζω_nω)`, via `atan2` so that it is continuous
/// (in `[0, π)` for `ζ ≥ 0`) through `ω = ω_n`.
pub fn beta(zeta: f64, wn: f64, w: f64) -> f64 {
    let r = w / wn;
    (2.0 * zeta * r).atan2(1.0 - r * r)
}

/// Corollary 1's phase function `arctan(ω/a) − ωτ − β(ω)`; `G(jω)e^(−jωτ)` lies on the
/// negative real axis (for α > 0) where it vanishes.
pub fn corollary1_phase(a: f64, zeta: f64, wn: f64, tau: f64, w: f64) -> f64 {
    (w / a).atan() - w * tau - beta(zeta, wn, w)
}

/// First root in `(u0, hi]` of a `φ` with `φ > 0` on `(0, u0]`, by a certified walk: a step
/// `[u, v]` is accepted when `φ(u) − max(0, sup(−φ′))·(v − u) > 0`, `dec(u, v)` bounding
/// `sup(−φ′)` on `[u, v]` from above; a refused step is halved. Every accepted point is thus
/// left of the first root, and the walk stops when the first point seen with `φ ≤ 0` is within
/// `10⁻¹³` relative of it; the bracket is refined by [`bracketed_root`]. `None` if `φ` stays
/// positive up to `hi`.
fn first_root_certified(
    phi: impl Fn(f64) -> f64,
    dec: impl Fn(f64, f64) -> f64,
    u0: f64,
    hi: f64,
) -> Result<Option<f64>> {
    let (mut u, mut fu) = (u0, phi(u0));
    let mut neg: Option<f64> = None;
    let mut step = u0;
    for _ in 0..100_000 {
        if let Some(v) = neg.filter(|&v| v - u <= 1e-13 * v) {
            return bracketed_root(&phi, u, v, 1e-15 * v).map(Some);
        }
        if u >= hi {
            return Ok(None);
        }
        let v = (u + step).min(hi).min(neg.unwrap_or(f64::INFINITY));
        let fv = phi(v);
        if fv > 0.0 && fu - dec(u, v).max(0.0) * (v - u) > 0.0 {
            u = v;
            fu = fv;
            step *= 2.0;
        } else {
            if fv <= 0.0 {
                neg = Some(v);
            }
            step *= 0.5;
            if neg.is_none() && step <= 1e-15 * u {
                // A tangential touch of zero (φ > 0 but not certifiable): the root is here.
                return Ok(Some(u));
            }
        }
    }
    Err(Error::NoConvergence {
        method: "phase walk",
        detail: format!("Corollary 1: first root not isolated (last ω = {u})"),
    })
}

/// Result of Corollary 1 (or of the first-order interval): the gains and the frequency.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct PaperInterval {
    /// Lower gain `k₁ = |D(0)|/α` (for α > 0).
    pub k1: f64,
    /// Upper gain `k₂ = |D(jω_c2)|/α`; `+∞` when no crossing exists (first order with τ = 0).
    pub k2: f64,
    /// The crossing frequency `ω_c2` (`+∞` if none).
    pub omega_c2: f64,
}

impl PaperInterval {
    /// The interval as `[lo, hi]` in ascending order (for α < 0 the gains are negative and
    /// `k₂/α < k < k₁/α`).
    pub fn ordered(&self) -> [f64; 2] {
        if self.k1 <= self.k2 {
            [self.k1, self.k2]
        } else {
            [self.k2, self.k1]
        }
    }
}

/// Lemma 1's gain interval for `α/(s − a)·e^(−τs)`: `a/α < k < √(a² + ω²)/α` with `ω > 0`
/// solving `ωτ = arctan(ω/a)` (for α < 0 the ends swap). `None` when `τ ≥ 1/a` (no
/// stabilising gain, Lemma 1). For `τ = 0` the upper end is `+∞` (as `k·α → ∞`).
///
/// # Errors
/// [`Error::InvalidParameter`] for `a ≤ 0`, `α = 0`, `τ < 0` or non-finite values.
///
/// # Example
/// ```
/// use delaystab::stability::paper::first_order_interval;
/// let i = first_order_interval(1.0, 1.0, 0.5).unwrap().unwrap();
/// assert!((i.k1 - 1.0).abs() < 1e-12 && i.k2 > 1.0);
/// ```
pub fn first_order_interval(alpha: f64, a: f64, tau: f64) -> Result<Option<PaperInterval>> {
    check_params(alpha, a, tau)?;
    if tau >= lemma1_tau_bound(a) {
        return Ok(None);
    }
    let sign = alpha.signum();
    let raw = if tau == 0.0 {
        PaperInterval {
            k1: a,
            k2: f64::INFINITY,
            omega_c2: f64::INFINITY,
        }
    } else {
        let phi = |w: f64| (w / a).atan() - w * tau;
        // φ is concave with φ(0) = 0 and φ'(0) = 1/a − τ > 0: it rises to its maximum at
        // ω* = a·√(1/(aτ) − 1) (φ(ω*) > 0) and falls to φ(π/(2τ)) = atan(π/(2aτ)) − π/2 < 0,
        // so [ω*, π/(2τ)] brackets the one positive root.
        let w_star = a * (1.0 / (a * tau) - 1.0).sqrt();
        let w_hi = std::f64::consts::FRAC_PI_2 / tau;
        let w = if phi(w_star) > 0.0 {
            bracketed_root(phi, w_star, w_hi, 1e-15 * w_star)?
        } else {
            w_star // aτ within rounding of 1: the root merges with the maximum
        };
        PaperInterval {
            k1: a,
            k2: (a * a + w * w).sqrt(),
            omega_c2: w,
        }
    };
    Ok(Some(PaperInterval {
        k1: raw.k1 * sign / alpha.abs(),
        k2: raw.k2 * sign / alpha.abs(),
        omega_c2: raw.omega_c2,
    }))
}

/// Corollary 1 with the α scaling (ERRATA 2): `k₁ = |D(0)|/α`, `k₂ = |D(jω_c2)|/α`, where
/// `ω_c2 > 0` is the first positive root of [`corollary1_phase`]. `None` when the paper's
/// premise `τ < τ*` fails (it then claims no gain exists), or when the phase function has no
/// positive root.
///
/// Corollary 1 as printed does not check `k₂ > k₁`; neither does this function (the exact
/// set, [`crate::stability::gains::stabilizing_gains`], decides).
///
/// # Errors
/// [`Error::InvalidParameter`] for `a ≤ 0`, `α = 0`, `ω_n ≤ 0`, `ζ < 0`, `τ < 0` or non-finite
/// values.
///
/// # Example
/// ```
/// use delaystab::stability::paper::corollary1_interval;
/// // The paper's CSTR: ω_n² = 29.26, 2ζω_n = 10.51 (ERRATA 2: 533.20 < k < 926.70).
/// let wn = 29.26f64.sqrt();
/// let c = corollary1_interval(0.0646, 1.1772, 10.51 / (2.0 * wn), wn, 0.25).unwrap().unwrap();
/// assert!((c.k1 - 533.20).abs() < 0.01 && (c.k2 - 926.70).abs() < 0.01);
/// ```
pub fn corollary1_interval(
    alpha: f64,
    a: f64,
    zeta: f64,
    wn: f64,
    tau: f64,
) -> Result<Option<PaperInterval>> {
    check_params(alpha, a, tau)?;
    if !(wn.is_finite() && wn > 0.0) {
        return Err(Error::invalid(
            Param::Wn,
            format!("natural frequency must be > 0, got {wn}"),
        ));
    }
    if !(zeta.is_finite() && zeta >= 0.0) {
        return Err(Error::invalid(
            Param::Zeta,
            format!("damping must be ≥ 0, got {zeta}"),
        ));
    }
    if tau >= lemma2_tau_bound(a, zeta, wn) {
        return Ok(None);
    }
    let phi = |w: f64| corollary1_phase(a, zeta, wn, tau, w);
    // c = φ'(0) = 1/a − τ − 2ζ/ω_n > 0 (τ < τ*). With atan x ≥ x − x³/3 and β ≤ tan β =
    // 2ζr/(1 − r²) (r = ω/ω_n < 1), φ(ω) ≥ ω·(c − ω²/(3a³) − (2ζ/ω_n)·r²/(1 − r²)) ≥ ω·c/3 > 0
    // on (0, u0]: no root there.
    let c = 1.0 / a - tau - 2.0 * zeta / wn;
    let mut u0 = a * (c * a).sqrt();
    if zeta > 0.0 {
        let q = c * wn / (6.0 * zeta);
        u0 = u0.min(wn * (q / (1.0 + q)).sqrt());
    } else {
        u0 = u0.min(0.5 * wn);
    }
    // sup(−φ′) on [u, v]: τ + sup β′ − inf d/dω atan(ω/a), with
    // β′ = 2ζω_n(ω_n² + ω²)/((ω_n² − ω²)² + 4ζ²ω_n²ω²).
    let dec = |u: f64, v: f64| {
        let wn2 = wn * wn;
        let d = (u * u - wn2).max(wn2 - v * v).max(0.0);
        let den = d * d + 4.0 * zeta * zeta * wn2 * u * u;
        let bsup = if zeta == 0.0 {
            0.0
        } else if den > 0.0 {
            2.0 * zeta * wn * (wn2 + v * v) / den
        } else {
            f64::INFINITY
        };
        tau + bsup - a / (a * a + v * v)
    };
    // For ζ > 0, φ(ω_n) = atan(ω_n/a) − π/2 − ω_nτ < 0: the first root lies in (u0, ω_n]. For
    // ζ = 0, β jumps from 0 to π at ω_n: the root is below ω_n or at the jump.
    let w = if zeta > 0.0 {
        first_root_certified(phi, dec, u0, wn)?
    } else {
        Some(first_root_certified(phi, dec, u0, wn * (1.0 - 1e-15))?.unwrap_or(wn))
    };
    let Some(w) = w else {
        return Ok(None);
    };
    let k1 = corollary1_magnitude(a, zeta, wn, 0.0) / alpha;
    let k2 = corollary1_magnitude(a, zeta, wn, w) / alpha;
    Ok(Some(PaperInterval {
        k1,
        k2,
        omega_c2: w,
    }))
}

fn check_params(alpha: f64, a: f64, tau: f64) -> Result<()> {
    if !(alpha.is_finite() && alpha != 0.0) {
        return Err(Error::invalid(
            Param::Alpha,
            format!("must be finite and nonzero, got {alpha}"),
        ));
    }
    if !(a.is_finite() && a > 0.0) {
        return Err(Error::invalid(
            Param::PoleA,
            format!("the unstable pole must be > 0, got {a}"),
        ));
    }
    if !(tau.is_finite() && tau >= 0.0) {
        return Err(Error::invalid(
            Param::Tau,
            format!("delay must be finite and ≥ 0, got {tau}"),
        ));
    }
    Ok(())
}

/// What the paper says about a plant (the `paper_condition` object of `analyze --json`).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PaperCondition {
    /// The plant is in one of the paper's classes (eq. 5 or eq. 4/9).
    pub applies: bool,
    /// The delay bound: Lemma 1's `1/a` or Lemma 2's `τ* = 1/a − 2ζ/ω_n`.
    pub tau_bound: Option<f64>,
    /// `τ < tau_bound`, i.e. the paper claims a stabilising gain exists.
    pub satisfied: Option<bool>,
    /// `[k₁, k₂]` from Corollary 1 (or Lemma 1's interval), ascending, α scaling included.
    /// Serialises as `{lo, hi}`; an infinite end (first order, τ = 0) as `"inf"`. `None`
    /// (JSON `null`) when the paper gives no interval or when it is empty
    /// ([`PaperCondition::interval_empty`]; `k1`, `k2` still hold the corollary's values).
    #[serde(serialize_with = "crate::num::interval::serialize_opt_array")]
    pub gain_interval: Option<[f64; 2]>,
    /// Corollary 1's `k₁ = |D(0)|/α` as computed (or Lemma 1's `a/α`); `None` when the paper
    /// gives no interval.
    #[serde(serialize_with = "serialize_opt_extended")]
    pub k1: Option<f64>,
    /// Corollary 1's `k₂ = |D(jω_c2)|/α` as computed (or Lemma 1's `√(a² + ω²)/α`; `±∞`,
    /// JSON `"inf"`/`"-inf"`, for τ = 0); `None` when the paper gives no interval.
    #[serde(serialize_with = "serialize_opt_extended")]
    pub k2: Option<f64>,
    /// Corollary 1's crossing frequency `ω_c2` (finite only).
    pub omega_c2: Option<f64>,
    /// True when Corollary 1's `|k₂| ≤ |k₁|`: the corollary's interval `k₁ < k < k₂` is empty
    /// even though Lemma 2 claims stabilisability.
    pub interval_empty: bool,
    /// The recognised class and its parameters.
    pub class: Option<PaperClass>,
}

impl PaperCondition {
    /// Evaluates the paper's conditions on any plant: Lemma 1 and its interval for the
    /// first-order class, Lemma 2 and Corollary 1 for the third-order class, nothing otherwise.
    ///
    /// # Errors
    /// Numerical failure of the phase root finder (not expected for valid plants).
    ///
    /// # Example
    /// ```
    /// use delaystab::{lti::Plant, stability::paper::PaperCondition};
    /// let p = Plant::third_order(0.0646, 1.1772, 10.51 / (2.0 * 29.26f64.sqrt()), 29.26f64.sqrt(), 0.25).unwrap();
    /// let c = PaperCondition::of(&p).unwrap();
    /// assert!(c.applies && c.satisfied == Some(true));
    /// assert!((c.tau_bound.unwrap() - 0.4903).abs() < 5e-5);
    /// ```
    pub fn of(plant: &Plant) -> Result<PaperCondition> {
        let tau = plant.delay();
        let class = plant.paper_class();
        let (bound, interval) = match class {
            None => {
                return Ok(PaperCondition {
                    applies: false,
                    tau_bound: None,
                    satisfied: None,
                    gain_interval: None,
                    k1: None,
                    k2: None,
                    omega_c2: None,
                    interval_empty: false,
                    class: None,
                });
            }
            Some(PaperClass::FirstOrder { alpha, a }) => {
                (lemma1_tau_bound(a), first_order_interval(alpha, a, tau)?)
            }
            Some(PaperClass::ThirdOrder { alpha, a, zeta, wn }) => (
                lemma2_tau_bound(a, zeta, wn),
                corollary1_interval(alpha, a, zeta, wn, tau)?,
            ),
        };
        let interval_empty = interval.is_some_and(|i| i.k2.abs() <= i.k1.abs());
        Ok(PaperCondition {
            applies: true,
            tau_bound: Some(bound),
            satisfied: Some(tau < bound),
            gain_interval: interval.filter(|_| !interval_empty).map(|i| i.ordered()),
            k1: interval.map(|i| i.k1),
            k2: interval.map(|i| i.k2),
            omega_c2: interval.map(|i| i.omega_c2).filter(|w| w.is_finite()),
            interval_empty,
            class,
        })
    }
}

fn serialize_opt_extended<S: serde::Serializer>(
    v: &Option<f64>,
    s: S,
) -> std::result::Result<S::Ok, S::Error> {
    match v {
        Some(x) => crate::num::complex_json::serialize_extended(x, s),
        None => s.serialize_none(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Source: closed form — Note 2 (corrected) equals Lemma 2 with ζω_n = b, ω_n² = b² + b_i².
    #[test]
    fn note2_matches_lemma2() {
        let (a, b, bi): (f64, f64, f64) = (1.3, 0.7, 2.1);
        let wn = (b * b + bi * bi).sqrt();
        let zeta = b / wn;
        assert!((note2_tau_bound(a, b, bi) - lemma2_tau_bound(a, zeta, wn)).abs() < 1e-14);
        for w in [0.0, 0.5, 2.0, 7.0] {
            let want = corollary1_magnitude(a, zeta, wn, w);
            assert!((note2_k_magnitude(a, b, bi, w) - want).abs() < 1e-12 * want);
        }
        assert!((note2_tau_bound_as_printed(a, b, bi) - note2_tau_bound(a, b, bi)).abs() > 0.1);
    }
}
