//! The typed closed loop: what a scenario file describes, as a value that code builds and
//! changes directly.
//!
//! A [`Loop`] is a plant, a controller, inputs (steps, ramps, sines, pwl, noise) and
//! integration options. Everything that runs or analyses a loop takes `&Loop`
//! ([`Loop::simulate`], [`Loop::spectrum`],
//! `analysis::robust`, `analysis::sweep`, the report, all above `sim`); a perturbation is a
//! change of a field. TOML files are one way to build a loop
//! ([`crate::sim::scenario::Scenario::into_loop`]); [`Loop::assemble`] compiles it into the
//! delay equation that is integrated and whose spectrum is reported
//! ([`crate::sim::closed_loop::ClosedLoop`]).
//!
//! # Example
//! The paper's Fig. 6 loop with the true delay 12 % longer than the predictor's, built in
//! code:
//! ```
//! use delaystab::lti::parse_plant;
//! use delaystab::sim::model::{Input, Loop, Predictor, ReferenceGain, SimOptions};
//! let g = parse_plant("0.0646/((s-1.1772)*(s^2+10.51*s+29.26))*exp(-0.28*s)")?;
//! let predictor = Predictor::new(600.0, &[-1.0, -3.0, -5.0], 0.25)
//!     .with_reference_gain(ReferenceGain::UnityDc);
//! let lp = Loop::new(g, predictor)
//!     .with_input(Input::reference(0.0, 1.0))
//!     .with_options(SimOptions::until(20.0).with_output_step(0.1));
//! assert!(lp.spectrum()?.spectral_abscissa < 0.0);
//! # Ok::<(), delaystab::Error>(())
//! ```

use crate::design::pid::Pid;
use crate::error::Param;
use crate::error::{Error, Result};
use crate::lti::Plant;
use crate::lti::ss::Realization;
use crate::models::cstr::{CstrInput, CstrPlant};
pub use crate::sim::waveform::Shape;
use num_complex::Complex64;

/// A closed loop: plant, controller, inputs, integration options.
#[derive(Debug, Clone, PartialEq)]
pub struct Loop {
    /// The true process.
    pub plant: PlantModel,
    /// The controller.
    pub controller: Controller,
    /// Inputs on the reference, the disturbances or the measurement (any order).
    pub inputs: Vec<Input>,
    /// Horizon, output grid and tolerances.
    pub options: SimOptions,
}

/// The true process.
#[derive(Debug, Clone, PartialEq)]
pub enum PlantModel {
    /// A linear plant `G(s)·e^(−τs)` (its [`Plant`] carries τ).
    Linear(LinearPlant),
    /// The nonlinear CSTR of Section 4 in deviation variables.
    Cstr(CstrPlant),
}

/// A linear plant and its initial condition.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearPlant {
    /// `G(s)·e^(−τs)`.
    pub transfer: Plant,
    /// Constant initial history of the plant state chosen so that `y` equals this value
    /// (the state `y₀·x_dc`, `x_dc = −A⁻¹B/G(0)`); 0 by default.
    pub initial_output: f64,
}

impl From<Plant> for PlantModel {
    fn from(transfer: Plant) -> Self {
        PlantModel::Linear(LinearPlant {
            transfer,
            initial_output: 0.0,
        })
    }
}

impl From<CstrPlant> for PlantModel {
    fn from(p: CstrPlant) -> Self {
        PlantModel::Cstr(p)
    }
}

/// The controller.
#[derive(Debug, Clone, PartialEq)]
pub enum Controller {
    /// `u = r − k·y`.
    Static {
        /// The feedback gain.
        k: f64,
    },
    /// The predictor–controller of the paper's Fig. 2 (eq. 13), optionally inside a PID.
    Predictor(Predictor),
    /// `u = PID(r − y)`.
    Pid(Pid),
}

impl From<Predictor> for Controller {
    fn from(p: Predictor) -> Self {
        Controller::Predictor(p)
    }
}

impl From<Pid> for Controller {
    fn from(p: Pid) -> Self {
        Controller::Pid(p)
    }
}

