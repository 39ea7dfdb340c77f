//! Step-response figures of merit per input event, measured against the final value and
//! reported only when earned, in the manner of MATLAB's
//! `stepinfo`.
//!
//! A run is cut into **events**: one per time at which step inputs act (the reference step,
//! then each disturbance), each with the window up to the next event or `t_end`. Only steps
//! make events: a ramp, a sine or a piecewise-linear input has no final value and hence no
//! settling time, so an event whose window such an input acts in is not measured at all (a
//! run with only such inputs has no events); measurement noise (mean zero) leaves the final
//! value as it is, and the settled test then reads the noisy y. Every event is measured
//! against its **final value** `y_f`:
//! - *equilibrium*: for a linear plant, the equilibrium of the loop with the step inputs that
//!   act after the event (the closed-loop DC gain times the inputs), computed from the assembled
//!   loop, not read off the last sample; for output limits, only when the equilibrium's
//!   control lies inside them;
//! - *trajectory*: otherwise (the nonlinear reactor), the mean of y over the last quarter of
//!   the window, which the settled test below then has to confirm.
//!
//! With `Δ = y_f − y(at)` the event's change and `D = max |y − y_f|` over the window, the
//! band's scale is `|Δ|` when `|Δ| ≥ D/10` (a step), otherwise `D` (a disturbance rejected
//! back to about the previous value: then rise time, overshoot and undershoot are not
//! applicable). The band is ±2 % of that scale ([`SETTLING_BAND`]).
//!
//! **Settled**, against an *equilibrium*: y enters the band and stays in it until the window
//! ends, i.e. the window's last sample lies in the band (all samples finite); the settling
//! time is the last entry into the band (interpolated, since the event; 0 if y never left
//! it). The band is around the exact equilibrium, so nothing is estimated from the window: the
//! answer does not depend on where the window ends (the next event or `t_end`) as long as y
//! is in the band from its last entry to the window's end. Against a *trajectory* final
//! value the mean of the last quarter is only an estimate, so it must be confirmed: every
//! sample of that quarter in the band, and the end trend (least-squares slope over the
//! quarter, times its length) below half the band (a window-dependent test, the price of not
//! knowing the equilibrium). Only when settled are the settling time and the steady-state
//! error `r − y_f` reported; otherwise they are `None` ("not settled within t_end"). Rise
//! time is 10 % → 90 % of `Δ`; overshoot and undershoot are in % of `|Δ|`; peak is the value
//! of y farthest from `y(at)`; all times are measured from the event's time `at`. The same
//! rule serves `simulate`, `tune`'s step certificate, `sweep` and the Python package.
//!
//! ## References
//! - MathWorks, *stepinfo: rise time, settling time, and other step-response
//!   characteristics* (documentation of Control System Toolbox).

use crate::sim::closed_loop::ClosedLoop;
use crate::sim::dde::DdeSystem;
use crate::sim::model::{Controller, Loop, PlantModel, Shape, Signal};
use crate::sim::run::Sample;

/// Half-width of the settling band, relative to the event's scale (2 %).
pub const SETTLING_BAND: f64 = 0.02;

/// Where an event's final value comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FinalValueBasis {
    /// The loop's equilibrium with the inputs acting after the event (closed-loop DC gain ×
    /// input).
    Equilibrium,
    /// The mean of y over the last quarter of the event's window (no equilibrium known).
    Trajectory,
}

/// An input event: the time steps act and the final value expected after it.
#[derive(Debug, Clone, PartialEq)]
pub struct Event {
    /// Time of the steps (≥ 0).
    pub at: f64,
    /// What steps: `"reference"`, `"disturbance"`, `"Tf"`, ... (joined with `+` when several
    /// step together), or `"initial_condition"` for a run without inputs.
    pub label: String,
    /// The exact final value, when the loop's equilibrium is known.
    pub final_value: Option<f64>,
    /// False when a ramp, sine or pwl input acts in the event's window: it still ends the
    /// previous window, but gets no figures of merit.
    pub measured: bool,
}

