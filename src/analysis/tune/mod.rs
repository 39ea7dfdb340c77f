//! Tuning with guarantees, no Padé: optimise a P, PI, PID (alone or around the
//! predictor–controller) or the predictor–controller itself over its **exact** stabilising
//! set, and certify the result (spectral abscissa, Ms exact with the delay, gain/phase/delay
//! margins, step response).
//!
//! ## Method
//! - The search starts from points of the exact stable regions of
//!   [`crate::design::pid_region`] (PI: the (kp, ki) plane at kd = 0; PID: the (ki, kd) plane at
//!   several kp across the exact kp range; P: a kp grid), keeps the best by the objective, and
//!   refines it by Nelder–Mead with the objective set to +∞ outside the stable set (every
//!   evaluated point is checked by the spectral method), so the optimum is never worse than the
//!   best starting point.
//! - Objectives: `abscissa` minimises the spectral abscissa (fastest guaranteed decay);
//!   `ki-ms` maximises ki subject to `Ms ≤ ms_max` (MIGO, Åström–Hägglund), Ms computed on the
//!   delayed loop; `delay-margin` maximises the smallest extra delay that destabilises the loop.
//! - The predictor–controller: `abscissa` — the nominal spectrum is `eig(A − BF) ∪
//!   {roots of D + kN e^(−τs)}` (eq. (15)), so the optimum is k minimising the static loop's
//!   abscissa σ* (exact gain set, [`crate::stability::gains::best_gain`]) with F placing
//!   `1.05σ*·{1, 1.5, 2, …}` (distinct, just left of σ*); `delay-margin` — the largest true delay above τ (τ̂ = τ fixed)
//!   tolerated, over a grid of k in the exact gain set and pole scales `c·{−1, −3, −5, …}`.
//!
//! ## References
//! - K. J. Åström, T. Hägglund, *Advanced PID Control*, ISA, 2006, §7 (MIGO: max ki s.t. Ms).
//! - J. A. Nelder, R. Mead, "A simplex method for function minimization", *Computer Journal*
//!   7 (1965) 308–313.
//! - W. Michiels, S.-I. Niculescu, *Stability and Stabilization of Time-Delay Systems*, SIAM,
//!   2007, ch. 9 (minimising the spectral abscissa of delay systems).

mod freq;
mod search;

use crate::design::pid_region::{PidLoop, Plane, RegionOptions, Structure, kp_range, pid_region};
use crate::design::predictor::{PredictorController, ReferenceScaling};
use crate::error::Param;
use crate::error::{DesignError, Error, Result};
use crate::freq::margins::Margins;
use crate::lti::Plant;
use crate::lti::ss::{Realization, StateSpace};
use num_complex::Complex64;
use std::str::FromStr;

/// Which controller to tune.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ControllerKind {
    /// Proportional.
    P,
    /// Proportional–integral.
    Pi,
    /// Proportional–integral–derivative.
    Pid,
    /// The predictor–controller's k and placed poles.
    Predictor,
}

impl FromStr for ControllerKind {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "p" => Ok(ControllerKind::P),
            "pi" => Ok(ControllerKind::Pi),
            "pid" => Ok(ControllerKind::Pid),
            "predictor" => Ok(ControllerKind::Predictor),
            o => Err(Error::invalid(
                Param::Controller,
                format!("`{o}`: expected p|pi|pid|predictor"),
            )),
        }
    }
}

/// What to optimise.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub enum Objective {
    /// Minimum spectral abscissa.
    Abscissa,
    /// Maximum ki subject to `Ms ≤ ms_max`.
    KiMs(f64),
    /// Maximum delay margin (for the predictor: largest true delay tolerated).
    DelayMargin,
}

impl Objective {
    /// Parses `abscissa | ki-ms | delay-margin` (`ms_max` for `ki-ms`, must be > 1).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for another name or `ms_max ≤ 1`.
    pub fn parse(s: &str, ms_max: f64) -> Result<Objective> {
        match s {
            "abscissa" => Ok(Objective::Abscissa),
            "ki-ms" if ms_max.is_finite() && ms_max > 1.0 => Ok(Objective::KiMs(ms_max)),
            "ki-ms" => Err(Error::invalid(
                Param::Ms,
                format!("must be > 1, got {ms_max}"),
            )),
            "delay-margin" => Ok(Objective::DelayMargin),
            o => Err(Error::invalid(
                Param::Objective,
                format!("`{o}`: expected abscissa|ki-ms|delay-margin"),
            )),
        }
    }

