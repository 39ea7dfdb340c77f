//! Monte Carlo uncertainty sweeps: the true plant's parameters are drawn
//! around their nominal values, the controller (and the predictor's model and τ̂) stays as
//! designed, and each sample's loop is judged by its exact spectrum and, when stable, by the
//! settling time of a simulation.
//!
//! ## Which parameters (the paper's "up to 16 %", ERRATA 9)
//! - Paper class, third order `α/((s − a)(s² + 2ζω_n s + ω_n²))·e^(−τs)`: the five physical
//!   coefficients `α, a, 2ζω_n, ω_n², τ` (so ζ and ω_n move together through the two
//!   coefficients of the stable factor, as a coefficient uncertainty would).
//! - Paper class, first order `α/(s − a)·e^(−τs)`: `α, a, τ`.
//! - Any other transfer function `N(s)/D(s)`: every nonzero coefficient of N and of D except
//!   D's monic leading one (named `n0, n1, …`, `d0, d1, …` by power of s), and τ.
//!
//! Each parameter is multiplied by its own factor, uniform in `[1 − spread, 1 + spread]`,
//! independently. The predictor keeps the nominal model and τ̂.
//!
//! ## Reproducibility
//! Sample i's factors come from a SplitMix64 generator seeded with a hash of `(seed, i)`
//! alone, and results are collected in index order, so a sweep is bit-identical for a fixed
//! seed whatever the number of threads or the scheduling.
//!
//! ## Per sample
//! The loop with the sample's plant ([`Loop::assemble`], the one that is simulated), its delay
//! equation, the spectral abscissa σ by [`rightmost_roots`] (stable ⇔ σ < 0), and for stable
//! samples the 2 % settling time of y from [`simulate_loop`] on the loop's horizon and
//! inputs (`None`, counted as *unsettled*, if y has not settled by `t_end`). Quantiles are
//! linear interpolations of the order statistics (Hyndman–Fan type 7).
//!
//! ## References
//! - G. Steele, D. Lea, C. Flood, "Fast splittable pseudorandom number generators",
//!   *OOPSLA 2014* (SplitMix64).
//! - R. J. Hyndman, Y. Fan, "Sample quantiles in statistical packages", *The American
//!   Statistician* 50(4), 361–365, 1996.

use crate::error::{Error, Result};
use crate::lti::PaperClass;
use crate::lti::Plant;
use crate::poly::Poly;
use crate::sim::closed_loop::ClosedLoop;
use crate::sim::model::Loop;
use crate::sim::run::simulate_loop;
use crate::stability::roots::{RootsOptions, rightmost_roots};
use rayon::prelude::*;
use std::ops::Range;
use std::sync::atomic::{AtomicUsize, Ordering};

pub mod param;
mod partial;
mod stats;

use param::{ControllerKey, draw};
pub use param::{Distribution, ParamSpread, Spread};
pub use partial::*;
pub use stats::*;

/// Largest number of samples of one sweep (`10⁹`: the statistics stream in bounded memory,
/// but beyond this the run time is unreasonable on any machine; shard it instead).
pub const MAX_SAMPLES: u64 = 1_000_000_000;

/// Options of [`sweep`].
#[derive(Debug, Clone, PartialEq)]
pub struct SweepOptions {
    /// Number of samples (≥ 1).
    pub samples: usize,
    /// Relative spread s: factors uniform in `[1 − s, 1 + s]`, `0 ≤ s < 1`.
    pub spread: f64,
    /// PRNG seed.
    pub seed: u64,
    /// Simulate stable samples for the settling time.
    pub simulate: bool,
    /// Worker threads (`None`: rayon's global pool).
    pub threads: Option<usize>,
    /// The parameters to vary and their laws ([`param`] docs); empty: every plant parameter
    /// uniform within `±spread` of its nominal value.
    pub params: Vec<ParamSpread>,
}

