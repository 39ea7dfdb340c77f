//! Every library call the designer makes, in one place: parsing and validating the design,
//! the plant's cached view (gain set, (τ, k) chart), one slider move's evaluation, the scenario
//! built from the design, its TOML and CLI command, and the downloadable figures.
//!
//! The page holds no numerics and neither does the server around this module: it parses,
//! validates through the library, calls it, and serialises (docs/json.md).

use crate::input::{
    ControllerInput, ControllerKind, DesignInput, MAX_HORIZON, MAX_MAGNITUDE, MAX_ORDER,
    MAX_PLANT_TEXT, PlantForm, PlantInput, Pole,
};
use crate::json::{Complex, Interval, factor_interval, gain_interval, robust_interval};
use delaystab::Error;
use delaystab::lti::Plant;
use delaystab::sim::closed_loop::{ClosedLoop, simulate_loop};
use delaystab::sim::scenario::{
    ControllerKind as ScKind, ControllerSpec, InputKind, InputStep, PidSpec, PlantSpec, PoleSpec,
    ReferenceGain, Scenario, SimulationSpec,
};
use delaystab::stability::gains::{GainSet, stabilizing_gains};
use delaystab::stability::robust::{RobustOptions, delay_robustness, gain_robustness};
use delaystab::stability::roots::{RootsOptions, closed_loop_roots, rightmost_roots};
use serde::Serialize;
use std::sync::Arc;

/// Rightmost roots shown on the root map of the static loop (scalar quasi-polynomial: cheap).
pub const ROOT_COUNT: usize = 8;
/// Rightmost roots of the predictor and PID loops (their certification region grows fast with
/// the count: 4 roots take ~0.3 ms for the paper's predictor loop, 8 take 70–350 ms).
pub const LOOP_ROOT_COUNT: usize = 4;
/// Samples of the response (the output grid is `horizon / RESPONSE_SAMPLES`).
pub const RESPONSE_SAMPLES: usize = 400;
/// Samples of the Nyquist curve.
pub const NYQUIST_SAMPLES: usize = 600;
/// Grid points of the delay and gain-factor scans (boundaries are Newton-refined: exact).
pub const SCAN_POINTS: usize = 31;
/// Raster of the (τ, k) chart.
pub const CHART_RASTER: (usize, usize) = (120, 90);
/// Integrator tolerances of the live response (relative, absolute).
pub const LIVE_TOLERANCES: (f64, f64) = (1e-6, 1e-9);

/// A request the designer refuses: which field, the library's message, and where in the
/// field's text (parse errors). Answered as HTTP 400 (422 for numerical failures).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Rejection {
    /// The page's field: `plant`, `gain`, `poles`, `model_delay`, `delay`, `pid`, `horizon`,
    /// `disturbance`, or `design` when the library names no single field.
    pub field: String,
    /// The message the CLI prints for the same input.
    pub error: String,
    /// 0-based character offset in the plant text (parse errors only).
    pub position: Option<usize>,
    /// False for internal (numerical) failures: the input was acceptable.
    #[serde(skip)]
    pub input_error: bool,
}

impl Rejection {
    /// The library error `e`, attributed to `field`.
    pub fn from_error(field: &str, e: Error) -> Rejection {
        let position = match &e {
            Error::Parse { position, .. } => Some(*position),
            _ => None,
        };
        let field = match &e {
            Error::Scenario { key, .. } => scenario_field(key).unwrap_or(field),
            _ => field,
        };
        Rejection {
            field: field.to_string(),
            input_error: e.is_input_error(),
            error: e.to_string(),
            position,
        }
    }

    fn invalid(field: &str, reason: impl Into<String>) -> Rejection {
        Rejection::from_error(field, Error::invalid(field, reason))
    }
}

/// The page's field for a scenario key.
fn scenario_field(key: &str) -> Option<&'static str> {
    Some(match key {
        "controller.gain" => "gain",
        "controller.poles" => "poles",
        "controller.model_delay" => "model_delay",
        k if k.starts_with("controller.pid") => "pid",
        "plant.delay" => "delay",
        k if k.starts_with("simulation") => "horizon",
        _ => return None,
    })
}

type Res<T> = std::result::Result<T, Rejection>;

