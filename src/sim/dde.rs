//! Delay-differential-equation integrator: Dormand–Prince 5(4) with dense output.
//!
//! Solves systems with several constant delays
//!
//! ```text
//! x'(t) = f(t, x(t), x(t − τ_1), …, x(t − τ_m)),   t ∈ [t0, t_end],
//! x(t)  = φ(t),                                   t ≤ t0,
//! ```
//!
//! as needed for the closed loops of the paper (plant output `y(t) = C x(t − τ)`, the
//! predictor's `C x̂(t − τ̂)`, eq. (13)) and for nonlinear plants such as the CSTR.
//!
//! ## Algorithm
//! - **Method**: the explicit Runge–Kutta pair of Dormand & Prince (1980), order 5 with an
//!   embedded order-4 error estimate, FSAL (first same as last), 6 new stages per step.
//! - **History interpolant**: every accepted step stores the 4th-order continuous extension
//!   of Hairer, Nørsett & Wanner (Solving ODEs I, §II.6, the `CONTD5` interpolant of
//!   `DOPRI5`): `x(t_n + θh) = r1 + θ(r2 + (1−θ)(r3 + θ(r4 + (1−θ) r5)))`. Delayed values
//!   `x(s)`, `s < t`, come from these segments, or from the initial history `φ` for
//!   `s ≤ t0`. The same interpolant fills the fixed output grid.
//! - **Steps versus delays**: the step is capped, `h ≤ τ_min` (the smallest delay), so every
//!   delayed argument `t_n + c_i h − τ_j ≤ t_n` lies in already computed history and the
//!   method stays explicit (no iteration). With loop delays of the order of the plant's
//!   time constants this cap rarely binds at the tolerances of interest.
//! - **Lookup**: segments live in a ring buffer; each delay keeps a moving cursor, so a
//!   lookup is O(1) amortised. Segments that end before `t_prev − τ_max` (start of the last
//!   step) are dropped, so memory is bounded by about `τ_max / h + 2` segments on any horizon (see [`SolverStats::max_history`]).
//!
//! ## Error control
//! Hairer's scaled RMS norm `err = sqrt(1/n Σ (e_i / (atol + rtol·max(|x_i|, |x̃_i|)))²)` of the
//! embedded error `e = h Σ (b_i − b̂_i) k_i`; a step is accepted when `err ≤ 1`. The new step
//! comes from the PI (Lund-stabilised) controller of `DOPRI5`:
//! `h_new = h · clamp(0.9 · err^(−α) · err_old^β, 0.2, 10)` with `α = 0.2 − 0.75 β`,
//! `β = 0.04`; after a rejection the step may not grow. The initial step, unless given,
//! follows Hairer's `HINIT` estimate.
//!
//! ## Breaking points
//! The solution of a DDE is not smooth at `t0` (the history's derivative generally differs
//! from `f` at `t0⁺`) nor at the input steps the system declares
//! ([`DdeSystem::discontinuities`]); every delay propagates such a point `t_b` to
//! `t_b + τ_j`, each generation one derivative smoother (Bellen & Zennaro 2003, §4.1).
//! The solver computes all `t_b + Σ n_j τ_j` with `Σ n_j ≤` [`SolverOptions::breaking_depth`]
//! (default 5: beyond that the jump is in `x⁽⁷⁾` or higher and invisible to a 5th-order
//! method) up to `t_end`, merges points closer than `1000 ε·max(|t0|, |t_end|, 1)`, and
//! lands steps on them exactly (a step that would end just past a point is shortened to end
//! on it; one that would leave a sliver is halved). At a declared input step the right-hand
//! side is evaluated just left of the point (`t_b` minus one ulp) for the stages of the step
//! that ends there, and the FSAL stage is recomputed at `t_b` for the next step (the input is
//! taken as right-continuous: `rhs(t_b, …)` is the post-jump value).
//!
//! ## Design
//! In the style of `argmin`: [`DdeSolver`] holds the state and computes one step
//! ([`DdeSolver::step`]); [`solve_observed`] loops and hands every accepted step to an
//! [`Observer`] (e.g. [`StepTimes`], or a closure); [`solve`] adds the fixed-grid sampler
//! ([`GridSampler`]) and returns a [`SimResult`].
//!
//! ## References
//! - J. R. Dormand, P. J. Prince, *A family of embedded Runge–Kutta formulae*, J. Comput.
//!   Appl. Math. 6(1), 19–26 (1980).
//! - E. Hairer, S. P. Nørsett, G. Wanner, *Solving Ordinary Differential Equations I:
//!   Nonstiff Problems*, 2nd ed., Springer (1993): §II.4 (error norm, step control,
//!   initial step), §II.5 (Dormand–Prince pair), §II.6 (dense output), §IV.2 (PI control).
//! - A. Bellen, M. Zennaro, *Numerical Methods for Delay Differential Equations*, Oxford
//!   University Press (2003): continuous extensions as history interpolants, propagation of
//!   discontinuities (breaking points).

