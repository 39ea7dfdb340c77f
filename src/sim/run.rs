//! Running a loop: integration on the output grid, figures of merit, and the run beside its
//! exact spectrum (what `delaystab simulate` reports).

use crate::error::Result;
use crate::sim::closed_loop::ClosedLoop;
use crate::sim::dde::{
    DdeSolver, DdeSystem, History, Observer, SolverOptions, SolverStats, solve_observed,
};
use crate::sim::model::Loop;
use crate::sim::stepinfo::{Event, StepInfo, events, step_info};
use crate::sim::verdict::{SpectrumBasis, Verdict};
use crate::stability::roots::{CharRoot, RightmostRoots, RootsOptions, rightmost_roots_available};

/// One row of the output table.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Sample {
    /// Time.
    pub t: f64,
    /// Reference r.
    pub r: f64,
    /// Plant output y = C x(t − τ) (the controller sees `y + n` when an input acts on the
    /// measurement; `n` is the column of that name in `simulate --csv`).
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

/// Figures of merit of a run: those of its first event (the step) at the top, every event
/// in `events` ([`crate::sim::stepinfo`] for the definitions).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ResponseSummary {
    /// The value of y farthest from its start within the first event's window (not the later
    /// disturbances').
    pub peak: f64,
    /// Time of the peak.
    pub peak_time: f64,
    /// Every event settled (in the ±2 % band around its final value from its last entry to
    /// its window's end: [`crate::sim::stepinfo`]).
    pub settled: bool,
    /// The first event's settling time (2 %) since its time (`None` unless every event
    /// settled: not earned).
    pub settling_time: Option<f64>,
    /// r − y_f after the last event (`None` unless every event settled).
    pub steady_state_error: Option<f64>,
    /// ∫|r − y| dt.
    pub iae: f64,
    /// ∫(r − y)² dt.
    pub ise: f64,
    /// Per input event (step, then each disturbance).
    pub events: Vec<StepInfo>,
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
            definition: self.clone(),
            closed_loop: lp,
            spectrum,
            result,
        })
    }
}

/// The `count` rightmost roots of an assembled loop, or fewer when only fewer can be certified
/// (small delays; [`rightmost_roots_available`]): the verdict needs the rightmost one.
///
/// # Errors
/// The spectral method, when not even the rightmost root can be certified.
pub fn spectrum_of(lp: &ClosedLoop, count: usize) -> Result<RightmostRoots> {
    rightmost_roots_available(&lp.loop_equation()?, &RootsOptions { count, nodes: None })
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
    let summary = summarize(&sampler.samples, &events(lp_def));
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

/// Figures of merit of a sampled response against its input events (see
/// [`crate::sim::stepinfo::events`] for the events of a loop).
pub fn summarize(s: &[Sample], events: &[Event]) -> ResponseSummary {
    let (mut iae, mut ise) = (0.0, 0.0);
    for p in s.windows(2) {
        let h = p[1].t - p[0].t;
        let (e0, e1) = (p[0].r - p[0].y, p[1].r - p[1].y);
        iae += 0.5 * h * (e0.abs() + e1.abs());
        ise += 0.5 * h * (e0 * e0 + e1 * e1);
    }
    let info = step_info(s, events);
    let settled = !info.is_empty() && info.iter().all(|e| e.settled);
    let first = info.first();
    ResponseSummary {
        peak: first.map_or(f64::NAN, |e| e.peak),
        peak_time: first.map_or(f64::NAN, |e| e.at + e.peak_time),
        settled,
        settling_time: first.and_then(|e| e.settling_time).filter(|_| settled),
        steady_state_error: info
            .last()
            .and_then(|e| e.steady_state_error)
            .filter(|_| settled),
        iae,
        ise,
        events: info,
    }
}

/// A loop that has been run: the loop, its assembled form, its spectrum, and the sampled
/// signals.
#[derive(Debug, Clone)]
pub struct LoopRun {
    /// The loop that was run.
    pub definition: Loop,
    /// The assembled loop.
    pub closed_loop: ClosedLoop,
    /// Rightmost roots of the loop's characteristic equation (of its linearization without
    /// output limits, see [`Verdict`]).
    pub spectrum: RightmostRoots,
    /// Signals and figures of merit.
    pub result: SimulationResult,
}

/// The `simulate --json` summary.
#[derive(Debug, Clone, serde::Serialize)]
pub struct RunReport {
    /// Stable by the spectrum and not contradicted by the trajectory (`verdict.agree`).
    pub stable: bool,
    /// Spectrum and trajectory side by side.
    pub verdict: Verdict,
    /// Spectral abscissa of the closed loop (of `verdict.spectrum.basis`).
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
    /// Predictor gain F (predictor only; JSON `feedback_gain`, `null` without a predictor).
    #[serde(rename = "feedback_gain")]
    pub f: Option<Vec<f64>>,
    /// Reference gain N̄ (predictor only; JSON `reference_gain`, `null` without a predictor).
    #[serde(rename = "reference_gain")]
    pub nbar: Option<f64>,
}

impl LoopRun {
    /// Stable by the spectrum (of the linearization without limits: [`LoopRun::verdict`]
    /// joins the trajectory).
    pub fn stable(&self) -> bool {
        self.spectrum.spectral_abscissa < 0.0
    }

    /// The spectrum beside the trajectory.
    pub fn verdict(&self) -> Verdict {
        Verdict::new(
            &self.definition,
            self.spectrum.spectral_abscissa,
            &self.result.samples,
            &self.result.summary.events,
        )
    }

    /// The figures of merit, with nothing earned by a loop whose exact spectrum is unstable
    /// (its equilibrium is not reached, whatever the trajectory did within the run).
    pub fn summary(&self) -> ResponseSummary {
        let mut s = self.result.summary.clone();
        if !self.stable() && SpectrumBasis::of(&self.definition) == SpectrumBasis::Exact {
            s.settled = false;
            s.settling_time = None;
            s.steady_state_error = None;
            for e in &mut s.events {
                e.settled = false;
                e.settling_time = None;
                e.steady_state_error = None;
            }
        }
        s
    }

    /// The summary printed by `simulate`.
    pub fn report(&self) -> RunReport {
        let p = self.closed_loop.predictor();
        let verdict = self.verdict();
        RunReport {
            stable: verdict.spectrum.stable && verdict.agree,
            verdict,
            spectral_abscissa: self.spectrum.spectral_abscissa,
            rightmost_roots: self.spectrum.roots.clone(),
            summary: self.summary(),
            steps: self.result.steps,
            rejected_steps: self.result.rejected_steps,
            rows: self.result.samples.len(),
            f: p.map(|p| p.f.clone()),
            nbar: p.map(|p| p.nbar),
        }
    }
}
