//! A design request validated and turned into the library's scenario (built in code, not from
//! TOML text).

use crate::engine::{LIVE_TOLERANCES, RESPONSE_SAMPLES, Rejection, parse_plant};
use crate::input::{ControllerInput, ControllerKind, DesignInput, MAX_HORIZON, MAX_MAGNITUDE};
use delaystab::lti::Plant;
use delaystab::sim::scenario::{
    ControllerKind as ScKind, ControllerSpec, InputKind, InputStep, PidSpec, PlantSpec, PoleSpec,
    ReferenceGain, Scenario, SimulationSpec,
};

type Res<T> = std::result::Result<T, Rejection>;

/// A validated design: the plant, the scenario, and the settings derived from it.
#[derive(Debug, Clone)]
pub struct Design {
    /// The nominal plant (its delay as typed).
    pub plant: Plant,
    /// The loop as a scenario (true delay, horizon, steps).
    pub scenario: Scenario,
    /// The controller as requested.
    pub controller: ControllerInput,
    /// True delay.
    pub tau: f64,
    /// Model delay τ̂ (predictor) or τ.
    pub tau_hat: f64,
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

/// Validates the request and builds the scenario (in code, not from TOML text).
///
/// # Errors
/// The first invalid parameter, with the library's message.
pub fn design(input: &DesignInput) -> Res<Design> {
    let plant = parse_plant(&input.plant)?;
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
    let (kind, poles, model_delay) = if c.kind.has_predictor() {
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
        let mut ps = Vec::with_capacity(c.poles.len());
        for p in &c.poles {
            let (re, im) = (finite("poles", p.re)?, finite("poles", p.im)?);
            ps.push(if im == 0.0 {
                PoleSpec::Real(re)
            } else {
                PoleSpec::Complex([re, im])
            });
        }
        let zs: Vec<_> = ps.iter().map(|p| p.to_complex()).collect();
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
        (ScKind::Predictor, ps, Some(tau_hat))
    } else if c.kind == ControllerKind::Pid {
        (ScKind::Pid, Vec::new(), None)
    } else {
        (ScKind::Static, Vec::new(), None)
    };
    let pid = if c.kind.has_pid() {
        let g = c
            .pid
            .ok_or_else(|| Rejection::invalid("pid", "give kp, ki and kd"))?;
        Some(PidSpec {
            kp: finite("pid", g.kp)?,
            ki: finite("pid", g.ki)?,
            kd: finite("pid", g.kd)?,
            filter: None,
            u_min: None,
            u_max: None,
        })
    } else {
        None
    };
    let transfer = plant
        .with_delay(0.0)
        .map_err(|e| Rejection::from_error("plant", e))?
        .to_string();
    let mut steps = vec![InputStep {
        kind: InputKind::Reference,
        at: 0.0,
        value: 1.0,
        input: None,
    }];
    if disturbance != 0.0 {
        steps.push(InputStep {
            kind: InputKind::Disturbance,
            at: 0.5 * horizon,
            value: disturbance,
            input: None,
        });
    }
    let scenario = Scenario {
        plant: PlantSpec {
            transfer: Some(transfer),
            model: None,
            delay: tau,
            initial_output: 0.0,
            cstr: Default::default(),
            steady_state: None,
        },
        controller: ControllerSpec {
            kind,
            gain: (kind != ScKind::Pid).then_some(gain),
            poles,
            model_delay,
            model_transfer: None,
            reference_gain: if kind == ScKind::Predictor {
                ReferenceGain::UnityDc
            } else {
                ReferenceGain::None
            },
            realization: None,
            pid,
        },
        input: steps,
        simulation: SimulationSpec {
            t_end: horizon,
            output_step: horizon / RESPONSE_SAMPLES as f64,
            rtol: LIVE_TOLERANCES.0,
            atol: LIVE_TOLERANCES.1,
        },
    };
    Ok(Design {
        plant,
        scenario,
        controller: c.clone(),
        tau,
        tau_hat,
    })
}
