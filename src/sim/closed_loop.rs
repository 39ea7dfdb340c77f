//! Closed-loop experiments: a [`Scenario`] assembled into a delay equation, integrated, and
//! summarised (issue 3, item 6).
//!
//! State layout of the assembled system (documented because `--csv` users see its effects):
//! `[x (plant, n) | x̂ (predictor, n, if any) | PID integral | PID filter state (with a filter)]`.
//! The spectrum reported beside a run is that of the loop without output limits.
//!
//! Signals, with every input right-continuous at its step time:
//! - plant `x' = A x + B (u + d)`, measured output `y(t) = C x(t − τ)`;
//! - static: `u = r − k y`;
//! - PID alone: `u = PID(r − y)` (parallel form, derivative on the measurement: without a
//!   filter `y' = C A x(t − τ)`, which needs relative degree ≥ 2; see [`crate::design::pid`]);
//! - predictor (paper Fig. 2, eq. 13): `x̂' = A_m x̂ + B_m u + B_m k (y − C_m x̂(t − τ̂))`,
//!   `u = N̄ v − F x̂` with `v = r`, or `v = PID(r − y)` when `[controller.pid]` is given.
//!
//! The initial history is constant: the plant state is `y₀·x_dc` where `x_dc = −A⁻¹B/G(0)` is
//! the equilibrium direction with unit output (so `y = initial_output` on the whole history);
//! everything else starts at zero. With `initial_output ≠ 0` the predictor therefore starts
//! with a nonzero error `x̂ − x`, the situation of the paper's Fig. 5.

use crate::design::pid::{Pid, PidInputs, PidState};
use crate::design::place::{PlacementMethod, place, reference_gain};
use crate::error::{Error, Result};
use crate::lti::Plant;
use crate::lti::ss::{Realization, StateSpace};
use crate::sim::cstr::{CstrInput, CstrOutput, CstrParams};
use crate::sim::dde::{
    DdeSolver, DdeSystem, History, Observer, SolverOptions, SolverStats, solve_observed,
};
use crate::sim::scenario::{ControllerKind, InputKind, ReferenceGain, Scenario};

/// The predictor–controller part of an assembled loop.
#[derive(Debug, Clone)]
pub struct PredictorPart {
    /// The predictor's model (A_m, B_m, C_m).
    pub model: StateSpace,
    /// Injection gain k.
    pub k: f64,
    /// State feedback F (u = N̄ v − F x̂).
    pub f: Vec<f64>,
    /// Reference gain N̄ (1 when `reference_gain = "none"`).
    pub nbar: f64,
    /// Model delay τ̂.
    pub model_delay: f64,
}

/// The nonlinear CSTR of Section 4 as the true plant, in deviation variables around one of
/// its steady states (`[plant] model = "cstr"`): state `x − x_ss` (C_A, T, T_j), input
/// `u = T_jf − T_jf,ss`, measured output `y(t) = C_A(t − τ) − C_A,ss`.
#[derive(Debug, Clone)]
pub struct CstrPlant {
    /// Parameters and steady inputs.
    pub params: CstrParams,
    /// The operating point (C_A, T, T_j).
    pub steady: [f64; 3],
}

