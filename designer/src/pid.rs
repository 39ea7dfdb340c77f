//! The PID panels: the exact (ki, kd) region at the design's kp with the current point
//! (`design::pid_region`), and the "tune" button (`analysis::tune`). Numerics are the
//! library's; this file builds the library's loop values from the design and shapes the JSON.

use crate::engine::{Design, Rejection};
use crate::input::{ControllerKind, DesignInput};
use delaystab::Error;
use delaystab::analysis::tune::{
    ControllerKind as TuneKind, Objective, TuneOptions, Tuned, Tuning, tune as library_tune,
};
use delaystab::design::pid_region::{PidLoop, PidRegion, Plane, RegionOptions, Window, pid_region};
use delaystab::design::predictor::{PredictorController, ReferenceScaling};
use delaystab::sim::model::Controller;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

type Res<T> = std::result::Result<T, Rejection>;

/// The (ki, kd) region panel: the exact stabilising set at the design's kp and where the
/// current (ki, kd) lies in it.
#[derive(Debug, Clone, Serialize)]
pub struct PidRegionPanel {
    /// False when the library refuses the plane (e.g. a neutral loop); `message` says why.
    pub available: bool,
    /// Why the region is missing.
    pub message: Option<String>,
    /// The regions (the `pid-region --json` shape).
    pub region: Option<Arc<PidRegion>>,
    /// The current point `[ki, kd]`.
    pub point: [f64; 2],
    /// Right-half-plane roots of the region holding the point (`null` on a boundary or
    /// outside the window).
    pub point_rhp_roots: Option<usize>,
    /// The region holding the point is stable.
    pub point_stable: Option<bool>,
}

/// The predictor–controller of the design, as `design::pid_region` and `analysis::tune`
/// take it (`None` for loops without a predictor).
///
/// # Errors
/// The library's design errors.
pub fn predictor_controller(d: &Design) -> Result<Option<PredictorController>, Error> {
    let Controller::Predictor(p) = &d.lp.controller else {
        return Ok(None);
    };
    let plant = d.lp.linear_plant()?;
    let scaling = match p.reference_gain {
        delaystab::sim::model::ReferenceGain::None => ReferenceScaling::None,
        delaystab::sim::model::ReferenceGain::UnityDc => ReferenceScaling::UnityDc,
    };
    let pc = PredictorController::design(plant, p.realization, p.k, &p.poles, scaling)?;
    Ok(Some(pc.with_model_delay(p.model_delay)?))
}

/// The PID's loop: the true plant alone, or the design's predictor around it.
///
/// # Errors
/// The library's errors.
pub fn pid_loop(d: &Design) -> Result<PidLoop, Error> {
    let plant = d.lp.linear_plant()?;
    match predictor_controller(d)? {
        None => PidLoop::alone(plant),
        Some(pc) => PidLoop::around_predictor(plant, &pc),
    }
}

/// The cache key of a design's region: everything the (ki, kd) set depends on (not ki, kd).
pub fn region_key(d: &Design) -> String {
    let c = &d.controller;
    let kp = c.pid.map_or(0.0, |g| g.kp);
    let poles: Vec<String> = c
        .poles
        .iter()
        .map(|p| format!("{}:{}", p.re, p.im))
        .collect();
    format!(
        "{}|{}|{:?}|{}|{}|{}|{kp}",
        d.plant,
        d.tau,
        c.kind,
        c.gain,
        poles.join(","),
        d.tau_hat
    )
}

/// The exact (ki, kd) set at the design's kp (automatic window, widened to show the current
/// point).
///
/// # Errors
/// The library's errors.
pub fn compute_region(d: &Design) -> Result<PidRegion, Error> {
    let g = d
        .controller
        .pid
        .ok_or_else(|| Error::invalid_input("pid", "give kp, ki and kd"))?;
    let lp = pid_loop(d)?;
    let plane = Plane::KiKd { kp: g.kp };
    let set = pid_region(&lp, plane, &RegionOptions::default())?;
    let w = set.window;
    let inside = |x: f64, (a, b): (f64, f64)| x >= a && x <= b;
    if inside(g.ki, w.x) && inside(g.kd, w.y) {
        return Ok(set);
    }
    let grow = |x: f64, (a, b): (f64, f64)| {
        let pad = 0.1 * (b - a).max(x.abs()).max(1e-3);
        (a.min(x - pad), b.max(x + pad))
    };
    let window = Window::new(grow(g.ki, w.x), grow(g.kd, w.y))?;
    pid_region(
        &lp,
        plane,
        &RegionOptions {
            window: Some(window),
            ..RegionOptions::default()
        },
    )
}

