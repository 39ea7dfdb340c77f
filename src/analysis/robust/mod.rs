//! Robustness of a closed loop to plant mismatch (issue 5, item 2): the exact set of true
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

use crate::error::{Error, Result};
use crate::lti::Plant;
use crate::poly::Poly;
use crate::sim::model::Loop;
use crate::stability::roots::{DelayEquation, RootsOptions, rightmost_roots};
use faer::Mat;
use num_complex::Complex64;
use rayon::prelude::*;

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
}

impl Mismatch {
    /// Short name (`delay`, `pole`, `gain`).
    pub fn name(self) -> &'static str {
        match self {
            Mismatch::Delay => "delay",
            Mismatch::Pole => "pole",
            Mismatch::Gain => "gain",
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
    /// Crossing frequency at `lo` (`None` at the start of the range).
    pub lo_omega: Option<f64>,
    /// Crossing frequency at `hi`.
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
    /// Its nominal value (τ̂ for the delay, 1 for a factor).
    pub nominal: f64,
    /// The searched range.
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
}

/// The robustness of a design against delay, pole and gain mismatch.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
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
}

/// A one-parameter family of loops `p ↦ Δ(s; p)`.
enum Family {
    Delay {
        a0: Mat<f64>,
        a_tau: Mat<f64>,
        hat: Option<(f64, Mat<f64>)>,
    },
    Plant {
        base: Box<Loop>,
        mismatch: Mismatch,
        num: Poly,
        den: Poly,
        /// `D(s)/(s − a)` and `a` (pole family).
        deflated: Option<(Poly, f64)>,
    },
}

impl Family {
    fn equation(&self, p: f64) -> Result<DelayEquation> {
        match self {
            Family::Delay { a0, a_tau, hat } => {
                let mut terms = vec![(p, a_tau.clone())];
                if let Some((t, a)) = hat {
                    terms.push((*t, a.clone()));
                }
                DelayEquation::new(a0.clone(), terms)
            }
            Family::Plant {
                base,
                mismatch,
                num,
                den,
                deflated,
            } => {
                let (n, d) = match (mismatch, deflated) {
                    (Mismatch::Gain, _) => (num.scale(p), den.clone()),
                    (Mismatch::Pole, Some((q, a))) => (num.clone(), den + &q.scale(a * (1.0 - p))),
                    _ => return Err(Error::Numerical("pole family without a pole".into())),
                };
                let mut lp = (**base).clone();
                lp.set_transfer(Plant::new(n, d, 0.0)?)?;
                lp.assemble()?.delay_equation()
            }
        }
    }

    /// `∂Δ/∂p (s)`, row-major.
    fn dchar(&self, p: f64, s: Complex64) -> Result<Vec<Complex64>> {
        match self {
            Family::Delay { a_tau, .. } => {
                let d = a_tau.nrows();
                let e = s * (-s * p).exp();
                Ok((0..d * d).map(|k| e * a_tau[(k / d, k % d)]).collect())
            }
            Family::Plant { .. } => {
                let h = 1e-6 * p.abs().max(1.0);
                let hi = self.equation(p + h)?.char_matrix(s);
                let lo = self.equation(p - h)?.char_matrix(s);
                let d = hi.nrows();
                Ok((0..d * d)
                    .map(|k| (hi[(k / d, k % d)] - lo[(k / d, k % d)]) / (2.0 * h))
                    .collect())
            }
        }
    }

    /// Smallest admissible parameter (τ ≥ 0).
    fn min_param(&self) -> f64 {
        match self {
            Family::Delay { .. } => 0.0,
            Family::Plant { .. } => f64::NEG_INFINITY,
        }
    }
}

fn delay_family(lp: &Loop) -> Result<(Family, f64)> {
    let tau_hat = lp.model_delay();
    let predictor = matches!(lp.controller, crate::sim::model::Controller::Predictor(_));
    // A probe delay distinct from τ̂ and > 0, so that A_τ and A_τ̂ come out separately.
    let probe = 1.0 + 2.0 * tau_hat.max(lp.delay()) + 0.123_456_789;
    let mut b = lp.unforced()?;
    b.set_delay(probe)?;
    let eq = b.assemble()?.delay_equation()?;
    let d = eq.dim();
    let mut a_tau = Mat::<f64>::zeros(d, d);
    let mut hat = None;
    for (t, a) in eq.delayed() {
        if *t == probe {
            a_tau = a.clone();
        } else if predictor && *t == tau_hat {
            hat = Some((tau_hat, a.clone()));
        } else {
            return Err(Error::Numerical(format!(
                "unexpected delay {t} in the assembled loop"
            )));
        }
    }
    Ok((
        Family::Delay {
            a0: eq.a0().clone(),
            a_tau,
            hat,
        },
        tau_hat,
    ))
}