impl CstrPlant {
    /// Builds the reactor, its operating point and its linearisation T_jf → C_A.
    fn from_scenario(sc: &Scenario) -> Result<(Plant, StateSpace, CstrPlant)> {
        let mut params = CstrParams::default();
        for (k, v) in &sc.plant.cstr {
            params
                .set(k, *v)
                .map_err(|e| Error::scenario(format!("plant.cstr.{k}"), e.to_string()))?;
        }
        let states = crate::sim::cstr::steady_states(&params)
            .map_err(|e| Error::scenario("plant.cstr", e.to_string()))?
            .steady_states;
        let idx = sc.plant.steady_state.unwrap_or(0);
        let st = states.get(idx).ok_or_else(|| {
            Error::scenario(
                "plant.steady_state",
                format!(
                    "the reactor has {} steady state(s) for these inputs, got index {idx}",
                    states.len()
                ),
            )
        })?;
        let x = st.x();
        let tf = crate::sim::cstr::transfer_function(
            &params,
            &x,
            CstrInput::Tjf,
            CstrOutput::CA,
            sc.plant.delay,
        )
        .map_err(|e| Error::scenario("plant.model", e.to_string()))?;
        let j = crate::sim::cstr::jacobian(&params, &x);
        let a = faer::Mat::<f64>::from_fn(3, 3, |r, c| j[r][c]);
        let b = crate::sim::cstr::input_column(&params, &x, CstrInput::Tjf).to_vec();
        let ss = StateSpace::new(a, b, vec![1.0, 0.0, 0.0], 0.0)?;
        Ok((tf, ss, CstrPlant { params, steady: x }))
    }

    /// Deviation dynamics with input offsets `off` (T_jf, F, F_jf, C_Af, T_f) plus `u` on T_jf.
    fn rhs(&self, off: &[f64; 5], u: f64, dx: &[f64]) -> [f64; 3] {
        let mut p = self.params.clone();
        p.Tjf += u + off[0];
        p.F += off[1];
        p.Fjf += off[2];
        p.CAf += off[3];
        p.Tf += off[4];
        let x = [
            self.steady[0] + dx[0],
            self.steady[1] + dx[1],
            self.steady[2] + dx[2],
        ];
        crate::sim::cstr::rhs(&p, &x)
    }
}

/// A scenario turned into a delay equation.
#[derive(Debug, Clone)]
pub struct ClosedLoop {
    /// The true plant (linear), as a realisation.
    pub plant: StateSpace,
    /// The true plant as a transfer function with its delay.
    pub plant_tf: Plant,
    /// True delay τ.
    pub delay: f64,
    /// Controller structure.
    pub kind: ControllerKind,
    /// Static gain (type = "static").
    pub static_gain: f64,
    /// Predictor part (type = "predictor").
    pub predictor: Option<PredictorPart>,
    /// PID: alone (type = "pid") or the predictor's outer loop.
    pub pid: Option<Pid>,
    /// Offset of the PID states `(integral, filter)` in the state vector.
    pid_offset: usize,
    /// `C A` of the true plant: `y' = C A x(t − τ)` for the unfiltered derivative.
    ca: Vec<f64>,
    /// The nonlinear CSTR as the true plant (`model = "cstr"`); `plant` is then its
    /// linearisation at the operating point.
    pub cstr: Option<CstrPlant>,
    steps: Vec<(f64, InputKind, f64, Option<CstrInput>)>,
    delays: Vec<f64>,
    /// Index into `delays` of τ and τ̂ (`usize::MAX` when that delay is zero).
    idx_tau: usize,
    idx_tau_hat: usize,
    n: usize,
    x0: Vec<f64>,
}

/// One row of the output table.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Sample {
    /// Time.
    pub t: f64,
    /// Reference r.
    pub r: f64,
    /// Measured output y = C x(t − τ).
    pub y: f64,
    /// Plant input u (without the disturbance).
    pub u: f64,
    /// Disturbance d.
    pub d: f64,
    /// Predictor output ŷ = C x̂(t − τ̂) (NaN without a predictor).
    pub y_hat: f64,
    /// Prediction error e_y = ŷ − y (NaN without a predictor).
    pub e_y: f64,
}

/// Step-response figures of merit.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ResponseSummary {
    /// Largest value of y.
    pub peak: f64,
    /// Time of the peak.
    pub peak_time: f64,
    /// Last time y is outside ±2 % of its final change (None if it never settles inside the run).
    pub settling_time: Option<f64>,
    /// r − y at the end of the run.
    pub steady_state_error: f64,
    /// ∫|r − y| dt.
    pub iae: f64,
    /// ∫(r − y)² dt.
    pub ise: f64,
}