/// Parses the plant field with the CLI's parsers and checks the caps.
///
/// # Errors
/// The parser's error (with its position), or the size caps.
pub fn parse_plant(input: &PlantInput) -> Res<Plant> {
    if input.text.chars().count() > MAX_PLANT_TEXT {
        return Err(Rejection::invalid(
            "plant",
            format!("at most {MAX_PLANT_TEXT} characters"),
        ));
    }
    let plant = match input.form {
        PlantForm::Expression => delaystab::lti::parse_plant(&input.text),
        PlantForm::FirstOrder => delaystab::lti::parse::parse_first_order(&input.text),
        PlantForm::ThirdOrder => delaystab::lti::parse::parse_third_order(&input.text),
    }
    .map_err(|e| Rejection::from_error("plant", e))?;
    if plant.order() > MAX_ORDER {
        return Err(Rejection::invalid(
            "plant",
            format!(
                "order {} is above the designer's cap {MAX_ORDER}",
                plant.order()
            ),
        ));
    }
    if plant.delay() > MAX_MAGNITUDE {
        return Err(Rejection::invalid("plant", "delay too large"));
    }
    Ok(plant)
}

/// What depends on the plant only: cached by the server, sent once per plant change.
#[derive(Debug, Clone, Serialize)]
pub struct PlantView {
    /// The plant as a re-parseable expression.
    pub expression: String,
    /// Readable form (display only).
    pub pretty: String,
    /// Plant summary (poles, zeros, DC gain, order, delay).
    pub summary: delaystab::stability::gains::PlantSummary,
    /// Some static gain stabilises it (exact).
    pub stabilizable: bool,
    /// The exact stabilising gain set at the plant's delay.
    pub stabilizing_gains: Vec<Interval>,
    /// The D-subdivision verdict was confirmed by the spectral method.
    pub confirmed: bool,
    /// Slider range of the gain.
    pub gain_window: Interval,
    /// Slider range of the delays.
    pub delay_window: Interval,
    /// The (τ, k) stability chart of the plant with its delay varied.
    pub chart: ChartView,
    /// Poles proposed for F: −1, −3, −5, … (one per state).
    pub default_poles: Vec<Pole>,
    /// A gain inside the stabilising set (its midpoint), if any.
    pub suggested_gain: Option<f64>,
    /// The horizon simulated when none is given.
    pub default_horizon: f64,
}

/// The (τ, k) chart as drawn by the page.
#[derive(Debug, Clone, Serialize)]
pub struct ChartView {
    /// Delay range.
    pub tau_range: Interval,
    /// Gain range.
    pub k_range: Interval,
    /// Columns (along τ).
    pub nx: usize,
    /// Rows (along k).
    pub ny: usize,
    /// Row-major stable cells as a string of `0`/`1` (cell `(i, j)` at `j·nx + i`).
    pub stable: String,
    /// D-subdivision curves, each a polyline of `[τ, k]`.
    pub boundaries: Vec<Vec<[f64; 2]>>,
    /// The paper's delay bound (Lemma 1/2), if the plant is in its class.
    pub paper_tau_bound: Option<f64>,
}

/// The plant's view: gain set, windows and the (τ, k) chart.
///
/// # Errors
/// Errors of the gain-set and chart computations.
pub fn plant_view(plant: &Plant) -> Res<PlantView> {
    let err = |e| Rejection::from_error("plant", e);
    let set = stabilizing_gains(plant).map_err(err)?;
    let ((t0, t1), (k0, k1)) = delaystab::stability::chart::default_window(plant).map_err(err)?;
    let t1 = t1.max(1.5 * plant.delay());
    let opts = delaystab::stability::chart::ChartOptions::new((t0, t1), (k0, k1))
        .raster(CHART_RASTER.0, CHART_RASTER.1);
    let data = delaystab::stability::chart::stability_chart_data(plant, &opts).map_err(err)?;
    let chart = ChartView {
        tau_range: Interval::finite(t0, t1),
        k_range: Interval::finite(k0, k1),
        nx: data.nx,
        ny: data.ny,
        stable: data
            .stable
            .iter()
            .map(|&s| if s { '1' } else { '0' })
            .collect(),
        boundaries: data
            .boundaries
            .iter()
            .map(|c| c.iter().map(|&(t, k)| [t, k]).collect())
            .collect(),
        paper_tau_bound: data.paper_tau_bound,
    };
    let suggested_gain = set
        .intervals
        .iter()
        .find(|i| i.lo.is_some() && i.hi.is_some())
        .map(|i| i.interior_point(1.0));
    Ok(PlantView {
        expression: plant.to_string(),
        pretty: plant.pretty(5),
        summary: delaystab::stability::gains::PlantSummary::of(plant).map_err(err)?,
        stabilizable: set.stabilizable(),
        stabilizing_gains: set.intervals.iter().map(gain_interval).collect(),
        confirmed: set.confirmed,
        gain_window: Interval::finite(k0, k1),
        delay_window: Interval::finite(0.0, t1),
        chart,
        default_poles: (0..plant.order())
            .map(|i| Pole {
                re: -(2.0 * i as f64 + 1.0),
                im: 0.0,
            })
            .collect(),
        suggested_gain,
        default_horizon: default_horizon(plant)?,
    })
}