/// The panel for a PID design (`None` for loops without a PID), from a region source (the
/// server caches regions per plant, predictor and kp).
///
/// # Errors
/// Input errors of the library; a refused plane is an unavailable panel, not an error.
pub fn region_panel(
    d: &Design,
    region: &dyn Fn(&Design) -> Result<Arc<PidRegion>, Error>,
) -> Res<Option<PidRegionPanel>> {
    let Some(g) = d.controller.pid.filter(|_| d.controller.kind.has_pid()) else {
        return Ok(None);
    };
    let point = [g.ki, g.kd];
    Ok(Some(match region(d) {
        Ok(set) => {
            let r = set.region_at(g.ki, g.kd);
            PidRegionPanel {
                available: true,
                message: None,
                point_rhp_roots: r.map(|r| r.rhp_roots),
                point_stable: r.map(|r| r.stable),
                region: Some(set),
                point,
            }
        }
        Err(e @ Error::Design(_)) => PidRegionPanel {
            available: false,
            message: Some(e.to_string()),
            region: None,
            point,
            point_rhp_roots: None,
            point_stable: None,
        },
        Err(e) => return Err(Rejection::from_error("pid", e)),
    }))
}

/// The "tune" request: the design and the objective chosen in the page.
#[derive(Debug, Clone, Deserialize, PartialEq, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TuneInput {
    /// The current design (its structure says what is tuned).
    pub design: DesignInput,
    /// `abscissa | ki-ms | delay-margin`.
    pub objective: String,
    /// Largest admissible Ms for `ki-ms` (default 1.4, as `delaystab tune`).
    #[serde(default)]
    pub ms: Option<f64>,
}

/// The tuned design: the library's answer with its certificate, and the page's new values.
#[derive(Debug, Clone, Serialize)]
pub struct TuneAnswer {
    /// Always true (the PID module is in the library).
    pub available: bool,
    /// Which controller was tuned (`p | pi | pid | predictor`).
    pub controller: TuneKind,
    /// The library's result (parameters, objective value, spectral abscissa, Ms, margins,
    /// step certificate).
    pub tuning: Tuning,
}

/// Tunes the design's controller for `objective` with `analysis::tune`: the static gain as
/// P, the predictor's k and poles, the PID alone or around the design's predictor.
///
/// # Errors
/// The library's errors (an objective that does not apply, nothing stabilises).
pub fn tune(d: &Design, objective: &str, ms: Option<f64>) -> Res<TuneAnswer> {
    let err = |e| Rejection::from_error("design", e);
    let objective = Objective::parse(objective, ms.unwrap_or(1.4))
        .map_err(|e| Rejection::from_error("objective", e))?;
    let plant = d.lp.linear_plant().map_err(err)?;
    let (controller, around) = match d.controller.kind {
        ControllerKind::Static => (TuneKind::P, None),
        ControllerKind::Predictor => (TuneKind::Predictor, None),
        ControllerKind::Pid => (TuneKind::Pid, None),
        ControllerKind::PidPredictor => (TuneKind::Pid, predictor_controller(d).map_err(err)?),
    };
    let opts = TuneOptions {
        around,
        step: false,
        ..TuneOptions::default()
    };
    let tuning = library_tune(plant, controller, objective, &opts).map_err(err)?;
    Ok(TuneAnswer {
        available: true,
        controller,
        tuning,
    })
}

/// The design with the tuned parameters applied (for tests: the loop the page shows next).
pub fn apply(input: &DesignInput, t: &Tuning) -> DesignInput {
    let mut i = input.clone();
    match &t.controller {
        Tuned::P { k } => i.controller.gain = *k,
        Tuned::Pid { kp, ki, kd } => {
            i.controller.pid = Some(crate::input::PidGains {
                kp: *kp,
                ki: *ki,
                kd: *kd,
            })
        }
        Tuned::Predictor { k, poles } => {
            i.controller.gain = *k;
            i.controller.poles = poles
                .iter()
                .map(|&re| crate::input::Pole { re, im: 0.0 })
                .collect();
        }
    }
    i
}
