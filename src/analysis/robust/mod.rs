//! Robustness of a closed loop to plant mismatch: the exact set of true
//! delays τ, and of relative factors on the plant's unstable pole `a` and gain `α`, for which
//! a [`Loop`] (typically the predictor–controller of the paper's Fig. 2, with its
//! model and model delay τ̂ held fixed) is stable.
//!
//! ## The loop
//! Every loop is the one [`Loop::assemble`] compiles and simulates, with the plant's field
//! changed; its linear delay equation is read off with [`crate::sim::closed_loop::ClosedLoop::delay_equation`]:
//! `Δ(s; p) = sI − A0 − A_τ e^(−sτ) − A_τ̂ e^(−sτ̂)` (two delays for the predictor; the
//! characteristic function `χ = D_p (D_c + k N e^(−sτ̂)) + k N_F N_p e^(−sτ)` in transfer-function
//! form, with `D_c = det(sI − A + BF)`, reducing to `D_c (D + k N e^(−sτ))` at `τ = τ̂`, paper
//! eq. (15)). The mismatches:
//! - **delay**: the true τ varies, τ̂ stays (A0, A_τ, A_τ̂ do not depend on τ and are read off
//!   once);
//! - **pole**: the true plant's rightmost real unstable pole `a` becomes `f·a`:
//!   `D_f(s) = D(s) + a(1 − f)·D(s)/(s − a)` (the other poles stay), model unchanged;
//! - **gain**: the true numerator becomes `g·N(s)`, model unchanged.
//!
//! ## Method
//! 1. The spectral abscissa σ(p) ([`rightmost_roots`], certified by the argument principle) on
//!    a uniform grid of the parameter.
//! 2. Every sign change of σ between neighbours is a root crossing the imaginary axis. It is
//!    refined by Newton's method on `det Δ(jω; p) = 0` in the two real unknowns (ω, p), started
//!    from the rightmost root at the unstable end of the cell and the linear interpolation of σ;
//!    with `F = det Δ`, `F_ω = j F tr(Δ⁻¹ ∂Δ/∂s)` and `F_p = F tr(Δ⁻¹ ∂Δ/∂p)` (Jacobi's formula),
//!    so each step solves `1 + j L_s δω + L_p δp = 0` for real (δω, δp). `∂Δ/∂τ = s A_τ e^(−sτ)`
//!    exactly; for the pole and gain factors `∂Δ/∂p` is a central difference of `Δ` (the
//!    residual, hence the root, is still exact to rounding; only the Jacobian is approximate).
//!    A real root (ω = 0) is the special case: `det Δ(0; p)` is real and changes sign, and is
//!    solved by safeguarded Newton on the bracket. If Newton leaves the cell, σ is bisected
//!    first and Newton restarted. The crossing speed `Re ds/dp = −Re(L_p / L_s)` and the
//!    direction (as p increases) are reported.
//! 3. The stable intervals are the runs between crossings.
//!
//! The grid must resolve the crossings: two crossings within one cell cancel and are missed
//! (raise `points`). The ω = 0 case never occurs for the delay (`Δ(0; τ)` does not depend on τ).
//!
//! ## How far to search in τ (the unstable tail)
//! Write `Δ(s; τ) = M(s) − A_τ e^(−sτ)` with `M(s) = sI − A0 − A_τ̂ e^(−sτ̂)` (the loop with
//! the measurement path cut). The true plant's open-loop poles are zeros of `det M` (nothing
//! feeds the plant state back except through the delayed measurement). Let `p*` be the
//! rightmost unstable open-loop pole and Γ a circle around it of radius `r < Re p*`. If
//! `‖M(s)⁻¹ A_τ‖ e^(−Re s·τ) < 1` on Γ, then `det(M − t A_τ e^(−sτ)) ≠ 0` on Γ for every
//! `t ∈ [0, 1]`, so (argument principle, homotopy in t) `det Δ(·; τ)` has as many zeros inside
//! Γ as `det M`, at least one, all with `Re s ≥ Re p* − r > 0`: **the loop is unstable for every
//! τ ≥ τ\* = max_Γ ln‖M⁻¹A_τ‖_F / Re s**. τ\* is evaluated on 720 points of Γ for radii
//! `Re p*/2, /4, /8` with a factor 1.5 on the norm for the sampling (the smallest τ\* is kept).
//! The default search limit is `max(1.02 τ*, 2 τ_ref)` with `τ_ref = max(τ, τ̂)`, so the
//! reported delay set is then complete on `[0, ∞)`; without an unstable open-loop pole the
//! default is `10·max(τ_ref, 1)` and nothing is claimed beyond it.
//!
//! The factor search range is `[0.05, 3]` by default (−95 % … +200 %); a zero gain is not a
//! plant, and beyond the range nothing is claimed.
//!
//! ## References
//! - K. Gu, V. L. Kharitonov, J. Chen, *Stability of Time-Delay Systems*, Birkhäuser, 2003,
//!   ch. 4 (two-delay systems, crossing directions of imaginary roots).
//! - W. Michiels, S.-I. Niculescu, *Stability, Control, and Computation for Time-Delay
//!   Systems*, 2nd ed., SIAM, 2014, ch. 4 (continuity of the spectral abscissa, crossing
//!   analysis by Newton on the characteristic matrix).
//! - M. Lichtner, M. Wolfrum, S. Yanchuk, "The spectrum of delay differential equations with
//!   large delay", *SIAM J. Math. Anal.* 43(2), 788–802, 2011 (the strongly unstable spectrum
//!   persists for large delay; made quantitative here by the bound τ\*).

