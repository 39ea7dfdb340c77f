//! Scenario files: one TOML file describes a closed-loop experiment (issue 3, item 6).
//!
//! The format is a contract; see [`Scenario`] for every key. Parsing happens in three stages:
//! TOML syntax and shape (unknown keys are rejected, `deny_unknown_fields`), then meaning
//! (negative delays, `t_end ≤ 0`, poles that are not conjugate-closed, ...), then resolution
//! into the typed [`Loop`] ([`Scenario::into_loop`]: expressions parsed, defaults filled in,
//! the CSTR's operating point found). Every error is an [`Error::Scenario`] whose `key` is the
//! dotted path of the offending entry. Nothing downstream sees the TOML.

use crate::design::pid::Pid;
use crate::error::{Error, Result};
use crate::lti::Plant;
use crate::lti::ss::Realization;
use crate::models::cstr::{CstrInput, CstrParams, CstrPlant};
use crate::sim::model::{Controller, LinearPlant, Loop, PlantModel, Predictor, Signal, SimOptions};
use serde::Deserialize;

pub use crate::sim::model::ReferenceGain;

/// A whole scenario file.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// `[plant]`: the true process.
    pub plant: PlantSpec,
    /// `[controller]`.
    pub controller: ControllerSpec,
    /// `[[input]]`: steps, ramps, sines, pwl and noise in the reference, the disturbance or
    /// the measurement.
    #[serde(default)]
    pub input: Vec<InputStep>,
    /// `[simulation]`.
    pub simulation: SimulationSpec,
}

/// `[plant]`.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PlantSpec {
    /// Delay-free part G(s) as an expression (see [`crate::lti::parse_plant`]); required unless
    /// `model` names a built-in nonlinear model.
    pub transfer: Option<String>,
    /// Built-in nonlinear model instead of `transfer`: `"cstr"`.
    pub model: Option<String>,
    /// The true delay τ (≥ 0).
    pub delay: f64,
    /// Constant initial history of the plant state chosen so that y equals this value.
    #[serde(default)]
    pub initial_output: f64,
    /// CSTR parameter overrides (`model = "cstr"`), names as in `delaystab cstr --set`.
    #[serde(default)]
    pub cstr: std::collections::BTreeMap<String, f64>,
    /// `model = "cstr"`: which steady state (0-based, by increasing T) is the operating point;
    /// the loop runs in deviation variables around it (default 0).
    pub steady_state: Option<usize>,
}

/// `[controller]`.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ControllerSpec {
    /// `"static" | "predictor" | "pid"`.
    #[serde(rename = "type")]
    pub kind: ControllerKind,
    /// k: the static feedback gain, or the predictor's injection gain.
    pub gain: Option<f64>,
    /// Predictor: closed-loop poles placed by F (real numbers, or `[re, im]` pairs).
    #[serde(default)]
    pub poles: Vec<PoleSpec>,
    /// Predictor: its model delay τ̂ (default: the plant's delay).
    pub model_delay: Option<f64>,
    /// Predictor: its model G(s) (default: the plant's `transfer`), for parameter mismatch.
    pub model_transfer: Option<String>,
    /// `"none" | "unity-dc"`: the reference gain N̄.
    #[serde(default)]
    pub reference_gain: ReferenceGain,
    /// State-space realisation used for the predictor: `controllable | observable | modal`.
    pub realization: Option<String>,
    /// `[controller.pid]`: the PID alone (type = "pid") or the predictor's outer loop.
    pub pid: Option<PidSpec>,
}

/// Controller structure.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum ControllerKind {
    /// u = r − k·y.
    Static,
    /// The predictor–controller of the paper's Fig. 2.
    Predictor,
    /// u = PID(r − y).
    Pid,
}

/// A pole: a real number or a `[re, im]` pair.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum PoleSpec {
    /// Real pole.
    Real(f64),
    /// Complex pole `[re, im]`.
    Complex([f64; 2]),
}

impl PoleSpec {
    /// As a complex number.
    pub fn to_complex(self) -> num_complex::Complex64 {
        match self {
            PoleSpec::Real(r) => num_complex::Complex64::new(r, 0.0),
            PoleSpec::Complex([re, im]) => num_complex::Complex64::new(re, im),
        }
    }
}

