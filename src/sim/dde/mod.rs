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
//! - **Steps versus delays**: the step is not capped by the delays. While every delayed
//!   argument `t_n + c_i h − τ_j ≤ t_n` lies in computed history the method is explicit.
//!   A step longer than a delay ("overlapping", Bellen & Zennaro 2003, §4.3; Hairer,
//!   Nørsett & Wanner §II.17) reads the arguments inside `(t_n, t_n + h]` from its own
//!   continuous extension, by fixed-point passes over the stages: the first pass
//!   extrapolates the previous step's extension, each next one uses the extension of the
//!   stages just computed, until two agree to 1 % of the local tolerance (scaled norm at
//!   `θ = 1/3, 2/3, 1`); a step that has not converged in 7 passes is rejected and halved.
//!   So a delay far below the step costs about the delay-free ODE's step count.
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
//! ([`GridSampler`]) and returns a [`SimResult`]. Modules: `tableau` (coefficients),
//! `history` (initial history, segment ring), `breaks` (breaking points), `stepper` (one
//! step), `observe` (observers); the driver is here.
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

mod breaks;
mod history;
mod observe;
mod stepper;
mod tableau;

pub use history::{History, HistoryFn};
pub use observe::{GridSampler, Observer, StepTimes};
pub use stepper::DdeSolver;

use crate::error::Result;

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
    /// The components of `x(t − τ_j)` that [`DdeSystem::rhs`] reads (default: all). The
    /// solver interpolates only these; the other entries of `delayed[j]` are unspecified.
    /// A loop that reads only the plant part of `x(t − τ)` saves the rest of the lookup.
    fn delayed_components(&self, j: usize) -> std::ops::Range<usize> {
        let _ = j;
        0..self.dim()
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
    /// Largest step; `None`: no limit.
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
    /// Accepted steps longer than a delay (stages iterated on the step's own extension).
    pub overlapping: usize,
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
/// [`Error::InvalidParameter`](crate::Error::InvalidParameter) for bad input (`t_end ≤ t0`, non-positive delays, NaN
/// options, bad `output_step`, history dimension); [`Error::NoConvergence`](crate::Error::NoConvergence) for a non-finite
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