/// Result of [`simulate`].
#[derive(Debug, Clone, serde::Serialize)]
pub struct SimulationResult {
    /// The output table.
    pub samples: Vec<Sample>,
    /// Figures of merit.
    pub summary: ResponseSummary,
    /// Integrator counters.
    #[serde(skip)]
    pub stats: SolverStats,
    /// Accepted steps.
    pub steps: usize,
    /// Rejected steps.
    pub rejected_steps: usize,
}

impl ClosedLoop {
    /// Assembles the loop described by `scenario` (linear plants only; `model = "cstr"`
    /// scenarios are assembled by the CSTR module).
    ///
    /// # Errors
    /// [`Error::Scenario`] naming the key for an unparsable transfer function or a design that
    /// cannot be built (uncontrollable model, wrong number of poles), or an unsupported
    /// combination.
    pub fn from_scenario(sc: &Scenario) -> Result<ClosedLoop> {
        let at_key = |key: &str| {
            let key = key.to_string();
            move |e: Error| Error::scenario(key.clone(), e.to_string())
        };
        let realization: Realization = match &sc.controller.realization {
            Some(r) => r.parse().map_err(at_key("controller.realization"))?,
            None => Realization::Controllable,
        };
        let (plant_tf, plant, cstr) = match (&sc.plant.transfer, &sc.plant.model) {
            (Some(transfer), _) => {
                let plant_tf = delay_free(transfer, "plant.transfer")?
                    .with_delay(sc.plant.delay)
                    .map_err(at_key("plant.delay"))?;
                let plant = StateSpace::from_plant(&plant_tf, realization)
                    .map_err(at_key("plant.transfer"))?;
                (plant_tf, plant, None)
            }
            (None, _) => {
                let (tf, ss, cp) = CstrPlant::from_scenario(sc)?;
                (tf, ss, Some(cp))
            }
        };
        let n = plant.order();
        let c = &sc.controller;
        let tau = sc.plant.delay;
        let mut predictor = None;
        let mut tau_hat = tau;
        match c.kind {
            ControllerKind::Predictor => {
                let model_tf = match &c.model_transfer {
                    Some(m) => delay_free(m, "controller.model_transfer")?,
                    None => plant_tf.clone(),
                };
                let model = StateSpace::from_plant(&model_tf, realization)
                    .map_err(at_key("controller.model_transfer"))?;
                if model.order() != n {
                    return Err(Error::scenario(
                        "controller.model_transfer",
                        format!(
                            "model order {} differs from the plant's order {n}",
                            model.order()
                        ),
                    ));
                }
                let poles: Vec<_> = c.poles.iter().map(|p| p.to_complex()).collect();
                let placed = place(&model, &poles, PlacementMethod::Auto)
                    .map_err(at_key("controller.poles"))?;
                let nbar = match c.reference_gain {
                    ReferenceGain::None => 1.0,
                    ReferenceGain::UnityDc => reference_gain(&model, &placed.f)
                        .map_err(at_key("controller.reference_gain"))?,
                };
                tau_hat = c.model_delay.unwrap_or(tau);
                predictor = Some(PredictorPart {
                    model,
                    k: c.gain.unwrap_or(0.0),
                    f: placed.f,
                    nbar,
                    model_delay: tau_hat,
                });
            }
            ControllerKind::Static | ControllerKind::Pid => {}
        }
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
                if pid.kd != 0.0 && pid.filter_time().is_none() && dot(&plant.c, &plant.b) != 0.0 {
                    return Err(Error::scenario(
                        "controller.pid.kd",
                        "an unfiltered derivative needs a plant of relative degree ≥ 2 \
                         (y' = C A x(t − τ)); give [controller.pid] filter = N",
                    ));
                }
                Some(pid)
            }
        };
        let ca: Vec<f64> = (0..n)
            .map(|j| (0..n).map(|i| plant.c[i] * plant.a[(i, j)]).sum())
            .collect();
        let mut delays = Vec::new();
        let mut push = |d: f64| -> usize {
            if d == 0.0 {
                return usize::MAX;
            }
            if let Some(i) = delays.iter().position(|&x| x == d) {
                return i;
            }
            delays.push(d);
            delays.len() - 1
        };
        let idx_tau = push(tau);
        let idx_tau_hat = if predictor.is_some() {
            push(tau_hat)
        } else {
            usize::MAX
        };
        let mut steps: Vec<_> = sc
            .input
            .iter()
            .map(|i| {
                (
                    i.at,
                    i.kind,
                    i.value,
                    i.input.as_deref().and_then(|n| n.parse().ok()),
                )
            })
            .collect();
        steps.sort_by(|a, b| a.0.total_cmp(&b.0));
        let pid_offset = n + if predictor.is_some() { n } else { 0 };
        // PID states: the integral, plus the derivative-filter state only when there is a filter
        // (an unused state would add a spurious root at s = 0).
        let pid_states = pid.map_or(0, |p| if p.filter_time().is_some() { 2 } else { 1 });
        let dim = pid_offset + pid_states;
        let mut x0 = vec![0.0; dim];
        if sc.plant.initial_output != 0.0 {
            let xdc = dc_direction(&plant).map_err(at_key("plant.initial_output"))?;
            for i in 0..n {
                x0[i] = sc.plant.initial_output * xdc[i];
            }
            if pid_states == 2 {
                x0[pid_offset + 1] = sc.plant.initial_output; // bumpless filter start
            }
        }
        Ok(ClosedLoop {
            plant,
            plant_tf,
            delay: tau,
            kind: c.kind,
            static_gain: c.gain.unwrap_or(0.0),
            predictor,
            pid,
            pid_offset,
            ca,
            cstr,
            steps,
            delays,
            idx_tau,
            idx_tau_hat,
            n,
            x0,
        })
    }

    /// Reference and disturbance at time `t` (steps are right-continuous).
    pub fn inputs(&self, t: f64) -> (f64, f64) {
        let (mut r, mut d) = (0.0, 0.0);
        for &(at, kind, v, named) in &self.steps {
            if at > t {
                break;
            }
            match (kind, named) {
                (InputKind::Reference, _) => r += v,
                (InputKind::Disturbance, None | Some(CstrInput::Tjf)) => d += v,
                (InputKind::Disturbance, Some(_)) => {}
            }
        }
        (r, d)
    }

    /// All signals at time `t` from the state `z(t)` and the delayed states.
    fn signals(&self, t: f64, z: &[f64], z_tau: &[f64], z_tau_hat: &[f64]) -> Sample {
        let n = self.n;
        let (r, d) = self.inputs(t);
        let y = dot(&self.plant.c, &z_tau[..n]);
        let pid_out = self.pid.as_ref().map(|pid| {
            pid.output(&self.pid_state(z), &self.pid_inputs(t, r, y, z_tau))
                .u
        });
        let (u, y_hat) = match (&self.kind, &self.predictor) {
            (ControllerKind::Predictor, Some(p)) => {
                let xh = &z[n..2 * n];
                let y_hat = dot(&p.model.c, &z_tau_hat[n..2 * n]);
                let v = pid_out.unwrap_or(r);
                (p.nbar * v - dot(&p.f, xh), y_hat)
            }
            (ControllerKind::Pid, _) => (pid_out.unwrap_or(0.0), f64::NAN),
            _ => (r - self.static_gain * y, f64::NAN),
        };
        Sample {
            t,
            r,
            y,
            u,
            d,
            y_hat,
            e_y: y_hat - y,
        }
    }

    fn pid_state(&self, z: &[f64]) -> PidState {
        PidState {
            integral: z[self.pid_offset],
            filter: z.get(self.pid_offset + 1).copied().unwrap_or(0.0),
        }
    }

    fn pid_inputs(&self, t: f64, r: f64, y: f64, z_tau: &[f64]) -> PidInputs {
        // y'(t) = C x'(t − τ): C A x(t − τ) for a linear plant (C B = 0), the reactor's own
        // dC_A/dt at t − τ for the CSTR (T_jf does not enter it).
        let dy = match &self.cstr {
            Some(c) => c.rhs(&self.model_inputs(t - self.delay), 0.0, &z_tau[..3])[0],
            None => dot(&self.ca, &z_tau[..self.n]),
        };
        PidInputs { r, y, dy }
    }

    /// Offsets of the reactor's inputs (T_jf, F, F_jf, C_Af, T_f) from their steady values at
    /// time `t`, from the `input = "..."` disturbance steps.
    fn model_inputs(&self, t: f64) -> [f64; 5] {
        let mut off = [0.0; 5];
        for &(at, kind, v, named) in &self.steps {
            if at > t {
                break;
            }
            if let (InputKind::Disturbance, Some(u)) = (kind, named) {
                if u != CstrInput::Tjf {
                    off[CstrInput::ALL.iter().position(|&x| x == u).unwrap_or(0)] += v;
                }
            }
        }
        off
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

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// `x_dc = −A⁻¹B / G(0)`: the equilibrium state direction with unit output.
fn dc_direction(ss: &StateSpace) -> Result<Vec<f64>> {
    let n = ss.order();
    let m = faer::Mat::<f64>::from_fn(n, n, |i, j| -ss.a[(i, j)]);
    let x = crate::lti::ss::solve(&m, &ss.b).ok_or_else(|| {
        Error::invalid(
            "initial_output",
            "the plant has a pole at s = 0: no equilibrium state",
        )
    })?;
    let g0 = dot(&ss.c, &x);
    if g0 == 0.0 {
        return Err(Error::invalid(
            "initial_output",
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
        let z_tau = if self.idx_tau == usize::MAX {
            z
        } else {
            delayed[self.idx_tau]
        };
        let z_tau_hat = if self.idx_tau_hat == usize::MAX {
            z
        } else {
            delayed[self.idx_tau_hat]
        };
        let s = self.signals(t, z, z_tau, z_tau_hat);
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
        if let Some(p) = &self.predictor {
            let xh = &z[n..2 * n];
            let inj = p.k * (s.y - s.y_hat);
            for i in 0..n {
                let mut v = p.model.b[i] * (s.u + inj);
                for j in 0..n {
                    v += p.model.a[(i, j)] * xh[j];
                }
                dz[n + i] = v;
            }
        }
        if let Some(pid) = &self.pid {
            let ds = pid.state_derivative(&self.pid_state(z), &self.pid_inputs(t, s.r, s.y, z_tau));
            dz[self.pid_offset] = ds.integral;
            if let Some(w) = dz.get_mut(self.pid_offset + 1) {
                *w = ds.filter;
            }
        }
    }

    fn discontinuities(&self) -> Vec<f64> {
        self.steps.iter().map(|s| s.0).collect()
    }
}

/// Samples every signal on the output grid, evaluating the delayed states from the dense
/// output.
struct SignalSampler<'a> {
    lp: &'a ClosedLoop,
    dt: f64,
    t_end: f64,
    next: usize,
    samples: Vec<Sample>,
    buf: [Vec<f64>; 3],
}

impl SignalSampler<'_> {
    fn sample(&mut self, solver: &DdeSolver<'_>, t: f64) -> Result<()> {
        let [z, zt, zh] = &mut self.buf;
        if t > solver.t_prev() {
            solver.eval_last(t, z);
        } else {
            solver.eval(t, z)?;
        }
        solver.eval(t - self.lp.delay, zt)?;
        let th = self
            .lp
            .predictor
            .as_ref()
            .map_or(self.lp.delay, |p| p.model_delay);
        if th == self.lp.delay {
            zh.copy_from_slice(zt);
        } else if self.lp.predictor.is_some() {
            solver.eval(t - th, zh)?;
        }
        self.samples.push(self.lp.signals(t, z, zt, zh));
        Ok(())
    }
}

impl Observer for SignalSampler<'_> {
    fn observe(&mut self, solver: &DdeSolver<'_>) -> Result<()> {
        loop {
            let tg = (self.next as f64 * self.dt).min(self.t_end);
            if tg > solver.t()
                || (self.next > 0 && self.samples.last().is_some_and(|s| s.t >= self.t_end))
            {
                return Ok(());
            }
            self.sample(solver, tg)?;
            self.next += 1;
        }
    }
}