/// `[controller.pid]`: parallel PID kp + ki/s + kd·s, derivative on the measurement.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PidSpec {
    /// Proportional gain.
    pub kp: f64,
    /// Integral gain.
    #[serde(default)]
    pub ki: f64,
    /// Derivative gain.
    #[serde(default)]
    pub kd: f64,
    /// Derivative filter N (none when absent).
    pub filter: Option<f64>,
    /// Lower output limit (anti-windup by conditional integration).
    pub u_min: Option<f64>,
    /// Upper output limit.
    pub u_max: Option<f64>,
}

/// `[[input]]`: one input, a step by default; the other shapes and their keys are in
/// [`crate::sim::input_spec`] (a key of another shape is an error naming it).
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct InputStep {
    /// `"reference"` (r), `"disturbance"` (added to the plant input) or `"measurement"`
    /// (added to the measured y the controller sees).
    pub kind: InputKind,
    /// `"step" | "ramp" | "sine" | "pwl" | "noise"` (default `"step"`).
    #[serde(default)]
    pub shape: InputShape,
    /// Start time (required for a step; default 0 for ramp, sine and noise; not with pwl,
    /// whose points carry their times).
    pub at: Option<f64>,
    /// Step only: size of the step (added to the signal's previous value).
    pub value: Option<f64>,
    /// Ramp only: slope, signal units per time unit.
    pub slope: Option<f64>,
    /// Sine only: amplitude.
    pub amplitude: Option<f64>,
    /// Sine only: angular frequency ω in rad per time unit.
    pub frequency_rad: Option<f64>,
    /// Sine only: phase φ in rad at the start (default 0).
    pub phase_rad: Option<f64>,
    /// Pwl only: `[[t, value], ...]`, t strictly increasing and ≥ 0.
    pub points: Option<Vec<[f64; 2]>>,
    /// Pwl only: a CSV file with columns `t,value` (path relative to the scenario file).
    pub file: Option<String>,
    /// Noise only: standard deviation σ (≥ 0).
    pub std: Option<f64>,
    /// Noise only: hold time of each sample (> 0; default `simulation.output_step`).
    pub sample_time: Option<f64>,
    /// Noise only: the seed of its random stream (default 0).
    pub seed: Option<u64>,
    /// `model = "cstr"` disturbances only: which reactor input steps (`Tjf`, `F`, `Fjf`, `CAf`,
    /// `Tf`); default: added to the manipulated input T_jf like any disturbance.
    pub input: Option<String>,
    /// The points read from `file` (filled in when the scenario is read).
    #[serde(skip)]
    pub file_points: Option<Vec<(f64, f64)>>,
}

/// Which signal an input acts on.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum InputKind {
    /// The reference r.
    Reference,
    /// A disturbance added to the plant input.
    Disturbance,
    /// An offset of the measured output the controller sees (not of the plant output).
    Measurement,
}

/// The time course of an input ([`crate::sim::waveform`]).
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "lowercase")]
pub enum InputShape {
    /// A step of `value` at `at`.
    #[default]
    Step,
    /// A ramp of `slope` from `at`.
    Ramp,
    /// `amplitude·sin(frequency_rad·(t − at) + phase_rad)` from `at`.
    Sine,
    /// Piecewise linear through `points` or the rows of `file`.
    Pwl,
    /// Zero-order-held white Gaussian noise (`std`, `sample_time`, `seed`).
    Noise,
}

/// `[simulation]`.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SimulationSpec {
    /// End time (> 0).
    pub t_end: f64,
    /// Output grid step (> 0).
    #[serde(default = "default_output_step")]
    pub output_step: f64,
    /// Relative tolerance.
    #[serde(default = "default_rtol")]
    pub rtol: f64,
    /// Absolute tolerance.
    #[serde(default = "default_atol")]
    pub atol: f64,
}

fn default_output_step() -> f64 {
    0.01
}
fn default_rtol() -> f64 {
    1e-9
}
fn default_atol() -> f64 {
    1e-12
}

impl Scenario {
    /// Parses and validates a scenario from TOML text.
    ///
    /// # Errors
    /// [`Error::Scenario`] naming the key: TOML syntax errors (key = the table being parsed),
    /// unknown or missing keys, wrong types, and impossible values.
    ///
    /// # Example
    /// ```
    /// use delaystab::sim::scenario::Scenario;
    /// let s = Scenario::from_toml_str(r#"
    /// [plant]
    /// transfer = "1/(s-1)"
    /// delay = 0.1
    /// [controller]
    /// type = "static"
    /// gain = 2.0
    /// [simulation]
    /// t_end = 5.0
    /// "#).unwrap();
    /// assert_eq!(s.simulation.output_step, 0.01);
    /// let err = Scenario::from_toml_str("[plant]\ndelay = -1\n").unwrap_err();
    /// assert!(err.to_string().contains("plant") || err.to_string().contains("controller"));
    /// ```
    pub fn from_toml_str(text: &str) -> Result<Scenario> {
        Scenario::from_toml_str_in(text, None)
    }