/// The predictor–controller: `x̂' = A_m x̂ + B_m u + B_m k (y − C_m x̂(t − τ̂))`,
/// `u = N̄ v − F x̂` with F placing `poles`, `v = r` or `v = PID(r − y)` with an outer PID.
#[derive(Debug, Clone, PartialEq)]
pub struct Predictor {
    /// Injection gain k.
    pub k: f64,
    /// Closed-loop poles placed by F (conjugate-closed).
    pub poles: Vec<Complex64>,
    /// The model delay τ̂ (≥ 0).
    pub model_delay: f64,
    /// The model's delay-free `G_m(s)`; `None` = the true plant's (its linearisation for the
    /// CSTR). [`Loop::pin_model`] fixes it before the plant is perturbed.
    pub model: Option<Plant>,
    /// Reference scaling N̄.
    pub reference_gain: ReferenceGain,
    /// State-space realisation of the model (and of a linear true plant).
    pub realization: Realization,
    /// The outer PID (paper's Fig. 7), if any.
    pub outer: Option<Pid>,
}

impl Predictor {
    /// A predictor with gain `k`, real `poles` and model delay τ̂; model = the true plant,
    /// `N̄ = 1`, controllable realisation, no outer loop.
    pub fn new(k: f64, poles: &[f64], model_delay: f64) -> Predictor {
        Predictor {
            k,
            poles: poles.iter().map(|&p| Complex64::new(p, 0.0)).collect(),
            model_delay,
            model: None,
            reference_gain: ReferenceGain::None,
            realization: Realization::Controllable,
            outer: None,
        }
    }

    /// With complex poles.
    pub fn with_poles(mut self, poles: Vec<Complex64>) -> Self {
        self.poles = poles;
        self
    }

    /// With its own delay-free model `G_m(s)` (parameter mismatch).
    pub fn with_model(mut self, model: Plant) -> Self {
        self.model = Some(model);
        self
    }

    /// With a reference scaling.
    pub fn with_reference_gain(mut self, g: ReferenceGain) -> Self {
        self.reference_gain = g;
        self
    }

    /// With a realisation.
    pub fn with_realization(mut self, r: Realization) -> Self {
        self.realization = r;
        self
    }

    /// Inside an outer PID.
    pub fn with_outer(mut self, pid: Pid) -> Self {
        self.outer = Some(pid);
        self
    }
}

/// Reference scaling of the predictor–controller.
#[derive(Debug, Clone, Copy, serde::Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "kebab-case")]
pub enum ReferenceGain {
    /// u = v − F x̂.
    #[default]
    None,
    /// u = N̄ v − F x̂ with N̄ = 1/(C(BF − A)⁻¹B): unit DC gain.
    UnityDc,
}

/// One input: a [`Shape`] (step, ramp, sine, pwl, noise) acting on one signal from `at`,
/// right-continuous there ([`crate::sim::waveform`] for the definitions).
#[derive(Debug, Clone, PartialEq)]
pub struct Input {
    /// Start time (≥ 0; a pwl's first point).
    pub at: f64,
    /// Size of a step (added to the signal's previous value); 0 for the other shapes.
    pub value: f64,
    /// Which signal it acts on.
    pub signal: Signal,
    /// Its time course.
    pub shape: Shape,
}

impl Input {
    /// A step of the reference r.
    pub fn reference(at: f64, value: f64) -> Input {
        Input::step(Signal::Reference, at, value)
    }

    /// A step of the disturbance d added to the plant input.
    pub fn disturbance(at: f64, value: f64) -> Input {
        Input::step(Signal::Disturbance, at, value)
    }

    /// A step of `value` in `signal` at `at`.
    pub fn step(signal: Signal, at: f64, value: f64) -> Input {
        Input {
            at,
            value,
            signal,
            shape: Shape::Step,
        }
    }

    /// A ramp of `slope` in `signal` from `at`.
    pub fn ramp(signal: Signal, at: f64, slope: f64) -> Input {
        Input::shaped(signal, at, Shape::Ramp { slope })
    }

    /// `amplitude·sin(omega·(t − at) + phase)` in `signal` from `at` (ω in rad per time unit,
    /// φ in rad).
    pub fn sine(signal: Signal, at: f64, amplitude: f64, omega: f64, phase: f64) -> Input {
        Input::shaped(
            signal,
            at,
            Shape::Sine {
                amplitude,
                omega,
                phase,
            },
        )
    }