impl Default for SweepOptions {
    /// 1000 samples, spread 0.16 (the paper's 16 %), seed 1, with simulation.
    fn default() -> Self {
        SweepOptions {
            samples: 1000,
            spread: 0.16,
            seed: 1,
            simulate: true,
            threads: None,
            params: Vec::new(),
        }
    }
}

/// An uncertain parameter.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SweepParameter {
    /// Name (`alpha`, `a`, `2zeta_wn`, `wn2`, `tau`, or `n<i>`/`d<i>`).
    pub name: String,
    /// Nominal value.
    pub nominal: f64,
    /// Its law in the sweep.
    pub distribution: Distribution,
}

/// One Monte Carlo sample.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SweepSample {
    /// Sample index (its RNG stream).
    pub index: u64,
    /// Parameter values (in the order of [`SweepReport::parameters`]).
    pub values: Vec<f64>,
    /// Spectral abscissa of the loop (NaN if the sample failed).
    pub spectral_abscissa: f64,
    /// σ < 0.
    pub stable: bool,
    /// 2 % settling time (stable, simulated samples that settled).
    pub settling_time: Option<f64>,
    /// Why the sample is undecided (a numerical failure), if it is.
    pub error: Option<String>,
    /// The kind of that failure, without its sample-specific detail (how undecided samples
    /// are grouped).
    pub reason: Option<String>,
}

/// The least stable sample.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct WorstCase {
    /// Its index.
    pub index: u64,
    /// `(name, value, factor)` of every parameter.
    pub parameters: Vec<WorstParameter>,
    /// Its spectral abscissa.
    pub spectral_abscissa: f64,
}

/// One parameter of the worst case.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct WorstParameter {
    /// Name.
    pub name: String,
    /// Value in the sample.
    pub value: f64,
    /// value / nominal.
    pub factor: f64,
}

/// Result of [`sweep`] (or of [`SweepPartial::finish`]).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SweepReport {
    /// Number of samples drawn.
    pub samples: usize,
    /// The spread.
    pub spread: f64,
    /// The seed.
    pub seed: u64,
    /// The uncertain parameters.
    pub parameters: Vec<SweepParameter>,
    /// σ of the nominal loop.
    pub nominal_spectral_abscissa: f64,
    /// Samples decided stable (σ < 0).
    pub stable: usize,
    /// Samples decided unstable (σ ≥ 0).
    pub unstable: usize,
    /// Samples that could not be decided (`stable + unstable + undecided = samples`).
    pub undecided: usize,
    /// stable / samples (over **all** samples: an undecided one is not counted stable).
    pub fraction_stable: f64,
    /// unstable / samples.
    pub fraction_unstable: f64,
    /// undecided / samples.
    pub fraction_undecided: f64,
    /// Why samples were undecided: one entry per kind of failure with its count and the
    /// lowest indices, most frequent first.
    pub undecided_reasons: Vec<UndecidedReason>,
    /// Quantiles of σ over the decided samples (JSON
    /// `spectral_abscissa_quantiles`: `spectral_abscissa` is a number everywhere).
    #[serde(rename = "spectral_abscissa_quantiles")]
    pub spectral_abscissa: Quantiles,
    /// Quantiles of the settling time over stable samples that settled (None without any;
    /// JSON `settling_time_quantiles`).
    #[serde(rename = "settling_time_quantiles")]
    pub settling_time: Option<Quantiles>,
    /// Stable samples whose output had not settled by `t_end`.
    pub unsettled: usize,
    /// The sample with the largest σ.
    pub worst_case: WorstCase,
    /// The [`WORST_KEPT`] samples with the largest σ, worst first (ties: lowest index).
    pub worst_cases: Vec<WorstCase>,
}

pub use crate::num::rng::SplitMix64;

/// How the plant is parametrised.
#[derive(Debug, Clone)]
enum Param {
    Third,
    First,
    Coeffs {
        num_idx: Vec<usize>,
        den_idx: Vec<usize>,
        n: usize,
        m: usize,
    },
}

