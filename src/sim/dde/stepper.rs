//! One Dormand–Prince step of a DDE: stages with delayed lookups, error estimate, PI step
//! control, landing on breaking points, and the dense-output segment of an accepted step.
//!
//! A step longer than a delay ("overlapping", Bellen & Zennaro 2003, §4.3; Hairer, Nørsett &
//! Wanner, §II.17) reads `x(t_n + c_i h − τ_j) `, `> t_n`, from a provisional continuous
//! extension of the step itself: first the previous step's extension extrapolated (or
//! `x_n + (s − t_n) f_n` at the start and after an input step), then the extension built
//! from the stages just computed, until two passes agree to [`ITER_TOL`] of the local
//! tolerance at `θ = 1/3, 2/3, 1`; after [`MAX_PASSES`] the step is rejected and halved.

use super::breaks::breaking_points;
use super::history::{History, Segments, eval_block};
use super::tableau::*;
use super::{DdeSystem, SolverOptions, SolverStats, StepOutcome};
use crate::error::Param;
use crate::error::{Error, Result};
use std::ops::Range;

/// Fixed-point passes of an overlapping step before it is rejected.
pub(super) const MAX_PASSES: usize = 7;
/// Agreement of two passes' extensions, in units of the local tolerance (scaled RMS norm).
pub(super) const ITER_TOL: f64 = 1e-2;

/// Where lookups `s > t_n` inside the current step come from.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Ext {
    /// `x_n + (s − t_n) k_0`.
    Linear,
    /// The last stored segment, extrapolated.
    Extrap,
    /// The coefficient block `ext` over `[t_n, t_n + h]`.
    Own,
}

/// One delay's lookup state.
struct Lag {
    tau: f64,
    /// Segment of the last lookup (lookups move forward: O(1) amortised).
    cursor: usize,
    /// Components of `x(t − τ)` the system reads.
    range: std::ops::Range<usize>,
}

/// One-step Dormand–Prince DDE solver (state of an integration).
///
/// Create with [`DdeSolver::new`], advance with [`DdeSolver::step`]; between steps the
/// stored solution can be read with [`DdeSolver::eval`] on `[t − τ_max, t]`.
pub struct DdeSolver<'a> {
    sys: &'a dyn DdeSystem,
    history: &'a History,
    delays: Vec<f64>,
    n: usize,
    t0: f64,
    t_end: f64,
    t: f64,
    t_prev: f64,
    h: f64,
    h_cap: f64,
    h_min_scale: f64,
    tau_max: f64,
    rtol: f64,
    atol: f64,
    max_steps: usize,
    x: Vec<f64>,
    x_new: Vec<f64>,
    xs: Vec<f64>,
    k: [Vec<f64>; 7],
    delayed: Vec<f64>,
    /// Per delay: the lookup cursor and the components the system reads.
    lags: Vec<Lag>,
    segs: Segments,
    /// Breaking points (sorted, merged), ending with `t_end`; flag: declared input step.
    breaks: Vec<(f64, bool)>,
    next_break: usize,
    restart: bool,
    fac_old: f64,
    last_rejected: bool,
    nonfinite: usize,
    tol_t: f64,
    /// Provisional extension of the current step (interleaved `r1..r5`, as in `Segments`).
    ext_mode: Ext,
    ext: Vec<f64>,
    ext_new: Vec<f64>,
    ext_inv_h: f64,
    tmp: Vec<f64>,
    /// A lookup fell inside the current step during this pass.
    hits: bool,
    stats: SolverStats,
}