    /// A piecewise-linear signal through `(t, value)` points (times strictly increasing,
    /// checked by [`Loop::assemble`]); it starts at the first point.
    pub fn pwl(signal: Signal, points: Vec<(f64, f64)>) -> Input {
        let at = points.first().map_or(0.0, |p| p.0);
        Input::shaped(signal, at, Shape::Pwl { points })
    }

    /// Zero-order-held white Gaussian noise of standard deviation `std`, one sample every
    /// `sample_time` from `at`, stream `seed` (usually on [`Signal::Measurement`]).
    pub fn noise(signal: Signal, at: f64, std: f64, sample_time: f64, seed: u64) -> Input {
        Input::shaped(
            signal,
            at,
            Shape::Noise {
                std,
                sample_time,
                seed,
            },
        )
    }

    fn shaped(signal: Signal, at: f64, shape: Shape) -> Input {
        Input {
            at,
            value: 0.0,
            signal,
            shape,
        }
    }

    /// The input's offset at time `t`.
    pub fn value_at(&self, t: f64) -> f64 {
        self.shape.value(self.at, self.value, t)
    }
}

/// Which signal an input acts on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Signal {
    /// The reference r.
    Reference,
    /// A disturbance added to the plant input (for the CSTR: to T_jf).
    Disturbance,
    /// An offset added to the measured output the controller sees, `y_m = y + n` (sensor
    /// noise or bias); the plant output `y` itself is not changed.
    Measurement,
    /// One of the reactor's inputs (CSTR plants only; `Tjf` is [`Signal::Disturbance`]).
    Reactor(CstrInput),
}

/// Horizon, output grid and integrator tolerances.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimOptions {
    /// End time (> 0).
    pub t_end: f64,
    /// Output grid step (> 0).
    pub output_step: f64,
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
}

impl SimOptions {
    /// Up to `t_end`, output step 0.01, `rtol = 1e-9`, `atol = 1e-12` (the scenario defaults).
    pub fn until(t_end: f64) -> SimOptions {
        SimOptions {
            t_end,
            output_step: 0.01,
            rtol: 1e-9,
            atol: 1e-12,
        }
    }

    /// With another output step.
    pub fn with_output_step(mut self, dt: f64) -> Self {
        self.output_step = dt;
        self
    }
}

impl Default for SimOptions {
    /// [`SimOptions::until`] 10.
    fn default() -> Self {
        SimOptions::until(10.0)
    }
}

impl PlantModel {
    /// The true delay τ.
    pub fn delay(&self) -> f64 {
        match self {
            PlantModel::Linear(p) => p.transfer.delay(),
            PlantModel::Cstr(c) => c.delay,
        }
    }

    /// The linear transfer function, if the plant is linear.
    pub fn linear(&self) -> Option<&Plant> {
        match self {
            PlantModel::Linear(p) => Some(&p.transfer),
            PlantModel::Cstr(_) => None,
        }
    }
}

impl Loop {
    /// A loop with no inputs and [`SimOptions::default`].
    pub fn new(plant: impl Into<PlantModel>, controller: impl Into<Controller>) -> Loop {
        Loop {
            plant: plant.into(),
            controller: controller.into(),
            inputs: Vec::new(),
            options: SimOptions::default(),
        }
    }

    /// With one more input.
    pub fn with_input(mut self, input: Input) -> Self {
        self.inputs.push(input);
        self
    }

    /// With integration options.
    pub fn with_options(mut self, options: SimOptions) -> Self {
        self.options = options;
        self
    }

    /// The value of one input signal at time `t`: the sum of its inputs at `t`
    /// (right-continuous), i.e. the offset of that signal from its initial value.
    pub fn signal_value(&self, signal: Signal, t: f64) -> f64 {
        self.inputs
            .iter()
            .filter(|i| i.signal == signal)
            .fold(0.0, |acc, i| acc + i.value_at(t))
    }

    /// Parses a scenario (TOML) into a loop ([`crate::sim::scenario::Scenario`]).
    ///
    /// # Errors
    /// [`Error::Scenario`] naming the key.
    pub fn from_toml_str(text: &str) -> Result<Loop> {
        crate::sim::scenario::Scenario::from_toml_str(text)?.into_loop()
    }

