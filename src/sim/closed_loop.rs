//! The compiled form of a [`Loop`]: its delay equation, integrated by [`crate::sim::dde`] and
//! read off for the spectrum.
//!
//! State layout of the assembled system (documented because `--csv` users see its effects):
//! `[x (plant, n) | x̂ (predictor, n, if any) | PID integral | PID filter state (with a filter)]`.
//! The spectrum reported beside a run is that of the loop without output limits.
//!
//! Signals, with every input right-continuous at its start (inputs of every shape,
//! [`crate::sim::waveform`]; their kinks and jumps are the integrator's breaking points):
//! - plant `x' = A x + B (u + d)`, plant output `y(t) = C x(t − τ)`, measurement seen by the
//!   controller `y_m = y + n` (`n`: the measurement inputs, noise or bias; 0 without them);
//! - static: `u = r − k y_m` (and `y_m` in place of `y` below);
//! - PID alone: `u = PID(r − y)` (parallel form, derivative on the measurement: without a
//!   filter `y' = C A x(t − τ)`, which needs relative degree ≥ 2; see [`crate::design::pid`]);
//! - predictor (paper Fig. 2, eq. 13): `x̂' = A_m x̂ + B_m u + B_m k (y − C_m x̂(t − τ̂))`,
//!   `u = N̄ v − F x̂` with `v = r`, or `v = PID(r − y)` with an outer PID.
//!
//! The initial history is constant: the plant state is `y₀·x_dc` where `x_dc = −A⁻¹B/G(0)` is
//! the equilibrium direction with unit output (so `y = initial_output` on the whole history);
//! everything else starts at zero. With `initial_output ≠ 0` the predictor therefore starts
//! with a nonzero error `x̂ − x`, the situation of the paper's Fig. 5.

use crate::design::pid::{Pid, PidInputs, PidState};
use crate::design::place::{PlacementMethod, place, reference_gain};
use crate::error::Param;
use crate::error::{Error, Result};
use crate::lti::DelayEquation;
use crate::lti::Plant;
use crate::lti::ss::{Realization, StateSpace};
use crate::models::cstr::{CstrInput, CstrPlant};
use crate::sim::dde::DdeSystem;
use crate::sim::model::{Controller, Loop, PlantModel, ReferenceGain, Signal};
use crate::sim::run::Sample;
use crate::sim::waveform::{MAX_NOISE_SAMPLES, Shape};

/// The predictor–controller part of an assembled loop.
#[derive(Debug, Clone)]
pub struct PredictorPart {
    /// The predictor's model (A_m, B_m, C_m).
    pub model: StateSpace,
    /// Injection gain k.
    pub k: f64,
    /// State feedback F (u = N̄ v − F x̂).
    pub f: Vec<f64>,
    /// Reference gain N̄ (1 for [`ReferenceGain::None`]).
    pub nbar: f64,
    /// Model delay τ̂.
    pub model_delay: f64,
    /// Offset of x̂ in the state vector.
    offset: usize,
}

/// The control law of an assembled loop.
#[derive(Debug, Clone)]
enum Law {
    Static { k: f64 },
    Predictor(PredictorPart),
    Pid,
}

/// The PID and where its states sit.
#[derive(Debug, Clone, Copy)]
struct PidPart {
    pid: Pid,
    /// Offset of the integral.
    integral: usize,
    /// Offset of the derivative-filter state (only with a filter).
    filter: Option<usize>,
}

/// Where a delayed state is read from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Lag {
    /// Zero delay: the current state.
    None,
    /// `delayed[i]` of the right-hand side.
    Delay(usize),
}

/// What an input acts on.
#[derive(Debug, Clone, Copy)]
enum Target {
    Reference,
    Disturbance,
    /// The measured output the controller sees (`y_m = y + n`).
    Measurement,
    /// Index into the reactor's input offsets ([`CstrInput::ALL`] order).
    Reactor(usize),
}