use crate::error::{Error, Result};

/// A system of delay differential equations with constant delays.
///
/// `x'(t) = f(t, x(t), x(t − τ_1), …, x(t − τ_m))`. The CSTR model and the closed loops of
/// eq. (13) implement this trait.
pub trait DdeSystem {
    /// Dimension `n` of the state.
    fn dim(&self) -> usize;
    /// The constant delays `τ_j > 0` (may be empty: an ODE).
    fn delays(&self) -> &[f64];
    /// Right-hand side: writes `dx = f(t, x(t), x(t − τ_1), …)`, where `delayed[j]` is the
    /// full state vector `x(t − τ_j)`.
    fn rhs(&self, t: f64, x: &[f64], delayed: &[&[f64]], dx: &mut [f64]);
    /// Times where the right-hand side jumps (input steps). They and their propagation by the
    /// delays become breaking points. Inputs are taken as right-continuous.
    fn discontinuities(&self) -> Vec<f64> {
        Vec::new()
    }
}

/// Boxed history function: `phi(t, out)` writes `x(t)` for `t ≤ t0`.
pub type HistoryFn = Box<dyn Fn(f64, &mut [f64]) + Send + Sync>;

/// Initial history `x(t) = φ(t)`, `t ≤ t0`. The initial state is `φ(t0)`.
pub enum History {
    /// `φ(t) = c` for all `t ≤ t0`.
    Constant(Vec<f64>),
    /// `φ(t)` given by a function writing into its output slice.
    Function(HistoryFn),
}

impl History {
    fn eval(&self, t: f64, out: &mut [f64]) {
        match self {
            History::Constant(c) => out.copy_from_slice(c),
            History::Function(f) => f(t, out),
        }
    }
}

impl std::fmt::Debug for History {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            History::Constant(c) => f.debug_tuple("Constant").field(c).finish(),
            History::Function(_) => f.write_str("Function(..)"),
        }
    }
}

/// Integrator options.
#[derive(Debug, Clone, PartialEq)]
pub struct SolverOptions {
    /// Relative tolerance (`> 0`).
    pub rtol: f64,
    /// Absolute tolerance (`≥ 0`; `rtol`/`atol` not both tiny).
    pub atol: f64,
    /// Initial step; `None`: Hairer's estimate.
    pub h_init: Option<f64>,
    /// Largest step; `None`: no limit besides `τ_min`.
    pub h_max: Option<f64>,
    /// Maximum number of step attempts (accepted + rejected).
    pub max_steps: usize,
    /// Generations of breaking-point propagation (`Σ n_j` in `t_b + Σ n_j τ_j`).
    pub breaking_depth: usize,
}

impl Default for SolverOptions {
    fn default() -> Self {
        SolverOptions {
            rtol: 1e-6,
            atol: 1e-9,
            h_init: None,
            h_max: None,
            max_steps: 10_000_000,
            breaking_depth: 5,
        }
    }
}

/// Counters of one integration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct SolverStats {
    /// Accepted steps.
    pub steps: usize,
    /// Rejected steps.
    pub rejected: usize,
    /// Right-hand-side evaluations.
    pub rhs_evals: usize,
    /// Largest number of dense-output segments stored at once (memory bound check).
    pub max_history: usize,
    /// Breaking points that were step endpoints.
    pub breaking_points_hit: usize,
}

/// Result of [`solve`]: the state on the output grid.
#[derive(Debug, Clone, PartialEq)]
pub struct SimResult {
    /// Output times `t0, t0 + Δ, …` (and `t_end` if it is not on the grid).
    pub t: Vec<f64>,
    /// `x[i]` is the state at `t[i]`.
    pub x: Vec<Vec<f64>>,
    /// Integration counters.
    pub stats: SolverStats,
}