/// The parameters a sweep with `opts` varies, with their nominal values and laws (module
/// docs and [`param`]).
///
/// # Errors
/// [`Error::Scenario`] if the plant is not a linear transfer function;
/// [`Error::InvalidParameter`] (`--param`) for an unknown or repeated name, or a controller
/// key this controller does not have.
pub fn sweep_parameters(lp: &Loop, opts: &SweepOptions) -> Result<Vec<SweepParameter>> {
    let (_, plant) = parametrize(lp)?;
    Ok(varied(lp, plant, opts)?.1)
}

/// The target of `name` (`plant.<p>` or `controller.<key>`) and its nominal value.
fn resolve(lp: &Loop, plant: &[SweepParameter], name: &str) -> Result<(Target, f64)> {
    let bad = |why: String| {
        Error::invalid(
            crate::error::Param::SweepParameter,
            format!("`{name}`: {why}"),
        )
    };
    if let Some(short) = name.strip_prefix("plant.") {
        let short = if short == "delay" { "tau" } else { short };
        let i = plant.iter().position(|p| p.name == short).ok_or_else(|| {
            let names: Vec<String> = plant.iter().map(|p| format!("plant.{}", p.name)).collect();
            bad(format!(
                "this plant's parameters are {} (and plant.delay)",
                names.join(", ")
            ))
        })?;
        Ok((Target::Plant(i), plant[i].nominal))
    } else {
        let key = ControllerKey::parse(name).ok_or_else(|| {
            bad(
                "not plant.<parameter>; controller parameters are controller.gain, \
                 controller.model_delay, controller.pid.kp, controller.pid.ki, controller.pid.kd"
                    .into(),
            )
        })?;
        let v = key
            .get(lp)
            .ok_or_else(|| bad("this scenario's controller has no such parameter".into()))?;
        Ok((Target::Controller(key), v))
    }
}

/// A loop family over one named parameter (`plant.<p>` or `controller.<key>`, as
/// [`ParamSpread`]): the nominal value, and the loop with the parameter set to any value
/// (the predictor's model pinned to the nominal plant, as in a sweep).
///
/// # Example
/// ```
/// use delaystab::analysis::sweep::ParameterFamily;
/// use delaystab::lti::Plant;
/// use delaystab::sim::model::{Controller, Loop};
/// let lp = Loop::new(Plant::first_order(1.0, 1.0, 0.1)?, Controller::Static { k: 2.0 });
/// let f = ParameterFamily::new(&lp, "plant.delay")?;
/// assert_eq!(f.nominal(), 0.1);
/// assert_eq!(f.at(0.3)?.delay(), 0.3);
/// # Ok::<(), delaystab::Error>(())
/// ```
#[derive(Debug, Clone)]
pub struct ParameterFamily {
    base: Loop,
    param: Param,
    plant: Vec<f64>,
    target: Target,
    nominal: f64,
}

impl ParameterFamily {
    /// The family of `lp` over `name`.
    ///
    /// # Errors
    /// [`Error::Scenario`] for a nonlinear plant; [`Error::InvalidParameter`] (`--param`) for
    /// an unknown name.
    pub fn new(lp: &Loop, name: &str) -> Result<ParameterFamily> {
        let (param, plant) = parametrize(lp)?;
        let (target, nominal) = resolve(lp, &plant, name)?;
        let mut base = lp.clone();
        base.pin_model()?;
        Ok(ParameterFamily {
            base,
            param,
            plant: plant.iter().map(|p| p.nominal).collect(),
            target,
            nominal,
        })
    }

    /// The nominal value.
    pub fn nominal(&self) -> f64 {
        self.nominal
    }

    /// The loop with the parameter at `value`.
    ///
    /// # Errors
    /// Errors of building the sample's plant.
    pub fn at(&self, value: f64) -> Result<Loop> {
        let mut plant = self.plant.clone();
        let mut base = self.base.clone();
        match self.target {
            Target::Plant(i) => plant[i] = value,
            Target::Controller(k) => k.set(&mut base, value),
        }
        sample_loop(&base, &self.param, &plant)
    }
}