    /// The CLI name.
    pub fn name(&self) -> &'static str {
        match self {
            Objective::Abscissa => "abscissa",
            Objective::KiMs(_) => "ki-ms",
            Objective::DelayMargin => "delay-margin",
        }
    }
}

/// The tuned parameters.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[serde(untagged)]
pub enum Tuned {
    /// P: `{"k": …}`.
    P {
        /// Gain.
        k: f64,
    },
    /// PI/PID: `{"kp": …, "ki": …, "kd": …}`.
    Pid {
        /// Proportional gain.
        kp: f64,
        /// Integral gain.
        ki: f64,
        /// Derivative gain.
        kd: f64,
    },
    /// Predictor: `{"k": …, "poles": […]}` (real poles).
    Predictor {
        /// Injection gain.
        k: f64,
        /// Placed poles of F.
        poles: Vec<f64>,
    },
}

/// Step-response summary of the certificate (reference step at t = 0).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct StepCertificate {
    /// Simulated horizon.
    pub t_end: f64,
    /// Peak output.
    pub peak: f64,
    /// The final value measured against: the loop's equilibrium (never y(t_end)), see
    /// [`crate::sim::stepinfo`].
    pub final_value: f64,
    /// Where the final value comes from.
    pub final_value_basis: Option<crate::sim::stepinfo::FinalValueBasis>,
    /// In the ±2 % band around the final value from the last entry to `t_end`.
    pub settled: bool,
    /// 2 % settling time (last entry into the band), `None` unless settled.
    pub settling_time: Option<f64>,
    /// `(t, y, u)` samples.
    #[serde(skip)]
    pub samples: Vec<(f64, f64, f64)>,
}

/// A tuned controller with its certificate.
fn ser_snake<S: serde::Serializer>(name: &&'static str, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(&name.replace('-', "_"))
}

#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Tuning {
    /// The parameters.
    pub controller: Tuned,
    /// The objective's name as the command line takes it (`ki-ms`); JSON snake_case
    /// (`"ki_ms"`, docs/json.md).
    #[serde(serialize_with = "ser_snake")]
    pub objective: &'static str,
    /// The objective's value at the optimum (abscissa, ki, or delay margin).
    pub value: f64,
    /// Spectral abscissa of the closed loop (spectral method).
    pub spectral_abscissa: f64,
    /// Margins of the tuned loop exactly as `margins --json` gives them (Ms, Mt and the disk
    /// margin inside; for the predictor: of its k-loop `1 + kG e^(−τs)`).
    pub margins: Margins,
    /// False when the objective's optimum lies on the boundary of the stabilising set (a
    /// supremum approached by barely stable loops, never attained): the result is then the
    /// last stable point, not an optimum, and `warnings` says how to bound the search.
    pub attained: bool,
    /// Ms above [`FRAGILE_MS`] or a gain-margin factor within [`FRAGILE_GAIN`] of 1.
    pub fragile: bool,
    /// What the first line of a report must say (not attained, fragile), with the
    /// robustness-constrained alternative.
    pub warnings: Vec<String>,
    /// The largest true delay tolerated with the model delay fixed (predictor only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub delay_tolerated: Option<f64>,
    /// Step response.
    pub step: StepCertificate,
}

/// A tuning with Ms above this is fragile.
pub const FRAGILE_MS: f64 = 2.5;
/// A tuning whose gain-margin factor lies within this fraction of 1 is fragile.
pub const FRAGILE_GAIN: f64 = 0.1;
/// The optimum counts as on the stability boundary when its spectral abscissa is above
/// `−BOUNDARY_ABSCISSA·ρ` (ρ = max(1/τ, largest pole modulus)).
pub const BOUNDARY_ABSCISSA: f64 = 1e-4;

/// Options of [`tune`].
#[derive(Debug, Clone, PartialEq)]
pub struct TuneOptions {
    /// Derivative filter `N` for the PID (`None`: ideal derivative).
    pub filter_n: Option<f64>,
    /// PI/PID around this predictor–controller instead of alone.
    pub around: Option<PredictorController>,
    /// Simulate the step response (on by default).
    pub step: bool,
}