impl<'a> DdeSolver<'a> {
    /// Prepares an integration of `sys` from `t0` to `t_end` with initial history `history`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for `t_end ≤ t0`, non-finite times, non-positive or
    /// non-finite delays, bad tolerances or options, a history of the wrong dimension;
    /// [`Error::NoConvergence`] if the right-hand side is not finite at `t0`.
    pub fn new(
        sys: &'a dyn DdeSystem,
        history: &'a History,
        t0: f64,
        t_end: f64,
        opts: &SolverOptions,
    ) -> Result<Self> {
        crate::error::finite(Param::StartTime, t0)?;
        crate::error::finite(Param::EndTime, t_end)?;
        if t_end <= t0 {
            return Err(Error::invalid(
                Param::EndTime,
                format!("must be greater than t0 = {t0}, got {t_end}"),
            ));
        }
        let n = sys.dim();
        if n == 0 {
            return Err(Error::invalid(Param::Dimension, "the system has no states"));
        }
        let delays = sys.delays().to_vec();
        for (j, &tau) in delays.iter().enumerate() {
            if !(tau.is_finite() && tau > 0.0) {
                return Err(Error::invalid(
                    Param::SystemDelay,
                    format!("delay {j} must be finite and positive, got {tau}"),
                ));
            }
        }
        if !(opts.rtol.is_finite() && opts.rtol > 0.0) {
            return Err(Error::invalid(
                Param::Rtol,
                format!("must be finite and > 0, got {}", opts.rtol),
            ));
        }
        if !(opts.atol.is_finite() && opts.atol >= 0.0) {
            return Err(Error::invalid(
                Param::Atol,
                format!("must be finite and ≥ 0, got {}", opts.atol),
            ));
        }
        if opts.rtol < 1e3 * f64::EPSILON && opts.atol == 0.0 {
            return Err(Error::invalid(
                Param::Rtol,
                "below 1000·ε with atol = 0: unattainable",
            ));
        }
        for (name, v) in [
            (Param::InitialStep, opts.h_init),
            (Param::MaxStep, opts.h_max),
        ] {
            if let Some(v) = v
                && !(v.is_finite() && v > 0.0)
            {
                return Err(Error::invalid(
                    name,
                    format!("must be finite and > 0, got {v}"),
                ));
            }
        }
        if opts.max_steps == 0 {
            return Err(Error::invalid(Param::MaxSteps, "must be at least 1"));
        }
        if let History::Constant(c) = history
            && c.len() != n
        {
            return Err(Error::invalid(
                Param::History,
                format!(
                    "constant history has {} entries, the system has {n} states",
                    c.len()
                ),
            ));
        }
        let m = delays.len();
        let tau_max = delays.iter().copied().fold(0.0, f64::max);
        let h_cap = opts.h_max.unwrap_or(f64::INFINITY).min(t_end - t0);
        let scale = t0.abs().max(t_end.abs()).max(1.0);
        let tol_t = 1e3 * f64::EPSILON * scale;

        let breaks = breaking_points(
            &sys.discontinuities(),
            &delays,
            t0,
            t_end,
            opts.breaking_depth,
            tol_t,
        )?;
        let mut x = vec![0.0; n];
        history.eval(t0, &mut x);
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            return Err(Error::invalid(
                Param::History,
                format!("state {i} is not finite at t0 = {t0}"),
            ));
        }
        let mut lags = Vec::with_capacity(m);
        for (j, &tau) in delays.iter().enumerate() {
            let r = sys.delayed_components(j);
            if r.start > r.end || r.end > n {
                return Err(Error::invalid(
                    Param::DelayedComponents,
                    format!("delay {j}: {r:?} is not a range of 0..{n}"),
                ));
            }
            lags.push(Lag {
                tau,
                cursor: 0,
                range: r,
            });
        }
        // Segment capacity: enough for τ_max at moderate steps; grows if needed.
        let cap = if m == 0 { 4 } else { 64 };
        let mut s = DdeSolver {
            sys,
            history,
            delays,
            n,
            t0,
            t_end,
            t: t0,
            t_prev: t0,
            h: 0.0,
            h_cap,
            h_min_scale: 16.0 * f64::EPSILON,
            tau_max,
            rtol: opts.rtol,
            atol: opts.atol,
            max_steps: opts.max_steps,
            x,
            x_new: vec![0.0; n],
            xs: vec![0.0; n],
            k: std::array::from_fn(|_| vec![0.0; n]),
            delayed: vec![0.0; m * n],
            lags,
            segs: Segments::new(n, cap),
            breaks,
            next_break: 0,
            restart: false,
            fac_old: 1e-4,
            last_rejected: false,
            nonfinite: 0,
            tol_t,
            ext_mode: Ext::Linear,
            ext: vec![0.0; 5 * n],
            ext_new: vec![0.0; 5 * n],
            ext_inv_h: 0.0,
            tmp: vec![0.0; n],
            hits: false,
            stats: SolverStats::default(),
        };
        s.first_stage()?;
        s.h = match opts.h_init {
            Some(h) => h.min(h_cap),
            None => s.initial_step(),
        };
        Ok(s)
    }

    /// Current time.
    pub fn t(&self) -> f64 {
        self.t
    }

    /// Start of the last accepted step (`t0` before the first).
    pub fn t_prev(&self) -> f64 {
        self.t_prev
    }

    /// Current state `x(t)`.
    pub fn state(&self) -> &[f64] {
        &self.x
    }

    /// Step size the next attempt will start from (before landing on breaking points).
    pub fn step_size(&self) -> f64 {
        self.h
    }

    /// Counters so far.
    pub fn stats(&self) -> SolverStats {
        self.stats
    }

    /// Number of dense-output segments currently stored.
    pub fn history_len(&self) -> usize {
        self.segs.len
    }

    /// The breaking points (sorted, merged, up to `t_end` inclusive).
    pub fn breaking_points(&self) -> Vec<f64> {
        self.breaks.iter().map(|b| b.0).collect()
    }

    /// True when the integration has reached `t_end`.
    pub fn finished(&self) -> bool {
        self.t >= self.t_end
    }

    /// Writes the computed solution `x(s)` into `out`, for `s ≤ t0` (the history) or
    /// `s ∈ [t_prev − τ_max, t]` (the stored dense output: everything an observer of the last
    /// step may need at `[t_prev, t] − τ_j`), by binary search over the stored segments
    /// (a handful: about `τ_max / h`).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] if `s` is outside the stored range or `out` has the wrong
    /// length.
    pub fn eval(&self, s: f64, out: &mut [f64]) -> Result<()> {
        self.eval_range(s, 0..self.n, out)
    }

    /// Writes components `range` of `x(s)` into `out` (length `range.len()`), on the same
    /// range of `s` as [`DdeSolver::eval`]: an observer that needs only the plant part of a
    /// delayed state interpolates only that.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] if `s` is outside the stored range, `range` is not inside
    /// `0..n`, or `out` has the wrong length.
    pub fn eval_range(&self, s: f64, range: Range<usize>, out: &mut [f64]) -> Result<()> {
        if range.start > range.end || range.end > self.n {
            return Err(Error::invalid(
                Param::ComponentRange,
                format!("{range:?} is not a range of 0..{}", self.n),
            ));
        }
        if out.len() != range.len() {
            return Err(Error::invalid(
                Param::OutputBuffer,
                format!("length must be {}", range.len()),
            ));
        }
        if s <= self.t0 {
            if range.len() == self.n {
                self.history.eval(s, out);
            } else {
                let mut full = vec![0.0; self.n];
                self.history.eval(s, &mut full);
                out.copy_from_slice(&full[range]);
            }
            return Ok(());
        }
        let ok = self.segs.len > 0
            && s >= self.segs.start_of(0) - self.tol_t
            && s <= self.t + self.tol_t;
        if !ok {
            return Err(Error::invalid(
                Param::EvalTime,
                format!("time {s} is outside the stored history (t = {})", self.t),
            ));
        }
        let i = self.segs.search(s);
        self.segs.eval_range(i, s, range, out);
        Ok(())
    }

    /// Evaluates `f` at `(t, xs)` into `k[idx]`, looking delayed values up at `td − τ_j`.
    fn rhs(&mut self, t: f64, td: f64, from_state: bool, idx: usize) {
        let n = self.n;
        let t_n = self.t;
        for (lag, out) in self.lags.iter_mut().zip(self.delayed.chunks_exact_mut(n)) {
            let s = td - lag.tau;
            if s > t_n {
                // Inside the current step: its provisional extension.
                self.hits = true;
                let r = lag.range.clone();
                match self.ext_mode {
                    Ext::Linear => {
                        let k0 = &self.k[0];
                        for i in r {
                            out[i] = self.x[i] + (s - t_n) * k0[i];
                        }
                    }
                    Ext::Extrap => {
                        let last = self.segs.len - 1;
                        self.segs.eval_range(last, s, r.clone(), &mut out[r]);
                    }
                    Ext::Own => {
                        let th = (s - t_n) * self.ext_inv_h;
                        eval_block(&self.ext, th, r.clone(), &mut out[r]);
                    }
                }
            } else if s <= self.t0 || self.segs.len == 0 {
                self.history.eval(s, out);
            } else {
                let i = self.segs.locate(&mut lag.cursor, s);
                let r = lag.range.clone();
                self.segs.eval_range(i, s, r.clone(), &mut out[r]);
            }
        }
        let x = if from_state { &self.x } else { &self.xs };
        let m = self.delays.len();
        const STACK: usize = 4;
        if m <= STACK {
            let mut refs: [&[f64]; STACK] = [&[]; STACK];
            for (j, r) in refs.iter_mut().enumerate().take(m) {
                *r = &self.delayed[j * n..(j + 1) * n];
            }
            self.sys.rhs(t, x, &refs[..m], &mut self.k[idx]);
        } else {
            let refs: Vec<&[f64]> = self.delayed.chunks_exact(n).collect();
            self.sys.rhs(t, x, &refs, &mut self.k[idx]);
        }
        self.stats.rhs_evals += 1;
    }

    /// `k[0] = f(t, x(t), …)` at the current point (start or restart after an input step).
    fn first_stage(&mut self) -> Result<()> {
        let t = self.t;
        self.rhs(t, t, true, 0);
        if let Some(i) = self.k[0].iter().position(|v| !v.is_finite()) {
            return Err(Error::NoConvergence {
                method: "Dormand–Prince",
                detail: format!("right-hand side component {i} is not finite at t = {t}"),
            });
        }
        Ok(())
    }

    fn sk(&self, a: f64, b: f64) -> f64 {
        self.atol + self.rtol * a.abs().max(b.abs())
    }

    /// Hairer's initial step estimate (HINIT), capped by `h_max` and the span.
    fn initial_step(&mut self) -> f64 {
        let n = self.n;
        let (mut dnf, mut dny) = (0.0, 0.0);
        for i in 0..n {
            let sk = self.sk(self.x[i], 0.0);
            dnf += (self.k[0][i] / sk).powi(2);
            dny += (self.x[i] / sk).powi(2);
        }
        let mut h = if dnf <= 1e-10 || dny <= 1e-10 {
            1e-6
        } else {
            (dny / dnf).sqrt() * 0.01
        };
        h = h.min(self.h_cap);
        for i in 0..n {
            self.xs[i] = self.x[i] + h * self.k[0][i];
        }
        let t = self.t0 + h;
        self.ext_mode = Ext::Linear;
        self.rhs(t, t, false, 1);
        let mut der2 = 0.0;
        for i in 0..n {
            let sk = self.sk(self.x[i], 0.0);
            der2 += ((self.k[1][i] - self.k[0][i]) / sk).powi(2);
        }
        let der2 = der2.sqrt() / h;
        let der12 = der2.abs().max(dnf.sqrt());
        let h1 = if der12 <= 1e-15 || !der12.is_finite() {
            (h * 1e-3).max(1e-6)
        } else {
            (0.01 / der12).powf(0.2)
        };
        (100.0 * h).min(h1).min(self.h_cap)
    }

    /// Attempts one step.
    ///
    /// # Errors
    /// [`Error::NoConvergence`] when `max_steps` is exceeded, the step size underflows, or the
    /// state stays non-finite (the error names the time).
    pub fn step(&mut self) -> Result<StepOutcome> {
        if self.finished() {
            return Ok(StepOutcome::Finished);
        }
        if self.stats.steps + self.stats.rejected >= self.max_steps {
            return Err(Error::NoConvergence {
                method: "Dormand–Prince",
                detail: format!(
                    "maximum number of steps ({}) exceeded at t = {}",
                    self.max_steps, self.t
                ),
            });
        }
        let t = self.t;
        // Initial guess for lookups inside the step: extrapolate the previous step unless
        // there is none or the right-hand side just jumped.
        self.ext_mode = if self.restart || self.segs.len == 0 {
            Ext::Linear
        } else {
            Ext::Extrap
        };
        if self.restart {
            self.first_stage()?;
            self.restart = false;
        }
        // Next breaking point strictly ahead.
        while self.next_break + 1 < self.breaks.len()
            && self.breaks[self.next_break].0 <= t + self.tol_t
        {
            self.next_break += 1;
        }
        let (tb, input_jump) = self.breaks[self.next_break];
        let h_prop = self.h.min(self.h_cap);
        let mut h = h_prop;
        let lands = t + h >= tb - self.tol_t;
        if lands {
            h = tb - t;
        } else if t + 2.0 * h > tb {
            h = 0.5 * (tb - t);
        }
        if h.is_nan() || h < self.h_min_scale * t.abs().max(1.0) {
            return Err(Error::NoConvergence {
                method: "Dormand–Prince",
                detail: format!("step size underflow (h = {h:e}) at t = {t}"),
            });
        }
        let t_new = if lands { tb } else { t + h };
        // Stages with c = 1 just left of an input step.
        let t_c1 = if lands && input_jump {
            tb.next_down()
        } else {
            t_new
        };

        let n = self.n;
        // Stage combinations x + h Σ a_ij k_j, on slices of length n (no bounds checks).
        macro_rules! stage {
            ($idx:expr, $c:expr, $tc:expr, [$($a:expr => $j:expr),+]) => {{
                {
                    let x = &self.x[..n];
                    let xs = &mut self.xs[..n];
                    let k = &self.k;
                    for i in 0..n {
                        xs[i] = x[i] + h * (0.0 $(+ $a * k[$j][i])+);
                    }
                }
                self.rhs($tc, t + $c * h, false, $idx);
            }};
        }
        let mut passes = 0;
        loop {
            self.hits = false;
            stage!(1, C2, t + C2 * h, [A21 => 0]);
            stage!(2, C3, t + C3 * h, [A31 => 0, A32 => 1]);
            stage!(3, C4, t + C4 * h, [A41 => 0, A42 => 1, A43 => 2]);
            stage!(4, C5, t + C5 * h, [A51 => 0, A52 => 1, A53 => 2, A54 => 3]);
            stage!(5, 1.0, t_c1, [A61 => 0, A62 => 1, A63 => 2, A64 => 3, A65 => 4]);
            {
                let x = &self.x[..n];
                let x1 = &mut self.x_new[..n];
                let [k0, _, k2, k3, k4, k5, _] = &self.k;
                let (k0, k2, k3, k4, k5) = (&k0[..n], &k2[..n], &k3[..n], &k4[..n], &k5[..n]);
                for i in 0..n {
                    x1[i] = x[i]
                        + h * (A71 * k0[i] + A73 * k2[i] + A74 * k3[i] + A75 * k4[i] + A76 * k5[i]);
                }
            }
            std::mem::swap(&mut self.xs, &mut self.x_new);
            self.rhs(t_c1, t + h, false, 6);
            std::mem::swap(&mut self.xs, &mut self.x_new);
            if !self.hits {
                break; // every delayed argument was in stored history: explicit
            }
            // Overlapping step: compare this pass's extension with the one it used.
            {
                let (x, x1, k) = (&self.x[..n], &self.x_new[..n], &self.k);
                dense_block(x, x1, k, h, &mut self.ext_new);
            }
            let change = self.ext_change(t, h);
            std::mem::swap(&mut self.ext, &mut self.ext_new);
            self.ext_mode = Ext::Own;
            self.ext_inv_h = 1.0 / h;
            passes += 1;
            if change <= ITER_TOL || !change.is_finite() {
                break; // converged (a non-finite state is handled below)
            }
            if passes >= MAX_PASSES {
                self.h = 0.5 * h;
                self.stats.rejected += 1;
                self.last_rejected = true;
                return Ok(StepOutcome::Rejected);
            }
        }

        let mut err = 0.0;
        {
            let (x, x1) = (&self.x[..n], &self.x_new[..n]);
            let [k0, _, k2, k3, k4, k5, k6] = &self.k;
            let (k0, k2, k3, k4, k5, k6) =
                (&k0[..n], &k2[..n], &k3[..n], &k4[..n], &k5[..n], &k6[..n]);
            let (atol, rtol) = (self.atol, self.rtol);
            for i in 0..n {
                let e = h
                    * (E1 * k0[i] + E3 * k2[i] + E4 * k3[i] + E5 * k4[i] + E6 * k5[i] + E7 * k6[i]);
                let sk = atol + rtol * x[i].abs().max(x1[i].abs());
                let q = e / sk;
                err += q * q;
            }
        }
        let err = (err / n as f64).sqrt();

        if !err.is_finite() {
            self.nonfinite += 1;
            if self.nonfinite >= 5 {
                return Err(Error::NoConvergence {
                    method: "Dormand–Prince",
                    detail: format!("non-finite state near t = {t} (step {h:e})"),
                });
            }
            self.h = 0.1 * h;
            self.stats.rejected += 1;
            self.last_rejected = true;
            return Ok(StepOutcome::Rejected);
        }
        self.nonfinite = 0;
        let fac11 = err.powf(EXPO1);
        if err <= 1.0 {
            // PI controller.
            let fac = (fac11 / self.fac_old.powf(BETA) / SAFE).clamp(1.0 / FAC_MAX, 1.0 / FAC_MIN);
            let mut h_new = h / fac;
            self.fac_old = err.max(1e-4);
            if self.last_rejected {
                h_new = h_new.min(h);
            }
            if h < h_prop && !self.last_rejected {
                // Shortened to land on or approach a breaking point: keep the proposal.
                h_new = h_new.max(h_prop);
            }
            self.last_rejected = false;
            if passes > 0 {
                self.stats.overlapping += 1;
            }
            self.accept(t, h, t_new);
            self.h = h_new;
            if lands {
                self.stats.breaking_points_hit += 1;
                self.restart = input_jump;
            }
            Ok(StepOutcome::Accepted)
        } else {
            self.h = h / (fac11 / SAFE).min(1.0 / FAC_MIN);
            self.stats.rejected += 1;
            self.last_rejected = true;
            Ok(StepOutcome::Rejected)
        }
    }

    /// Stores the dense-output segment of the accepted step and advances.
    fn accept(&mut self, t: f64, h: f64, t_new: f64) {
        let n = self.n;
        {
            let (x, x1, k) = (&self.x, &self.x_new, &self.k);
            let c = self.segs.push(t, t_new - t);
            dense_block(&x[..n], &x1[..n], k, h, c);
        }
        std::mem::swap(&mut self.x, &mut self.x_new);
        self.k.swap(0, 6); // FSAL
        self.t_prev = t;
        self.t = t_new;
        self.stats.steps += 1;
        // Drop segments no longer reachable by any delay from within the last step (so
        // observers can evaluate x(s − τ) for every s in the last step; keep at least one).
        let keep_from = t - self.tau_max;
        let mut dropped = 0;
        while self.segs.len > 1 && self.segs.end_of(0) < keep_from {
            self.segs.pop_front();
            dropped += 1;
        }
        if dropped > 0 {
            for lag in &mut self.lags {
                lag.cursor = lag.cursor.saturating_sub(dropped);
            }
        }
        self.stats.max_history = self.stats.max_history.max(self.segs.len);
    }

    /// Scaled RMS difference, at `θ = 1/3, 2/3, 1` of the step `[t, t + h]`, between the
    /// extension `ext_new` of this pass and the one the pass read (`ext_mode`).
    fn ext_change(&mut self, t: f64, h: f64) -> f64 {
        let n = self.n;
        let mut sum = 0.0;
        for th in [1.0 / 3.0, 2.0 / 3.0, 1.0] {
            let s = t + th * h;
            match self.ext_mode {
                Ext::Linear => {
                    for i in 0..n {
                        self.xs[i] = self.x[i] + (s - t) * self.k[0][i];
                    }
                }
                Ext::Extrap => self.segs.eval(self.segs.len - 1, s, &mut self.xs),
                Ext::Own => eval_block(&self.ext, th, 0..n, &mut self.xs),
            }
            eval_block(&self.ext_new, th, 0..n, &mut self.tmp);
            for i in 0..n {
                let q = (self.tmp[i] - self.xs[i]) / self.sk(self.x[i], self.x_new[i]);
                sum += q * q;
            }
        }
        (sum / (3 * n) as f64).sqrt()
    }

    /// Evaluates the last accepted step's dense output at `s ∈ [t_prev, t]` (no search: the
    /// cheap path for observers sampling the step just taken; `out` must have length `n`).
    pub fn eval_last(&self, s: f64, out: &mut [f64]) {
        if s >= self.t || self.segs.len == 0 {
            out.copy_from_slice(&self.x);
        } else {
            self.segs.eval(self.segs.len - 1, s, out);
        }
    }
}