/// The figures of merit of one event (see the module docs for every definition).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct StepInfo {
    /// What stepped.
    pub event: String,
    /// Time of the event.
    pub at: f64,
    /// End of the event's window (the next event or `t_end`).
    pub until: f64,
    /// y at the event.
    pub initial_value: f64,
    /// The final value measured against.
    pub final_value: f64,
    /// Where the final value comes from.
    pub final_value_basis: FinalValueBasis,
    /// In the band from the last entry to the window's end (module docs; against a trajectory
    /// final value, also over the last quarter with a small end trend).
    pub settled: bool,
    /// Time from the event to the last entry into the ±2 % band (`None` unless settled).
    pub settling_time: Option<f64>,
    /// 10 % → 90 % of the change (`None` for a rejected disturbance or if never reached).
    pub rise_time: Option<f64>,
    /// Overshoot beyond the final value, in % of the change (`None` when not applicable).
    pub overshoot_pct: Option<f64>,
    /// Undershoot opposite to the change, in % of the change (`None` when not applicable).
    pub undershoot_pct: Option<f64>,
    /// The value of y farthest from its value at the event.
    pub peak: f64,
    /// Time from the event to the peak.
    pub peak_time: f64,
    /// `r − y_f` after the event (`None` unless settled).
    pub steady_state_error: Option<f64>,
}

/// The figures of merit of every event of a run (`events` in any order; samples on an
/// increasing time grid).
///
/// # Example
/// ```
/// use delaystab::sim::run::Sample;
/// use delaystab::sim::stepinfo::{Event, step_info};
/// // y = 1 − e^(−t) on [0, 10]: settles at t = ln 50 = 3.912 (2 % band).
/// let s: Vec<Sample> = (0..=10_000).map(|i| { let t = i as f64 * 1e-3;
///     Sample { t, r: 1.0, y: 1.0 - (-t).exp(), u: 0.0, d: 0.0, y_hat: f64::NAN, e_y: f64::NAN } })
///     .collect();
/// let ev = Event { at: 0.0, label: "reference".into(), final_value: Some(1.0), measured: true };
/// let info = &step_info(&s, &[ev])[0];
/// assert!(info.settled && (info.settling_time.unwrap() - 50f64.ln()).abs() < 1e-6);
/// ```
pub fn step_info(samples: &[Sample], events: &[Event]) -> Vec<StepInfo> {
    let mut ev: Vec<&Event> = events.iter().collect();
    ev.sort_by(|a, b| a.at.total_cmp(&b.at));
    let t_end = samples.last().map_or(0.0, |s| s.t);
    (0..ev.len())
        .filter_map(|i| {
            let until = ev.get(i + 1).map_or(t_end, |e| e.at);
            if !ev[i].measured {
                return None;
            }
            measure(samples, ev[i], until)
        })
        .collect()
}