/// The verdict line.
#[derive(Debug, Clone, Serialize)]
pub struct Verdict {
    /// Spectral abscissa < 0.
    pub stable: bool,
    /// Largest real part of the closed loop's characteristic roots.
    pub spectral_abscissa: f64,
    /// Roots with `Re s > 0` among those found.
    pub rhp_roots: usize,
    /// What the verdict is computed from.
    pub basis: &'static str,
}

/// Gain, phase and delay margins of the loop.
#[derive(Debug, Clone, Serialize)]
pub struct MarginsView {
    /// Factors on the loop gain keeping it stable (`null` when unstable).
    pub gain_margin: Option<Interval>,
    /// `20·log10` of the factor interval's ends.
    pub gain_margin_db: Option<Interval>,
    /// Smallest phase margin over the gain crossovers, degrees (static loops only).
    pub phase_margin_deg: Option<f64>,
    /// Its crossover frequency.
    pub omega: Option<f64>,
    /// Extra true delay keeping the loop stable (`"inf"` when any).
    pub delay_margin: Option<serde_json::Value>,
    /// Which loop the margins are of.
    pub basis: &'static str,
}

/// The Nyquist curve of `k·G(jω)e^(−jωτ)`.
#[derive(Debug, Clone, Serialize)]
pub struct NyquistView {
    /// Which loop: `static` (u = −k·y) or `injection` (the predictor's error loop, τ̂).
    pub basis: &'static str,
    /// The gain k.
    pub k: f64,
    /// The delay in the curve.
    pub delay: f64,
    /// Frequencies (log-spaced).
    pub omega: Vec<f64>,
    /// `k·G(jω)e^(−jωτ)`.
    pub points: Vec<Complex>,
}

/// The sampled response: a unit reference step at t = 0 and the disturbance at half the horizon.
#[derive(Debug, Clone, Serialize)]
pub struct ResponseView {
    /// Time.
    pub t: Vec<f64>,
    /// Reference.
    pub r: Vec<f64>,
    /// Output.
    pub y: Vec<f64>,
    /// Plant input.
    pub u: Vec<f64>,
    /// Disturbance.
    pub d: Vec<f64>,
    /// Predictor output ŷ (predictor loops only).
    pub y_hat: Option<Vec<f64>>,
    /// Peak, settling time, IAE, ...
    pub summary: delaystab::sim::closed_loop::ResponseSummary,
    /// Time of the disturbance step (`null` without one).
    pub disturbance_at: Option<f64>,
}

/// The panel of the PID's (ki, kd) region or the "tune" button, until the PID module lands.
#[derive(Debug, Clone, Serialize)]
pub struct Unavailable {
    /// Always false here.
    pub available: bool,
    /// What the page shows instead.
    pub message: &'static str,
}

/// The text the page shows for the PID region and tuning until `design::pid_region` and
/// `analysis::tune` are in the library.
pub const NEEDS_PID_MODULE: &str = "needs the PID module (design::pid_region, analysis::tune)";