impl Default for TuneOptions {
    fn default() -> Self {
        TuneOptions {
            filter_n: None,
            around: None,
            step: true,
        }
    }
}

/// Tunes `controller` for `objective` over the exact stabilising set (module docs).
///
/// # Errors
/// [`Error::InvalidParameter`] for an objective that does not apply (`ki-ms` without integral
/// action); [`Error::Design`] when nothing stabilises or the loop is neutral; errors of the
/// region computation and the spectral method.
///
/// # Example
/// ```
/// use delaystab::{analysis::tune::*, lti::Plant};
/// let p = Plant::first_order(1.0, 1.0, 0.2).unwrap();
/// let t = tune(&p, ControllerKind::Pi, Objective::Abscissa, &TuneOptions { step: false, ..Default::default() }).unwrap();
/// assert!(t.spectral_abscissa < 0.0);
/// ```
pub fn tune(
    plant: &Plant,
    controller: ControllerKind,
    objective: Objective,
    opts: &TuneOptions,
) -> Result<Tuning> {
    if controller == ControllerKind::Predictor {
        return tune_predictor(plant, objective, opts);
    }
    if matches!(objective, Objective::KiMs(_)) && controller == ControllerKind::P {
        return Err(Error::invalid(
            Param::Objective,
            "ki-ms maximises the integral gain: it needs a PI or PID controller",
        ));
    }
    let mut lp = match &opts.around {
        None => PidLoop::alone(plant)?,
        Some(pc) => PidLoop::around_predictor(plant, pc)?,
    };
    if let (Some(n), ControllerKind::Pid) = (opts.filter_n, controller) {
        lp = lp.with_filter(n)?;
    }
    if controller == ControllerKind::Pid && lp.neutral_with_derivative() {
        return Err(DesignError::NeutralPidLoop.into());
    }
    let cost = |g: &[f64]| -> f64 { cost_of(&lp, controller, objective, g) };
    let mut starts = starting_points(&lp, controller)?;
    if let Objective::KiMs(ms_max) = objective {
        // Phase 1: a feasible point, by minimising Ms over the stable set from the best
        // starting points.
        let ms_cost = |g: &[f64]| ms_of(&lp, controller, g);
        let mut scored: Vec<(f64, Vec<f64>)> =
            starts.iter().map(|g| (ms_cost(g), g.clone())).collect();
        scored.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut feasible: Vec<Vec<f64>> = scored
            .iter()
            .filter(|s| s.0.is_finite() && s.0 <= ms_max)
            .filter(|s| {
                let (kp, ki, kd) = gains_of(controller, &s.1);
                freq::ms_within(&lp, kp, ki, kd, ms_max).unwrap_or(false)
            })
            .map(|s| s.1.clone())
            .collect();
        if feasible.is_empty() {
            let (x, _) = search::nelder_mead(
                &|g: &[f64]| ms_of(&lp, controller, g),
                &scored[0].1,
                0.05,
                300,
            );
            let (kp, ki, kd) = gains_of(controller, &x);
            if !freq::ms_within(&lp, kp, ki, kd, ms_max).unwrap_or(false) {
                let m = freq::max_sensitivity(&lp, kp, ki, kd).unwrap_or(f64::INFINITY);
                return Err(DesignError::SensitivityBoundUnreachable {
                    ms_max,
                    smallest: m,
                }
                .into());
            }
            feasible.push(x);
        }
        starts = feasible;
    }
    let mut best: Option<(f64, Vec<f64>)> = None;
    let mut scored: Vec<(f64, Vec<f64>)> = starts.into_iter().map(|g| (cost(&g), g)).collect();
    scored.sort_by(|a, b| a.0.total_cmp(&b.0));
    for (c, g) in scored.iter().take(2) {
        if !c.is_finite() {
            continue;
        }
        let (x, fx) = search::nelder_mead(&cost, g, 0.05, 200);
        if best.as_ref().is_none_or(|b| fx < b.0) {
            best = Some((fx, x));
        }
    }
    let Some((fx, g)) = best.filter(|b| b.0.is_finite()) else {
        return Err(DesignError::ConstraintInfeasible.into());
    };
    let (kp, ki, kd) = gains_of(controller, &g);
    certify_pid(&lp, controller, objective, (kp, ki, kd), fx, opts)
}