/// What a varied parameter sets.
#[derive(Debug, Clone, Copy)]
enum Target {
    /// Index into the plant's parameter vector.
    Plant(usize),
    Controller(ControllerKey),
}

/// One varied parameter: its target and law (`relative`: today's default factor draw).
#[derive(Debug, Clone)]
struct Varied {
    target: Target,
    law: Distribution,
    relative: Option<f64>,
}

fn varied(
    lp: &Loop,
    plant: Vec<SweepParameter>,
    opts: &SweepOptions,
) -> Result<(Vec<Varied>, Vec<SweepParameter>)> {
    if opts.params.is_empty() {
        let s = opts.spread;
        return Ok(plant
            .into_iter()
            .enumerate()
            .map(|(i, mut p)| {
                p.distribution = Spread::UniformRelative { r: s }.law(p.nominal);
                (
                    Varied {
                        target: Target::Plant(i),
                        law: p.distribution,
                        relative: Some(s),
                    },
                    p,
                )
            })
            .unzip());
    }
    let mut out: (Vec<Varied>, Vec<SweepParameter>) = (Vec::new(), Vec::new());
    let mut seen: Vec<(bool, usize, Option<ControllerKey>)> = Vec::new();
    for ps in &opts.params {
        let bad = |why: String| {
            Error::invalid(
                crate::error::Param::SweepParameter,
                format!("`{}`: {why}", ps.name),
            )
        };
        let (target, nominal) = resolve(lp, &plant, &ps.name)?;
        let id = match target {
            Target::Plant(i) => (true, i, None),
            Target::Controller(k) => (false, 0, Some(k)),
        };
        if seen.contains(&id) {
            return Err(bad("given twice".into()));
        }
        seen.push(id);
        let law = ps.spread.law(nominal);
        out.0.push(Varied {
            target,
            law,
            relative: None,
        });
        out.1.push(SweepParameter {
            name: ps.name.clone(),
            nominal,
            distribution: law,
        });
    }
    Ok(out)
}

fn parametrize(lp: &Loop) -> Result<(Param, Vec<SweepParameter>)> {
    let plant = lp.linear_plant()?;
    let p = |name: &str, nominal: f64| SweepParameter {
        name: name.into(),
        nominal,
        distribution: Distribution::Uniform {
            lo: nominal,
            hi: nominal,
        },
    };
    let tau = plant.delay();
    Ok(match plant.paper_class() {
        Some(PaperClass::ThirdOrder { alpha, a, zeta, wn }) => (
            Param::Third,
            vec![
                p("alpha", alpha),
                p("a", a),
                p("2zeta_wn", 2.0 * zeta * wn),
                p("wn2", wn * wn),
                p("tau", tau),
            ],
        ),
        Some(PaperClass::FirstOrder { alpha, a }) => (
            Param::First,
            vec![p("alpha", alpha), p("a", a), p("tau", tau)],
        ),
        None => {
            let (num, den) = (plant.num(), plant.den());
            let num_idx: Vec<usize> = (0..num.coeffs().len())
                .filter(|&i| num.coeff(i) != 0.0)
                .collect();
            let den_idx: Vec<usize> = (0..den.degree()).filter(|&i| den.coeff(i) != 0.0).collect();
            let mut ps: Vec<SweepParameter> = num_idx
                .iter()
                .map(|&i| p(&format!("n{i}"), num.coeff(i)))
                .chain(den_idx.iter().map(|&i| p(&format!("d{i}"), den.coeff(i))))
                .collect();
            ps.push(p("tau", tau));
            (
                Param::Coeffs {
                    num_idx,
                    den_idx,
                    n: num.coeffs().len(),
                    m: den.degree(),
                },
                ps,
            )
        }
    })
}

