//! The design as a scenario file and as a CLI command.

use crate::engine::Design;
use crate::input::ControllerKind;
use delaystab::design::pid::Pid;
use delaystab::sim::model::{Controller, Loop, ReferenceGain, Signal};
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

/// The loop as a scenario file (the TOML format of `src/sim/scenario.rs`), at the CLI's
/// default tolerances (the live view integrates more loosely).
/// `Loop::from_toml_str` reads it back to the same loop (test `scenario_toml_round_trips`).
///
/// # Errors
/// A message for a loop the designer does not build (a nonlinear plant, a reactor input) or
/// if serialisation fails (not expected: every value is finite).
pub fn scenario_toml(lp: &Loop) -> Result<String, String> {
    let transfer = lp
        .linear_plant()
        .and_then(|p| p.with_delay(0.0))
        .map_err(|e| e.to_string())?
        .to_string();
    let pid_out = |p: &Pid| PidOut {
        kp: p.kp,
        ki: p.ki,
        kd: p.kd,
    };
    let controller = match &lp.controller {
        Controller::Static { k } => ControllerOut {
            kind: "static",
            gain: Some(*k),
            poles: Vec::new(),
            model_delay: None,
            reference_gain: "none",
            pid: None,
            _p: std::marker::PhantomData,
        },
        Controller::Pid(p) => ControllerOut {
            kind: "pid",
            gain: None,
            poles: Vec::new(),
            model_delay: None,
            reference_gain: "none",
            pid: Some(pid_out(p)),
            _p: std::marker::PhantomData,
        },
        Controller::Predictor(p) => ControllerOut {
            kind: "predictor",
            gain: Some(p.k),
            poles: p
                .poles
                .iter()
                .map(|z| {
                    if z.im == 0.0 {
                        toml::Value::Float(z.re)
                    } else {
                        // docs/scenario.md: a complex number is {re = …, im = …}.
                        let mut t = toml::Table::new();
                        t.insert("re".into(), toml::Value::Float(z.re));
                        t.insert("im".into(), toml::Value::Float(z.im));
                        toml::Value::Table(t)
                    }
                })
                .collect(),
            model_delay: Some(p.model_delay),
            reference_gain: match p.reference_gain {
                ReferenceGain::None => "none",
                ReferenceGain::UnityDc => "unity-dc",
            },
            pid: p.outer.as_ref().map(pid_out),
            _p: std::marker::PhantomData,
        },
    };
    let mut input = Vec::with_capacity(lp.inputs.len());
    for i in &lp.inputs {
        if !i.shape.is_step() {
            return Err(format!("{} inputs are not exported", i.shape.name()));
        }
        input.push(InputOut {
            kind: match i.signal {
                Signal::Reference => "reference",
                Signal::Disturbance => "disturbance",
                Signal::Measurement => return Err("measurement inputs are not exported".into()),
                Signal::Reactor(_) => return Err("reactor inputs are not exported".into()),
            },
            at: i.at,
            value: i.value,
        });
    }
    let file = File {
        plant: PlantOut {
            transfer: &transfer,
            delay: lp.delay(),
        },
        controller,
        input,
        simulation: SimOut {
            t_end: lp.options.t_end,
            output_step: lp.options.output_step,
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