    /// Reads a scenario file into a loop.
    ///
    /// # Errors
    /// As [`crate::sim::scenario::Scenario::from_file`] and [`Loop::from_toml_str`].
    pub fn from_file(path: &std::path::Path) -> Result<Loop> {
        crate::sim::scenario::Scenario::from_file(path)?.into_loop()
    }

    /// Reads a scenario file with `--set` overrides applied to it
    /// ([`crate::sim::scenario::Scenario::from_toml_str_with`]).
    ///
    /// # Errors
    /// As [`Loop::from_file`], and [`Error::Scenario`] naming an override's unknown key.
    pub fn from_file_with(
        path: &std::path::Path,
        sets: &[crate::sim::scenario::Override],
    ) -> Result<Loop> {
        crate::sim::scenario::Scenario::from_file_with(path, sets)?.into_loop()
    }

    /// The true delay τ.
    pub fn delay(&self) -> f64 {
        self.plant.delay()
    }

    /// The predictor's model delay τ̂ (τ itself for a controller without a model).
    pub fn model_delay(&self) -> f64 {
        match &self.controller {
            Controller::Predictor(p) => p.model_delay,
            _ => self.delay(),
        }
    }

    /// Sets the true delay τ (the predictor's τ̂ stays).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a negative or non-finite delay.
    pub fn set_delay(&mut self, tau: f64) -> Result<()> {
        match &mut self.plant {
            PlantModel::Linear(p) => p.transfer = p.transfer.with_delay(tau)?,
            PlantModel::Cstr(c) => {
                if !tau.is_finite() || tau < 0.0 {
                    return Err(Error::invalid(
                        Param::Delay,
                        format!("must be a finite number ≥ 0, got {tau}"),
                    ));
                }
                c.delay = tau;
            }
        }
        Ok(())
    }

    /// Replaces the true plant's transfer function, keeping its delay and initial output
    /// (the predictor's model is not changed if it is pinned, see [`Loop::pin_model`]).
    ///
    /// # Errors
    /// [`Error::Scenario`] (`plant.transfer`) when the true plant is not linear.
    pub fn set_transfer(&mut self, g: Plant) -> Result<()> {
        match &mut self.plant {
            PlantModel::Linear(p) => {
                p.transfer = g.with_delay(p.transfer.delay())?;
                Ok(())
            }
            PlantModel::Cstr(_) => Err(linear_required()),
        }
    }

    /// The true plant's linear transfer function.
    ///
    /// # Errors
    /// [`Error::Scenario`] (`plant.transfer`) for a nonlinear plant.
    pub fn linear_plant(&self) -> Result<&Plant> {
        self.plant.linear().ok_or_else(linear_required)
    }

    /// Makes the predictor's model explicit (the true plant's delay-free transfer function,
    /// or the CSTR's linearisation), so that perturbing the plant leaves the controller as
    /// designed. No-op for other controllers or a model already given.
    ///
    /// # Errors
    /// A CSTR whose linearisation fails.
    pub fn pin_model(&mut self) -> Result<()> {
        if let Controller::Predictor(p) = &self.controller
            && p.model.is_none()
        {
            let g = match &self.plant {
                PlantModel::Linear(l) => l.transfer.with_delay(0.0)?,
                PlantModel::Cstr(c) => c.linearization()?.0.with_delay(0.0)?,
            };
            if let Controller::Predictor(p) = &mut self.controller {
                p.model = Some(g);
            }
        }
        Ok(())
    }

    /// The loop without inputs and initial condition (they do not enter the spectrum), with
    /// the predictor's model pinned: the base of every parameter family.
    ///
    /// # Errors
    /// As [`Loop::pin_model`].
    pub fn unforced(&self) -> Result<Loop> {
        let mut b = self.clone();
        b.inputs.clear();
        if let PlantModel::Linear(p) = &mut b.plant {
            p.initial_output = 0.0;
        }
        b.pin_model()?;
        Ok(b)
    }
}

fn linear_required() -> Error {
    Error::scenario(
        "plant.transfer",
        "a linear transfer function is required here",
    )
}