mod crossing;
mod family;

use crate::error::Param;
use crate::error::{Error, Result};
use crate::sim::model::Loop;
pub use crossing::MAX_ROBUST_POINTS;
use crossing::{analyze, check_points};
use family::{Family, delay_family, true_plant, unstable_real_pole, unstable_tail};

/// Options of the robustness analysis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobustOptions {
    /// Upper end of the τ search; `None` = the certified default (module docs).
    pub tau_max: Option<f64>,
    /// Grid points per parameter (3 ..= 100 000).
    pub points: usize,
    /// Range of the pole and gain factors, `0 < lo < hi`.
    pub factor_range: (f64, f64),
}

impl Default for RobustOptions {
    /// Certified τ range, 401 points, factors in [0.05, 3].
    fn default() -> Self {
        RobustOptions {
            tau_max: None,
            points: 401,
            factor_range: (0.05, 3.0),
        }
    }
}

/// Which plant parameter is mismatched.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Mismatch {
    /// The true delay τ (absolute value, τ̂ fixed).
    Delay,
    /// Factor f on the plant's unstable pole: a → f·a.
    Pole,
    /// Factor g on the plant's gain: N → g·N.
    Gain,
    /// Any named plant or controller parameter (absolute value; [`parameter_robustness`]).
    Parameter,
}

impl Mismatch {
    /// Short name (`delay`, `pole`, `gain`).
    pub fn name(self) -> &'static str {
        match self {
            Mismatch::Delay => "delay",
            Mismatch::Pole => "pole",
            Mismatch::Gain => "gain",
            Mismatch::Parameter => "parameter",
        }
    }
}

/// An interval of the parameter on which the loop is stable.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct RobustInterval {
    /// Lower end (a crossing, or the start of the searched range when `lo_omega` is `None`).
    pub lo: f64,
    /// Upper end; `None` when the loop is still stable at the end of the searched range.
    pub hi: Option<f64>,
    /// Crossing frequency at `lo` (`None` at the start of the range, or when `lo` is the first
    /// decided grid point after an undecided one).
    pub lo_omega: Option<f64>,
    /// Crossing frequency at `hi` (`None` when `hi` is the last decided grid point before an
    /// undecided one).
    pub hi_omega: Option<f64>,
}

impl RobustInterval {
    /// True when `x` lies in the closed interval (`hi = None` is unbounded above).
    pub fn contains(&self, x: f64) -> bool {
        x >= self.lo && self.hi.is_none_or(|h| x <= h)
    }
}