fn gains_of(c: ControllerKind, g: &[f64]) -> (f64, f64, f64) {
    match c {
        ControllerKind::P => (g[0], 0.0, 0.0),
        ControllerKind::Pi => (g[0], g[1], 0.0),
        _ => (g[0], g[1], g[2]),
    }
}

/// Ms of a stable point sampled for the search's ranking (decisions are certified by
/// `freq::ms_within`), +∞ when unstable.
fn ms_of(lp: &PidLoop, c: ControllerKind, g: &[f64]) -> f64 {
    let (kp, ki, kd) = gains_of(c, g);
    if cost_of(lp, c, Objective::Abscissa, g).is_finite() {
        freq::ms_estimate(lp, kp, ki, kd).unwrap_or(f64::INFINITY)
    } else {
        f64::INFINITY
    }
}

/// The objective to minimise; +∞ outside the stable set or the constraint.
fn cost_of(lp: &PidLoop, c: ControllerKind, obj: Objective, g: &[f64]) -> f64 {
    let (kp, ki, kd) = gains_of(c, g);
    if c != ControllerKind::P && ki <= 0.0 {
        return f64::INFINITY;
    }
    if lp.filter_n().is_some() && kd != 0.0 && kp <= 0.0 {
        return f64::INFINITY;
    }
    let Ok((n, sa)) = lp.spectral_count(kp, ki, kd) else {
        return f64::INFINITY;
    };
    if n > 0 || sa >= 0.0 {
        return f64::INFINITY;
    }
    match obj {
        Objective::Abscissa => sa,
        Objective::KiMs(ms_max) => {
            // Sampled during the search; the optimum's Ms is certified in `certify_pid`.
            if freq::ms_estimate(lp, kp, ki, kd).is_ok_and(|m| m <= ms_max) {
                -ki
            } else {
                f64::INFINITY
            }
        }
        Objective::DelayMargin => match freq::margins(lp, kp, ki, kd)
            .ok()
            .and_then(|m| m.delay_margin)
            .and_then(|d| d.delay)
        {
            Some(d) => -d,
            None => f64::INFINITY,
        },
    }
}

/// Points inside the exact stable regions (module docs).
fn starting_points(lp: &PidLoop, c: ControllerKind) -> Result<Vec<Vec<f64>>> {
    let opts = RegionOptions {
        slabs: 60,
        ..RegionOptions::default()
    };
    let mut out = Vec::new();
    match c {
        ControllerKind::P | ControllerKind::Pi => {
            let set = pid_region(lp, Plane::KpKi { kd: 0.0 }, &opts)?;
            let w = set.window;
            for i in 0..24 {
                for j in 0..24 {
                    let x = w.x.0 + (w.x.1 - w.x.0) * (i as f64 + 0.5) / 24.0;
                    let y = w.y.0 + (w.y.1 - w.y.0) * (j as f64 + 0.5) / 24.0;
                    if set.region_at(x, y).is_some_and(|r| r.stable) {
                        out.push(if c == ControllerKind::P {
                            vec![x]
                        } else {
                            vec![x, y]
                        });
                    }
                }
            }
            if c == ControllerKind::P {
                out.sort_by(|a, b| a[0].total_cmp(&b[0]));
                out.dedup();
            }
        }
        _ => {
            let Some((lo, hi)) = kp_range(lp, Plane::KiKd { kp: 0.0 })? else {
                return Err(DesignError::EmptyStabilizingSet { no_kp: true }.into());
            };
            for i in 0..6 {
                let kp = lo + (hi - lo) * (i as f64 + 0.5) / 6.0;
                let set = pid_region(lp, Plane::KiKd { kp }, &opts)?;
                let w = set.window;
                for a in 0..10 {
                    for b in 0..10 {
                        let x = w.x.0 + (w.x.1 - w.x.0) * (a as f64 + 0.5) / 10.0;
                        let y = w.y.0 + (w.y.1 - w.y.0) * (b as f64 + 0.5) / 10.0;
                        if set.region_at(x, y).is_some_and(|r| r.stable) {
                            out.push(vec![kp, x, y]);
                        }
                    }
                }
            }
        }
    }
    if out.is_empty() {
        return Err(DesignError::EmptyStabilizingSet { no_kp: false }.into());
    }
    Ok(out)
}