    /// As [`Scenario::from_toml_str`], with the files the scenario names (pwl inputs' `file`)
    /// relative to `base` (the scenario file's folder; `None`: the working directory).
    ///
    /// # Errors
    /// As [`Scenario::from_toml_str`], and [`Error::Scenario`] naming `input[i].file` when a
    /// file cannot be read or parsed.
    pub fn from_toml_str_in(text: &str, base: Option<&std::path::Path>) -> Result<Scenario> {
        let mut s: Scenario = toml::from_str(text).map_err(|e| {
            let key = e
                .span()
                .map(|sp| key_at(text, sp.start))
                .unwrap_or_default();
            let key = if key.is_empty() {
                "(file)".to_string()
            } else {
                key
            };
            let msg = e.message().trim().to_string();
            let msg = if msg.contains("untagged enum PoleSpec") {
                "expected a pole as a number or an [re, im] pair, e.g. [-1.0, [-2.0, 1.5], [-2.0, -1.5]]"
                    .to_string()
            } else {
                msg
            };
            Error::scenario(key, msg)
        })?;
        crate::sim::input_spec::read_files(&mut s.input, base)?;
        s.validate()?;
        Ok(s)
    }

    /// Reads and parses a scenario file.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] if the file cannot be read (a bad path is bad input),
    /// otherwise as [`Scenario::from_toml_str`].
    pub fn from_file(path: &std::path::Path) -> Result<Scenario> {
        let text = std::fs::read_to_string(path).map_err(|e| {
            Error::invalid("SCENARIO", format!("cannot read {}: {e}", path.display()))
        })?;
        Scenario::from_toml_str_in(&text, path.parent())
    }