/// Runs a scenario with a linear plant.
///
/// # Errors
/// As [`ClosedLoop::from_scenario`], or an integrator failure.
pub fn simulate(sc: &Scenario) -> Result<(ClosedLoop, SimulationResult)> {
    let lp = ClosedLoop::from_scenario(sc)?;
    let res = simulate_loop(&lp, sc)?;
    Ok((lp, res))
}

/// Integrates an assembled loop on the scenario's grid.
///
/// # Errors
/// Integrator failures.
pub fn simulate_loop(lp: &ClosedLoop, sc: &Scenario) -> Result<SimulationResult> {
    let sim = &sc.simulation;
    let opts = SolverOptions {
        rtol: sim.rtol,
        atol: sim.atol,
        ..Default::default()
    };
    let history = History::Constant(lp.x0.clone());
    let dim = lp.dim();
    let mut sampler = SignalSampler {
        lp,
        dt: sim.output_step,
        t_end: sim.t_end,
        next: 0,
        samples: Vec::with_capacity((sim.t_end / sim.output_step) as usize + 2),
        buf: [vec![0.0; dim], vec![0.0; dim], vec![0.0; dim]],
    };
    // t = 0 itself, from the history.
    let solver = solve_observed(lp, &history, 0.0, sim.t_end, &opts, &mut sampler)?;
    let stats = solver.stats();
    let summary = summarize(&sampler.samples);
    Ok(SimulationResult {
        samples: sampler.samples,
        summary,
        stats,
        steps: stats.steps,
        rejected_steps: stats.rejected,
    })
}