/// A step input (kept apart from the other shapes: sorted, summed until the first later one).
#[derive(Debug, Clone, Copy)]
struct Step {
    at: f64,
    value: f64,
    target: Target,
}

/// A ramp, sine, pwl or noise input ([`crate::sim::waveform`]).
#[derive(Debug, Clone)]
struct Wave {
    at: f64,
    shape: Shape,
    target: Target,
}

/// The input offsets at one instant.
#[derive(Debug, Clone, Copy, Default)]
struct Offsets {
    r: f64,
    d: f64,
    /// Measurement offset n and its right derivative.
    n: f64,
    dn: f64,
}

/// A [`Loop`] compiled into a delay equation (a [`DdeSystem`]).
#[derive(Debug, Clone)]
pub struct ClosedLoop {
    /// The true plant (linear, or the CSTR's linearisation), as a realisation.
    plant: StateSpace,
    /// The true plant (or linearisation) as a transfer function with its delay.
    plant_tf: Plant,
    delay: f64,
    law: Law,
    pid: Option<PidPart>,
    /// `C A` of the true plant: `y' = C A x(t − τ)` for the unfiltered derivative.
    ca: Vec<f64>,
    cstr: Option<CstrPlant>,
    steps: Vec<Step>,
    waves: Vec<Wave>,
    /// The horizon (the noise samples' breaking points end there).
    t_end: f64,
    delays: Vec<f64>,
    tau: Lag,
    tau_hat: Lag,
    n: usize,
    x0: Vec<f64>,
}

fn at_key(key: &'static str) -> impl Fn(Error) -> Error {
    move |e: Error| match e {
        Error::Scenario { .. } => e,
        e => Error::scenario(key, e.to_string()),
    }
}