/// The true plant's rational part `(N, D)`, D monic.
fn true_plant(lp: &Loop) -> Result<(Poly, Poly)> {
    let p = lp.linear_plant()?;
    Ok((p.num().clone(), p.den().clone()))
}

/// The rightmost real pole `a > 0` of `D` (Newton-polished) and `D/(s − a)`.
fn unstable_real_pole(den: &Poly) -> Result<Option<(f64, Poly)>> {
    let roots = den.roots()?;
    let scale = 1.0 + roots.iter().map(|z| z.norm()).fold(0.0, f64::max);
    let Some(mut a) = roots
        .iter()
        .filter(|z| z.im.abs() <= 1e-8 * scale && z.re > 0.0)
        .map(|z| z.re)
        .reduce(f64::max)
    else {
        return Ok(None);
    };
    let dd = den.derivative();
    for _ in 0..4 {
        let g = dd.eval(a);
        if g != 0.0 {
            a -= den.eval(a) / g;
        }
    }
    // Synthetic division: D(s) = (s − a) Q(s) + remainder.
    let c = den.coeffs();
    let n = c.len() - 1;
    let mut q = vec![0.0; n];
    let mut acc = 0.0;
    for i in (1..=n).rev() {
        acc = c[i] + a * acc;
        q[i - 1] = acc;
    }
    Ok(Some((a, Poly::new(q))))
}

/// σ and the rightmost root (Im ≥ 0) at `p`.
fn sigma_at(fam: &Family, p: f64) -> Result<(f64, Complex64)> {
    let eq = fam.equation(p)?;
    let r = rightmost_roots(
        &eq,
        &RootsOptions {
            count: 1,
            nodes: None,
        },
    )?;
    let s = r
        .roots
        .first()
        .map(|c| Complex64::new(c.s.re, c.s.im.abs()))
        .unwrap_or(Complex64::new(r.spectral_abscissa, 0.0));
    Ok((r.spectral_abscissa, s))
}

/// Row-major `Δ(s)` of an equation.
fn char_rows(eq: &DelayEquation, s: Complex64) -> Vec<Complex64> {
    let m = eq.char_matrix(s);
    let d = m.nrows();
    (0..d * d).map(|k| m[(k / d, k % d)]).collect()
}

/// Row-major `∂Δ/∂s = I + Σ τ_j A_j e^(−sτ_j)`.
fn dchar_ds(eq: &DelayEquation, s: Complex64) -> Vec<Complex64> {
    let d = eq.dim();
    let mut m = vec![Complex64::new(0.0, 0.0); d * d];
    for i in 0..d {
        m[i * d + i] = Complex64::new(1.0, 0.0);
    }
    for (t, a) in eq.delayed() {
        let e = (-s * *t).exp() * *t;
        for k in 0..d * d {
            m[k] += e * a[(k / d, k % d)];
        }
    }
    m
}

/// Complex LU with partial pivoting (row-major).
struct Lu {
    m: Vec<Complex64>,
    piv: Vec<usize>,
    d: usize,
    det: Complex64,
}

impl Lu {
    fn new(mut m: Vec<Complex64>, d: usize) -> Option<Lu> {
        let (det, piv) = crate::stability::roots::lu_in_place(&mut m, d)?;
        Some(Lu { m, piv, d, det })
    }

    /// Column `col` of `Δ⁻¹ B` for row-major `B`, into `x`.
    fn solve_column(&self, b: &[Complex64], col: usize, x: &mut [Complex64]) {
        let d = self.d;
        for i in 0..d {
            x[i] = b[self.piv[i] * d + col];
        }
        crate::stability::roots::lu_solve(&self.m, d, x);
    }

    /// `trace(Δ⁻¹ B)` for row-major `B`.
    fn trace_solve(&self, b: &[Complex64]) -> Complex64 {
        let mut x = vec![Complex64::new(0.0, 0.0); self.d];
        (0..self.d)
            .map(|col| {
                self.solve_column(b, col, &mut x);
                x[col]
            })
            .sum()
    }

    /// Frobenius norm of `Δ⁻¹ B`.
    fn solve_norm(&self, b: &[Complex64]) -> f64 {
        let mut x = vec![Complex64::new(0.0, 0.0); self.d];
        let mut sum = 0.0;
        for col in 0..self.d {
            self.solve_column(b, col, &mut x);
            sum += x.iter().map(|v| v.norm_sqr()).sum::<f64>();
        }
        sum.sqrt()
    }
}