/// Outcome of one call to [`DdeSolver::step`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepOutcome {
    /// The step was accepted; the solver advanced.
    Accepted,
    /// The step was rejected; the solver will retry with a smaller step.
    Rejected,
    /// `t_end` has been reached; nothing was done.
    Finished,
}

// Dormand–Prince 5(4) coefficients (Dormand & Prince 1980; Hairer et al., Table II.5.2).
const C2: f64 = 0.2;
const C3: f64 = 0.3;
const C4: f64 = 0.8;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 0.2;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
// Dense output (Hairer et al. §II.6, DOPRI5's CONTD5).
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

// PI step-size controller (DOPRI5 defaults).
const SAFE: f64 = 0.9;
const BETA: f64 = 0.04;
const EXPO1: f64 = 0.2 - BETA * 0.75;
const FAC_MIN: f64 = 0.2;
const FAC_MAX: f64 = 10.0;

/// Ring buffer of dense-output segments `[t_start, t_start + h]`, 5 coefficient vectors each.
struct Segments {
    n: usize,
    start: Vec<f64>,
    h: Vec<f64>,
    coef: Vec<f64>,
    head: usize,
    len: usize,
}

impl Segments {
    fn new(n: usize, cap: usize) -> Self {
        let cap = cap.max(4);
        Segments {
            n,
            start: vec![0.0; cap],
            h: vec![0.0; cap],
            coef: vec![0.0; cap * 5 * n],
            head: 0,
            len: 0,
        }
    }

    fn cap(&self) -> usize {
        self.start.len()
    }

    fn slot(&self, i: usize) -> usize {
        let p = self.head + i;
        if p >= self.cap() { p - self.cap() } else { p }
    }

    fn start_of(&self, i: usize) -> f64 {
        self.start[self.slot(i)]
    }

    fn end_of(&self, i: usize) -> f64 {
        let s = self.slot(i);
        self.start[s] + self.h[s]
    }

    /// Doubles the capacity, linearising the ring (rare: amortised O(1)).
    fn grow(&mut self) {
        let (cap, w) = (self.cap(), 5 * self.n);
        let mut start = vec![0.0; 2 * cap];
        let mut h = vec![0.0; 2 * cap];
        let mut coef = vec![0.0; 2 * cap * w];
        for i in 0..self.len {
            let s = self.slot(i);
            start[i] = self.start[s];
            h[i] = self.h[s];
            coef[i * w..(i + 1) * w].copy_from_slice(&self.coef[s * w..(s + 1) * w]);
        }
        self.start = start;
        self.h = h;
        self.coef = coef;
        self.head = 0;
    }

    /// Appends a segment; returns the mutable coefficient block to fill.
    fn push(&mut self, t: f64, h: f64) -> &mut [f64] {
        if self.len == self.cap() {
            self.grow();
        }
        let s = self.slot(self.len);
        self.len += 1;
        self.start[s] = t;
        self.h[s] = h;
        let w = 5 * self.n;
        &mut self.coef[s * w..(s + 1) * w]
    }

    fn pop_front(&mut self) {
        if self.len > 0 {
            self.head = self.slot(1);
            self.len -= 1;
        }
    }

    /// Evaluates segment `i` (logical index) at time `s`.
    fn eval(&self, i: usize, s: f64, out: &mut [f64]) {
        let n = self.n;
        let k = self.slot(i);
        let th = (s - self.start[k]) / self.h[k];
        let th1 = 1.0 - th;
        let c = &self.coef[k * 5 * n..(k + 1) * 5 * n];
        let (r1, rest) = c.split_at(n);
        let (r2, rest) = rest.split_at(n);
        let (r3, rest) = rest.split_at(n);
        let (r4, r5) = rest.split_at(n);
        let it = out.iter_mut().zip(r1).zip(r2).zip(r3).zip(r4).zip(r5);
        for (((((o, a), b), c), d), e) in it {
            *o = a + th * (b + th1 * (c + th * (d + th1 * e)));
        }
    }

    /// Index of the segment containing `s`, searched from `cursor` (moved there).
    fn locate(&self, cursor: &mut usize, s: f64) -> usize {
        let mut c = (*cursor).min(self.len - 1);
        while c > 0 && s < self.start_of(c) {
            c -= 1;
        }
        while c + 1 < self.len && s > self.end_of(c) {
            c += 1;
        }
        *cursor = c;
        c
    }

