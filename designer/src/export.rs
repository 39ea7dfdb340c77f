//! The design as a scenario file and as a CLI command.

use crate::engine::Design;
use crate::input::ControllerKind;
use delaystab::sim::scenario::{
    ControllerKind as ScKind, InputKind, PoleSpec, ReferenceGain, Scenario,
};
use serde::Serialize;

#[derive(Serialize)]
struct File<'a> {
    plant: PlantOut<'a>,
    controller: ControllerOut<'a>,
    input: Vec<InputOut>,
    simulation: SimOut,
}

#[derive(Serialize)]
struct PlantOut<'a> {
    transfer: &'a str,
    delay: f64,
}

#[derive(Serialize)]
struct ControllerOut<'a> {
    #[serde(rename = "type")]
    kind: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    gain: Option<f64>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    poles: Vec<toml::Value>,
    #[serde(skip_serializing_if = "Option::is_none")]
    model_delay: Option<f64>,
    reference_gain: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    pid: Option<PidOut>,
    #[serde(skip)]
    _p: std::marker::PhantomData<&'a ()>,
}

#[derive(Serialize)]
struct PidOut {
    kp: f64,
    ki: f64,
    kd: f64,
}

#[derive(Serialize)]
struct InputOut {
    kind: &'static str,
    at: f64,
    value: f64,
}

#[derive(Serialize)]
struct SimOut {
    t_end: f64,
    output_step: f64,
    rtol: f64,
    atol: f64,
}

/// The scenario as TOML (the format of `src/sim/scenario.rs`), at the CLI's default
/// tolerances (the live view integrates more loosely).
///
/// # Errors
/// A message if serialisation fails (not expected: every value is finite).
pub fn scenario_toml(sc: &Scenario) -> Result<String, String> {
    let c = &sc.controller;
    let file = File {
        plant: PlantOut {
            transfer: sc.plant.transfer.as_deref().unwrap_or_default(),
            delay: sc.plant.delay,
        },
        controller: ControllerOut {
            kind: match c.kind {
                ScKind::Static => "static",
                ScKind::Predictor => "predictor",
                ScKind::Pid => "pid",
            },
            gain: c.gain,
            poles: c
                .poles
                .iter()
                .map(|p| match *p {
                    PoleSpec::Real(r) => toml::Value::Float(r),
                    PoleSpec::Complex([re, im]) => {
                        toml::Value::Array(vec![toml::Value::Float(re), toml::Value::Float(im)])
                    }
                })
                .collect(),
            model_delay: c.model_delay,
            reference_gain: match c.reference_gain {
                ReferenceGain::None => "none",
                ReferenceGain::UnityDc => "unity-dc",
            },
            pid: c.pid.map(|p| PidOut {
                kp: p.kp,
                ki: p.ki,
                kd: p.kd,
            }),
            _p: std::marker::PhantomData,
        },
        input: sc
            .input
            .iter()
            .map(|i| InputOut {
                kind: match i.kind {
                    InputKind::Reference => "reference",
                    InputKind::Disturbance => "disturbance",
                },
                at: i.at,
                value: i.value,
            })
            .collect(),
        simulation: SimOut {
            t_end: sc.simulation.t_end,
            output_step: sc.simulation.output_step,
            rtol: 1e-9,
            atol: 1e-12,
        },
    };
    let body = toml::to_string(&file).map_err(|e| e.to_string())?;
    Ok(format!(
        "# Exported by `delaystab designer`; run it with `delaystab simulate FILE.toml`.\n{body}"
    ))
}

/// Single-quoted for a POSIX shell.
fn sh(s: &str) -> String {
    format!("'{}'", s.replace('\'', r"'\''"))
}

/// The CLI command answering the same question: `margins` for the static gain, `design` for
/// the predictor, `simulate` of the exported scenario for PID loops.
pub fn cli_command(d: &Design) -> String {
    let k = d.controller.gain;
    let at = |tau: f64| {
        d.plant
            .with_delay(tau)
            .map(|p| p.to_string())
            .unwrap_or_default()
    };
    match d.controller.kind {
        ControllerKind::Static => format!("delaystab margins {} --gain {k}", sh(&at(d.tau))),
        ControllerKind::Predictor => {
            let poles: Vec<String> = d
                .controller
                .poles
                .iter()
                .map(|p| {
                    if p.im == 0.0 {
                        format!("{}", p.re)
                    } else if p.im > 0.0 {
                        format!("{}+{}j", p.re, p.im)
                    } else {
                        format!("{}{}j", p.re, p.im)
                    }
                })
                .collect();
            format!(
                "delaystab design {} --gain {k} --poles={}",
                sh(&at(d.tau_hat)),
                poles.join(",")
            )
        }
        ControllerKind::Pid | ControllerKind::PidPredictor => {
            "delaystab simulate designer.toml   # the exported scenario".to_string()
        }
    }
}