/// The sample's loop: the true plant from `values` (the controller of `base` is pinned to the
/// nominal model and τ̂).
fn sample_loop(base: &Loop, param: &Param, values: &[f64]) -> Result<Loop> {
    let (num, den) = match param {
        Param::Third => {
            let [alpha, a, c1, c0, _] = [values[0], values[1], values[2], values[3], values[4]];
            (
                Poly::constant(alpha),
                &Poly::new(vec![-a, 1.0]) * &Poly::new(vec![c0, c1, 1.0]),
            )
        }
        Param::First => (Poly::constant(values[0]), Poly::new(vec![-values[1], 1.0])),
        Param::Coeffs {
            num_idx,
            den_idx,
            n,
            m,
        } => {
            let mut nc = vec![0.0; *n];
            for (k, &i) in num_idx.iter().enumerate() {
                nc[i] = values[k];
            }
            let mut dc = vec![0.0; m + 1];
            dc[*m] = 1.0;
            for (k, &i) in den_idx.iter().enumerate() {
                dc[i] = values[num_idx.len() + k];
            }
            (Poly::new(nc), Poly::new(dc))
        }
    };
    let mut lp = base.clone();
    lp.set_transfer(Plant::new(num, den, 0.0)?)?;
    lp.set_delay(values[values.len() - 1].max(0.0))?;
    Ok(lp)
}

fn spectral_abscissa(lp: &ClosedLoop) -> Result<f64> {
    let eq = lp.loop_equation()?;
    Ok(rightmost_roots(
        &eq,
        &RootsOptions {
            count: 1,
            nodes: None,
        },
    )?
    .spectral_abscissa)
}

fn run_sample(su: &Setup, opts: &SweepOptions, index: u64) -> SweepSample {
    let mut rng = SplitMix64::for_sample(opts.seed, index);
    let values: Vec<f64> = su
        .varied
        .iter()
        .zip(&su.nominal)
        .map(|(v, nom)| match v.relative {
            Some(s) => nom * (1.0 - s + 2.0 * s * rng.next_f64()),
            None => draw(&v.law, &mut rng),
        })
        .collect();
    let outcome = (|| -> Result<(f64, Option<f64>)> {
        let mut plant = su.plant_nominal.clone();
        let mut base = su.base.clone();
        for (v, &x) in su.varied.iter().zip(&values) {
            match v.target {
                Target::Plant(i) => plant[i] = x,
                Target::Controller(k) => k.set(&mut base, x),
            }
        }
        let sample = sample_loop(&base, &su.param, &plant)?;
        let lp = sample.assemble()?;
        let sigma = spectral_abscissa(&lp)?;
        if !sigma.is_finite() {
            return Err(Error::NotCertified {
                what: "spectral abscissa",
                detail: format!("not finite ({sigma})"),
            });
        }
        let settling = if sigma < 0.0 && opts.simulate {
            simulate_loop(&lp, &sample)?.summary.settling_time
        } else {
            None
        };
        Ok((sigma, settling))
    })();
    match outcome {
        Ok((sigma, settling_time)) => SweepSample {
            index,
            values,
            spectral_abscissa: sigma,
            stable: sigma < 0.0,
            settling_time,
            error: None,
            reason: None,
        },
        Err(e) => SweepSample {
            index,
            values,
            spectral_abscissa: f64::NAN,
            stable: false,
            settling_time: None,
            reason: Some(e.kind()),
            error: Some(e.to_string()),
        },
    }
}