/// What happens as the parameter increases through a boundary.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Direction {
    /// A root crosses into the right half plane (stable below, unstable above).
    Destabilizing,
    /// A root crosses back into the left half plane (unstable below, stable above).
    Stabilizing,
}

/// A stability boundary: a characteristic root on the imaginary axis.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Boundary {
    /// Parameter value at the crossing.
    pub value: f64,
    /// Crossing frequency ω ≥ 0 (the root is ±jω; 0 for a real root).
    pub omega: f64,
    /// Change of stability of the loop as the parameter increases (from σ on the grid).
    pub direction: Direction,
    /// `Re ds/dp` of the crossing root (its sign agrees with `direction` for a simple crossing).
    pub crossing_speed: f64,
    /// Relative residual `|det Δ(jω)| / Π‖S_i‖` (as in [`crate::stability::roots`]).
    pub residual: f64,
    /// True when Newton converged; false if only bisection of σ bracketed it.
    pub refined: bool,
}

/// Robustness against one mismatched parameter.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ParameterRobustness {
    /// Which parameter.
    pub parameter: Mismatch,
    /// Its name for [`Mismatch::Parameter`] (`plant.<p>` or `controller.<key>`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Its nominal value (τ̂ for the delay, 1 for a factor).
    pub nominal: f64,
    /// The searched range (JSON `{lo, hi}`).
    #[serde(serialize_with = "crate::num::interval::serialize_pair")]
    pub range: (f64, f64),
    /// Stable intervals, increasing.
    pub intervals: Vec<RobustInterval>,
    /// Every boundary found, increasing.
    pub boundaries: Vec<Boundary>,
    /// The stable interval containing the nominal value, if it is stable.
    pub nominal_interval: Option<RobustInterval>,
    /// `(parameter, spectral abscissa)` on the grid plus the boundaries (σ = 0), for plotting.
    pub curve: Vec<(f64, f64)>,
    /// Delay only: the loop is provably unstable for every τ ≥ this (module docs).
    pub unstable_beyond: Option<f64>,
    /// Grid points (or cells, at their midpoint) whose stability could not be decided, with
    /// the reason; no stable interval is claimed across one.
    pub undecided: Vec<UndecidedPoint>,
}

/// A parameter value whose stability could not be decided.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct UndecidedPoint {
    /// The parameter value.
    pub value: f64,
    /// The kind of failure (without its detail).
    pub reason: String,
    /// The full message.
    pub error: String,
}

/// The robustness of a design against delay, pole and gain mismatch.
///
/// JSON (docs/json.md): `{"delay": τ, "model_delay": τ̂, "unstable_pole", "stable_sets":
/// {"delay", "pole", "gain"}}`.
#[derive(Debug, Clone, PartialEq)]
pub struct RobustnessReport {
    /// The loop's true delay.
    pub tau: f64,
    /// The predictor's model delay τ̂ (equals `tau` for other controllers).
    pub tau_hat: f64,
    /// The true plant's unstable pole `a` that the pole factor scales (None if there is none).
    pub unstable_pole: Option<f64>,
    /// Against the true delay.
    pub delay: ParameterRobustness,
    /// Against a factor on `a` (None without a real unstable pole).
    pub pole: Option<ParameterRobustness>,
    /// Against a factor on the gain.
    pub gain: ParameterRobustness,
    /// Against named parameters ([`parameter_robustness`]; empty unless asked for; in JSON
    /// under `stable_sets` by name).
    pub parameters: Vec<ParameterRobustness>,
}