fn certify_pid(
    lp: &PidLoop,
    c: ControllerKind,
    obj: Objective,
    (kp, ki, kd): (f64, f64, f64),
    fx: f64,
    opts: &TuneOptions,
) -> Result<Tuning> {
    let (_, sa) = lp.spectral_count(kp, ki, kd)?;
    let margins = freq::margins(lp, kp, ki, kd)?;
    let mut violated = None;
    if let (Objective::KiMs(ms_max), Some(ms)) = (obj, margins.ms)
        && ms.value > ms_max
    {
        violated = Some((ms_max, ms));
    }
    let value = match obj {
        Objective::Abscissa => fx,
        _ => -fx,
    };
    let controller = match c {
        ControllerKind::P => Tuned::P { k: kp },
        _ => Tuned::Pid { kp, ki, kd },
    };
    let step = if opts.step {
        step_certificate(lp.plant(), lp.structure(), &controller, lp.filter_n(), sa)?
    } else {
        empty_step()
    };
    let mut t = judged(
        Tuning::unjudged(controller, obj, value, sa, margins, None, step),
        lp.plant(),
        obj,
    );
    if let Some((ms_max, ms)) = violated {
        t.warnings.insert(
            0,
            format!(
                "the certified Ms of the result, {:.6} (bound {:.6}), exceeds the constraint \
                 Ms ≤ {ms_max}: the search's sampled Ms missed a peak",
                ms.value, ms.upper_bound
            ),
        );
    }
    Ok(t)
}

impl Tuning {
    /// A result before [`judged`] sets `attained`, `fragile` and the warnings.
    fn unjudged(
        controller: Tuned,
        obj: Objective,
        value: f64,
        spectral_abscissa: f64,
        margins: Margins,
        delay_tolerated: Option<f64>,
        step: StepCertificate,
    ) -> Tuning {
        Tuning {
            controller,
            objective: obj.name(),
            value,
            spectral_abscissa,
            margins,
            attained: true,
            fragile: false,
            warnings: Vec::new(),
            delay_tolerated,
            step,
        }
    }
}

/// Sets `attained`, `fragile` and the warnings (see [`Tuning`]).
fn judged(mut t: Tuning, plant: &Plant, obj: Objective) -> Tuning {
    let rho = plant
        .poles()
        .unwrap_or_default()
        .iter()
        .map(|p| p.norm())
        .fold(
            if plant.delay() > 0.0 {
                1.0 / plant.delay()
            } else {
                0.0
            },
            f64::max,
        )
        .max(1e-3);
    let ms = t.margins.ms.map(|p| p.value);
    if obj != Objective::Abscissa && t.spectral_abscissa > -BOUNDARY_ABSCISSA * rho {
        t.attained = false;
        t.warnings.push(format!(
            "the {} objective has no optimum inside the stabilising set: it improves toward \
             the boundary, where the loop is barely stable (spectral abscissa {:.3e}, Ms {}); \
             this is the last stable point found, not an optimum — bound the robustness \
             instead: --objective ki-ms --ms 2",
            obj.name(),
            t.spectral_abscissa,
            ms.map_or("unknown".into(), |m| format!("{m:.4}"))
        ));
    }
    let gm = t.margins.gain_margin.as_ref();
    let near_one = gm.is_some_and(|g| {
        g.lower_factor.is_some_and(|l| l > 1.0 - FRAGILE_GAIN)
            || g.upper_factor.is_some_and(|u| u < 1.0 + FRAGILE_GAIN)
    });
    if ms.is_some_and(|m| m > FRAGILE_MS) || near_one {
        t.fragile = true;
        let f = |x: Option<f64>| x.map_or("∞".into(), |v| format!("{v:.4}"));
        t.warnings.push(format!(
            "fragile: Ms = {}, gain factors ({}, {}) — a small change in the plant destabilises \
             it; the robustness-constrained alternative: --objective ki-ms --ms 1.6",
            ms.map_or("unknown".into(), |m| format!("{m:.4}")),
            f(gm.and_then(|g| g.lower_factor)),
            f(gm.and_then(|g| g.upper_factor))
        ));
    }
    t
}

fn empty_step() -> StepCertificate {
    StepCertificate {
        t_end: 0.0,
        peak: f64::NAN,
        final_value: f64::NAN,
        final_value_basis: None,
        settled: false,
        settling_time: None,
        samples: vec![],
    }
}