impl Loop {
    /// Compiles the loop into its delay equation: realisations, the predictor's F and N̄, the
    /// state layout (module docs of [`crate::sim::closed_loop`]).
    ///
    /// # Errors
    /// [`Error::Scenario`] naming the field (with the scenario file's key names): non-finite
    /// or negative values, poles that are not conjugate-closed, a design that cannot be built
    /// (uncontrollable model, wrong number of poles), a model of another order, an unfiltered
    /// derivative on a plant of relative degree 1, a reactor input on a linear plant.
    pub fn assemble(&self) -> Result<ClosedLoop> {
        self.check()?;
        let realization = match &self.controller {
            Controller::Predictor(p) => p.realization,
            _ => Realization::Controllable,
        };
        let (plant_tf, plant, cstr, initial_output) = match &self.plant {
            PlantModel::Linear(l) => {
                let ss = StateSpace::from_plant(&l.transfer, realization)
                    .map_err(at_key("plant.transfer"))?;
                (l.transfer.clone(), ss, None, l.initial_output)
            }
            PlantModel::Cstr(c) => {
                let (tf, ss) = c.linearization().map_err(at_key("plant.model"))?;
                (tf, ss, Some(c.clone()), 0.0)
            }
        };
        let n = plant.order();
        let tau = self.delay();
        let (law, outer) = match &self.controller {
            Controller::Static { k } => (Law::Static { k: *k }, None),
            Controller::Pid(pid) => (Law::Pid, Some(*pid)),
            Controller::Predictor(p) => {
                let model = match &p.model {
                    Some(m) => StateSpace::from_plant(m, realization)
                        .map_err(at_key("controller.model_transfer"))?,
                    None => StateSpace::from_plant(&plant_tf, realization)
                        .map_err(at_key("controller.model_transfer"))?,
                };
                if model.order() != n {
                    return Err(Error::scenario(
                        "controller.model_transfer",
                        format!(
                            "model order {} differs from the plant's order {n}",
                            model.order()
                        ),
                    ));
                }
                let placed = place(&model, &p.poles, PlacementMethod::Auto)
                    .map_err(at_key("controller.poles"))?;
                let nbar = match p.reference_gain {
                    ReferenceGain::None => 1.0,
                    ReferenceGain::UnityDc => reference_gain(&model, &placed.f)
                        .map_err(at_key("controller.reference_gain"))?,
                };
                let part = PredictorPart {
                    model,
                    k: p.k,
                    f: placed.f,
                    nbar,
                    model_delay: p.model_delay,
                    offset: n,
                };
                (Law::Predictor(part), p.outer)
            }
        };
        if let Some(pid) = &outer
            && pid.kd != 0.0
            && pid.filter_time().is_none()
            && dot(&plant.c, &plant.b) != 0.0
        {
            return Err(Error::scenario(
                "controller.pid.kd",
                "an unfiltered derivative needs a plant of relative degree ≥ 2 \
                 (y' = C A x(t − τ)); give [controller.pid] filter = N",
            ));
        }
        let ca: Vec<f64> = (0..n)
            .map(|j| (0..n).map(|i| plant.c[i] * plant.a[(i, j)]).sum())
            .collect();
        let mut delays = Vec::new();
        let mut push = |d: f64| -> Lag {
            if d == 0.0 {
                return Lag::None;
            }
            if let Some(i) = delays.iter().position(|&x| x == d) {
                return Lag::Delay(i);
            }
            delays.push(d);
            Lag::Delay(delays.len() - 1)
        };
        let lag_tau = push(tau);
        let lag_tau_hat = match &law {
            Law::Predictor(p) => push(p.model_delay),
            _ => Lag::None,
        };
        let target = |s: Signal| match s {
            Signal::Reference => Target::Reference,
            Signal::Disturbance | Signal::Reactor(CstrInput::Tjf) => Target::Disturbance,
            Signal::Measurement => Target::Measurement,
            Signal::Reactor(u) => {
                Target::Reactor(CstrInput::ALL.iter().position(|&x| x == u).unwrap_or(0))
            }
        };
        let mut steps: Vec<Step> = Vec::new();
        let mut waves: Vec<Wave> = Vec::new();
        for i in &self.inputs {
            match &i.shape {
                Shape::Step => steps.push(Step {
                    at: i.at,
                    value: i.value,
                    target: target(i.signal),
                }),
                shape => waves.push(Wave {
                    at: i.at,
                    shape: shape.clone(),
                    target: target(i.signal),
                }),
            }
        }
        steps.sort_by(|a, b| a.at.total_cmp(&b.at));
        let pid_offset = n + if matches!(law, Law::Predictor(_)) {
            n
        } else {
            0
        };
        // PID states: the integral, plus the derivative-filter state only when there is a filter
        // (an unused state would add a spurious root at s = 0).
        let pid = outer.map(|pid| PidPart {
            pid,
            integral: pid_offset,
            filter: pid.filter_time().map(|_| pid_offset + 1),
        });
        let dim = pid_offset + pid.map_or(0, |p| 1 + usize::from(p.filter.is_some()));
        let mut x0 = vec![0.0; dim];
        if initial_output != 0.0 {
            let xdc = dc_direction(&plant).map_err(at_key("plant.initial_output"))?;
            for i in 0..n {
                x0[i] = initial_output * xdc[i];
            }
            if let Some(f) = pid.and_then(|p| p.filter) {
                x0[f] = initial_output; // bumpless filter start
            }
        }
        Ok(ClosedLoop {
            plant,
            plant_tf,
            delay: tau,
            law,
            pid,
            ca,
            cstr,
            steps,
            waves,
            t_end: self.options.t_end,
            delays,
            tau: lag_tau,
            tau_hat: lag_tau_hat,
            n,
            x0,
        })
    }