    /// Index of the segment containing `s` by binary search.
    fn search(&self, s: f64) -> usize {
        let (mut lo, mut hi) = (0, self.len);
        while lo < hi {
            let mid = (lo + hi) / 2;
            if self.end_of(mid) < s {
                lo = mid + 1
            } else {
                hi = mid
            }
        }
        lo.min(self.len - 1)
    }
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
    cursors: Vec<usize>,
    segs: Segments,
    /// Breaking points (sorted, merged), ending with `t_end`; flag: declared input step.
    breaks: Vec<(f64, bool)>,
    next_break: usize,
    restart: bool,
    fac_old: f64,
    last_rejected: bool,
    nonfinite: usize,
    tol_t: f64,
    stats: SolverStats,
}

impl<'a> DdeSolver<'a> {
    /// Prepares an integration of `sys` from `t0` to `t_end` with initial history `history`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for `t_end ≤ t0`, non-finite times, non-positive or
    /// non-finite delays, bad tolerances or options, a history of the wrong dimension;
    /// [`Error::Numerical`] if the right-hand side is not finite at `t0`.
    pub fn new(
        sys: &'a dyn DdeSystem,
        history: &'a History,
        t0: f64,
        t_end: f64,
        opts: &SolverOptions,
    ) -> Result<Self> {
        crate::error::finite("t0", t0)?;
        crate::error::finite("t_end", t_end)?;
        if t_end <= t0 {
            return Err(Error::invalid(
                "t_end",
                format!("must be greater than t0 = {t0}, got {t_end}"),
            ));
        }
        let n = sys.dim();
        if n == 0 {
            return Err(Error::invalid("dim", "the system has no states"));
        }
        let delays = sys.delays().to_vec();
        for (j, &tau) in delays.iter().enumerate() {
            if !(tau.is_finite() && tau > 0.0) {
                return Err(Error::invalid(
                    format!("delays[{j}]"),
                    format!("delays must be finite and positive, got {tau}"),
                ));
            }
        }
        if !(opts.rtol.is_finite() && opts.rtol > 0.0) {
            return Err(Error::invalid(
                "rtol",
                format!("must be finite and > 0, got {}", opts.rtol),
            ));
        }
        if !(opts.atol.is_finite() && opts.atol >= 0.0) {
            return Err(Error::invalid(
                "atol",
                format!("must be finite and ≥ 0, got {}", opts.atol),
            ));
        }
        if opts.rtol < 1e3 * f64::EPSILON && opts.atol == 0.0 {
            return Err(Error::invalid(
                "rtol",
                "below 1000·ε with atol = 0: unattainable",
            ));
        }
        for (name, v) in [("h_init", opts.h_init), ("h_max", opts.h_max)] {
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
            return Err(Error::invalid("max_steps", "must be at least 1"));
        }
        if let History::Constant(c) = history
            && c.len() != n
        {
            return Err(Error::invalid(
                "history",
                format!(
                    "constant history has {} entries, the system has {n} states",
                    c.len()
                ),
            ));
        }
        let m = delays.len();
        let tau_min = delays.iter().copied().fold(f64::INFINITY, f64::min);
        let tau_max = delays.iter().copied().fold(0.0, f64::max);
        let h_cap = opts
            .h_max
            .unwrap_or(f64::INFINITY)
            .min(tau_min)
            .min(t_end - t0);
        let scale = t0.abs().max(t_end.abs()).max(1.0);
        let tol_t = 1e3 * f64::EPSILON * scale;

        let breaks = breaking_points(sys, &delays, t0, t_end, opts.breaking_depth, tol_t)?;
        let mut x = vec![0.0; n];
        history.eval(t0, &mut x);
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            return Err(Error::invalid(
                "history",
                format!("state {i} is not finite at t0 = {t0}"),
            ));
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
            cursors: vec![0; m],
            segs: Segments::new(n, cap),
            breaks,
            next_break: 0,
            restart: false,
            fac_old: 1e-4,
            last_rejected: false,
            nonfinite: 0,
            tol_t,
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
    /// step may need at `[t_prev, t] − τ_j`).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] if `s` is outside the stored range or `out` has the wrong
    /// length.
    pub fn eval(&self, s: f64, out: &mut [f64]) -> Result<()> {
        if out.len() != self.n {
            return Err(Error::invalid("out", format!("length must be {}", self.n)));
        }
        if s <= self.t0 {
            self.history.eval(s, out);
            return Ok(());
        }
        let ok = self.segs.len > 0
            && s >= self.segs.start_of(0) - self.tol_t
            && s <= self.t + self.tol_t;
        if !ok {
            return Err(Error::invalid(
                "s",
                format!("time {s} is outside the stored history (t = {})", self.t),
            ));
        }
        let i = self.segs.search(s);
        self.segs.eval(i, s, out);
        Ok(())
    }

    /// Evaluates `f` at `(t, xs)` into `k[idx]`, looking delayed values up at `td − τ_j`.
    fn rhs(&mut self, t: f64, td: f64, from_state: bool, idx: usize) {
        let n = self.n;
        for (j, &tau) in self.delays.iter().enumerate() {
            let s = td - tau;
            let out = &mut self.delayed[j * n..(j + 1) * n];
            if s <= self.t0 || self.segs.len == 0 {
                self.history.eval(s, out);
            } else {
                let i = self.segs.locate(&mut self.cursors[j], s);
                self.segs.eval(i, s, out);
            }
        }
        let x = if from_state { &self.x } else { &self.xs };
        let m = self.delays.len();
        const STACK: usize = 16;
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
            return Err(Error::Numerical(format!(
                "right-hand side component {i} is not finite at t = {t}"
            )));
        }
        Ok(())
    }