/// Figures of merit of a sampled response.
pub fn summarize(s: &[Sample]) -> ResponseSummary {
    let mut peak = f64::NEG_INFINITY;
    let mut peak_time = 0.0;
    let (mut iae, mut ise) = (0.0, 0.0);
    for (i, x) in s.iter().enumerate() {
        if x.y > peak {
            peak = x.y;
            peak_time = x.t;
        }
        if i > 0 {
            let p = &s[i - 1];
            let h = x.t - p.t;
            let (e0, e1) = (p.r - p.y, x.r - x.y);
            iae += 0.5 * h * (e0.abs() + e1.abs());
            ise += 0.5 * h * (e0 * e0 + e1 * e1);
        }
    }
    let last = s.last().copied();
    let first = s.first().copied();
    let settling_time = match (first, last) {
        (Some(f), Some(l)) => {
            let band = 0.02 * (l.y - f.y).abs().max(1e-300);
            let outside = s.iter().rposition(|x| (x.y - l.y).abs() > band);
            match outside {
                None => Some(f.t),
                Some(i) if i + 1 < s.len() => Some(s[i + 1].t),
                Some(_) => None,
            }
        }
        _ => None,
    };
    ResponseSummary {
        peak,
        peak_time,
        settling_time,
        steady_state_error: last.map_or(f64::NAN, |l| l.r - l.y),
        iae,
        ise,
    }
}

