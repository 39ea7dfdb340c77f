//! Scenario files: one TOML file describes a closed-loop experiment.
//!
//! The format is a contract: every key is a row of [`SCENARIO_KEYS`] (documented in
//! `docs/scenario.md`, generated from that table). Parsing happens in four stages: TOML
//! syntax, then the document's keys against the table (unknown keys, missing tables and
//! required keys, [`keys::check_document`]; `--set` overrides are applied just before, see
//! [`Override`]), then the typed shape (`deny_unknown_fields` as a backstop), then meaning
//! (negative delays, `t_end ≤ 0`, poles that are not conjugate-closed, ...), then resolution
//! into the typed [`Loop`] ([`Scenario::into_loop`]: expressions parsed, defaults filled in,
//! the CSTR's operating point found). Every error is an [`Error::Scenario`] whose `key` is the
//! dotted path of the offending entry. Nothing downstream sees the TOML.

use crate::design::pid::Pid;
use crate::error::Param;
use crate::error::{Error, Result};
use crate::lti::Plant;
use crate::lti::ss::Realization;
use crate::models::cstr::{CstrInput, CstrParams, CstrPlant};
use crate::sim::model::{Controller, LinearPlant, Loop, PlantModel, Predictor, Signal, SimOptions};
use serde::Deserialize;

pub use crate::sim::model::ReferenceGain;
pub use keys::{KeyDoc, SCENARIO_KEYS, Shape};
pub use overrides::Override;
pub use reference_text::reference_markdown;

/// The scenario key that sets `param`: the TOML front end's one map from the library's
/// parameters to its names.
pub fn key_of(param: Param) -> Option<&'static str> {
    Some(match param {
        Param::NumCoefficients => "plant.num",
        Param::DenCoefficients => "plant.den",
        Param::ZpkGain => "plant.gain",
        Param::Zeros => "plant.zeros",
        Param::Poles => "plant.poles",
        Param::StateMatrix => "plant.a",
        Param::InputMatrix => "plant.b",
        Param::OutputMatrix => "plant.c",
        Param::Feedthrough => "plant.d",
        Param::Delay => "plant.delay",
        Param::InitialOutput => "plant.initial_output",
        Param::SteadyState => "plant.steady_state",
        Param::Gain => "controller.gain",
        Param::StateFeedback => "controller.poles",
        Param::Realization => "controller.realization",
        Param::ReferenceGain => "controller.reference_gain",
        Param::ModelDelay => "controller.model_delay",
        Param::Kp => "controller.pid.kp",
        Param::Ki => "controller.pid.ki",
        Param::Kd => "controller.pid.kd",
        Param::FilterN => "controller.pid.filter",
        Param::Limits => "controller.pid.u_min",
        Param::Amplitude => "input.amplitude",
        Param::FrequencyRad => "input.frequency_rad",
        Param::PhaseRad => "input.phase_rad",
        Param::Slope => "input.slope",
        Param::InputValue => "input.value",
        Param::Atol => "simulation.atol",
        Param::Rtol => "simulation.rtol",
        Param::OutputStep => "simulation.output_step",
        Param::EndTime => "simulation.t_end",
        _ => return None,
    })
}

pub mod keys;
pub mod overrides;
mod plant_form;
mod reference_text;
mod validate;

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