    /// The meaning checks that TOML's shape cannot express.
    fn validate(&self) -> Result<()> {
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
        match (&p.transfer, &p.model) {
            (None, None) => {
                return Err(Error::scenario(
                    "plant.transfer",
                    "missing: give `transfer` or `model`",
                ));
            }
            (Some(_), Some(_)) => {
                return Err(Error::scenario(
                    "plant.model",
                    "give either `transfer` or `model`, not both",
                ));
            }
            (None, Some(m)) if m != "cstr" => {
                return Err(Error::scenario(
                    "plant.model",
                    format!("unknown model `{m}`; known: \"cstr\""),
                ));
            }
            _ => {}
        }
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
                    "not conjugate-closed: every complex pole [re, im] needs its conjugate [re, -im]",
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

    /// Resolves the scenario into the typed loop: expressions parsed into plants, defaults
    /// filled in (τ̂ = τ, `rtol`, ...), the CSTR's operating point found.
    ///
    /// # Errors
    /// [`Error::Scenario`] naming the key: an unparsable or improper transfer function, a delay
    /// factor inside `transfer`, an unknown realisation, PID settings the PID rejects, a CSTR
    /// without the chosen steady state.
    ///
    /// # Example
    /// ```
    /// use delaystab::sim::{model::Controller, scenario::Scenario};
    /// let lp = Scenario::from_toml_str("[plant]\ntransfer = \"1/(s-1)\"\ndelay = 0.1\n\
    ///     [controller]\ntype = \"static\"\ngain = 2.0\n[simulation]\nt_end = 5.0\n")?
    ///     .into_loop()?;
    /// assert_eq!(lp.controller, Controller::Static { k: 2.0 });
    /// assert_eq!(lp.delay(), 0.1);
    /// # Ok::<(), delaystab::Error>(())
    /// ```
    pub fn into_loop(self) -> Result<Loop> {
        let at_key = |key: &str| {
            let key = key.to_string();
            move |e: Error| Error::scenario(key.clone(), e.to_string())
        };
        let p = &self.plant;
        let plant = match (&p.transfer, &p.model) {
            (Some(transfer), _) => PlantModel::Linear(LinearPlant {
                transfer: delay_free(transfer, "plant.transfer")?
                    .with_delay(p.delay)
                    .map_err(at_key("plant.delay"))?,
                initial_output: p.initial_output,
            }),
            (None, _) => {
                let mut params = CstrParams::default();
                for (k, v) in &p.cstr {
                    params
                        .set(k, *v)
                        .map_err(at_key(&format!("plant.cstr.{k}")))?;
                }
                let idx = p.steady_state.unwrap_or(0);
                let cp =
                    CstrPlant::at_steady_state(params, idx, p.delay).map_err(|e| match &e {
                        Error::InvalidParameter { name, .. } if name == "steady_state" => {
                            Error::scenario("plant.steady_state", invalid_reason(&e))
                        }
                        _ => Error::scenario("plant.cstr", e.to_string()),
                    })?;
                PlantModel::Cstr(cp)
            }
        };
        let c = &self.controller;
        let pid = match &c.pid {
            None => None,
            Some(spec) => {
                let mut pid =
                    Pid::new(spec.kp, spec.ki, spec.kd).map_err(at_key("controller.pid"))?;
                if let Some(nf) = spec.filter {
                    pid = pid
                        .with_filter(nf)
                        .map_err(at_key("controller.pid.filter"))?;
                }
                if spec.u_min.is_some() || spec.u_max.is_some() {
                    let lo = spec.u_min.unwrap_or(f64::NEG_INFINITY);
                    let hi = spec.u_max.unwrap_or(f64::INFINITY);
                    pid = pid
                        .with_limits(lo, hi)
                        .map_err(at_key("controller.pid.u_min"))?;
                }
                Some(pid)
            }
        };
        let controller = match c.kind {
            ControllerKind::Static => Controller::Static {
                k: c.gain.unwrap_or(0.0),
            },
            ControllerKind::Pid => match pid {
                Some(pid) => Controller::Pid(pid),
                None => return Err(Error::scenario("controller.pid", "missing")),
            },
            ControllerKind::Predictor => {
                let realization: Realization = match &c.realization {
                    Some(r) => r.parse().map_err(at_key("controller.realization"))?,
                    None => Realization::Controllable,
                };
                let model = match &c.model_transfer {
                    Some(m) => Some(delay_free(m, "controller.model_transfer")?),
                    None => None,
                };
                Controller::Predictor(Predictor {
                    k: c.gain.unwrap_or(0.0),
                    poles: c.poles.iter().map(|p| p.to_complex()).collect(),
                    model_delay: c.model_delay.unwrap_or(p.delay),
                    model,
                    reference_gain: c.reference_gain,
                    realization,
                    outer: pid,
                })
            }
        };
        let inputs = self
            .input
            .iter()
            .map(|i| {
                let signal = match (i.kind, i.input.as_deref().and_then(|n| n.parse().ok())) {
                    (InputKind::Reference, _) => Signal::Reference,
                    (InputKind::Measurement, _) => Signal::Measurement,
                    (InputKind::Disturbance, None | Some(CstrInput::Tjf)) => Signal::Disturbance,
                    (InputKind::Disturbance, Some(u)) => Signal::Reactor(u),
                };
                i.to_input(signal, self.simulation.output_step)
            })
            .collect();
        let s = &self.simulation;
        Ok(Loop {
            plant,
            controller,
            inputs,
            options: SimOptions {
                t_end: s.t_end,
                output_step: s.output_step,
                rtol: s.rtol,
                atol: s.atol,
            },
        })
    }
}

/// The reason of an [`Error::InvalidParameter`] (its message otherwise).
fn invalid_reason(e: &Error) -> String {
    match e {
        Error::InvalidParameter { reason, .. } => reason.clone(),
        e => e.to_string(),
    }
}

/// Parses a scenario's delay-free `G(s)`; a delay factor in it is an error (the delays are
/// `plant.delay` and `controller.model_delay`), not silently dropped.
fn delay_free(text: &str, key: &str) -> Result<Plant> {
    let g = crate::lti::parse_plant(text).map_err(|e| Error::scenario(key, e.to_string()))?;
    if g.delay() != 0.0 {
        return Err(Error::scenario(
            key,
            format!(
                "is the delay-free part G(s) but contains a delay factor e^(−{}s); give the delay in \
                 `plant.delay` (or `controller.model_delay`)",
                g.delay()
            ),
        ));
    }
    Ok(g)
}

/// True when every non-real pole's conjugate is present with the same multiplicity.
pub fn conjugate_closed(poles: &[num_complex::Complex64]) -> bool {
    let scale = 1.0 + poles.iter().map(|z| z.norm()).fold(0.0, f64::max);
    let tol = 1e-9 * scale;
    let mut used = vec![false; poles.len()];
    for i in 0..poles.len() {
        if used[i] || poles[i].im.abs() <= tol {
            continue;
        }
        let partner = (0..poles.len())
            .find(|&j| j != i && !used[j] && (poles[j] - poles[i].conj()).norm() <= tol);
        match partner {
            Some(j) => {
                used[i] = true;
                used[j] = true;
            }
            None => return false,
        }
    }
    true
}

/// Dotted key path of the entry at byte offset `pos`: the enclosing `[table]` or
/// `[[array]]` header plus the key on that line.
fn key_at(text: &str, pos: usize) -> String {
    let pos = pos.min(text.len());
    let before = &text[..pos];
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let line_end = text[pos..].find('\n').map_or(text.len(), |i| pos + i);
    let line = text[line_start..line_end].trim();
    let mut table = String::new();
    for l in before[..line_start].lines() {
        let l = l.trim();
        if l.starts_with('[') {
            table = l.trim_matches(|c| c == '[' || c == ']').trim().to_string();
        }
    }
    if line.starts_with('[') {
        return line
            .trim_matches(|c| c == '[' || c == ']')
            .trim()
            .to_string();
    }
    let key = line
        .split('=')
        .next()
        .unwrap_or("")
        .trim()
        .trim_matches('"');
    match (table.is_empty(), key.is_empty() || !line.contains('=')) {
        (true, true) => String::new(),
        (true, false) => key.to_string(),
        (false, true) => table,
        (false, false) => format!("{table}.{key}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const OK: &str = r#"
[plant]
transfer = "0.0646/((s-1.1772)*(s^2+10.51*s+29.26))"
delay = 0.28
[controller]
type = "predictor"
gain = 600.0
poles = [-1.0, -3.0, -5.0]
model_delay = 0.25
reference_gain = "unity-dc"
[controller.pid]
kp = 108.0
ki = 0.3
kd = 0.8
[[input]]
kind = "reference"
at = 0.0
value = 1.0
[[input]]
kind = "disturbance"
at = 50.0
value = -2.0
[simulation]
t_end = 100.0
output_step = 0.01
rtol = 1e-9
atol = 1e-12
"#;

    #[test]
    fn contract_example_parses() {
        let s = Scenario::from_toml_str(OK).unwrap();
        assert_eq!(s.controller.kind, ControllerKind::Predictor);
        assert_eq!(s.controller.reference_gain, ReferenceGain::UnityDc);
        assert_eq!(s.input.len(), 2);
        assert_eq!(s.input[1].kind, InputKind::Disturbance);
        assert_eq!(s.controller.pid.unwrap().kp, 108.0);
    }

    fn key_of(text: &str) -> String {
        match Scenario::from_toml_str(text) {
            Err(Error::Scenario { key, .. }) => key,
            other => panic!("expected a scenario error, got {other:?}"),
        }
    }

    #[test]
    fn errors_name_the_key() {
        assert_eq!(
            key_of(&OK.replace("delay = 0.28", "delay = -0.28")),
            "plant.delay"
        );
        assert_eq!(
            key_of(&OK.replace("t_end = 100.0", "t_end = 0.0")),
            "simulation.t_end"
        );
        assert_eq!(
            key_of(&OK.replace("kp = 108.0", "kp = 108.0\nkq = 1.0")),
            "controller.pid.kq"
        );
        assert_eq!(
            key_of(&OK.replace(
                "poles = [-1.0, -3.0, -5.0]",
                "poles = [[-1.0, 2.0], -3.0, -5.0]"
            )),
            "controller.poles"
        );
        assert_eq!(
            key_of(&OK.replace("model_delay = 0.25", "model_delay = -0.25")),
            "controller.model_delay"
        );
        let no_plant = OK.replace(
            "[plant]\ntransfer = \"0.0646/((s-1.1772)*(s^2+10.51*s+29.26))\"\ndelay = 0.28\n",
            "",
        );
        assert!(matches!(
            Scenario::from_toml_str(&no_plant),
            Err(Error::Scenario { .. })
        ));
        assert!(
            Scenario::from_toml_str(&no_plant)
                .unwrap_err()
                .to_string()
                .contains("plant")
        );
    }

    #[test]
    fn conjugate_pairs() {
        use num_complex::Complex64 as C;
        assert!(conjugate_closed(&[
            C::new(-1.0, 2.0),
            C::new(-3.0, 0.0),
            C::new(-1.0, -2.0)
        ]));
        assert!(!conjugate_closed(&[C::new(-1.0, 2.0), C::new(-3.0, 0.0)]));
    }
}
