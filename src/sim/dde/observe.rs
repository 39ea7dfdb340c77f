//! Observers of accepted steps: step times, the fixed output grid, closures.

use super::stepper::DdeSolver;
use crate::error::Param;
use crate::error::{Error, Result};

/// Something told about every accepted step.
pub trait Observer {
    /// Called after each accepted step; the step is `solver.t_prev()..solver.t()`.
    ///
    /// # Errors
    /// An error stops the integration and is returned by [`solve_observed`](super::solve_observed).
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
                Param::OutputStep,
                format!("must be finite and > 0, got {dt}"),
            ));
        }
        let span = (t_end - t0) / dt;
        if span.is_nan() || span >= 1e8 {
            return Err(Error::invalid(
                Param::OutputStep,
                "more than 10⁸ output points",
            ));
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