impl ClosedLoop {
    /// The linear delay equation `z' = A₀ z + Σ_j A_j z(t − τ_j)` of the assembled loop with
    /// its inputs at zero, read off the right-hand side column by column (exact for a linear
    /// loop: the system that is simulated is the system whose spectrum is reported).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] if the matrices are not finite.
    pub fn delay_equation(&self) -> Result<crate::stability::roots::DelayEquation> {
        // Output limits make the loop nonlinear: the spectrum is that of the unsaturated loop.
        let mut unsat = self.clone();
        if let Some(p) = unsat.pid.as_mut() {
            p.limits = None;
        }
        unsat.delay_equation_linear()
    }

    fn delay_equation_linear(&self) -> Result<crate::stability::roots::DelayEquation> {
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
        crate::stability::roots::DelayEquation::new(a0, terms)
    }
}

/// A scenario that has been run: the loop, its exact spectrum, and the sampled signals.
#[derive(Debug, Clone)]
pub struct ScenarioRun {
    /// The assembled loop.
    pub closed_loop: ClosedLoop,
    /// Rightmost roots of the loop's characteristic equation.
    pub spectrum: crate::stability::roots::RightmostRoots,
    /// Signals and figures of merit.
    pub result: SimulationResult,
}

/// The `simulate --json` summary.
#[derive(Debug, Clone, serde::Serialize)]
pub struct ScenarioReport {
    /// Stable by the exact spectrum (spectral abscissa < 0), not by the trajectory.
    pub stable: bool,
    /// Spectral abscissa of the closed loop.
    pub spectral_abscissa: f64,
    /// The rightmost closed-loop roots.
    pub rightmost_roots: Vec<crate::stability::roots::CharRoot>,
    /// Figures of merit of y.
    #[serde(flatten)]
    pub summary: ResponseSummary,
    /// Accepted integrator steps.
    pub steps: usize,
    /// Rejected integrator steps.
    pub rejected_steps: usize,
    /// Rows in the output table.
    pub rows: usize,
    /// Predictor gain F (predictor only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub f: Option<Vec<f64>>,
    /// Reference gain N̄ (predictor only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub nbar: Option<f64>,
}