/// Relative residual `|det Δ(s)| / Π_i ‖S_i‖₂` (Hadamard bound, as in `roots`).
fn residual(eq: &DelayEquation, s: Complex64) -> f64 {
    let d = eq.dim();
    let m = char_rows(eq, s);
    let det = Lu::new(m, d).map_or(0.0, |lu| lu.det.norm());
    let mut scale = 1.0;
    for i in 0..d {
        let mut row = 0.0;
        for j in 0..d {
            let mut v = eq.a0()[(i, j)].abs() + if i == j { s.norm() } else { 0.0 };
            for (t, a) in eq.delayed() {
                v += a[(i, j)].abs() * (-s.re * t).exp();
            }
            row += v * v;
        }
        scale *= row.sqrt();
    }
    if scale > 0.0 { det / scale } else { det }
}

/// `(L_s, L_p)` at (ω, p), or None if Δ is exactly singular there.
fn log_derivs(fam: &Family, w: f64, p: f64) -> Result<Option<(Complex64, Complex64)>> {
    let s = Complex64::new(0.0, w);
    let eq = fam.equation(p)?;
    let d = eq.dim();
    let Some(lu) = Lu::new(char_rows(&eq, s), d) else {
        return Ok(None);
    };
    let ls = lu.trace_solve(&dchar_ds(&eq, s));
    let lp = lu.trace_solve(&fam.dchar(p, s)?);
    Ok(Some((ls, lp)))
}

/// Newton on `det Δ(jω; p) = 0` in (ω, p); `Some((ω, p))` when it converges inside the cell.
fn newton_crossing(fam: &Family, w0: f64, p0: f64, cell: (f64, f64)) -> Result<Option<(f64, f64)>> {
    let width = cell.1 - cell.0;
    let (mut w, mut p) = (w0, p0);
    let mut converged = false;
    for _ in 0..60 {
        let Some((ls, lp)) = log_derivs(fam, w, p)? else {
            converged = true;
            break;
        };
        // Re/Im of 1 + j L_s δω + L_p δp = 0.
        let (a11, a12, a21, a22) = (-ls.im, lp.re, ls.re, lp.im);
        let det = a11 * a22 - a12 * a21;
        if !(det.is_finite() && det != 0.0) {
            return Ok(None);
        }
        let mut dw = -a22 / det;
        let mut dp = a21 / det;
        if !(dw.is_finite() && dp.is_finite()) {
            return Ok(None);
        }
        let lim = 2.0 * width;
        if dp.abs() > lim {
            let f = lim / dp.abs();
            dw *= f;
            dp *= f;
        }
        w += dw;
        p = (p + dp).max(fam.min_param());
        if dw.abs() <= 1e-14 * (1.0 + w.abs()) && dp.abs() <= 1e-14 * (p.abs() + width) {
            converged = true;
            break;
        }
    }
    let slack = 1e-6 * width.max(f64::EPSILON);
    if converged && p >= cell.0 - slack && p <= cell.1 + slack {
        Ok(Some((w.abs(), p)))
    } else {
        Ok(None)
    }
}

/// A real root crossing: `det Δ(0; p)` (real) changes sign on the cell; safeguarded Newton.
fn real_crossing(fam: &Family, cell: (f64, f64)) -> Result<Option<f64>> {
    let g = |p: f64| -> Result<(f64, f64)> {
        let eq = fam.equation(p)?;
        let d = eq.dim();
        let s = Complex64::new(0.0, 0.0);
        match Lu::new(char_rows(&eq, s), d) {
            None => Ok((0.0, 0.0)),
            Some(lu) => {
                let lp = lu.trace_solve(&fam.dchar(p, s)?);
                Ok((lu.det.re, lu.det.re * lp.re))
            }
        }
    };
    let (mut lo, mut hi) = cell;
    let (glo, _) = g(lo)?;
    let (ghi, _) = g(hi)?;
    if glo == 0.0 {
        return Ok(Some(lo));
    }
    if ghi == 0.0 {
        return Ok(Some(hi));
    }
    if glo.signum() == ghi.signum() {
        return Ok(None);
    }
    let mut x = 0.5 * (lo + hi);
    for _ in 0..200 {
        let (gx, dg) = g(x)?;
        if gx == 0.0 {
            return Ok(Some(x));
        }
        if gx.signum() == glo.signum() {
            lo = x;
        } else {
            hi = x;
        }
        let newton = if dg != 0.0 { x - gx / dg } else { f64::NAN };
        let next = if newton > lo && newton < hi {
            newton
        } else {
            0.5 * (lo + hi)
        };
        if (next - x).abs() <= 2.0 * f64::EPSILON * x.abs().max(f64::MIN_POSITIVE)
            || hi - lo <= 2.0 * f64::EPSILON * x.abs().max(f64::MIN_POSITIVE)
        {
            return Ok(Some(next));
        }
        x = next;
    }
    Ok(Some(x))
}