    fn sk(&self, a: f64, b: f64) -> f64 {
        self.atol + self.rtol * a.abs().max(b.abs())
    }

    /// Hairer's initial step estimate (HINIT), capped by `τ_min` and `h_max`.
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
    /// [`Error::Numerical`] when `max_steps` is exceeded, the step size underflows, or the
    /// state stays non-finite (the error names the time).
    pub fn step(&mut self) -> Result<StepOutcome> {
        if self.finished() {
            return Ok(StepOutcome::Finished);
        }
        if self.stats.steps + self.stats.rejected >= self.max_steps {
            return Err(Error::Numerical(format!(
                "maximum number of steps ({}) exceeded at t = {}",
                self.max_steps, self.t
            )));
        }
        let t = self.t;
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
            return Err(Error::Numerical(format!(
                "step size underflow (h = {h:e}) at t = {t}"
            )));
        }
        let t_new = if lands { tb } else { t + h };
        // Stages with c = 1 just left of an input step.
        let t_c1 = if lands && input_jump {
            tb.next_down()
        } else {
            t_new
        };

        let n = self.n;
        macro_rules! stage {
            ($idx:expr, $c:expr, $tc:expr, |$i:ident| $e:expr) => {{
                for $i in 0..n {
                    self.xs[$i] = $e;
                }
                self.rhs($tc, t + $c * h, false, $idx);
            }};
        }
        stage!(1, C2, t + C2 * h, |i| self.x[i] + h * A21 * self.k[0][i]);
        stage!(2, C3, t + C3 * h, |i| self.x[i]
            + h * (A31 * self.k[0][i] + A32 * self.k[1][i]));
        stage!(3, C4, t + C4 * h, |i| self.x[i]
            + h * (A41 * self.k[0][i]
                + A42 * self.k[1][i]
                + A43 * self.k[2][i]));
        stage!(4, C5, t + C5 * h, |i| self.x[i]
            + h * (A51 * self.k[0][i]
                + A52 * self.k[1][i]
                + A53 * self.k[2][i]
                + A54 * self.k[3][i]));
        stage!(5, 1.0, t_c1, |i| self.x[i]
            + h * (A61 * self.k[0][i]
                + A62 * self.k[1][i]
                + A63 * self.k[2][i]
                + A64 * self.k[3][i]
                + A65 * self.k[4][i]));
        for i in 0..n {
            self.x_new[i] = self.x[i]
                + h * (A71 * self.k[0][i]
                    + A73 * self.k[2][i]
                    + A74 * self.k[3][i]
                    + A75 * self.k[4][i]
                    + A76 * self.k[5][i]);
        }
        std::mem::swap(&mut self.xs, &mut self.x_new);
        self.rhs(t_c1, t + h, false, 6);
        std::mem::swap(&mut self.xs, &mut self.x_new);