impl serde::Serialize for RobustnessReport {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        use serde::ser::{SerializeMap, SerializeStruct};
        /// `stable_sets`: keyed by the parameter's name (named parameters after the three).
        struct Sets<'a>(&'a RobustnessReport);
        impl serde::Serialize for Sets<'_> {
            fn serialize<S: serde::Serializer>(
                &self,
                s: S,
            ) -> std::result::Result<S::Ok, S::Error> {
                let r = self.0;
                let mut m = s.serialize_map(Some(3 + r.parameters.len()))?;
                m.serialize_entry("delay", &r.delay)?;
                m.serialize_entry("pole", &r.pole)?;
                m.serialize_entry("gain", &r.gain)?;
                for p in &r.parameters {
                    m.serialize_entry(p.name.as_deref().unwrap_or("parameter"), p)?;
                }
                m.end()
            }
        }
        let mut st = s.serialize_struct("RobustnessReport", 4)?;
        st.serialize_field("delay", &self.tau)?;
        st.serialize_field("model_delay", &self.tau_hat)?;
        st.serialize_field("unstable_pole", &self.unstable_pole)?;
        st.serialize_field("stable_sets", &Sets(self))?;
        st.end()
    }
}

/// Robustness against the true delay τ (τ̂ and the model fixed): the exact stable set of τ in
/// `[0, τ_max]`, every boundary refined to near machine precision (module docs).
///
/// # Errors
/// [`Error::InvalidParameter`] for bad options; errors of [`Loop::assemble`] (a failed
/// design) and [`Error::Scenario`] for a nonlinear plant; [`Error::NoConvergence`] or [`Error::NotCertified`]
/// when a spectrum cannot be certified.
///
/// # Example
/// ```
/// use delaystab::analysis::robust::{delay_robustness, RobustOptions};
/// use delaystab::lti::Plant;
/// use delaystab::sim::model::{Controller, Loop};
/// // Static loop 1/(s − 1) with u = −2y: stable iff τ < arccos(1/2)/√3 = π/(3√3).
/// let lp = Loop::new(Plant::first_order(1.0, 1.0, 0.1)?, Controller::Static { k: 2.0 });
/// let opts = RobustOptions { points: 41, ..Default::default() };
/// let r = delay_robustness(&lp, &opts)?;
/// let hi = r.intervals[0].hi.unwrap();
/// assert!((hi - std::f64::consts::PI / (3.0 * 3f64.sqrt())).abs() < 1e-12);
/// # Ok::<(), delaystab::Error>(())
/// ```
pub fn delay_robustness(lp: &Loop, opts: &RobustOptions) -> Result<ParameterRobustness> {
    check_points(opts.points)?;
    let (fam, tau_hat) = delay_family(lp)?;
    let tail = unstable_tail(&fam, lp)?;
    let tau_ref = tau_hat.max(lp.delay());
    let tau_max = match opts.tau_max {
        Some(t) if t.is_finite() && t > 0.0 => t,
        Some(t) => {
            return Err(Error::invalid(
                Param::TauMax,
                format!("must be a finite number > 0, got {t}"),
            ));
        }
        None => match tail {
            Some(t) => (1.02 * t).max(2.0 * tau_ref).max(1e-3),
            None => 10.0 * tau_ref.max(1.0),
        },
    };
    let mut r = analyze(&fam, Mismatch::Delay, tau_hat, (0.0, tau_max), opts.points)?;
    r.unstable_beyond = tail;
    Ok(r)
}

fn factor_range(opts: &RobustOptions) -> Result<(f64, f64)> {
    let (lo, hi) = opts.factor_range;
    if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && lo < hi) {
        return Err(Error::invalid(
            Param::FactorRange,
            format!("needs 0 < lo < hi (finite), got ({lo}, {hi})"),
        ));
    }
    Ok((lo, hi))
}

/// Robustness against a factor `f` on the true plant's rightmost real unstable pole
/// (`a → f·a`, other poles and the model fixed). `Ok(None)` when the plant has no real
/// unstable pole.
///
/// # Errors
/// As [`delay_robustness`].
pub fn pole_robustness(lp: &Loop, opts: &RobustOptions) -> Result<Option<ParameterRobustness>> {
    check_points(opts.points)?;
    let range = factor_range(opts)?;
    let (num, den) = true_plant(lp)?;
    let Some((a, q)) = unstable_real_pole(&den)? else {
        return Ok(None);
    };
    let fam = Family::Plant {
        base: Box::new(lp.unforced()?),
        mismatch: Mismatch::Pole,
        num,
        den,
        deflated: Some((q, a)),
    };
    analyze(&fam, Mismatch::Pole, 1.0, range, opts.points).map(Some)
}