/// One grid sample.
#[derive(Clone, Copy)]
struct GridPoint {
    p: f64,
    sigma: f64,
    root: Complex64,
}

/// Refines the boundary inside the cell `[a, b]` whose σ signs differ.
fn refine_boundary(fam: &Family, a: GridPoint, b: GridPoint) -> Result<Boundary> {
    let direction = if a.sigma < 0.0 {
        Direction::Destabilizing
    } else {
        Direction::Stabilizing
    };
    let (mut a, mut b) = (a, b);
    let mut found = None;
    for attempt in 0..2 {
        let unstable = if a.sigma >= 0.0 { a } else { b };
        let cell = (a.p, b.p);
        let guess = if a.sigma != b.sigma {
            (a.p + (b.p - a.p) * a.sigma / (a.sigma - b.sigma)).clamp(a.p, b.p)
        } else {
            0.5 * (a.p + b.p)
        };
        let w0 = unstable.root.im;
        let real = w0 <= 1e-7 * (1.0 + unstable.root.norm());
        if real && let Some(p) = real_crossing(fam, cell)? {
            found = Some((0.0, p));
            break;
        }
        if let Some(x) = newton_crossing(fam, w0.max(0.0), guess, cell)? {
            found = Some(x);
            break;
        }
        if attempt == 0 {
            // Bisect σ to isolate the first crossing, then retry from the narrowed cell.
            let target = b.p - a.p;
            while b.p - a.p > 1e-7 * target {
                let m = 0.5 * (a.p + b.p);
                let (sigma, root) = sigma_at(fam, m)?;
                let g = GridPoint { p: m, sigma, root };
                if (g.sigma < 0.0) == (a.sigma < 0.0) {
                    a = g;
                } else {
                    b = g;
                }
            }
        }
    }
    let (omega, value, refined) = match found {
        Some((w, p)) => (w, p, true),
        None => {
            let unstable = if a.sigma >= 0.0 { a } else { b };
            (unstable.root.im.abs(), 0.5 * (a.p + b.p), false)
        }
    };
    let eq = fam.equation(value)?;
    let s = Complex64::new(0.0, omega);
    let res = residual(&eq, s);
    let mut crossing_speed = f64::NAN;
    for nudge in [0.0, 1e-12, 1e-10] {
        if let Some((ls, lp)) = log_derivs(fam, omega + nudge * (1.0 + omega), value)? {
            crossing_speed = (-lp / ls).re;
            break;
        }
    }
    Ok(Boundary {
        value,
        omega,
        direction,
        crossing_speed,
        residual: res,
        refined,
    })
}

/// Grid, crossings and intervals of a family over `range`.
fn analyse(
    fam: &Family,
    parameter: Mismatch,
    nominal: f64,
    range: (f64, f64),
    points: usize,
) -> Result<ParameterRobustness> {
    let grid: Vec<f64> = (0..points)
        .map(|i| range.0 + (range.1 - range.0) * i as f64 / (points - 1) as f64)
        .collect();
    let samples: Vec<GridPoint> = grid
        .par_iter()
        .map(|&p| sigma_at(fam, p).map(|(sigma, root)| GridPoint { p, sigma, root }))
        .collect::<Result<_>>()?;
    let cells: Vec<usize> = (0..points - 1)
        .filter(|&i| (samples[i].sigma < 0.0) != (samples[i + 1].sigma < 0.0))
        .collect();
    let boundaries: Vec<Boundary> = cells
        .par_iter()
        .map(|&i| refine_boundary(fam, samples[i], samples[i + 1]))
        .collect::<Result<_>>()?;
    let mut intervals = Vec::new();
    let mut start = (samples[0].sigma < 0.0).then_some((range.0, None));
    for b in &boundaries {
        match b.direction {
            Direction::Destabilizing => {
                if let Some((lo, lo_omega)) = start.take() {
                    intervals.push(RobustInterval {
                        lo,
                        hi: Some(b.value),
                        lo_omega,
                        hi_omega: Some(b.omega),
                    });
                }
            }
            Direction::Stabilizing => start = Some((b.value, Some(b.omega))),
        }
    }
    if let Some((lo, lo_omega)) = start {
        intervals.push(RobustInterval {
            lo,
            hi: None,
            lo_omega,
            hi_omega: None,
        });
    }
    let mut curve: Vec<(f64, f64)> = samples.iter().map(|g| (g.p, g.sigma)).collect();
    curve.extend(boundaries.iter().map(|b| (b.value, 0.0)));
    curve.sort_by(|x, y| x.0.total_cmp(&y.0));
    let nominal_interval = intervals.iter().copied().find(|iv| iv.contains(nominal));
    Ok(ParameterRobustness {
        parameter,
        nominal,
        range,
        intervals,
        boundaries,
        nominal_interval,
        curve,
        unstable_beyond: None,
    })
}