/// `[plant]`: exactly one form — `transfer`, `num`/`den`, `zeros`/`poles`/`gain`,
/// `a`/`b`/`c`(/`d`) or `model`.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PlantSpec {
    /// Delay-free part G(s) as an expression (see [`crate::lti::parse_plant`]).
    pub transfer: Option<String>,
    /// Numerator coefficients, highest power first ([`Plant::from_coeffs`]).
    pub num: Option<Vec<f64>>,
    /// Denominator coefficients, highest power first.
    pub den: Option<Vec<f64>>,
    /// Zeros of the zeros–poles–gain form ([`Plant::from_zpk`]); default none.
    pub zeros: Option<Vec<ComplexSpec>>,
    /// Poles of the zeros–poles–gain form.
    pub poles: Option<Vec<ComplexSpec>>,
    /// Gain of the zeros–poles–gain form.
    pub gain: Option<f64>,
    /// State matrix A by rows ([`Plant::from_state_space`]).
    pub a: Option<Vec<Vec<f64>>>,
    /// Input vector B.
    pub b: Option<Vec<f64>>,
    /// Output vector C.
    pub c: Option<Vec<f64>>,
    /// Feedthrough D (must be 0; default 0).
    pub d: Option<f64>,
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
    /// Predictor: closed-loop poles placed by F (numbers or `{re, im}` tables).
    #[serde(default)]
    pub poles: Vec<ComplexSpec>,
    /// Predictor: its model delay τ̂ (default: the plant's delay).
    pub model_delay: Option<f64>,
    /// Predictor: its model G(s) (default: the plant's `transfer`), for parameter mismatch.
    pub model_transfer: Option<String>,
    /// `"none" | "unity-dc"`: the reference gain N̄; unset: `unity-dc` without an outer PID,
    /// `none` with one ([`ControllerSpec::resolved_reference_gain`]).
    pub reference_gain: Option<ReferenceGain>,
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

/// A complex number in TOML: a plain number or an inline table `{re = -2.0, im = 1.0}`
/// (the JSON output's shape). The former `[re, im]` pair is rejected with a message saying so.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ComplexSpec {
    /// A real number.
    Real(f64),
    /// `{re, im}`.
    Complex(ComplexParts),
}

/// The inline table `{re = …, im = …}`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ComplexParts {
    /// Real part.
    pub re: f64,
    /// Imaginary part.
    pub im: f64,
}

impl<'de> Deserialize<'de> for ComplexSpec {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = ComplexSpec;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a number or a complex number {re = …, im = …}")
            }
            fn visit_f64<E: serde::de::Error>(self, x: f64) -> std::result::Result<ComplexSpec, E> {
                Ok(ComplexSpec::Real(x))
            }
            fn visit_i64<E: serde::de::Error>(self, x: i64) -> std::result::Result<ComplexSpec, E> {
                Ok(ComplexSpec::Real(x as f64))
            }
            fn visit_u64<E: serde::de::Error>(self, x: u64) -> std::result::Result<ComplexSpec, E> {
                Ok(ComplexSpec::Real(x as f64))
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                _: A,
            ) -> std::result::Result<ComplexSpec, A::Error> {
                Err(serde::de::Error::custom(
                    "a complex number is written {re = …, im = …} (the [re, im] pair form is \
                     no longer read), e.g. [-1.0, {re = -2.0, im = 1.5}, {re = -2.0, im = -1.5}]",
                ))
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(
                self,
                mut m: A,
            ) -> std::result::Result<ComplexSpec, A::Error> {
                use serde::de::Error as _;
                let (mut re, mut im) = (None, None);
                while let Some(k) = m.next_key::<String>()? {
                    match k.as_str() {
                        "re" => re = Some(m.next_value::<f64>()?),
                        "im" => im = Some(m.next_value::<f64>()?),
                        _ => {
                            return Err(A::Error::custom(format!(
                                "unknown field `{k}` in a complex number {{re = …, im = …}}"
                            )));
                        }
                    }
                }
                match (re, im) {
                    (Some(re), Some(im)) => Ok(ComplexSpec::Complex(ComplexParts { re, im })),
                    _ => Err(A::Error::custom(
                        "a complex number needs both `re` and `im`: {re = …, im = …}",
                    )),
                }
            }
        }
        d.deserialize_any(V)
    }
}

/// The former name of [`ComplexSpec`].
pub type PoleSpec = ComplexSpec;

impl ComplexSpec {
    /// As a complex number.
    pub fn to_complex(self) -> num_complex::Complex64 {
        match self {
            ComplexSpec::Real(r) => num_complex::Complex64::new(r, 0.0),
            ComplexSpec::Complex(ComplexParts { re, im }) => num_complex::Complex64::new(re, im),
        }
    }
}