    /// The checks a loop built in code needs (a scenario file has passed them already).
    fn check(&self) -> Result<()> {
        let finite = |key: &str, x: f64| {
            if x.is_finite() {
                Ok(())
            } else {
                Err(Error::scenario(key, format!("must be finite, got {x}")))
            }
        };
        let nonneg = |key: &str, x: f64| {
            if x.is_finite() && x >= 0.0 {
                Ok(())
            } else {
                Err(Error::scenario(
                    key,
                    format!("must be a finite number ≥ 0, got {x}"),
                ))
            }
        };
        let positive = |key: &str, x: f64| {
            if x.is_finite() && x > 0.0 {
                Ok(())
            } else {
                Err(Error::scenario(
                    key,
                    format!("must be a finite number > 0, got {x}"),
                ))
            }
        };
        if let PlantModel::Linear(l) = &self.plant {
            finite("plant.initial_output", l.initial_output)?;
        }
        match &self.controller {
            Controller::Static { k } => {
                finite("controller.gain", *k)?;
                if let PlantModel::Linear(l) = &self.plant {
                    l.transfer
                        .check_loop_gain(*k)
                        .map_err(at_key("controller.gain"))?;
                }
            }
            // The loop-gain limit of C·G and its relative degree, as every front end checks.
            Controller::Pid(pid) => {
                if let PlantModel::Linear(l) = &self.plant {
                    crate::design::feedback::Feedback::Pid(*pid)
                        .loop_transfer(&l.transfer)
                        .map_err(at_key("controller.pid"))?;
                }
            }
            Controller::Predictor(p) => {
                finite("controller.gain", p.k)?;
                nonneg("controller.model_delay", p.model_delay)?;
                if p.poles
                    .iter()
                    .any(|z| !z.re.is_finite() || !z.im.is_finite())
                {
                    return Err(Error::scenario("controller.poles", "must be finite"));
                }
                if !crate::sim::scenario::conjugate_closed(&p.poles) {
                    return Err(Error::scenario(
                        "controller.poles",
                        "not conjugate-closed: every complex pole [re, im] needs its conjugate \
                         [re, -im]",
                    ));
                }
                if let Some(m) = &p.model
                    && m.delay() != 0.0
                {
                    return Err(Error::scenario(
                        "controller.model_transfer",
                        "the model is the delay-free G_m(s); its delay is model_delay",
                    ));
                }
            }
        }
        for (i, inp) in self.inputs.iter().enumerate() {
            nonneg(&format!("input[{i}].at"), inp.at)?;
            finite(&format!("input[{i}].value"), inp.value)?;
            inp.shape.check(&format!("input[{i}]"))?;
            if let Shape::Noise { sample_time, .. } = inp.shape
                && (self.options.t_end - inp.at) / sample_time > MAX_NOISE_SAMPLES
            {
                return Err(Error::scenario(
                    format!("input[{i}].sample_time"),
                    format!(
                        "too small: more than {MAX_NOISE_SAMPLES:e} noise samples up to t_end \
                         (each is a breaking point of the integrator)"
                    ),
                ));
            }
            if matches!(inp.signal, Signal::Reactor(_))
                && !matches!(self.plant, PlantModel::Cstr(_))
            {
                return Err(Error::scenario(
                    format!("input[{i}].input"),
                    "only for kind = \"disturbance\" with model = \"cstr\"",
                ));
            }
        }
        let s = &self.options;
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

/// `eq` without state `i` (its row and column removed from every matrix).
fn without_state(eq: &DelayEquation, i: usize) -> Result<DelayEquation> {
    let cut = |a: &faer::Mat<f64>| {
        let m = a.nrows() - 1;
        let k = |r: usize| if r < i { r } else { r + 1 };
        faer::Mat::<f64>::from_fn(m, m, |r, c| a[(k(r), k(c))])
    };
    DelayEquation::new(
        cut(eq.a0()),
        eq.delayed().iter().map(|(t, a)| (*t, cut(a))).collect(),
    )
}

impl ClosedLoop {
    /// The true plant (or the CSTR's linearisation) as a realisation.
    pub fn plant(&self) -> &StateSpace {
        &self.plant
    }

    /// The true plant (or the CSTR's linearisation) as a transfer function with its delay.
    pub fn plant_tf(&self) -> &Plant {
        &self.plant_tf
    }

    /// The true delay τ.
    pub fn delay(&self) -> f64 {
        self.delay
    }

    /// The predictor part, if the controller is the predictor.
    pub fn predictor(&self) -> Option<&PredictorPart> {
        match &self.law {
            Law::Predictor(p) => Some(p),
            _ => None,
        }
    }

    /// The PID (alone or outer), if any.
    pub fn pid(&self) -> Option<&Pid> {
        self.pid.as_ref().map(|p| &p.pid)
    }

    /// The constant initial history.
    pub fn initial_state(&self) -> &[f64] {
        &self.x0
    }

    /// The delay τ̂ the signals read x̂ at (τ without a predictor).
    pub(crate) fn model_delay(&self) -> f64 {
        self.predictor().map_or(self.delay, |p| p.model_delay)
    }

    /// Reference and disturbance at time `t` (inputs are right-continuous).
    pub fn inputs(&self, t: f64) -> (f64, f64) {
        let o = self.offsets(t);
        (o.r, o.d)
    }

    /// The offset `n` added to the measurement at time `t` (`y_m = y + n`).
    pub fn measurement_offset(&self, t: f64) -> f64 {
        self.offsets(t).n
    }

    fn offsets(&self, t: f64) -> Offsets {
        let mut o = Offsets::default();
        for s in &self.steps {
            if s.at > t {
                break;
            }
            match s.target {
                Target::Reference => o.r += s.value,
                Target::Disturbance => o.d += s.value,
                Target::Measurement => o.n += s.value,
                Target::Reactor(_) => {}
            }
        }
        for w in &self.waves {
            match w.target {
                Target::Reference => o.r += w.shape.value(w.at, 0.0, t),
                Target::Disturbance => o.d += w.shape.value(w.at, 0.0, t),
                Target::Measurement => {
                    o.n += w.shape.value(w.at, 0.0, t);
                    o.dn += w.shape.derivative(w.at, t);
                }
                Target::Reactor(_) => {}
            }
        }
        o
    }

    /// All signals at time `t` from the state `z(t)` and the delayed states. The controller
    /// sees the measurement `y_m = y + n`; the sample's `y` is the plant output.
    pub(crate) fn signals(&self, t: f64, z: &[f64], z_tau: &[f64], z_tau_hat: &[f64]) -> Sample {
        self.signals_and_offsets(t, z, z_tau, z_tau_hat).0
    }

    fn signals_and_offsets(
        &self,
        t: f64,
        z: &[f64],
        z_tau: &[f64],
        z_tau_hat: &[f64],
    ) -> (Sample, Offsets) {
        let n = self.n;
        let o = self.offsets(t);
        let (r, d) = (o.r, o.d);
        let y = dot(&self.plant.c, &z_tau[..n]);
        let y_m = y + o.n;
        let pid_out = self.pid.as_ref().map(|p| {
            p.pid
                .output(&self.pid_state(p, z), &self.pid_inputs(t, &o, y_m, z_tau))
                .u
        });
        let (u, y_hat) = match &self.law {
            Law::Predictor(p) => {
                let xh = &z[p.offset..p.offset + n];
                let y_hat = dot(&p.model.c, &z_tau_hat[p.offset..p.offset + n]);
                let v = pid_out.unwrap_or(r);
                (p.nbar * v - dot(&p.f, xh), y_hat)
            }
            Law::Pid => (pid_out.unwrap_or(0.0), f64::NAN),
            Law::Static { k } => (r - k * y_m, f64::NAN),
        };
        (
            Sample {
                t,
                r,
                y,
                u,
                d,
                y_hat,
                e_y: y_hat - y,
            },
            o,
        )
    }

    fn pid_state(&self, p: &PidPart, z: &[f64]) -> PidState {
        PidState {
            integral: z[p.integral],
            filter: p.filter.map_or(0.0, |i| z[i]),
        }
    }

    /// The PID's inputs from the measurement `y_m = y + n`.
    fn pid_inputs(&self, t: f64, o: &Offsets, y_m: f64, z_tau: &[f64]) -> PidInputs {
        // y'(t) = C x'(t − τ): C A x(t − τ) for a linear plant (C B = 0), the reactor's own
        // dC_A/dt at t − τ for the CSTR (T_jf does not enter it); plus n'(t).
        let dy = match &self.cstr {
            Some(c) => c.rhs(&self.model_inputs(t - self.delay), 0.0, &z_tau[..3])[0],
            None => dot(&self.ca, &z_tau[..self.n]),
        };
        PidInputs {
            r: o.r,
            y: y_m,
            dy: dy + o.dn,
        }
    }

    /// Offsets of the reactor's inputs (T_jf, F, F_jf, C_Af, T_f) from their steady values at
    /// time `t`, from the reactor-input steps.
    fn model_inputs(&self, t: f64) -> [f64; 5] {
        let mut off = [0.0; 5];
        for s in &self.steps {
            if s.at > t {
                break;
            }
            if let Target::Reactor(i) = s.target {
                off[i] += s.value;
            }
        }
        for w in &self.waves {
            if let Target::Reactor(i) = w.target {
                off[i] += w.shape.value(w.at, 0.0, t);
            }
        }
        off
    }

    fn lagged<'a>(&self, lag: Lag, z: &'a [f64], delayed: &[&'a [f64]]) -> &'a [f64] {
        match lag {
            Lag::None => z,
            Lag::Delay(i) => delayed[i],
        }
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// `x_dc = −A⁻¹B / G(0)`: the equilibrium state direction with unit output.
fn dc_direction(ss: &StateSpace) -> Result<Vec<f64>> {
    let n = ss.order();
    let m = faer::Mat::<f64>::from_fn(n, n, |i, j| -ss.a[(i, j)]);
    let x = crate::lti::ss::solve(&m, &ss.b).ok_or_else(|| {
        Error::invalid(
            Param::InitialOutput,
            "the plant has a pole at s = 0: no equilibrium state",
        )
    })?;
    let g0 = dot(&ss.c, &x);
    if g0 == 0.0 {
        return Err(Error::invalid(
            Param::InitialOutput,
            "G(0) = 0: no equilibrium with a nonzero output",
        ));
    }
    Ok(x.iter().map(|v| v / g0).collect())
}

impl DdeSystem for ClosedLoop {
    fn dim(&self) -> usize {
        self.x0.len()
    }

    fn delays(&self) -> &[f64] {
        &self.delays
    }

    fn rhs(&self, t: f64, z: &[f64], delayed: &[&[f64]], dz: &mut [f64]) {
        let z_tau = self.lagged(self.tau, z, delayed);
        let z_tau_hat = self.lagged(self.tau_hat, z, delayed);
        let (s, off) = self.signals_and_offsets(t, z, z_tau, z_tau_hat);
        let n = self.n;
        if let Some(c) = &self.cstr {
            let f = c.rhs(&self.model_inputs(t), s.u + s.d, &z[..3]);
            dz[..3].copy_from_slice(&f);
        } else {
            let a = &self.plant.a;
            for i in 0..n {
                let mut v = self.plant.b[i] * (s.u + s.d);
                for j in 0..n {
                    v += a[(i, j)] * z[j];
                }
                dz[i] = v;
            }
        }
        if let Law::Predictor(p) = &self.law {
            let o = p.offset;
            let xh = &z[o..o + n];
            let inj = p.k * (s.y + off.n - s.y_hat);
            for i in 0..n {
                let mut v = p.model.b[i] * (s.u + inj);
                for j in 0..n {
                    v += p.model.a[(i, j)] * xh[j];
                }
                dz[o + i] = v;
            }
        }
        if let Some(p) = &self.pid {
            let ds = p.pid.state_derivative(
                &self.pid_state(p, z),
                &self.pid_inputs(t, &off, s.y + off.n, z_tau),
            );
            dz[p.integral] = ds.integral;
            if let Some(f) = p.filter {
                dz[f] = ds.filter;
            }
        }
    }

    fn discontinuities(&self) -> Vec<f64> {
        let mut b: Vec<f64> = self.steps.iter().map(|s| s.at).collect();
        for w in &self.waves {
            b.extend(w.shape.breaks(w.at, self.t_end));
        }
        b
    }
}

impl ClosedLoop {
    /// The linear delay equation `z' = A₀ z + Σ_j A_j z(t − τ_j)` of the assembled loop with
    /// its inputs at zero, read off the right-hand side column by column (exact for a linear
    /// loop: the system that is simulated is the system whose spectrum is reported; for the
    /// CSTR, central differences give its linearisation).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] if the matrices are not finite.
    pub fn delay_equation(&self) -> Result<DelayEquation> {
        // Output limits make the loop nonlinear: the spectrum is that of the unsaturated loop.
        let mut unsat = self.clone();
        if let Some(p) = unsat.pid.as_mut() {
            p.pid.limits = None;
        }
        unsat.delay_equation_linear()
    }

    /// [`ClosedLoop::delay_equation`] of the loop's own dynamics, whose roots are the loop's
    /// spectrum: with ki = 0 the PID's integral state feeds nothing (its column is zero in
    /// every matrix), det Δ = s·det Δ', and its root s = 0 is not the loop's (a PD controller
    /// has no integral state); the loop is Δ' (as `roots --kp` and `PidLoop::spectral_count`).
    ///
    /// # Errors
    /// As [`ClosedLoop::delay_equation`].
    pub fn loop_equation(&self) -> Result<DelayEquation> {
        let eq = self.delay_equation()?;
        match &self.pid {
            Some(p) if p.pid.ki == 0.0 => without_state(&eq, p.integral),
            _ => Ok(eq),
        }
    }

    fn delay_equation_linear(&self) -> Result<DelayEquation> {
        let m = self.dim();
        let nd = self.delays.len();
        let zero = vec![0.0; m];
        let t = -1.0; // before every step input: r = d = 0
        let mut col = vec![0.0; m];
        let mut col2 = vec![0.0; m];
        // Central differences: exact for a linear loop with any step (1 is used); for the
        // nonlinear reactor a small relative step gives its Jacobian (the linearisation).
        let step = |i: usize| match &self.cstr {
            Some(c) if i < 3 => 1e-6 * c.steady[i].abs().max(1e-3),
            Some(_) => 1e-6,
            None => 1.0,
        };
        let mut probe = |which: Option<usize>, i: usize, out: &mut faer::Mat<f64>| {
            let h = step(i);
            for (sign, buf) in [(1.0, &mut col), (-1.0, &mut col2)] {
                let mut e = vec![0.0; m];
                e[i] = sign * h;
                let z: &[f64] = if which.is_none() { &e } else { &zero };
                let delayed: Vec<&[f64]> = (0..nd)
                    .map(|j| if which == Some(j) { &e[..] } else { &zero[..] })
                    .collect();
                self.rhs(t, z, &delayed, buf);
            }
            for r in 0..m {
                out[(r, i)] = (col[r] - col2[r]) / (2.0 * h);
            }
        };
        let mut a0 = faer::Mat::<f64>::zeros(m, m);
        for i in 0..m {
            probe(None, i, &mut a0);
        }
        let mut terms = Vec::with_capacity(nd);
        for j in 0..nd {
            let mut aj = faer::Mat::<f64>::zeros(m, m);
            for i in 0..m {
                probe(Some(j), i, &mut aj);
            }
            terms.push((self.delays[j], aj));
        }
        DelayEquation::new(a0, terms)
    }
}