/// The `CONTD5` coefficients `r1..r5` of a step (interleaved per component) into `c`.
fn dense_block(x: &[f64], x1: &[f64], k: &[Vec<f64>; 7], h: f64, c: &mut [f64]) {
    let n = x.len();
    let [k0, _, k2, k3, k4, k5, k6] = k;
    let (k0, k2, k3, k4, k5, k6) = (&k0[..n], &k2[..n], &k3[..n], &k4[..n], &k5[..n], &k6[..n]);
    for (i, r) in c.chunks_exact_mut(5).enumerate().take(n) {
        let ydiff = x1[i] - x[i];
        let bspl = h * k0[i] - ydiff;
        r[0] = x[i];
        r[1] = ydiff;
        r[2] = bspl;
        r[3] = ydiff - h * k6[i] - bspl;
        r[4] = h * (D1 * k0[i] + D3 * k2[i] + D4 * k3[i] + D5 * k4[i] + D6 * k5[i] + D7 * k6[i]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Lags {
        delays: Vec<f64>,
        jumps: Vec<f64>,
    }
    impl DdeSystem for Lags {
        fn dim(&self) -> usize {
            1
        }
        fn delays(&self) -> &[f64] {
            &self.delays
        }
        fn rhs(&self, t: f64, _x: &[f64], _d: &[&[f64]], dx: &mut [f64]) {
            dx[0] = 4.0 * t * t * t;
        }
        fn discontinuities(&self) -> Vec<f64> {
            self.jumps.clone()
        }
    }

    /// Source: Hairer, Nørsett & Wanner, §II.6: the DOPRI5 continuous extension has order 4,
    /// so it reproduces a quartic solution (x' = 4t³, x = t⁴) exactly inside each step.
    #[test]
    fn dense_output_exact_for_quartic() {
        let sys = Lags {
            delays: vec![],
            jumps: vec![],
        };
        let h = History::Constant(vec![0.0]);
        let opts = SolverOptions {
            h_init: Some(0.3),
            rtol: 1.0,
            atol: 1.0,
            ..Default::default()
        };
        let mut s = DdeSolver::new(&sys, &h, 0.0, 2.0, &opts).unwrap();
        let mut out = [0.0];
        while s.step().unwrap() != StepOutcome::Finished {
            let (a, b) = (s.t_prev(), s.t());
            for th in [0.1, 0.37, 0.5, 0.9] {
                let t = a + th * (b - a);
                s.eval(t, &mut out).unwrap();
                assert!(
                    (out[0] - t.powi(4)).abs() < 1e-13 * (1.0 + t.powi(4)),
                    "t={t}"
                );
            }
        }
        assert!(s.eval(-1.0, &mut out).is_ok() && out[0] == 0.0);
        assert!(s.eval(5.0, &mut out).is_err());
    }
}