/// One slider move's answer: every panel.
#[derive(Debug, Clone, Serialize)]
pub struct Evaluation {
    /// The request's sequence number.
    pub seq: Option<u64>,
    /// The plant as evaluated (the page checks it against its cached view).
    pub expression: String,
    /// Stable or not, from the exact spectrum of exactly the loop simulated.
    pub verdict: Verdict,
    /// Margins of the static loop (computed here: cheap); `null` for the other loops, whose
    /// margins come with [`robustness`].
    pub margins: Option<MarginsView>,
    /// Rightmost roots of the closed loop.
    pub roots: Vec<Complex>,
    /// Nyquist curve (loops with a static gain k only).
    pub nyquist: Option<NyquistView>,
    /// Step and disturbance response (`null` when the integrator failed, e.g. an unstable
    /// loop overflowing before the horizon: see `response_error`).
    pub response: Option<ResponseView>,
    /// Why the response is missing.
    pub response_error: Option<String>,
    /// The true delay τ.
    pub delay: f64,
    /// The exact stabilising set of the gain slider's k (static loop at τ, or the predictor's
    /// injection loop at τ̂); empty for the PID alone.
    pub gain_set: Vec<Interval>,
    /// The delay at which `gain_set` holds.
    pub gain_set_delay: Option<f64>,
    /// The point on the (τ, k) chart.
    pub chart_point: Option<[f64; 2]>,
    /// Predictor: F (`feedback_gain`) and N̄ (`reference_gain`).
    pub feedback_gain: Option<Vec<f64>>,
    /// Predictor: N̄.
    pub reference_gain: Option<f64>,
    /// The (ki, kd) region panel.
    pub pid_region: Unavailable,
    /// Server work by part, microseconds.
    pub timings_us: Vec<(String, u64)>,
}

/// A validated design: the plant, the scenario, and the settings derived from it.
#[derive(Debug, Clone)]
pub struct Design {
    /// The nominal plant (its delay as typed).
    pub plant: Plant,
    /// The loop as a scenario (true delay, horizon, steps).
    pub scenario: Scenario,
    /// The controller as requested.
    pub controller: ControllerInput,
    /// True delay.
    pub tau: f64,
    /// Model delay τ̂ (predictor) or τ.
    pub tau_hat: f64,
}

fn finite(field: &str, x: f64) -> Res<f64> {
    if x.is_finite() && x.abs() <= MAX_MAGNITUDE {
        Ok(x)
    } else {
        Err(Rejection::invalid(
            field,
            format!("must be a finite number of magnitude ≤ {MAX_MAGNITUDE:e}, got {x}"),
        ))
    }
}

fn nonneg(field: &str, x: f64) -> Res<f64> {
    let x = finite(field, x)?;
    if x < 0.0 {
        return Err(Rejection::invalid(field, format!("must be ≥ 0, got {x}")));
    }
    Ok(x)
}

/// The default horizon: 20 time constants of the slowest pole, at least 20 delays.
fn default_horizon(plant: &Plant) -> Res<f64> {
    let poles = plant
        .poles()
        .map_err(|e| Rejection::from_error("plant", e))?;
    let slow = poles
        .iter()
        .map(|p| p.norm())
        .filter(|m| *m > 0.0)
        .fold(f64::INFINITY, f64::min);
    let h = if slow.is_finite() { 20.0 / slow } else { 20.0 };
    Ok(h.max(20.0 * plant.delay()).clamp(1e-3, MAX_HORIZON))
}

