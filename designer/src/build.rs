//! A design request validated and turned into the library's typed loop
//! ([`delaystab::sim::model::Loop`], built in code, not from TOML text).

use crate::engine::{LIVE_TOLERANCES, RESPONSE_SAMPLES, Rejection};
use crate::input::{ControllerInput, DesignInput, MAX_HORIZON, MAX_MAGNITUDE};
use delaystab::design::pid::Pid;
use delaystab::lti::Plant;
use delaystab::sim::model::{Controller, Input, Loop, Predictor, ReferenceGain, SimOptions};
use num_complex::Complex64;

type Res<T> = std::result::Result<T, Rejection>;

/// A validated design: the plant, the typed loop, and the settings derived from it.
#[derive(Debug, Clone)]
pub struct Design {
    /// The nominal plant (its delay as typed).
    pub plant: Plant,
    /// The loop (true delay, controller, steps, horizon).
    pub lp: Loop,
    /// The controller as requested.
    pub controller: ControllerInput,
    /// True delay.
    pub tau: f64,
    /// Model delay τ̂ (predictor) or τ.
    pub tau_hat: f64,
    /// The unit-gain Nyquist curve the page holds (its key).
    pub nyquist_key: Option<String>,
    /// The response grid the page holds (its key).
    pub grid_key: Option<String>,
}

fn finite(field: &str, x: f64) -> Res<f64> {
    if x.is_finite() && x.abs() <= MAX_MAGNITUDE {
        Ok(x)
    } else {
        Err(Rejection::invalid(
            field,
            format!("must be a finite number of magnitude ≤ {MAX_MAGNITUDE:e}, got {x}"),
        ))
    }
}

fn nonneg(field: &str, x: f64) -> Res<f64> {
    let x = finite(field, x)?;
    if x < 0.0 {
        return Err(Rejection::invalid(field, format!("must be ≥ 0, got {x}")));
    }
    Ok(x)
}

/// The default horizon: 20 time constants of the slowest pole, at least 20 delays.
pub(crate) fn default_horizon(plant: &Plant) -> Res<f64> {
    let poles = plant
        .poles()
        .map_err(|e| Rejection::from_error("plant", e))?;
    let slow = poles
        .iter()
        .map(|p| p.norm())
        .filter(|m| *m > 0.0)
        .fold(f64::INFINITY, f64::min);
    let h = if slow.is_finite() { 20.0 / slow } else { 20.0 };
    Ok(h.max(20.0 * plant.delay()).clamp(1e-3, MAX_HORIZON))
}

/// Validates the request and builds the loop (in code, not from TOML text).
///
/// # Errors
/// The first invalid parameter, with the library's message.
pub fn design(input: &DesignInput) -> Res<Design> {
    design_with(input, &crate::engine::Uncached)
}

/// [`design`] with the plant parsed through `cache` (the server's: parsed once per text).
///
/// # Errors
/// As [`design`].
pub fn design_with(input: &DesignInput, cache: &dyn crate::engine::GainSets) -> Res<Design> {
    let plant = cache.plant(&input.plant)?;
    let c = &input.controller;
    let tau = match input.delay {
        Some(t) => nonneg("delay", t)?,
        None => plant.delay(),
    };
    let gain = finite("gain", c.gain)?;
    let horizon = match input.horizon {
        Some(h) => {
            let h = finite("horizon", h)?;
            if !(h > 0.0 && h <= MAX_HORIZON) {
                return Err(Rejection::invalid(
                    "horizon",
                    format!("must lie in (0, {MAX_HORIZON}], got {h}"),
                ));
            }
            h
        }
        None => default_horizon(&plant)?,
    };
    let disturbance = finite("disturbance", input.disturbance.unwrap_or(0.0))?;
    let mut tau_hat = tau;
    let pid = if c.kind.has_pid() {
        let g = c
            .pid
            .ok_or_else(|| Rejection::invalid("pid", "give kp, ki and kd"))?;
        let (kp, ki, kd) = (
            finite("pid", g.kp)?,
            finite("pid", g.ki)?,
            finite("pid", g.kd)?,
        );
        Some(Pid::new(kp, ki, kd).map_err(|e| Rejection::from_error("pid", e))?)
    } else {
        None
    };
    let controller = if c.kind.has_predictor() {
        if c.poles.len() != plant.order() {
            return Err(Rejection::invalid(
                "poles",
                format!(
                    "give {} poles (the plant's order), got {}",
                    plant.order(),
                    c.poles.len()
                ),
            ));
        }
        let mut zs = Vec::with_capacity(c.poles.len());
        for p in &c.poles {
            zs.push(Complex64::new(
                finite("poles", p.re)?,
                finite("poles", p.im)?,
            ));
        }
        if !delaystab::sim::scenario::conjugate_closed(&zs) {
            return Err(Rejection::invalid(
                "poles",
                "not conjugate-closed: every complex pole needs its conjugate",
            ));
        }
        tau_hat = match c.model_delay {
            Some(t) => nonneg("model_delay", t)?,
            None => plant.delay(),
        };
        // The predictor alone gets unit DC gain; inside the PID it is the paper's
        // u = v − F x̂ (Fig. 7: the integral action sets the DC gain).
        let scaling = if pid.is_some() {
            ReferenceGain::None
        } else {
            ReferenceGain::UnityDc
        };
        let mut pr = Predictor::new(gain, &[], tau_hat)
            .with_poles(zs)
            .with_reference_gain(scaling);
        if let Some(pid) = pid {
            pr = pr.with_outer(pid);
        }
        Controller::Predictor(pr)
    } else if let Some(pid) = pid {
        Controller::Pid(pid)
    } else {
        Controller::Static { k: gain }
    };
    let true_plant = plant
        .with_delay(tau)
        .map_err(|e| Rejection::from_error("delay", e))?;
    let mut lp = Loop::new(true_plant, controller)
        .with_input(Input::reference(0.0, 1.0))
        .with_options(SimOptions {
            t_end: horizon,
            output_step: horizon / RESPONSE_SAMPLES as f64,
            rtol: LIVE_TOLERANCES.0,
            atol: LIVE_TOLERANCES.1,
        });
    if disturbance != 0.0 {
        lp = lp.with_input(Input::disturbance(0.5 * horizon, disturbance));
    }
    Ok(Design {
        plant,
        lp,
        controller: c.clone(),
        tau,
        tau_hat,
        nyquist_key: input.nyquist_key.clone(),
        grid_key: input.grid_key.clone(),
    })
}
