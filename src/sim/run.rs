//! Running a loop: integration on the output grid, figures of merit, and the run beside its
//! exact spectrum (what `delaystab simulate` reports).

use crate::error::Result;
use crate::sim::closed_loop::ClosedLoop;
use crate::sim::dde::{
    DdeSolver, DdeSystem, History, Observer, SolverOptions, SolverStats, solve_observed,
};
use crate::sim::model::Loop;
use crate::stability::roots::{CharRoot, RightmostRoots, RootsOptions, rightmost_roots};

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

/// Result of [`Loop::simulate`].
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

impl Loop {
    /// Integrates the loop on its output grid.
    ///
    /// # Errors
    /// As [`Loop::assemble`], or an integrator failure.
    pub fn simulate(&self) -> Result<SimulationResult> {
        simulate_loop(&self.assemble()?, self)
    }

    /// The rightmost roots (6) of the loop's characteristic equation (its linearisation for
    /// the CSTR, without output limits).
    ///
    /// # Errors
    /// As [`Loop::assemble`], or the spectral method.
    pub fn spectrum(&self) -> Result<RightmostRoots> {
        spectrum_of(&self.assemble()?, 6)
    }

    /// Assembles, analyses and simulates the loop.
    ///
    /// # Errors
    /// As [`Loop::assemble`], the spectral method, or the integrator.
    ///
    /// # Example
    /// ```
    /// use delaystab::sim::model::Loop;
    /// let lp = Loop::from_toml_str("[plant]\ntransfer = \"1/(s-1)\"\ndelay = 0.1\n\
    ///     [controller]\ntype = \"static\"\ngain = 2.0\n[[input]]\nkind = \"reference\"\n\
    ///     at = 0.0\nvalue = 1.0\n[simulation]\nt_end = 10.0\n")?;
    /// let run = lp.run()?;
    /// // u = r − 2y on 1/(s − 1): y → 1/(2 − 1)·... the DC gain of the loop is 1/(2 − 1) = 1.
    /// assert!(run.stable() && (run.result.samples.last().unwrap().y - 1.0).abs() < 1e-3);
    /// # Ok::<(), delaystab::Error>(())
    /// ```
    pub fn run(&self) -> Result<LoopRun> {
        let lp = self.assemble()?;
        let spectrum = spectrum_of(&lp, 6)?;
        let result = simulate_loop(&lp, self)?;
        Ok(LoopRun {
            closed_loop: lp,
            spectrum,
            result,
        })
    }
}

/// The `count` rightmost roots of an assembled loop.
///
/// # Errors
/// The spectral method.
pub fn spectrum_of(lp: &ClosedLoop, count: usize) -> Result<RightmostRoots> {
    rightmost_roots(&lp.delay_equation()?, &RootsOptions { count, nodes: None })
}

/// Integrates an assembled loop on the grid of `lp_def.options` (the loop it was assembled
/// from).
///
/// # Errors
/// Integrator failures.
pub fn simulate_loop(lp: &ClosedLoop, lp_def: &Loop) -> Result<SimulationResult> {
    let sim = &lp_def.options;
    let opts = SolverOptions {
        rtol: sim.rtol,
        atol: sim.atol,
        ..Default::default()
    };
    let history = History::Constant(lp.initial_state().to_vec());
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
        let tau = self.lp.delay();
        solver.eval(t - tau, zt)?;
        let th = self.lp.model_delay();
        if th == tau {
            zh.copy_from_slice(zt);
        } else {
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

/// A loop that has been run: the assembled loop, its exact spectrum, and the sampled signals.
#[derive(Debug, Clone)]
pub struct LoopRun {
    /// The assembled loop.
    pub closed_loop: ClosedLoop,
    /// Rightmost roots of the loop's characteristic equation.
    pub spectrum: RightmostRoots,
    /// Signals and figures of merit.
    pub result: SimulationResult,
}

/// The `simulate --json` summary.
#[derive(Debug, Clone, serde::Serialize)]
pub struct RunReport {
    /// Stable by the exact spectrum (spectral abscissa < 0), not by the trajectory.
    pub stable: bool,
    /// Spectral abscissa of the closed loop.
    pub spectral_abscissa: f64,
    /// The rightmost closed-loop roots.
    pub rightmost_roots: Vec<CharRoot>,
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

impl LoopRun {
    /// Stable by the exact spectrum.
    pub fn stable(&self) -> bool {
        self.spectrum.spectral_abscissa < 0.0
    }

    /// The summary printed by `simulate`.
    pub fn report(&self) -> RunReport {
        let p = self.closed_loop.predictor();
        RunReport {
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
}