/// Validates the request and builds the scenario (in code, not from TOML text).
///
/// # Errors
/// The first invalid parameter, with the library's message.
pub fn design(input: &DesignInput) -> Res<Design> {
    let plant = parse_plant(&input.plant)?;
    let c = &input.controller;
    let tau = match input.delay {
        Some(t) => nonneg("delay", t)?,
        None => plant.delay(),
    };
    let gain = finite("gain", c.gain)?;
    let horizon = match input.horizon {
        Some(h) => {
            let h = finite("horizon", h)?;
            if !(h > 0.0 && h <= MAX_HORIZON) {
                return Err(Rejection::invalid(
                    "horizon",
                    format!("must lie in (0, {MAX_HORIZON}], got {h}"),
                ));
            }
            h
        }
        None => default_horizon(&plant)?,
    };
    let disturbance = finite("disturbance", input.disturbance.unwrap_or(0.0))?;
    let mut tau_hat = tau;
    let (kind, poles, model_delay) = if c.kind.has_predictor() {
        if c.poles.len() != plant.order() {
            return Err(Rejection::invalid(
                "poles",
                format!(
                    "give {} poles (the plant's order), got {}",
                    plant.order(),
                    c.poles.len()
                ),
            ));
        }
        let mut ps = Vec::with_capacity(c.poles.len());
        for p in &c.poles {
            let (re, im) = (finite("poles", p.re)?, finite("poles", p.im)?);
            ps.push(if im == 0.0 {
                PoleSpec::Real(re)
            } else {
                PoleSpec::Complex([re, im])
            });
        }
        let zs: Vec<_> = ps.iter().map(|p| p.to_complex()).collect();
        if !delaystab::sim::scenario::conjugate_closed(&zs) {
            return Err(Rejection::invalid(
                "poles",
                "not conjugate-closed: every complex pole needs its conjugate",
            ));
        }
        tau_hat = match c.model_delay {
            Some(t) => nonneg("model_delay", t)?,
            None => plant.delay(),
        };
        (ScKind::Predictor, ps, Some(tau_hat))
    } else if c.kind == ControllerKind::Pid {
        (ScKind::Pid, Vec::new(), None)
    } else {
        (ScKind::Static, Vec::new(), None)
    };
    let pid = if c.kind.has_pid() {
        let g = c
            .pid
            .ok_or_else(|| Rejection::invalid("pid", "give kp, ki and kd"))?;
        Some(PidSpec {
            kp: finite("pid", g.kp)?,
            ki: finite("pid", g.ki)?,
            kd: finite("pid", g.kd)?,
            filter: None,
            u_min: None,
            u_max: None,
        })
    } else {
        None
    };
    let transfer = plant
        .with_delay(0.0)
        .map_err(|e| Rejection::from_error("plant", e))?
        .to_string();
    let mut steps = vec![InputStep {
        kind: InputKind::Reference,
        at: 0.0,
        value: 1.0,
        input: None,
    }];
    if disturbance != 0.0 {
        steps.push(InputStep {
            kind: InputKind::Disturbance,
            at: 0.5 * horizon,
            value: disturbance,
            input: None,
        });
    }
    let scenario = Scenario {
        plant: PlantSpec {
            transfer: Some(transfer),
            model: None,
            delay: tau,
            initial_output: 0.0,
            cstr: Default::default(),
            steady_state: None,
        },
        controller: ControllerSpec {
            kind,
            gain: (kind != ScKind::Pid).then_some(gain),
            poles,
            model_delay,
            model_transfer: None,
            reference_gain: if kind == ScKind::Predictor {
                ReferenceGain::UnityDc
            } else {
                ReferenceGain::None
            },
            realization: None,
            pid,
        },
        input: steps,
        simulation: SimulationSpec {
            t_end: horizon,
            output_step: horizon / RESPONSE_SAMPLES as f64,
            rtol: LIVE_TOLERANCES.0,
            atol: LIVE_TOLERANCES.1,
        },
    };
    Ok(Design {
        plant,
        scenario,
        controller: c.clone(),
        tau,
        tau_hat,
    })
}

/// A source of exact gain sets (the server caches them per plant and delay).
pub trait GainSets {
    /// The exact stabilising gain set of `plant` (with its delay).
    ///
    /// # Errors
    /// Errors of [`stabilizing_gains`].
    fn gains(&self, plant: &Plant) -> Result<Arc<GainSet>, Error>;
}

/// No cache: every call computes.
pub struct Uncached;

impl GainSets for Uncached {
    fn gains(&self, plant: &Plant) -> Result<Arc<GainSet>, Error> {
        stabilizing_gains(plant).map(Arc::new)
    }
}