        let mut err = 0.0;
        for i in 0..n {
            let k = &self.k;
            let e = h
                * (E1 * k[0][i]
                    + E3 * k[2][i]
                    + E4 * k[3][i]
                    + E5 * k[4][i]
                    + E6 * k[5][i]
                    + E7 * k[6][i]);
            let sk = self.sk(self.x[i], self.x_new[i]);
            err += (e / sk).powi(2);
        }
        let err = (err / n as f64).sqrt();

        if !err.is_finite() {
            self.nonfinite += 1;
            if self.nonfinite >= 5 {
                return Err(Error::Numerical(format!(
                    "non-finite state near t = {t} (step {h:e})"
                )));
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
            let (r1, rest) = c.split_at_mut(n);
            let (r2, rest) = rest.split_at_mut(n);
            let (r3, rest) = rest.split_at_mut(n);
            let (r4, r5) = rest.split_at_mut(n);
            for i in 0..n {
                let ydiff = x1[i] - x[i];
                let bspl = h * k[0][i] - ydiff;
                r1[i] = x[i];
                r2[i] = ydiff;
                r3[i] = bspl;
                r4[i] = ydiff - h * k[6][i] - bspl;
                r5[i] = h
                    * (D1 * k[0][i]
                        + D3 * k[2][i]
                        + D4 * k[3][i]
                        + D5 * k[4][i]
                        + D6 * k[5][i]
                        + D7 * k[6][i]);
            }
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
            for c in &mut self.cursors {
                *c = c.saturating_sub(dropped);
            }
        }
        self.stats.max_history = self.stats.max_history.max(self.segs.len);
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

/// Breaking points `t_b + Σ n_j τ_j` (`Σ n_j ≤ depth`) in `(t0, t_end]`, sorted and merged,
/// `t_end` last. The flag marks declared input steps (`Σ n_j = 0`, `t_b > t0`).
fn breaking_points(
    sys: &dyn DdeSystem,
    delays: &[f64],
    t0: f64,
    t_end: f64,
    depth: usize,
    tol: f64,
) -> Result<Vec<(f64, bool)>> {
    let mut sources = vec![(t0, false)];
    for (i, &d) in sys.discontinuities().iter().enumerate() {
        if !d.is_finite() {
            return Err(Error::invalid(
                format!("discontinuities[{i}]"),
                format!("must be finite, got {d}"),
            ));
        }
        if d > t0 + tol && d < t_end {
            sources.push((d, true));
        }
    }
    let mut pts: Vec<(f64, bool)> = Vec::new();
    // Enumerate multi-indices with Σ n_j ≤ depth (recursively over the delays).
    fn rec(delays: &[f64], t: f64, left: usize, t_end: f64, out: &mut Vec<(f64, bool)>) {
        let Some((&tau, rest)) = delays.split_first() else {
            out.push((t, false));
            return;
        };
        let mut s = t;
        for k in 0..=left {
            if s > t_end {
                break;
            }
            rec(rest, s, left - k, t_end, out);
            s += tau;
        }
    }
    for &(tb, jump) in &sources {
        let start = pts.len();
        rec(delays, tb, depth, t_end, &mut pts);
        // The source itself comes first in enumeration order (all n_j = 0).
        if let Some(p) = pts.get_mut(start) {
            p.1 = jump;
        }
    }
    pts.retain(|p| p.0 > t0 + tol && p.0 < t_end - tol);
    pts.push((t_end, false));
    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut merged: Vec<(f64, bool)> = Vec::with_capacity(pts.len());
    for p in pts {
        match merged.last_mut() {
            Some(last) if p.0 - last.0 <= tol => {
                last.1 |= p.1;
                // Keep an input step's own time (or t_end) as the representative.
                if p.1 || p.0 == t_end {
                    last.0 = p.0;
                }
            }
            _ => merged.push(p),
        }
    }
    Ok(merged)
}

/// Something told about every accepted step.
pub trait Observer {
    /// Called after each accepted step; the step is `solver.t_prev()..solver.t()`.
    ///
    /// # Errors
    /// An error stops the integration and is returned by [`solve_observed`].
    fn observe(&mut self, solver: &DdeSolver<'_>) -> Result<()>;
}

impl Observer for () {
    fn observe(&mut self, _: &DdeSolver<'_>) -> Result<()> {
        Ok(())
    }
}

impl<F: FnMut(&DdeSolver<'_>)> Observer for F {
    fn observe(&mut self, solver: &DdeSolver<'_>) -> Result<()> {
        self(solver);
        Ok(())
    }
}

/// Records the accepted step endpoints (starting with `t0`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StepTimes(pub Vec<f64>);

impl Observer for StepTimes {
    fn observe(&mut self, solver: &DdeSolver<'_>) -> Result<()> {
        if self.0.is_empty() {
            self.0.push(solver.t_prev());
        }
        self.0.push(solver.t());
        Ok(())
    }
}

/// Fills the output grid `t0, t0 + Δ, …` (plus `t_end` if off the grid) from the dense output.
#[derive(Debug, Clone, PartialEq)]
pub struct GridSampler {
    t0: f64,
    dt: f64,
    t_end: f64,
    count: usize,
    next: usize,
    /// Output times filled so far.
    pub t: Vec<f64>,
    /// States at [`GridSampler::t`].
    pub x: Vec<Vec<f64>>,
}

impl GridSampler {
    /// A sampler on `[t0, t_end]` with step `dt`; records `x0 = x(t0)` immediately.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a non-finite or non-positive `dt`, or more than 10⁸
    /// output points.
    pub fn new(t0: f64, t_end: f64, dt: f64, x0: &[f64]) -> Result<Self> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(Error::invalid(
                "output_step",
                format!("must be finite and > 0, got {dt}"),
            ));
        }
        let span = (t_end - t0) / dt;
        if span.is_nan() || span >= 1e8 {
            return Err(Error::invalid("output_step", "more than 10⁸ output points"));
        }
        let mut count = (span + 1e-9).floor() as usize + 1;
        if t0 + (count - 1) as f64 * dt < t_end - 1e-9 * dt {
            count += 1; // t_end itself
        }
        let mut s = GridSampler {
            t0,
            dt,
            t_end,
            count,
            next: 1,
            t: Vec::with_capacity(count),
            x: Vec::with_capacity(count),
        };
        s.t.push(t0);
        s.x.push(x0.to_vec());
        Ok(s)
    }

    fn time(&self, i: usize) -> f64 {
        let t = self.t0 + i as f64 * self.dt;
        if i + 1 == self.count || t > self.t_end {
            self.t_end
        } else {
            t
        }
    }
}

impl Observer for GridSampler {
    fn observe(&mut self, solver: &DdeSolver<'_>) -> Result<()> {
        while self.next < self.count {
            let tg = self.time(self.next);
            if tg > solver.t() {
                break;
            }
            let mut v = vec![0.0; solver.state().len()];
            solver.eval_last(tg, &mut v);
            self.t.push(tg);
            self.x.push(v);
            self.next += 1;
        }
        Ok(())
    }
}

/// Integrates to `t_end`, handing every accepted step to `observer`; returns the solver
/// (final state, counters).
///
/// # Errors
/// As [`DdeSolver::new`] and [`DdeSolver::step`], or the observer's error.
pub fn solve_observed<'a>(
    sys: &'a dyn DdeSystem,
    history: &'a History,
    t0: f64,
    t_end: f64,
    opts: &SolverOptions,
    observer: &mut dyn Observer,
) -> Result<DdeSolver<'a>> {
    let mut solver = DdeSolver::new(sys, history, t0, t_end, opts)?;
    run(&mut solver, observer)?;
    Ok(solver)
}