/// Assembles, analyses and simulates a scenario.
///
/// # Errors
/// As [`ClosedLoop::from_scenario`], the spectral method, or the integrator.
pub fn run_scenario(sc: &Scenario) -> Result<ScenarioRun> {
    let lp = ClosedLoop::from_scenario(sc)?;
    let eq = lp.delay_equation()?;
    let spectrum = crate::stability::roots::rightmost_roots(
        &eq,
        &crate::stability::roots::RootsOptions {
            count: 6,
            nodes: None,
        },
    )?;
    let result = simulate_loop(&lp, sc)?;
    Ok(ScenarioRun {
        closed_loop: lp,
        spectrum,
        result,
    })
}

impl ScenarioRun {
    /// Stable by the exact spectrum.
    pub fn stable(&self) -> bool {
        self.spectrum.spectral_abscissa < 0.0
    }

    /// The summary printed by `simulate`.
    pub fn report(&self) -> ScenarioReport {
        let p = self.closed_loop.predictor.as_ref();
        ScenarioReport {
            stable: self.stable(),
            spectral_abscissa: self.spectrum.spectral_abscissa,
            rightmost_roots: self.spectrum.roots.clone(),
            summary: ResponseSummary {
                // An unstable loop does not settle, whatever the trajectory did within the run.
                settling_time: self.result.summary.settling_time.filter(|_| self.stable()),
                ..self.result.summary
            },
            steps: self.result.steps,
            rejected_steps: self.result.rejected_steps,
            rows: self.result.samples.len(),
            f: p.map(|p| p.f.clone()),
            nbar: p.map(|p| p.nbar),
        }
    }

    /// The output table as CSV with a header line: `t,r,y,u,d` plus `y_hat,e_y` for the
    /// predictor.
    pub fn csv(&self) -> String {
        let pred = self.closed_loop.predictor.is_some();
        let mut s = String::with_capacity(self.result.samples.len() * 64);
        s.push_str(if pred {
            "t,r,y,u,d,y_hat,e_y\n"
        } else {
            "t,r,y,u,d\n"
        });
        for x in &self.result.samples {
            use std::fmt::Write;
            let _ = write!(s, "{},{},{},{},{}", x.t, x.r, x.y, x.u, x.d);
            if pred {
                let _ = write!(s, ",{},{}", x.y_hat, x.e_y);
            }
            s.push('\n');
        }
        s
    }
}