/// Evaluates every panel for one design.
///
/// # Errors
/// Library errors (bad parameters are input errors; a failing numerical method is not).
pub fn evaluate(d: &Design, seq: Option<u64>, cache: &dyn GainSets) -> Res<Evaluation> {
    let mut timings = Vec::new();
    let mut clock = std::time::Instant::now();
    let mut lap = |name: &str, timings: &mut Vec<(String, u64)>| {
        let now = std::time::Instant::now();
        timings.push((name.to_string(), (now - clock).as_micros() as u64));
        clock = now;
    };
    let kind = d.controller.kind;
    let k = d.controller.gain;
    let err = |field: &'static str| move |e| Rejection::from_error(field, e);
    let true_plant = d.plant.with_delay(d.tau).map_err(err("delay"))?;
    // The loop with a static gain whose Nyquist curve and gain set the page shows.
    let gain_loop = match kind {
        ControllerKind::Static => Some((true_plant.clone(), "static")),
        ControllerKind::Predictor | ControllerKind::PidPredictor => Some((
            d.plant.with_delay(d.tau_hat).map_err(err("model_delay"))?,
            "injection",
        )),
        ControllerKind::Pid => None,
    };
    // Spectrum: the scalar quasi-polynomial for the static loop, the probed delay equation of
    // exactly the simulated loop otherwise.
    let lp = ClosedLoop::from_scenario(&d.scenario).map_err(err("design"))?;
    let spectrum = if kind == ControllerKind::Static {
        let opts = RootsOptions {
            count: ROOT_COUNT,
            nodes: None,
        };
        closed_loop_roots(&true_plant, k, &opts).map_err(err("gain"))?
    } else {
        let opts = RootsOptions {
            count: LOOP_ROOT_COUNT,
            nodes: None,
        };
        let eq = lp.delay_equation().map_err(err("design"))?;
        rightmost_roots(&eq, &opts).map_err(err("design"))?
    };
    lap("roots", &mut timings);
    let verdict = Verdict {
        stable: spectrum.spectral_abscissa < 0.0,
        spectral_abscissa: spectrum.spectral_abscissa,
        rhp_roots: spectrum.roots.iter().filter(|r| r.s.re > 0.0).count(),
        basis: "exact_spectrum",
    };
    let (gain_set, gain_set_delay) = match &gain_loop {
        Some((p, _)) => (
            cache
                .gains(p)
                .map_err(err("gain"))?
                .intervals
                .iter()
                .map(gain_interval)
                .collect(),
            Some(p.delay()),
        ),
        None => (Vec::new(), None),
    };
    lap("gain_set", &mut timings);
    let margins = if kind == ControllerKind::Static {
        let m = delaystab::freq::margins::margins(&true_plant, k).map_err(err("gain"))?;
        let pm = m
            .phase_margins
            .iter()
            .min_by(|a, b| a.degrees.total_cmp(&b.degrees));
        Some(MarginsView {
            gain_margin: m
                .gain_margin
                .map(|g| factor_interval(g.lower_factor, g.upper_factor)),
            gain_margin_db: m.gain_margin.map(|g| db_interval(g.lower_db, g.upper_db)),
            phase_margin_deg: m.stable.then(|| pm.map(|p| p.degrees)).flatten(),
            omega: m.stable.then(|| pm.map(|p| p.omega)).flatten(),
            delay_margin: m.delay_margin.map(|dm| match dm.delay {
                Some(x) => serde_json::json!(x),
                None => serde_json::json!("inf"),
            }),
            basis: "static_loop",
        })
    } else {
        None
    };
    lap("margins", &mut timings);
    let nyquist = match &gain_loop {
        Some((p, basis)) if k != 0.0 => {
            let (lo, hi) = nyquist_band(p).map_err(err("plant"))?;
            let pts = delaystab::freq::nyquist::nyquist_points(p, k, lo, hi, NYQUIST_SAMPLES)
                .map_err(err("gain"))?;
            Some(NyquistView {
                basis,
                k,
                delay: p.delay(),
                omega: pts.iter().map(|x| x.0).collect(),
                points: pts.iter().map(|x| Complex::from(x.1)).collect(),
            })
        }
        _ => None,
    };
    lap("nyquist", &mut timings);
    // An unstable loop may overflow before the horizon: the verdict stands, the response
    // panel says why it is missing.
    let (response, response_error) = match simulate_loop(&lp, &d.scenario) {
        Ok(sim) => {
            let s = &sim.samples;
            let view = ResponseView {
                t: s.iter().map(|x| x.t).collect(),
                r: s.iter().map(|x| x.r).collect(),
                y: s.iter().map(|x| x.y).collect(),
                u: s.iter().map(|x| x.u).collect(),
                d: s.iter().map(|x| x.d).collect(),
                y_hat: lp
                    .predictor
                    .as_ref()
                    .map(|_| s.iter().map(|x| x.y_hat).collect()),
                summary: delaystab::sim::closed_loop::ResponseSummary {
                    settling_time: sim.summary.settling_time.filter(|_| verdict.stable),
                    ..sim.summary
                },
                disturbance_at: d
                    .scenario
                    .input
                    .iter()
                    .find(|i| i.kind == InputKind::Disturbance)
                    .map(|i| i.at),
            };
            (Some(view), None)
        }
        Err(e) if !e.is_input_error() => (None, Some(e.to_string())),
        Err(e) => return Err(Rejection::from_error("design", e)),
    };
    let predictor = lp.predictor.as_ref();
    lap("response", &mut timings);
    Ok(Evaluation {
        seq,
        expression: d.plant.to_string(),
        verdict,
        margins,
        roots: spectrum.roots.iter().map(|r| Complex::from(r.s)).collect(),
        nyquist,
        response,
        response_error,
        delay: d.tau,
        gain_set,
        gain_set_delay,
        chart_point: gain_loop.as_ref().map(|(p, _)| [p.delay(), k]),
        feedback_gain: predictor.map(|p| p.f.clone()),
        reference_gain: predictor.map(|p| p.nbar),
        pid_region: Unavailable {
            available: false,
            message: NEEDS_PID_MODULE,
        },
        timings_us: timings,
    })
}