fn check_points(points: usize) -> Result<()> {
    if !(3..=100_000).contains(&points) {
        return Err(Error::invalid(
            "points",
            format!("must be between 3 and 100000, got {points}"),
        ));
    }
    Ok(())
}

/// τ\* of the module docs: the loop is unstable for every τ ≥ τ\* (None if the true plant has
/// no unstable pole or the bound cannot be established).
fn unstable_tail(fam: &Family, lp: &Loop) -> Result<Option<f64>> {
    let Family::Delay { a0, a_tau, hat } = fam else {
        return Ok(None);
    };
    let (_, den) = true_plant(lp)?;
    let Some(pstar) = den
        .roots()?
        .into_iter()
        .filter(|z| z.re > 0.0)
        .max_by(|x, y| x.re.total_cmp(&y.re))
    else {
        return Ok(None);
    };
    // M(s) = sI − A0 − A_τ̂ e^(−sτ̂): the loop with the measurement path cut.
    let m_eq = DelayEquation::new(a0.clone(), hat.iter().cloned().collect())?;
    let d = m_eq.dim();
    if residual(&m_eq, pstar) > 1e-8 {
        return Ok(None); // p* is not a zero of det M: the argument does not apply
    }
    let at: Vec<Complex64> = (0..d * d)
        .map(|k| Complex64::new(a_tau[(k / d, k % d)], 0.0))
        .collect();
    let mut best: Option<f64> = None;
    for div in [2.0, 4.0, 8.0] {
        let r = pstar.re / div;
        let mut tstar = 0.0f64;
        let mut ok = true;
        for k in 0..720 {
            let th = 2.0 * std::f64::consts::PI * k as f64 / 720.0;
            let s = pstar + Complex64::from_polar(r, th);
            let Some(lu) = Lu::new(char_rows(&m_eq, s), d) else {
                ok = false;
                break;
            };
            let nrm = 1.5 * lu.solve_norm(&at);
            if !nrm.is_finite() {
                ok = false;
                break;
            }
            tstar = tstar.max(nrm.ln() / s.re);
        }
        if ok {
            best = Some(best.map_or(tstar, |b: f64| b.min(tstar)));
        }
    }
    Ok(best)
}

/// Robustness against the true delay τ (τ̂ and the model fixed): the exact stable set of τ in
/// `[0, τ_max]`, every boundary refined to near machine precision (module docs).
///
/// # Errors
/// [`Error::InvalidParameter`] for bad options; errors of [`Loop::assemble`] (a failed
/// design) and [`Error::Scenario`] for a nonlinear plant; [`Error::Numerical`]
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
                "tau_max",
                format!("must be a finite number > 0, got {t}"),
            ));
        }
        None => match tail {
            Some(t) => (1.02 * t).max(2.0 * tau_ref).max(1e-3),
            None => 10.0 * tau_ref.max(1.0),
        },
    };
    let mut r = analyse(&fam, Mismatch::Delay, tau_hat, (0.0, tau_max), opts.points)?;
    r.unstable_beyond = tail;
    Ok(r)
}

fn factor_range(opts: &RobustOptions) -> Result<(f64, f64)> {
    let (lo, hi) = opts.factor_range;
    if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && lo < hi) {
        return Err(Error::invalid(
            "factor_range",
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
    analyse(&fam, Mismatch::Pole, 1.0, range, opts.points).map(Some)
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
    analyse(&fam, Mismatch::Gain, 1.0, range, opts.points)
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
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn deflation_is_exact_for_known_factor() {
        let d = &Poly::new(vec![-1.1772, 1.0]) * &Poly::new(vec![29.26, 10.51, 1.0]);
        let (a, q) = unstable_real_pole(&d).unwrap().unwrap();
        assert!((a - 1.1772).abs() < 1e-13);
        assert!((q.coeff(0) - 29.26).abs() < 1e-12 && (q.coeff(1) - 10.51).abs() < 1e-12);
    }
}
