//! The meaning checks of a scenario that TOML's shape cannot express (negative delays,
//! `t_end ≤ 0`, poles that are not conjugate-closed, keys of another controller type, ...).

use super::{ControllerKind, InputKind, Scenario, conjugate_closed, plant_form};
use crate::error::{Error, Result};
use crate::models::cstr::CstrInput;

impl Scenario {
    /// The meaning checks that TOML's shape cannot express.
    pub(super) fn validate(&self) -> Result<()> {
        let nonneg = |key: &str, x: f64| -> Result<()> {
            if !x.is_finite() || x < 0.0 {
                Err(Error::scenario(
                    key,
                    format!("must be a finite number ≥ 0, got {x}"),
                ))
            } else {
                Ok(())
            }
        };
        let positive = |key: &str, x: f64| -> Result<()> {
            if !x.is_finite() || x <= 0.0 {
                Err(Error::scenario(
                    key,
                    format!("must be a finite number > 0, got {x}"),
                ))
            } else {
                Ok(())
            }
        };
        let p = &self.plant;
        plant_form::check(p)?;
        if p.model.is_none() && !p.cstr.is_empty() {
            return Err(Error::scenario(
                "plant.cstr",
                "only allowed with model = \"cstr\"",
            ));
        }
        nonneg("plant.delay", p.delay)?;
        if !p.initial_output.is_finite() {
            return Err(Error::scenario("plant.initial_output", "must be finite"));
        }
        if p.model.is_none() && p.steady_state.is_some() {
            return Err(Error::scenario(
                "plant.steady_state",
                "only allowed with model = \"cstr\"",
            ));
        }
        if p.model.is_some() && p.initial_output != 0.0 {
            return Err(Error::scenario(
                "plant.initial_output",
                "not supported with model = \"cstr\" (the reactor starts at its steady state)",
            ));
        }
        let c = &self.controller;
        if let Some(k) = c.gain
            && !k.is_finite()
        {
            return Err(Error::scenario("controller.gain", "must be finite"));
        }
        if let Some(t) = c.model_delay {
            nonneg("controller.model_delay", t)?;
        }
        match c.kind {
            ControllerKind::Static | ControllerKind::Predictor if c.gain.is_none() => {
                return Err(Error::scenario(
                    "controller.gain",
                    "missing: required for this controller type",
                ));
            }
            ControllerKind::Pid if c.pid.is_none() => {
                return Err(Error::scenario(
                    "controller.pid",
                    "missing: type = \"pid\" needs [controller.pid]",
                ));
            }
            _ => {}
        }
        if c.kind == ControllerKind::Predictor {
            if c.poles.is_empty() {
                return Err(Error::scenario(
                    "controller.poles",
                    "missing: the predictor needs the closed-loop poles",
                ));
            }
            let poles: Vec<_> = c.poles.iter().map(|p| p.to_complex()).collect();
            if poles.iter().any(|z| !z.re.is_finite() || !z.im.is_finite()) {
                return Err(Error::scenario("controller.poles", "must be finite"));
            }
            if !conjugate_closed(&poles) {
                return Err(Error::scenario(
                    "controller.poles",
                    "not conjugate-closed: every complex pole {re, im} needs its conjugate {re, im = -im}",
                ));
            }
        } else {
            for (key, present) in [
                ("controller.poles", !c.poles.is_empty()),
                ("controller.model_delay", c.model_delay.is_some()),
                ("controller.model_transfer", c.model_transfer.is_some()),
                ("controller.realization", c.realization.is_some()),
            ] {
                if present {
                    return Err(Error::scenario(
                        key,
                        "only meaningful with type = \"predictor\"",
                    ));
                }
            }
        }
        if let Some(pid) = &c.pid {
            for (k, v) in [("kp", pid.kp), ("ki", pid.ki), ("kd", pid.kd)] {
                if !v.is_finite() {
                    return Err(Error::scenario(
                        format!("controller.pid.{k}"),
                        "must be finite",
                    ));
                }
            }
            if let Some(n) = pid.filter {
                positive("controller.pid.filter", n)?;
            }
            if let (Some(lo), Some(hi)) = (pid.u_min, pid.u_max) {
                if !(lo < hi) {
                    return Err(Error::scenario(
                        "controller.pid.u_min",
                        "must be below u_max",
                    ));
                }
            }
            if c.kind == ControllerKind::Static {
                return Err(Error::scenario(
                    "controller.pid",
                    "not used with type = \"static\"",
                ));
            }
        }
        for (i, inp) in self.input.iter().enumerate() {
            inp.validate(i, self.simulation.t_end)?;
            if let Some(name) = &inp.input {
                let ok = p.model.is_some() && inp.kind == InputKind::Disturbance;
                if !ok {
                    return Err(Error::scenario(
                        format!("input[{i}].input"),
                        "only for kind = \"disturbance\" with model = \"cstr\"",
                    ));
                }
                if name.parse::<CstrInput>().is_err() {
                    return Err(Error::scenario(
                        format!("input[{i}].input"),
                        format!("unknown CSTR input `{name}` (known: Tjf, F, Fjf, CAf, Tf)"),
                    ));
                }
            }
        }
        let s = &self.simulation;
        positive("simulation.t_end", s.t_end)?;
        positive("simulation.output_step", s.output_step)?;
        positive("simulation.rtol", s.rtol)?;
        positive("simulation.atol", s.atol)?;
        if s.t_end / s.output_step > 1e7 {
            return Err(Error::scenario(
                "simulation.output_step",
                "too small: more than 10⁷ output rows",
            ));
        }
        Ok(())
    }
}