/// One event on its window `[e.at, until]`; `None` if the window holds fewer than 2 samples.
fn measure(samples: &[Sample], e: &Event, until: f64) -> Option<StepInfo> {
    let lo = samples.partition_point(|s| s.t < e.at);
    let hi = samples.partition_point(|s| s.t <= until);
    let w = samples.get(lo..hi)?;
    if w.len() < 2 {
        return None;
    }
    let (a, b) = (w[0].t, w[w.len() - 1].t);
    let y0 = w[0].y;
    let quarter_start = b - 0.25 * (b - a);
    let tail = &w[w.partition_point(|s| s.t < quarter_start)..];
    let (yf, basis) = match e.final_value {
        Some(v) => (v, FinalValueBasis::Equilibrium),
        None => (
            tail.iter().map(|s| s.y).sum::<f64>() / tail.len() as f64,
            FinalValueBasis::Trajectory,
        ),
    };
    let delta = yf - y0;
    let dev = w.iter().map(|s| (s.y - yf).abs()).fold(0.0, f64::max);
    let is_step = delta.abs() >= 0.1 * dev && delta != 0.0;
    let scale = if is_step { delta.abs() } else { dev };
    let band = (SETTLING_BAND * scale).max(f64::EPSILON * (1.0 + yf.abs()));
    let finite = w.iter().all(|s| s.y.is_finite());
    let settled = finite
        && match basis {
            FinalValueBasis::Equilibrium => (w[w.len() - 1].y - yf).abs() <= band,
            FinalValueBasis::Trajectory => {
                let inside = tail.iter().all(|s| (s.y - yf).abs() <= band);
                let drift = slope(tail).abs() * (b - quarter_start);
                inside && drift <= 0.5 * band
            }
        };
    let settling_time = settled.then(|| {
        match w.iter().rposition(|s| (s.y - yf).abs() > band) {
            None => 0.0,
            Some(j) => {
                // Interpolate the entry into the band between samples j and j + 1.
                let (p, q) = (&w[j], &w[j + 1]);
                let (ep, eq) = ((p.y - yf).abs(), (q.y - yf).abs());
                let f = if ep > eq {
                    (ep - band) / (ep - eq)
                } else {
                    1.0
                };
                p.t + f.clamp(0.0, 1.0) * (q.t - p.t) - a
            }
        }
    });
    let (mut peak, mut peak_time) = (y0, 0.0);
    for s in w {
        if (s.y - y0).abs() > (peak - y0).abs() {
            peak = s.y;
            peak_time = s.t - a;
        }
    }
    let (rise_time, overshoot_pct, undershoot_pct) = if is_step && finite {
        let sign = delta.signum();
        let cross = |frac: f64| {
            let level = y0 + frac * delta;
            w.windows(2).find_map(|p| {
                let (u, v) = (sign * (p[0].y - level), sign * (p[1].y - level));
                (u < 0.0 && v >= 0.0).then(|| p[0].t + u / (u - v) * (p[1].t - p[0].t))
            })
        };
        let rise = match (cross(0.1), cross(0.9)) {
            (Some(t1), Some(t9)) => Some(t9 - t1),
            _ => None,
        };
        let over = w.iter().map(|s| sign * (s.y - yf)).fold(0.0, f64::max);
        let under = w.iter().map(|s| sign * (y0 - s.y)).fold(0.0, f64::max);
        (
            rise,
            Some(100.0 * over / delta.abs()),
            Some(100.0 * under / delta.abs()),
        )
    } else {
        (None, None, None)
    };
    let r_after = w[w.len() - 1].r;
    Some(StepInfo {
        event: e.label.clone(),
        at: a,
        until: b,
        initial_value: y0,
        final_value: yf,
        final_value_basis: basis,
        settled,
        settling_time,
        rise_time,
        overshoot_pct,
        undershoot_pct,
        peak,
        peak_time,
        steady_state_error: settled.then_some(r_after - yf),
    })
}

/// Least-squares slope of y against t.
fn slope(s: &[Sample]) -> f64 {
    let n = s.len() as f64;
    if s.len() < 2 {
        return 0.0;
    }
    let tm = s.iter().map(|x| x.t).sum::<f64>() / n;
    let ym = s.iter().map(|x| x.y).sum::<f64>() / n;
    let (mut num, mut den) = (0.0, 0.0);
    for x in s {
        num += (x.t - tm) * (x.y - ym);
        den += (x.t - tm) * (x.t - tm);
    }
    if den > 0.0 { num / den } else { 0.0 }
}