/// Checks the options (shared by [`sweep`], [`sweep_shard`], [`sweep_samples`]).
fn check_options(opts: &SweepOptions, range: &Range<u64>) -> Result<()> {
    if opts.samples == 0 {
        return Err(Error::invalid(
            crate::error::Param::Samples,
            "must be at least 1",
        ));
    }
    if opts.samples as u64 > MAX_SAMPLES {
        return Err(Error::invalid(
            crate::error::Param::Samples,
            format!("at most {MAX_SAMPLES} samples, got {}", opts.samples),
        ));
    }
    if !(opts.spread.is_finite() && (0.0..1.0).contains(&opts.spread)) {
        return Err(Error::invalid(
            crate::error::Param::Spread,
            format!("must be in [0, 1), got {}", opts.spread),
        ));
    }
    if opts.threads == Some(0) {
        return Err(Error::invalid(
            crate::error::Param::Threads,
            "must be at least 1",
        ));
    }
    if range.start > range.end || range.end > opts.samples as u64 {
        return Err(Error::invalid(
            crate::error::Param::Samples,
            format!(
                "shard {}..{} is not inside 0..{}",
                range.start, range.end, opts.samples
            ),
        ));
    }
    Ok(())
}

/// What every sample of a sweep shares: the pinned loop, its parametrisation, the nominal σ.
struct Setup {
    base: Loop,
    param: Param,
    plant_nominal: Vec<f64>,
    varied: Vec<Varied>,
    parameters: Vec<SweepParameter>,
    nominal: Vec<f64>,
    nominal_spectral_abscissa: f64,
}

fn setup(lp: &Loop, opts: &SweepOptions) -> Result<Setup> {
    let (param, plant) = parametrize(lp)?;
    let plant_nominal = plant.iter().map(|p| p.nominal).collect();
    let (varied, parameters) = varied(lp, plant, opts)?;
    let mut base = lp.clone();
    base.pin_model()?;
    let nominal_spectral_abscissa = spectral_abscissa(&base.assemble()?)?;
    let nominal = parameters.iter().map(|p| p.nominal).collect();
    Ok(Setup {
        base,
        param,
        plant_nominal,
        varied,
        parameters,
        nominal,
        nominal_spectral_abscissa,
    })
}

fn in_pool<T: Send>(threads: Option<usize>, work: impl FnOnce() -> T + Send) -> Result<T> {
    match threads {
        None => Ok(work()),
        Some(n) => Ok(rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .map_err(|e| {
                Error::invalid(
                    crate::error::Param::Threads,
                    format!("cannot start {n} threads: {e}"),
                )
            })?
            .install(work)),
    }
}

/// Runs a Monte Carlo sweep over the plant's parameters (module docs): one shard over every
/// sample, then [`SweepPartial::finish`]. `progress`, if given, is called with the number of
/// samples finished so far after each sample (from worker threads, in no particular order).
///
/// # Errors
/// [`Error::InvalidParameter`] for `samples = 0` or above [`MAX_SAMPLES`], a spread outside
/// `[0, 1)`, or 0 threads; scenario errors (a nonlinear model, a design that cannot be built)
/// of the nominal loop; [`Error::NotCertified`] if every sample fails.
///
/// # Example
/// ```
/// use delaystab::analysis::sweep::{sweep, SweepOptions};
/// use delaystab::lti::Plant;
/// use delaystab::sim::model::{Controller, Loop};
/// let lp = Loop::new(Plant::first_order(1.0, 1.0, 0.1)?, Controller::Static { k: 2.0 });
/// let opts = SweepOptions { samples: 8, spread: 0.1, simulate: false, ..Default::default() };
/// let r = sweep(&lp, &opts, None)?;
/// assert_eq!(r.samples, 8);
/// assert_eq!(r.fraction_stable, 1.0); // τ ≤ 0.11 < π/(3√3)·(bounds of the spread): stable
/// # Ok::<(), delaystab::Error>(())
/// ```
pub fn sweep(
    lp: &Loop,
    opts: &SweepOptions,
    progress: Option<&(dyn Fn(usize) + Sync)>,
) -> Result<SweepReport> {
    shard(lp, opts, 0..opts.samples as u64, progress)?.finish()
}

