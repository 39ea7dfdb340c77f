//! Basin limits of a nonlinear loop: the largest step of one input for
//! which the simulated loop still converges, by bisection on the step size.
//!
//! The loop's own inputs are replaced by one step of the chosen signal at `t = 0`; a run
//! *converges* when it settled ([`crate::sim::stepinfo`]: inside ±2 % of its final value over
//! the last quarter of the run, small end trend) and does not diverge
//! ([`crate::sim::verdict`]). The step size is doubled from `start` until a run fails, then
//! bisected until the bracket is narrower than `rel_tol` of its upper end. The limit found
//! is the edge of the region of attraction along that direction *as seen within the
//! horizon*: a longer horizon can only lower it.

use crate::error::Param;
use crate::error::{Error, Result};
use crate::sim::model::{Input, Loop, Signal};
use crate::sim::run::LoopRun;

/// Options of [`basin_limit`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BasinOptions {
    /// First step size tried (> 0; the sign gives the direction).
    pub start: f64,
    /// Horizon of each run (> 0).
    pub t_end: f64,
    /// Relative width of the final bracket (> 0).
    pub rel_tol: f64,
    /// Largest number of doublings before giving up (the loop converges for every size
    /// tried).
    pub max_doublings: usize,
}

impl Default for BasinOptions {
    /// Start 1e-5, horizon 80, 2 % bracket, 30 doublings.
    fn default() -> Self {
        BasinOptions {
            start: 1e-5,
            t_end: 80.0,
            rel_tol: 0.02,
            max_doublings: 30,
        }
    }
}

/// The bracket of the limit and the runs at its ends.
#[derive(Debug, Clone)]
pub struct BasinLimit {
    /// Which signal steps.
    pub signal: Signal,
    /// Largest step size found to converge.
    pub converges: f64,
    /// Smallest step size found not to converge (`None`: every size up to the last doubling
    /// converged).
    pub fails: Option<f64>,
    /// Runs simulated.
    pub runs: usize,
    /// The run just below the limit.
    pub below: LoopRun,
    /// The run just above the limit.
    pub above: Option<LoopRun>,
}

impl serde::Serialize for BasinLimit {
    fn serialize<S: serde::Serializer>(&self, ser: S) -> std::result::Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let mut st = ser.serialize_struct("BasinLimit", 4)?;
        st.serialize_field("signal", crate::sim::stepinfo::signal_name(self.signal))?;
        st.serialize_field("converges", &self.converges)?;
        st.serialize_field("fails", &self.fails)?;
        st.serialize_field("runs", &self.runs)?;
        st.end()
    }
}

/// The loop `base` with its inputs replaced by one step of `signal` of size `v` at 0.
pub fn with_step(base: &Loop, signal: Signal, v: f64, t_end: f64) -> Loop {
    let mut lp = base.clone();
    lp.inputs = vec![Input::step(signal, 0.0, v)];
    lp.options.t_end = t_end;
    lp
}

/// Whether a run converged (settled and not diverging).
pub fn converged(run: &LoopRun) -> bool {
    let v = run.verdict();
    run.result.summary.settled && !v.trajectory.diverging
}

/// The largest step of `signal` for which `base` converges (module docs).
///
/// # Errors
/// [`Error::InvalidParameter`] for bad options, or when the smallest step already fails;
/// errors of the runs.
///
/// # Example
/// ```no_run
/// use delaystab::analysis::basin::{BasinOptions, basin_limit};
/// use delaystab::sim::model::{Loop, Signal};
/// let lp = Loop::from_file("examples/cstr_predictor.toml".as_ref())?;
/// let b = basin_limit(&lp, Signal::Reference, &BasinOptions::default())?;
/// assert!(b.converges < b.fails.unwrap());
/// # Ok::<(), delaystab::Error>(())
/// ```
pub fn basin_limit(base: &Loop, signal: Signal, opts: &BasinOptions) -> Result<BasinLimit> {
    if !(opts.start.is_finite() && opts.start != 0.0) {
        return Err(Error::invalid(
            Param::BasinStart,
            "must be finite and nonzero",
        ));
    }
    if !(opts.t_end.is_finite() && opts.t_end > 0.0) {
        return Err(Error::invalid(Param::BasinTEnd, "must be finite and > 0"));
    }
    if !(opts.rel_tol > 0.0 && opts.rel_tol < 1.0) {
        return Err(Error::invalid(Param::BasinRelTol, "must be in (0, 1)"));
    }
    let mut runs = 0;
    let mut try_size = |v: f64| -> Result<(bool, LoopRun)> {
        runs += 1;
        let run = with_step(base, signal, v, opts.t_end).run()?;
        Ok((converged(&run), run))
    };
    let (ok, run) = try_size(opts.start)?;
    if !ok {
        return Err(Error::invalid(
            Param::BasinStart,
            format!(
                "the loop does not converge even for a step of {}",
                opts.start
            ),
        ));
    }
    let (mut lo, mut below) = (opts.start, run);
    let mut hi: Option<(f64, LoopRun)> = None;
    for _ in 0..opts.max_doublings {
        let v = 2.0 * lo;
        let (ok, run) = try_size(v)?;
        if ok {
            (lo, below) = (v, run);
        } else {
            hi = Some((v, run));
            break;
        }
    }
    let Some((mut h, mut above)) = hi else {
        return Ok(BasinLimit {
            signal,
            converges: lo,
            fails: None,
            runs,
            below,
            above: None,
        });
    };
    while (h - lo).abs() > opts.rel_tol * h.abs() {
        let v = 0.5 * (lo + h);
        let (ok, run) = try_size(v)?;
        if ok {
            (lo, below) = (v, run);
        } else {
            (h, above) = (v, run);
        }
    }
    Ok(BasinLimit {
        signal,
        converges: lo,
        fails: Some(h),
        runs,
        below,
        above: Some(above),
    })
}