/// Real poles `sigma·{1, 1.5, 2, …}` for an order-n model.
fn scaled_poles(n: usize, sigma: f64) -> Vec<f64> {
    (0..n).map(|i| sigma * (1.0 + 0.5 * i as f64)).collect()
}

fn predictor(plant: &Plant, k: f64, poles: &[f64]) -> Result<PredictorController> {
    let pc: Vec<Complex64> = poles.iter().map(|&p| Complex64::new(p, 0.0)).collect();
    PredictorController::design(
        plant,
        Realization::Controllable,
        k,
        &pc,
        ReferenceScaling::UnityDc,
    )
}

/// Spectral abscissa of the predictor scheme with the true delay `tau`.
fn predictor_abscissa(pc: &PredictorController, ss: &StateSpace, tau: f64) -> Result<f64> {
    Ok(pc.spectrum(ss, tau, 2)?.rightmost.spectral_abscissa)
}

/// The largest true delay above τ keeping the scheme stable (τ̂ = τ fixed): a scan in steps of
/// τ/8 up to 4τ + 1, then bisection to `10⁻⁶τ` (spectral method at each delay). NaN when the
/// nominal scheme is unstable, ∞ when still stable at 4τ + 1.
///
/// # Errors
/// Realisation errors.
pub fn delay_tolerated(pc: &PredictorController, plant: &Plant) -> Result<f64> {
    let ss = StateSpace::from_plant(plant, Realization::Controllable)?;
    let tau = plant.delay();
    let step = (tau / 8.0).max(1e-3);
    let stable = |t: f64| {
        predictor_abscissa(pc, &ss, t)
            .map(|a| a < 0.0)
            .unwrap_or(false)
    };
    if !stable(tau) {
        return Ok(f64::NAN);
    }
    let mut good = tau;
    let t_max = 4.0 * tau + 1.0;
    while good < t_max {
        let t = good + step;
        if !stable(t) {
            let mut bad = t;
            while bad - good > 1e-6 * tau.max(1e-3) {
                let m = 0.5 * (good + bad);
                if stable(m) {
                    good = m;
                } else {
                    bad = m;
                }
            }
            return Ok(good);
        }
        good = t;
    }
    Ok(f64::INFINITY)
}

fn tune_predictor(plant: &Plant, obj: Objective, opts: &TuneOptions) -> Result<Tuning> {
    let gs = crate::stability::gains::stabilizing_gains(plant)?;
    let n = plant.order();
    let (k, poles, value) = match obj {
        Objective::KiMs(_) => {
            return Err(Error::invalid(
                Param::Objective,
                "ki-ms applies to pi and pid; the predictor is tuned by abscissa or delay-margin",
            ));
        }
        Objective::Abscissa => {
            let Some(b) = crate::stability::gains::best_gain(plant, &gs)? else {
                return Err(DesignError::ErrorDynamicsUnstabilizable.into());
            };
            (
                b.k,
                scaled_poles(n, 1.05 * b.spectral_abscissa),
                b.spectral_abscissa,
            )
        }
        Objective::DelayMargin => {
            let mut best: Option<(f64, f64, f64)> = None;
            for iv in &gs.intervals {
                let (Some(lo), Some(hi)) = (iv.lo, iv.hi) else {
                    continue;
                };
                for i in 0..6 {
                    let k = lo + (hi - lo) * (i as f64 + 0.5) / 6.0;
                    for c in [0.5, 1.0, 2.0] {
                        let pc = predictor(plant, k, &scaled_poles(n, -c))?;
                        let d = delay_tolerated(&pc, plant)?;
                        if d.is_finite() && best.is_none_or(|b| d > b.0) {
                            best = Some((d, k, c));
                        }
                    }
                }
            }
            let Some((d, k, c)) = best else {
                return Err(DesignError::NoBoundedGainInterval.into());
            };
            (k, scaled_poles(n, -c), d)
        }
    };
    let pc = predictor(plant, k, &poles)?;
    let ss = StateSpace::from_plant(plant, Realization::Controllable)?;
    let sa = predictor_abscissa(&pc, &ss, plant.delay())?;
    let margins = crate::freq::margins::margins(plant, k)?;
    let tol = delay_tolerated(&pc, plant)?;
    let controller = Tuned::Predictor { k, poles };
    let step = if opts.step {
        step_certificate(plant, &Structure::Alone, &controller, None, sa)?
    } else {
        empty_step()
    };
    Ok(judged(
        Tuning::unjudged(controller, obj, value, sa, margins, Some(tol), step),
        plant,
        obj,
    ))
}