/// The second, slower half of a slider move: the exact range of true delays the design
/// tolerates (a scan of the spectral abscissa with Newton-refined boundaries), and for loops
/// other than the static gain the gain and delay margins from the same kind of scan. The page
/// asks for it after each [`evaluate`] answer, so the panels never wait for it.
#[derive(Debug, Clone, Serialize)]
pub struct Robustness {
    /// The request's sequence number.
    pub seq: Option<u64>,
    /// Stable intervals of the true delay (design fixed).
    pub delay_intervals: Vec<Interval>,
    /// The stable interval containing τ (`null` when unstable at τ).
    pub delay_range: Option<Interval>,
    /// The searched delay range.
    pub delay_scan: Interval,
    /// The loop is provably unstable for every true delay above this.
    pub unstable_beyond: Option<f64>,
    /// Margins from the scans (gain factor on the plant, extra true delay).
    pub margins: MarginsView,
    /// Server work by part, microseconds.
    pub timings_us: Vec<(String, u64)>,
}

/// Delay range and scan-based margins of the design.
///
/// # Errors
/// Library errors.
pub fn robustness(d: &Design, seq: Option<u64>) -> Res<Robustness> {
    let err = |field: &'static str| move |e| Rejection::from_error(field, e);
    let t0 = std::time::Instant::now();
    let robust = RobustOptions {
        points: SCAN_POINTS,
        ..RobustOptions::default()
    };
    let delay = delay_robustness(&d.scenario, &robust).map_err(err("delay"))?;
    let range = delay.intervals.iter().find(|i| i.contains(d.tau)).copied();
    let t1 = std::time::Instant::now();
    let delay_margin = range.map(|i| match i.hi {
        Some(h) => serde_json::json!(h - d.tau),
        None => serde_json::json!("inf"),
    });
    let g = gain_robustness(&d.scenario, &robust).map_err(err("design"))?;
    let iv = range.and_then(|_| g.intervals.iter().find(|i| i.contains(1.0)).copied());
    let t2 = std::time::Instant::now();
    Ok(Robustness {
        seq,
        delay_intervals: delay
            .intervals
            .iter()
            .map(|i| robust_interval(i, delay.range))
            .collect(),
        delay_range: range.map(|i| robust_interval(&i, delay.range)),
        delay_scan: Interval::finite(delay.range.0, delay.range.1),
        unstable_beyond: delay.unstable_beyond,
        margins: MarginsView {
            gain_margin: iv.map(|i| robust_interval(&i, g.range)),
            gain_margin_db: iv.map(|i| {
                let lo = (i.lo > g.range.0).then(|| 20.0 * i.lo.log10());
                let hi = i.hi.map(|h| 20.0 * h.log10());
                db_interval(lo, hi)
            }),
            phase_margin_deg: None,
            omega: None,
            delay_margin,
            basis: "plant_gain_factor",
        },
        timings_us: vec![
            ("delay_range".into(), (t1 - t0).as_micros() as u64),
            ("gain_factor_range".into(), (t2 - t1).as_micros() as u64),
        ],
    })
}

fn db_interval(lo: Option<f64>, hi: Option<f64>) -> Interval {
    Interval {
        lo: lo.map_or(serde_json::json!("-inf"), |x| serde_json::json!(x)),
        hi: hi.map_or(serde_json::json!("inf"), |x| serde_json::json!(x)),
    }
}

