//! The verdict of a run: what the spectrum says (and of which system), what the trajectory
//! did, and whether they agree.
//!
//! The spectrum is exact only for a linear loop without output limits. For the nonlinear
//! reactor it is that of the **linearization**; with PID output limits, that of the loop
//! **without saturation**. In both cases the trajectory is read as well, with the test
//! stated in [`TrajectoryVerdict::test`]:
//! - **converged**: the last event settled (module [`crate::sim::stepinfo`]: inside ±2 % of
//!   the final value over the last quarter of its window, end drift below half the band);
//! - **diverging**: y is not finite, or its largest deviation over the last quarter of the
//!   run exceeds twice that over the third quarter and ten times the run's scale (the largest
//!   |y| over its first quarter, |r| and the final values);
//! - **saturated** for most of the run: the control sits at a limit in more than half the
//!   samples.
//!
//! They **disagree** when a stable spectrum meets a diverging trajectory, an unstable one a
//! converged trajectory, or when the spectrum is not the simulated system's (basis other
//! than exact) and the trajectory does not confirm it (stable but not converged). A stable
//! exact spectrum with a trajectory still settling at `t_end` agrees (the run is too short,
//! the settling figures say so).

use crate::sim::model::{Controller, Loop, PlantModel};
use crate::sim::run::Sample;
use crate::sim::stepinfo::StepInfo;

/// Of which system the spectrum is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SpectrumBasis {
    /// The simulated loop itself (linear, no limits).
    Exact,
    /// The nonlinear plant's linearization.
    Linearization,
    /// The linear loop without its output limits.
    WithoutSaturation,
    /// The linearization, without the output limits.
    LinearizationWithoutSaturation,
}

impl SpectrumBasis {
    /// The basis of a loop's spectrum.
    pub fn of(lp: &Loop) -> SpectrumBasis {
        let nonlinear = matches!(lp.plant, PlantModel::Cstr(_));
        match (nonlinear, limits(lp).is_some()) {
            (false, false) => SpectrumBasis::Exact,
            (true, false) => SpectrumBasis::Linearization,
            (false, true) => SpectrumBasis::WithoutSaturation,
            (true, true) => SpectrumBasis::LinearizationWithoutSaturation,
        }
    }

    /// How the text names the system.
    pub fn describe(self) -> &'static str {
        match self {
            SpectrumBasis::Exact => "the exact spectrum",
            SpectrumBasis::Linearization => "the spectrum of the linearization",
            SpectrumBasis::WithoutSaturation => "the spectrum of the loop without saturation",
            SpectrumBasis::LinearizationWithoutSaturation => {
                "the spectrum of the linearization without saturation"
            }
        }
    }
}

/// The PID output limits of a loop, if any.
pub fn limits(lp: &Loop) -> Option<(f64, f64)> {
    match &lp.controller {
        Controller::Pid(p) => p.limits,
        Controller::Predictor(p) => p.outer.and_then(|o| o.limits),
        Controller::Static { .. } => None,
    }
}

/// What the spectrum says.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct SpectrumVerdict {
    /// Spectral abscissa < 0.
    pub stable: bool,
    /// Of which system.
    pub basis: SpectrumBasis,
    /// The spectral abscissa.
    pub spectral_abscissa: f64,
}

/// What the trajectory did (module docs for the tests).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct TrajectoryVerdict {
    /// The last event settled.
    pub converged: bool,
    /// The deviation grows without bound (or y is not finite).
    pub diverging: bool,
    /// Fraction of the samples with the control at a limit (`None` without limits).
    pub saturated_fraction: Option<f64>,
    /// Largest |y| of the run.
    pub max_abs_y: f64,
    /// The tests applied, in words.
    pub test: String,
}

/// Spectrum and trajectory side by side.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Verdict {
    /// What the spectrum says.
    pub spectrum: SpectrumVerdict,
    /// What the trajectory did.
    pub trajectory: TrajectoryVerdict,
    /// False when they contradict each other (module docs).
    pub agree: bool,
}

/// The test string of [`TrajectoryVerdict::test`].
pub const TRAJECTORY_TEST: &str = "converged: the last event's y within ±2 % of its final value \
    over the last quarter of its window, end drift < 1 % of the scale; diverging: y not finite, \
    or max |y − y_f| over the last quarter > 2 × that over the third quarter and > 10 × the \
    run's scale; saturated: u at a limit in > 50 % of the samples";

impl Verdict {
    /// Joins the spectral abscissa of the loop (of `basis`) with its run.
    pub fn new(
        lp: &Loop,
        spectral_abscissa: f64,
        samples: &[Sample],
        events: &[StepInfo],
    ) -> Verdict {
        let basis = SpectrumBasis::of(lp);
        let stable = spectral_abscissa < 0.0;
        let converged = events.last().is_some_and(|e| e.settled);
        let diverging = diverging(samples, events);
        let saturated_fraction = limits(lp).map(|(lo, hi)| {
            let eps = 1e-9 * (1.0 + lo.abs().max(hi.abs()).min(f64::MAX));
            let at = samples
                .iter()
                .filter(|s| s.u <= lo + eps || s.u >= hi - eps)
                .count();
            at as f64 / samples.len().max(1) as f64
        });
        let max_abs_y = samples.iter().map(|s| s.y.abs()).fold(0.0, f64::max);
        let agree = !((stable && diverging)
            || (!stable && converged)
            || (basis != SpectrumBasis::Exact && stable && !converged));
        Verdict {
            spectrum: SpectrumVerdict {
                stable,
                basis,
                spectral_abscissa,
            },
            trajectory: TrajectoryVerdict {
                converged,
                diverging,
                saturated_fraction,
                max_abs_y,
                test: TRAJECTORY_TEST.to_string(),
            },
            agree,
        }
    }

    /// Saturated for most of the run.
    pub fn saturated(&self) -> bool {
        self.trajectory.saturated_fraction.is_some_and(|f| f > 0.5)
    }
}

fn diverging(s: &[Sample], events: &[StepInfo]) -> bool {
    if s.iter().any(|x| !x.y.is_finite()) {
        return true;
    }
    let (Some(first), Some(last)) = (s.first(), s.last()) else {
        return false;
    };
    let (t0, t1) = (first.t, last.t);
    let yf = events.last().map_or(0.0, |e| e.final_value);
    let dev_on = |a: f64, b: f64| {
        s.iter()
            .filter(|x| x.t >= a && x.t <= b)
            .map(|x| (x.y - yf).abs())
            .fold(0.0, f64::max)
    };
    let q = 0.25 * (t1 - t0);
    let scale = s
        .iter()
        .filter(|x| x.t <= t0 + q)
        .map(|x| x.y.abs())
        .chain(s.iter().map(|x| x.r.abs()))
        .chain(events.iter().map(|e| e.final_value.abs()))
        .fold(f64::MIN_POSITIVE, f64::max);
    let (a3, a4) = (dev_on(t0 + 2.0 * q, t0 + 3.0 * q), dev_on(t0 + 3.0 * q, t1));
    a4 > 2.0 * a3 && a4 > 10.0 * scale
}