/// The events of a loop's run, with the exact final value after each when the plant is
/// linear: the equilibrium `z*` of the assembled loop without output limits,
/// `(A₀ + Σ A_j) z* + b = 0` with `b` the right-hand side at `z = 0` after the event, `y_f = C z*`
/// (kept only when its control lies inside the limits, if any). The reactor gets no exact
/// final value (its trajectory is measured instead).
pub fn events(lp: &Loop) -> Vec<Event> {
    let steps = || lp.inputs.iter().filter(|i| i.shape.is_step());
    let mut times: Vec<f64> = steps().map(|i| i.at).collect();
    times.sort_by(f64::total_cmp);
    times.dedup();
    if times.is_empty() {
        times.push(0.0);
    }
    // Ramps, sines and pwl inputs have no final value: an event whose window they act in has
    // no step-response figures (noise, of mean zero, leaves the final value as it is).
    let tracking_from = lp
        .inputs
        .iter()
        .filter(|i| !i.shape.is_step() && !matches!(i.shape, Shape::Noise { .. }))
        .map(|i| i.at)
        .fold(f64::INFINITY, f64::min);
    let until = |k: usize| times.get(k + 1).copied().unwrap_or(lp.options.t_end);
    let linear = matches!(lp.plant, PlantModel::Linear(_));
    let equilibrium = if linear { Equilibrium::of(lp) } else { None };
    times
        .iter()
        .enumerate()
        .map(|(k, &at)| {
            let mut names: Vec<String> = Vec::new();
            for i in steps().filter(|i| i.at == at) {
                let n = signal_name(i.signal);
                if !names.iter().any(|x| x == n) {
                    names.push(n.to_string());
                }
            }
            let label = if names.is_empty() {
                "initial_condition".to_string()
            } else {
                names.join("+")
            };
            Event {
                at,
                label,
                final_value: equilibrium.as_ref().and_then(|e| e.output_after(at)),
                measured: tracking_from >= until(k),
            }
        })
        .collect()
}

/// The name of a signal in event labels and CSV columns (`reference`, `disturbance`, or the
/// reactor input's name).
pub fn signal_name(s: Signal) -> &'static str {
    match s {
        Signal::Reference => "reference",
        Signal::Disturbance => "disturbance",
        Signal::Measurement => "measurement",
        Signal::Reactor(u) => u.name(),
    }
}

/// The loop without output limits and its summed delay matrix.
struct Equilibrium {
    unsat: ClosedLoop,
    a_sum: faer::Mat<f64>,
    limits: Option<(f64, f64)>,
}

impl Equilibrium {
    fn of(lp: &Loop) -> Option<Equilibrium> {
        let mut free = lp.clone();
        free.inputs.retain(|i| i.shape.is_step());
        let limits = match &mut free.controller {
            Controller::Pid(p) => p.limits.take(),
            Controller::Predictor(p) => p.outer.as_mut().and_then(|o| o.limits.take()),
            Controller::Static { .. } => None,
        };
        let unsat = free.assemble().ok()?;
        let eq = unsat.delay_equation().ok()?;
        let mut a_sum = eq.a0().clone();
        for (_, aj) in eq.delayed() {
            a_sum += aj;
        }
        Some(Equilibrium {
            unsat,
            a_sum,
            limits,
        })
    }

    /// `y` at the equilibrium with the inputs acting just after `at`.
    fn output_after(&self, at: f64) -> Option<f64> {
        let m = self.unsat.dim();
        let zero = vec![0.0; m];
        let delayed: Vec<&[f64]> = (0..self.unsat.delays().len()).map(|_| &zero[..]).collect();
        let mut b = vec![0.0; m];
        self.unsat.rhs(at, &zero, &delayed, &mut b);
        // A state that feeds neither the dynamics nor y nor u (the integrator of a PID with
        // ki = 0) has no equilibrium of its own: it is dropped from the solve (set to 0).
        let base = self.unsat.signals(at, &zero, &zero, &zero);
        let keep: Vec<usize> = (0..m)
            .filter(|&j| {
                let mut e = zero.clone();
                e[j] = 1.0;
                let sj = self.unsat.signals(at, &e, &e, &e);
                (0..m).any(|i| self.a_sum[(i, j)] != 0.0) || sj.y != base.y || sj.u != base.u
            })
            .collect();
        let a = faer::Mat::from_fn(keep.len(), keep.len(), |i, j| {
            self.a_sum[(keep[i], keep[j])]
        });
        let neg: Vec<f64> = keep.iter().map(|&i| -b[i]).collect();
        let zk = crate::lti::ss::solve(&a, &neg)?;
        let mut z = zero.clone();
        for (&i, v) in keep.iter().zip(zk) {
            z[i] = v;
        }
        if !z.iter().all(|v| v.is_finite()) {
            return None;
        }
        let s = self.unsat.signals(at, &z, &z, &z);
        if let Some((lo, hi)) = self.limits
            && !(lo..=hi).contains(&s.u)
        {
            return None;
        }
        Some(s.y)
    }
}