impl ControllerSpec {
    /// The reference gain in force: the key's value, or when it is absent `unity-dc` for a
    /// predictor without an outer PID (y tracks r) and `none` with one (the PID's integral
    /// action sets the DC gain; docs/scenario.md, *Defaults*).
    pub fn resolved_reference_gain(&self) -> ReferenceGain {
        self.reference_gain.unwrap_or(if self.pid.is_some() {
            ReferenceGain::None
        } else {
            ReferenceGain::UnityDc
        })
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
        Scenario::parse(text, &[], base)
    }

    /// As [`Scenario::from_toml_str`], with `--set` overrides applied to the document first
    /// (in order; a later one wins).
    ///
    /// # Errors
    /// As [`Scenario::from_toml_str`], and [`Error::Scenario`] naming an override's key when
    /// it is not a scenario key ([`overrides::apply`]).
    ///
    /// # Example
    /// ```
    /// use delaystab::sim::scenario::{Override, Scenario};
    /// let text = "[plant]\ntransfer = \"1/(s-1)\"\ndelay = 0.1\n\
    ///     [controller]\ntype = \"static\"\ngain = 2.0\n[simulation]\nt_end = 5.0\n";
    /// let s = Scenario::from_toml_str_with(text, &[Override::parse("simulation.t_end=60")?])?;
    /// assert_eq!(s.simulation.t_end, 60.0);
    /// let bad = Scenario::from_toml_str_with(text, &[Override::parse("controller.gian=1")?]);
    /// assert!(bad.unwrap_err().to_string().contains("controller.gian"));
    /// # Ok::<(), delaystab::Error>(())
    /// ```
    pub fn from_toml_str_with(text: &str, sets: &[Override]) -> Result<Scenario> {
        Scenario::parse(text, sets, None)
    }

    /// Overrides, key check, typed parse, pwl files, meaning checks.
    fn parse(text: &str, sets: &[Override], base: Option<&std::path::Path>) -> Result<Scenario> {
        let mut doc: toml::Table = toml::from_str(text).map_err(|e| toml_error(text, &e))?;
        let edited;
        let text = if sets.is_empty() {
            text
        } else {
            for o in sets {
                overrides::apply(&mut doc, o)?;
            }
            edited = toml::to_string(&doc).map_err(|e| {
                Error::scenario("(--set)", format!("cannot write the document: {e}"))
            })?;
            edited.as_str()
        };
        keys::check_document(&doc)?;
        let mut s: Scenario = toml::from_str(text).map_err(|e| toml_error(text, &e))?;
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
        Scenario::from_file_with(path, &[])
    }

    /// Reads a scenario file and applies `--set` overrides ([`Scenario::from_toml_str_with`]).
    ///
    /// # Errors
    /// As [`Scenario::from_file`] and [`Scenario::from_toml_str_with`].
    pub fn from_file_with(path: &std::path::Path, sets: &[Override]) -> Result<Scenario> {
        let text = std::fs::read_to_string(path).map_err(|e| {
            Error::invalid(
                Param::ScenarioFile,
                format!("cannot read {}: {e}", path.display()),
            )
        })?;
        Scenario::parse(&text, sets, path.parent())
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
        let plant = match plant_form::linear(p)? {
            Some(g) => PlantModel::Linear(LinearPlant {
                transfer: g.with_delay(p.delay).map_err(at_key("plant.delay"))?,
                initial_output: p.initial_output,
            }),
            None => {
                let mut params = CstrParams::default();
                for (k, v) in &p.cstr {
                    params
                        .set(k, *v)
                        .map_err(at_key(&format!("plant.cstr.{k}")))?;
                }
                let idx = p.steady_state.unwrap_or(0);
                let cp =
                    CstrPlant::at_steady_state(params, idx, p.delay).map_err(|e| match &e {
                        Error::InvalidParameter {
                            param: crate::error::Param::SteadyState,
                            ..
                        } => Error::scenario("plant.steady_state", invalid_reason(&e)),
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
                    reference_gain: c.resolved_reference_gain(),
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

/// A TOML syntax or typed-shape error, at the key path of its span.
fn toml_error(text: &str, e: &toml::de::Error) -> Error {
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
    Error::scenario(key, msg)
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
mod tests;