/// Step-response certificate: horizon `8/|σ|` clamped to [10, 200].
fn step_certificate(
    plant: &Plant,
    structure: &Structure,
    c: &Tuned,
    filter_n: Option<f64>,
    sigma: f64,
) -> Result<StepCertificate> {
    let t_end = (8.0 / sigma.abs()).clamp(10.0, 200.0);
    let run = step_run(plant, structure, c, filter_n, t_end)?;
    let samples: Vec<(f64, f64, f64)> = run.samples.iter().map(|s| (s.t, s.y, s.u)).collect();
    let peak = samples
        .iter()
        .map(|s| s.1)
        .fold(f64::NEG_INFINITY, f64::max);
    let info = run.summary.events.first();
    let settled = info.is_some_and(|e| e.settled) && sigma < 0.0;
    Ok(StepCertificate {
        t_end,
        peak,
        final_value: info.map_or(f64::NAN, |e| e.final_value),
        final_value_basis: info.map(|e| e.final_value_basis),
        settled,
        settling_time: info.and_then(|e| e.settling_time).filter(|_| settled),
        samples,
    })
}

/// The ONE place the simulator is called: a unit reference step at t = 0 of the typed loop
/// ([`crate::sim::model::Loop`]), `(t, y, u)` samples.
///
/// # Errors
/// Invalid gains (typed errors of [`Pid`](crate::design::pid::Pid) and the loop's
/// validation) and integrator failures.
pub fn step_response(
    plant: &Plant,
    structure: &Structure,
    c: &Tuned,
    filter_n: Option<f64>,
    t_end: f64,
) -> Result<Vec<(f64, f64, f64)>> {
    let res = step_run(plant, structure, c, filter_n, t_end)?;
    Ok(res.samples.iter().map(|s| (s.t, s.y, s.u)).collect())
}

/// The simulated unit reference step of [`step_response`], with its figures of merit.
fn step_run(
    plant: &Plant,
    structure: &Structure,
    c: &Tuned,
    filter_n: Option<f64>,
    t_end: f64,
) -> Result<crate::sim::run::SimulationResult> {
    use crate::sim::model::{Controller, Input, Loop, Predictor, ReferenceGain, SimOptions};
    let pid = |kp: f64, ki: f64, kd: f64| -> Result<crate::design::pid::Pid> {
        let p = crate::design::pid::Pid::new(kp, ki, kd)?;
        match filter_n {
            Some(n) if kd != 0.0 => p.with_filter(n),
            _ => Ok(p),
        }
    };
    let controller: Controller = match (c, structure) {
        (Tuned::Predictor { k, poles }, _) => Predictor::new(*k, poles, plant.delay())
            .with_reference_gain(ReferenceGain::UnityDc)
            .into(),
        (Tuned::P { k }, Structure::Alone) => Controller::Pid(pid(*k, 0.0, 0.0)?),
        (Tuned::Pid { kp, ki, kd }, Structure::Alone) => Controller::Pid(pid(*kp, *ki, *kd)?),
        (Tuned::P { k }, Structure::AroundPredictor(pc)) => around(pc, pid(*k, 0.0, 0.0)?)?,
        (Tuned::Pid { kp, ki, kd }, Structure::AroundPredictor(pc)) => {
            around(pc, pid(*kp, *ki, *kd)?)?
        }
    };
    fn around(
        pc: &crate::design::predictor::PredictorController,
        outer: crate::design::pid::Pid,
    ) -> Result<Controller> {
        let eig =
            crate::lti::ss::eigenvalues(&crate::design::place::closed_loop_matrix(&pc.ss, &pc.f))?;
        Ok(Predictor::new(pc.k, &[], pc.model_delay)
            .with_poles(eig)
            .with_reference_gain(if pc.reference_gain == 1.0 {
                ReferenceGain::None
            } else {
                ReferenceGain::UnityDc
            })
            .with_outer(outer)
            .into())
    }
    let lp = Loop::new(plant.clone(), controller)
        .with_input(Input::reference(0.0, 1.0))
        .with_options({
            let mut o = SimOptions::until(t_end).with_output_step(t_end / 500.0);
            o.rtol = 1e-8;
            o.atol = 1e-11;
            o
        });
    lp.simulate()
}