/// Robustness against a factor `g` on the true plant's gain (`N → g·N`, the model fixed).
///
/// # Errors
/// As [`delay_robustness`].
pub fn gain_robustness(lp: &Loop, opts: &RobustOptions) -> Result<ParameterRobustness> {
    check_points(opts.points)?;
    let range = factor_range(opts)?;
    let (num, den) = true_plant(lp)?;
    let fam = Family::Plant {
        base: Box::new(lp.unforced()?),
        mismatch: Mismatch::Gain,
        num,
        den,
        deflated: None,
    };
    analyze(&fam, Mismatch::Gain, 1.0, range, opts.points)
}

/// All three analyses of a loop.
///
/// # Errors
/// As [`delay_robustness`].
pub fn robustness(lp: &Loop, opts: &RobustOptions) -> Result<RobustnessReport> {
    let (_, den) = true_plant(lp)?;
    let unstable_pole = unstable_real_pole(&den)?.map(|(a, _)| a);
    Ok(RobustnessReport {
        tau: lp.delay(),
        tau_hat: lp.model_delay(),
        unstable_pole,
        delay: delay_robustness(lp, opts)?,
        pole: pole_robustness(lp, opts)?,
        gain: gain_robustness(lp, opts)?,
        parameters: Vec::new(),
    })
}

/// Robustness against one named parameter (`plant.<p>` or `controller.<key>`, the names of
/// [`crate::analysis::sweep::ParamSpread`]) over `range`, its absolute value: the exact stable
/// intervals and boundaries, as for the delay (the predictor's model pinned to the nominal
/// plant; `∂Δ/∂p` by central differences, as for the pole and gain factors).
///
/// # Errors
/// As [`delay_robustness`]; [`Error::InvalidParameter`] for an unknown name or a range that is
/// not finite with `lo < hi`.
///
/// # Example
/// ```
/// use delaystab::analysis::robust::{parameter_robustness, RobustOptions};
/// use delaystab::lti::Plant;
/// use delaystab::sim::model::{Controller, Loop};
/// // 1/(s − 1)·e^(−0.1 s), u = −k y: stable for k from 1 (a root at s = 0) upwards.
/// let lp = Loop::new(Plant::first_order(1.0, 1.0, 0.1)?, Controller::Static { k: 2.0 });
/// let opts = RobustOptions { points: 41, ..Default::default() };
/// let r = parameter_robustness(&lp, "controller.gain", (0.5, 3.0), &opts)?;
/// assert!((r.intervals[0].lo - 1.0).abs() < 1e-9);
/// # Ok::<(), delaystab::Error>(())
/// ```
pub fn parameter_robustness(
    lp: &Loop,
    name: &str,
    range: (f64, f64),
    opts: &RobustOptions,
) -> Result<ParameterRobustness> {
    check_points(opts.points)?;
    let (lo, hi) = range;
    if !(lo.is_finite() && hi.is_finite() && lo < hi) {
        return Err(Error::invalid(
            Param::SweepParameter,
            format!("`{name}`: the searched range needs finite LO < HI, got [{lo}, {hi}]"),
        ));
    }
    let fam = crate::analysis::sweep::ParameterFamily::new(&lp.unforced()?, name)?;
    let nominal = fam.nominal();
    let mut r = analyze(
        &Family::Named(Box::new(fam)),
        Mismatch::Parameter,
        nominal,
        range,
        opts.points,
    )?;
    r.name = Some(name.to_string());
    Ok(r)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::poly::Poly;

    #[test]
    fn deflation_is_exact_for_known_factor() {
        let d = &Poly::new(vec![-1.1772, 1.0]) * &Poly::new(vec![29.26, 10.51, 1.0]);
        let (a, q) = unstable_real_pole(&d).unwrap().unwrap();
        assert!((a - 1.1772).abs() < 1e-13);
        assert!((q.coeff(0) - 29.26).abs() < 1e-12 && (q.coeff(1) - 10.51).abs() < 1e-12);
    }
}