/// Three decades below the smallest and two above the largest pole modulus (as
/// `delaystab plot nyquist`).
fn nyquist_band(p: &Plant) -> Result<(f64, f64), Error> {
    let mods: Vec<f64> = p
        .poles()?
        .iter()
        .map(|q| q.norm())
        .filter(|m| *m > 0.0)
        .collect();
    let lo = mods.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = mods.iter().copied().fold(0.0, f64::max);
    Ok(if lo.is_finite() && hi > 0.0 {
        (1e-3 * lo, 1e2 * hi)
    } else {
        (1e-3, 1e2)
    })
}

/// The "tune" button: the objectives of the PID issue, until `analysis::tune` lands.
pub fn tune(_d: &Design) -> Unavailable {
    Unavailable {
        available: false,
        message: NEEDS_PID_MODULE,
    }
}

/// The design as a scenario file (`delaystab simulate` reads it back to the same loop), at
/// the CLI's default tolerances and output step.
///
/// # Errors
/// Serialisation failure (not expected).
pub fn scenario_toml(d: &Design) -> Res<String> {
    crate::export::scenario_toml(&d.scenario)
        .map_err(|e| Rejection::from_error("design", Error::Numerical(e)))
}

/// The CLI command that answers the same question (`margins` / `design` / `simulate`).
pub fn cli_command(d: &Design) -> String {
    crate::export::cli_command(d)
}

/// The downloadable figures: SVG from the library's `report::figures` (the same drawings as
/// `delaystab plot`), each with its CSV data. Names are `NAME.svg` and `NAME.csv`.
///
/// # Errors
/// Library errors.
pub fn figures(d: &Design, view: &PlantView) -> Res<Vec<(String, String)>> {
    use delaystab::report::figures::{
        ChartFigureOptions, ResponseOptions, ResponseRun, nyquist_figure, response_figure,
        root_map_figure, stability_chart_figure,
    };
    let err = |e| Rejection::from_error("design", e);
    let k = d.controller.gain;
    let mut figs = Vec::new();
    let true_plant = d.plant.with_delay(d.tau).map_err(err)?;
    if d.controller.kind != ControllerKind::Pid && k != 0.0 {
        let p = if d.controller.kind.has_predictor() {
            d.plant.with_delay(d.tau_hat).map_err(err)?
        } else {
            true_plant.clone()
        };
        figs.push(("nyquist", nyquist_figure(&p, k, None).map_err(err)?));
        figs.push(("roots", root_map_figure(&p, &[k], ROOT_COUNT).map_err(err)?));
        let (t0, t1) = (view.chart.tau_range.lo_f64(), view.chart.tau_range.hi_f64());
        let (k0, k1) = (view.chart.k_range.lo_f64(), view.chart.k_range.hi_f64());
        let opts = delaystab::stability::chart::ChartOptions::new((t0, t1), (k0, k1))
            .raster(CHART_RASTER.0, CHART_RASTER.1);
        let data = delaystab::stability::chart::stability_chart_data(&p, &opts).map_err(err)?;
        let fo = ChartFigureOptions {
            operating_point: Some((p.delay(), k)),
            ..ChartFigureOptions::default()
        };
        figs.push(("chart", stability_chart_figure(&data, &fo).map_err(err)?));
    }
    let (_, res) = delaystab::sim::closed_loop::simulate(&d.scenario).map_err(err)?;
    let opts = ResponseOptions {
        title: "Closed-loop response (designer)".into(),
        error: d.controller.kind.has_predictor(),
        ..ResponseOptions::default()
    };
    let run = ResponseRun {
        label: "designer",
        samples: &res.samples,
    };
    figs.push(("response", response_figure(&[run], &opts).map_err(err)?));
    let mut out = Vec::new();
    for (name, f) in figs {
        out.push((format!("{name}.svg"), f.svg().map_err(err)?));
        out.push((format!("{name}.csv"), f.csv()));
    }
    Ok(out)
}

/// The loop's spectrum for `d` as `delaystab simulate` computes it (for tests and the
/// benchmark: the same loop, the CLI's tolerances).
///
/// # Errors
/// Library errors.
pub fn reference_run(d: &Design) -> Result<delaystab::sim::closed_loop::ScenarioRun, Error> {
    delaystab::sim::closed_loop::run_scenario(&d.scenario)
}

/// `Interval` conversion helper for the delay-free window.
impl Interval {
    fn lo_f64(&self) -> f64 {
        self.lo.as_f64().unwrap_or(f64::NEG_INFINITY)
    }
    fn hi_f64(&self) -> f64 {
        self.hi.as_f64().unwrap_or(f64::INFINITY)
    }
}