/// The driver loop: steps until `t_end`, observing accepted steps.
fn run(solver: &mut DdeSolver<'_>, observer: &mut dyn Observer) -> Result<()> {
    loop {
        match solver.step()? {
            StepOutcome::Accepted => observer.observe(solver)?,
            StepOutcome::Rejected => {}
            StepOutcome::Finished => return Ok(()),
        }
    }
}

/// Solves the DDE on `[t0, t_end]` and samples the solution on the grid `t0, t0 + Δ, …`
/// (`Δ = output_step`, plus `t_end` if it is not a grid point) from the dense output.
///
/// # Errors
/// [`Error::InvalidParameter`] for bad input (`t_end ≤ t0`, non-positive delays, NaN
/// options, bad `output_step`, history dimension); [`Error::Numerical`] for a non-finite
/// state (with its time), `max_steps` exceeded, or step-size underflow.
///
/// # Example
/// `x' = −x(t − 1)`, `x = 1` for `t ≤ 0`: on `[0, 1]` the solution is `1 − t`.
/// ```
/// use delaystab::sim::dde::{solve, DdeSystem, History, SolverOptions};
/// struct Lag;
/// impl DdeSystem for Lag {
///     fn dim(&self) -> usize { 1 }
///     fn delays(&self) -> &[f64] { &[1.0] }
///     fn rhs(&self, _t: f64, _x: &[f64], d: &[&[f64]], dx: &mut [f64]) { dx[0] = -d[0][0]; }
/// }
/// let opts = SolverOptions { rtol: 1e-10, atol: 1e-12, ..Default::default() };
/// let r = solve(&Lag, &History::Constant(vec![1.0]), 0.0, 2.0, 0.5, &opts).unwrap();
/// assert_eq!(r.t, vec![0.0, 0.5, 1.0, 1.5, 2.0]);
/// assert!((r.x[1][0] - 0.5).abs() < 1e-12);
/// // on [1, 2]: 1 − t + (t − 1)²/2
/// assert!((r.x[3][0] - (1.0 - 1.5 + 0.125)).abs() < 1e-10);
/// ```
pub fn solve(
    sys: &dyn DdeSystem,
    history: &History,
    t0: f64,
    t_end: f64,
    output_step: f64,
    opts: &SolverOptions,
) -> Result<SimResult> {
    let mut solver = DdeSolver::new(sys, history, t0, t_end, opts)?;
    let mut grid = GridSampler::new(t0, t_end, output_step, solver.state())?;
    run(&mut solver, &mut grid)?;
    Ok(SimResult {
        t: grid.t,
        x: grid.x,
        stats: solver.stats(),
    })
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

    /// Source: definition (Bellen & Zennaro 2003, §4.1): from t0 = 0 with delays 1 and 1.5,
    /// depth 2, the points are n₁·1 + n₂·1.5 with n₁ + n₂ ∈ {1, 2}: 1, 1.5, 2, 2.5, 3; an
    /// input step at 0.2 adds 0.2, 1.2, 1.7, 2.2, 2.7, 3.2 (all ≤ t_end = 3.5).
    #[test]
    fn breaking_points_enumerated_merged_and_flagged() {
        let sys = Lags {
            delays: vec![1.0, 1.5],
            jumps: vec![0.2, -1.0, 9.0],
        };
        let b = breaking_points(&sys, &sys.delays, 0.0, 3.5, 2, 1e-12).unwrap();
        let t: Vec<f64> = b.iter().map(|p| p.0).collect();
        let want = [0.2, 1.0, 1.2, 1.5, 1.7, 2.0, 2.2, 2.5, 2.7, 3.0, 3.2, 3.5];
        assert_eq!(t.len(), want.len(), "{t:?}");
        for (a, w) in t.iter().zip(want) {
            assert!((a - w).abs() < 1e-14, "{t:?}");
        }
        // only the declared input step is flagged
        assert!(b[0].1 && b.iter().skip(1).all(|p| !p.1));
        // a duplicate within tolerance is merged
        let sys = Lags {
            delays: vec![1.0],
            jumps: vec![1.0 + 1e-15],
        };
        let b = breaking_points(&sys, &sys.delays, 0.0, 1.5, 3, 1e-12).unwrap();
        assert_eq!(b.len(), 2);
        assert!(b[0].1);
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

    /// Source: ring-buffer invariants: FIFO order survives growth and wrap-around.
    #[test]
    fn segment_ring_grows_and_wraps() {
        let mut r = Segments::new(1, 4);
        for i in 0..3 {
            r.push(i as f64, 1.0).fill(i as f64);
        }
        r.pop_front();
        r.pop_front();
        for i in 3..20 {
            r.push(i as f64, 1.0).fill(i as f64);
        }
        assert_eq!(r.len, 18);
        let mut out = [0.0];
        for i in 0..r.len {
            assert_eq!(r.start_of(i), (i + 2) as f64);
            r.eval(i, r.start_of(i), &mut out);
            assert_eq!(out[0], (i + 2) as f64);
        }
        let mut cur = 0;
        assert_eq!(r.locate(&mut cur, 10.5), 8);
        assert_eq!(r.search(10.5), 8);
        assert_eq!(r.locate(&mut cur, 2.1), 0);
    }
}