/// The statistics of samples `samples` (indices in `0..opts.samples`) of the sweep `opts`:
/// each sample is seeded by its index ([`SplitMix64::for_sample`]), so shards computed
/// anywhere and merged with [`SweepPartial::merge`] in any order give, after
/// [`SweepPartial::finish`], exactly the report of [`sweep`] over all samples.
///
/// # Errors
/// As [`sweep`], and [`Error::InvalidParameter`] if the range is not inside `0..samples`.
///
/// # Example
/// ```
/// use delaystab::analysis::sweep::{sweep, sweep_shard, SweepOptions};
/// use delaystab::lti::Plant;
/// use delaystab::sim::model::{Controller, Loop};
/// let lp = Loop::new(Plant::first_order(1.0, 1.0, 0.1)?, Controller::Static { k: 2.0 });
/// let opts = SweepOptions { samples: 10, spread: 0.1, simulate: false, ..Default::default() };
/// let a = sweep_shard(&lp, &opts, 0..4)?;
/// let b = sweep_shard(&lp, &opts, 4..10)?;
/// assert_eq!(b.merge(a)?.finish()?, sweep(&lp, &opts, None)?);
/// # Ok::<(), delaystab::Error>(())
/// ```
pub fn sweep_shard(lp: &Loop, opts: &SweepOptions, samples: Range<u64>) -> Result<SweepPartial> {
    shard(lp, opts, samples, None)
}

fn shard(
    lp: &Loop,
    opts: &SweepOptions,
    range: Range<u64>,
    progress: Option<&(dyn Fn(usize) + Sync)>,
) -> Result<SweepPartial> {
    check_options(opts, &range)?;
    let su = setup(lp, opts)?;
    let empty = || SweepPartial::empty(opts, su.parameters.clone(), su.nominal_spectral_abscissa);
    let done = AtomicUsize::new(0);
    let work = || -> Result<SweepPartial> {
        range
            .clone()
            .into_par_iter()
            .fold(
                || Ok(empty()),
                |acc: Result<SweepPartial>, i| {
                    let mut acc = acc?;
                    let s = run_sample(&su, opts, i);
                    acc.push(s)?;
                    let k = done.fetch_add(1, Ordering::Relaxed) + 1;
                    if let Some(cb) = progress {
                        cb(k);
                    }
                    Ok(acc)
                },
            )
            .reduce(|| Ok(empty()), |a, b| a?.merge(b?))
    };
    in_pool(opts.threads, work)?
}

/// Every sample of `samples` in index order, with its parameter values, σ and settling time
/// (for inspection; memory grows with the range — use [`sweep_shard`] for statistics).
///
/// # Errors
/// As [`sweep_shard`].
///
/// # Example
/// ```
/// use delaystab::analysis::sweep::{sweep_samples, SweepOptions};
/// use delaystab::lti::Plant;
/// use delaystab::sim::model::{Controller, Loop};
/// let lp = Loop::new(Plant::first_order(1.0, 1.0, 0.1)?, Controller::Static { k: 2.0 });
/// let opts = SweepOptions { samples: 10, spread: 0.1, simulate: false, ..Default::default() };
/// let s = sweep_samples(&lp, &opts, 3..5)?;
/// assert_eq!((s[0].index, s[1].index), (3, 4));
/// # Ok::<(), delaystab::Error>(())
/// ```
pub fn sweep_samples(
    lp: &Loop,
    opts: &SweepOptions,
    samples: Range<u64>,
) -> Result<Vec<SweepSample>> {
    check_options(opts, &samples)?;
    let su = setup(lp, opts)?;
    in_pool(opts.threads, || {
        samples
            .into_par_iter()
            .map(|i| run_sample(&su, opts, i))
            .collect()
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Source: Steele, Lea & Flood's reference output for seed 0 (first value
    /// 0xE220A8397B1DCDAF, as in Vigna's splitmix64.c).
    #[test]
    fn splitmix_reference_value() {
        let mut r = SplitMix64::new(0);
        assert_eq!(r.next_u64(), 0xE220_A839_7B1D_CDAF);
    }
}
