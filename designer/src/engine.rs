//! Every library call the designer makes, in one place: parsing and validating the design,
//! the plant's cached view (gain set, (τ, k) chart), one slider move's evaluation, the loop
//! built from the design, its TOML and CLI command, and the downloadable figures.
//!
//! The page holds no numerics and neither does the server around this module: it parses,
//! validates through the library, calls it, and serialises (docs/json.md).

use crate::input::{
    ControllerKind, MAX_MAGNITUDE, MAX_ORDER, MAX_PLANT_TEXT, PlantForm, PlantInput, Pole,
};
use crate::json::{Complex, Interval, factor_interval, gain_interval, robust_interval};
use delaystab::Error;
use delaystab::analysis::robust::{RobustOptions, delay_robustness, gain_robustness};
use delaystab::design::pid_region::PidRegion;
use delaystab::freq::nyquist::{default_band, nyquist_points};
use delaystab::lti::Plant;
use delaystab::sim::model::Signal;
use delaystab::sim::run::{LoopRun, ResponseSummary, simulate_loop};
use delaystab::stability::gains::{GainSet, best_gain, stabilizing_gains};
use delaystab::stability::roots::{RootsOptions, closed_loop_roots_available};
use serde::Serialize;
use std::sync::Arc;

use crate::build::default_horizon;
pub use crate::build::{Design, design, design_with};
pub use crate::view::*;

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
            Error::InvalidParameter { param, .. } => param_field(*param).unwrap_or(field),
            _ => field,
        };
        Rejection {
            field: field.to_string(),
            input_error: e.is_input_error(),
            error: e.to_string(),
            position,
        }
    }

    pub(crate) fn invalid(field: &str, reason: impl Into<String>) -> Rejection {
        Rejection::from_error(field, Error::invalid_input(field, reason))
    }
}

/// The page's field that sets each library parameter: the designer's one map from
/// [`delaystab::Param`] to its form.
fn param_field(p: delaystab::Param) -> Option<&'static str> {
    use delaystab::Param::*;
    Some(match p {
        Gain => "gain",
        StateFeedback => "poles",
        ModelDelay => "model_delay",
        Kp | Ki | Kd | FilterN | Limits => "pid",
        EndTime => "horizon",
        _ => return None,
    })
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

/// The plant's view: gain set, best gain, windows and the (τ, k) chart.
///
/// # Errors
/// Errors of the gain-set and chart computations.
pub fn plant_view(plant: &Plant) -> Res<PlantView> {
    plant_view_with(plant, &Uncached)
}

/// [`plant_view`] with the gain set from `cache` (the server's: the set is then computed once
/// for the plant view and every slider move).
///
/// # Errors
/// As [`plant_view`].
pub fn plant_view_with(plant: &Plant, cache: &dyn GainSets) -> Res<PlantView> {
    let err = |e| Rejection::from_error("plant", e);
    let set = cache.gains(plant).map_err(err)?;
    // The library's best gain (minimal spectral abscissa over the exact set, as `analyze`).
    let best = best_gain(plant, &set).map_err(err)?;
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
        best_gain: best,
        default_horizon: default_horizon(plant)?,
    })
}

/// What depends on the plant alone, computed once per plant (the server caches it, bounded):
/// the parsed plant, its exact gain set per delay, the unit-gain Nyquist curve per delay, the
/// (ki, kd) region per plant and kp.
pub trait GainSets {
    /// The plant field parsed and checked ([`parse_plant`]).
    ///
    /// # Errors
    /// As [`parse_plant`].
    fn plant(&self, input: &PlantInput) -> Res<Plant> {
        parse_plant(input)
    }

    /// The unit-gain Nyquist curve `G(jω)e^(−jωτ)` of `plant` ([`unit_curve`]).
    ///
    /// # Errors
    /// As [`unit_curve`].
    fn nyquist_curve(&self, plant: &Plant) -> Result<Arc<UnitCurve>, Error> {
        unit_curve(plant).map(Arc::new)
    }

    /// The exact stabilising gain set of `plant` (with its delay).
    ///
    /// # Errors
    /// Errors of [`stabilizing_gains`].
    fn gains(&self, plant: &Plant) -> Result<Arc<GainSet>, Error>;

    /// The exact (ki, kd) set of a PID design at its kp ([`crate::pid::compute_region`]).
    ///
    /// # Errors
    /// Errors of `design::pid_region`.
    fn pid_region(&self, d: &Design) -> Result<Arc<PidRegion>, Error> {
        crate::pid::compute_region(d).map(Arc::new)
    }
}

/// The unit-gain Nyquist curve: `G(jω)e^(−jωτ)` on the library's default band
/// ([`default_band`], as `delaystab plot nyquist`), [`NYQUIST_SAMPLES`] log-spaced frequencies.
/// The loop's curve at gain k is `k` times it, which the page draws.
#[derive(Debug, Clone, PartialEq)]
pub struct UnitCurve {
    /// Identifies the plant and delay (the plant's expression).
    pub key: String,
    /// Points `[Re, Im]`.
    pub points: Vec<[f64; 2]>,
}

/// Computes the [`UnitCurve`] of `plant` (with its delay).
///
/// # Errors
/// Errors of the library's band and frequency response.
pub fn unit_curve(plant: &Plant) -> Result<UnitCurve, Error> {
    let (lo, hi) = default_band(plant)?;
    let pts = nyquist_points(plant, 1.0, lo, hi, NYQUIST_SAMPLES)?;
    Ok(UnitCurve {
        key: plant.to_string(),
        points: pts.iter().map(|x| [x.1.re, x.1.im]).collect(),
    })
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
    let lp = d.lp.assemble().map_err(err("design"))?;
    // A numerical method that cannot decide (not certified, no convergence) is not a bad
    // input: the answer says what is undecided instead of giving a verdict.
    let mut undecided = Vec::new();
    let spectrum = if kind == ControllerKind::Static {
        let opts = RootsOptions {
            count: ROOT_COUNT,
            nodes: None,
        };
        closed_loop_roots_available(&true_plant, k, &opts)
    } else {
        delaystab::sim::run::spectrum_of(&lp, LOOP_ROOT_COUNT)
    };
    let spectrum = match spectrum {
        Ok(s) => Some(s),
        Err(e) if !e.is_input_error() => {
            undecided.push(Undecided::new("spectrum", &e));
            None
        }
        Err(e) => {
            let field = if kind == ControllerKind::Static {
                "gain"
            } else {
                "design"
            };
            return Err(Rejection::from_error(field, e));
        }
    };
    lap("roots", &mut timings);
    let set = match &gain_loop {
        Some((p, _)) => match cache.gains(p) {
            Ok(set) => {
                if !set.confirmed {
                    undecided.push(Undecided {
                        part: "gain_set",
                        reason: "the exact gain set is not confirmed by the spectral method".into(),
                    });
                }
                Some(set)
            }
            Err(e) if !e.is_input_error() => {
                undecided.push(Undecided::new("gain_set", &e));
                None
            }
            Err(e) => return Err(Rejection::from_error("gain", e)),
        },
        None => None,
    };
    // The static loop's two exact answers must agree: k in the set iff the abscissa is < 0.
    if let (ControllerKind::Static, Some(sp), Some(set)) = (kind, &spectrum, &set)
        && set.confirmed
        && set.contains(k) != (sp.spectral_abscissa < 0.0)
    {
        undecided.push(Undecided {
            part: "agreement",
            reason: format!(
                "the exact gain set and the spectrum disagree at k = {k} (spectral abscissa {:e})",
                sp.spectral_abscissa
            ),
        });
    }
    let verdict = spectrum
        .as_ref()
        .filter(|_| undecided.is_empty())
        .map(|sp| Verdict {
            stable: sp.spectral_abscissa < 0.0,
            spectral_abscissa: sp.spectral_abscissa,
            rhp_roots: sp.roots.iter().filter(|r| r.s.re > 0.0).count(),
            basis: "exact_spectrum",
        });
    let stable = verdict.as_ref().is_some_and(|v| v.stable);
    let gain_set = set
        .as_ref()
        .map(|s| s.intervals.iter().map(gain_interval).collect())
        .unwrap_or_default();
    let gain_set_delay = gain_loop.as_ref().map(|(p, _)| p.delay());
    lap("gain_set", &mut timings);
    let nyquist = match &gain_loop {
        Some((p, basis)) if k != 0.0 => {
            let curve = cache.nyquist_curve(p).map_err(err("plant"))?;
            let known = d.nyquist_key.as_deref() == Some(curve.key.as_str());
            Some(NyquistView {
                basis,
                k,
                delay: p.delay(),
                key: curve.key.clone(),
                unit_points: (!known).then(|| curve.points.clone()),
            })
        }
        _ => None,
    };
    lap("nyquist", &mut timings);
    // An unstable loop may overflow before the horizon: the verdict stands, the response
    // panel says why it is missing.
    let (response, response_error) = match simulate_loop(&lp, &d.lp) {
        Ok(sim) => {
            let s = &sim.samples;
            // The grid and the reference depend on the horizon and the steps alone.
            let grid_key = format!(
                "{}|{}|{}",
                s.len(),
                s.last().map_or(0.0, |x| x.t),
                d.lp.options.t_end
            );
            let known = d.grid_key.as_deref() == Some(grid_key.as_str());
            let view = ResponseView {
                t: (!known).then(|| s.iter().map(|x| x.t).collect()),
                r: (!known).then(|| s.iter().map(|x| x.r).collect()),
                grid_key,
                y: s.iter().map(|x| x.y).collect(),
                y_hat: lp.predictor().map(|_| s.iter().map(|x| x.y_hat).collect()),
                summary: ResponseSummary {
                    settling_time: sim.summary.settling_time.filter(|_| stable),
                    ..sim.summary
                },
                disturbance_at: d
                    .lp
                    .inputs
                    .iter()
                    .find(|i| i.signal == Signal::Disturbance)
                    .map(|i| i.at),
            };
            (Some(view), None)
        }
        Err(e) if !e.is_input_error() => (None, Some(e.to_string())),
        Err(e) => return Err(Rejection::from_error("design", e)),
    };
    let predictor = lp.predictor();
    lap("response", &mut timings);
    let pid_region = crate::pid::region_panel(d, &|d| cache.pid_region(d))?;
    lap("pid_region", &mut timings);
    Ok(Evaluation {
        seq,
        expression: d.plant.to_string(),
        verdict,
        undecided,
        roots: spectrum
            .as_ref()
            .map(|sp| sp.roots.iter().map(|r| Complex::from(r.s)).collect())
            .unwrap_or_default(),
        nyquist,
        response,
        response_error,
        delay: d.tau,
        gain_set,
        gain_set_delay,
        chart_point: gain_loop.as_ref().map(|(p, _)| [p.delay(), k]),
        feedback_gain: predictor.map(|p| p.f.clone()),
        reference_gain: predictor.map(|p| p.nbar),
        pid_region,
        timings_us: timings,
    })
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
    let delay = delay_robustness(&d.lp, &robust).map_err(err("delay"))?;
    let range = delay.intervals.iter().find(|i| i.contains(d.tau)).copied();
    let t1 = std::time::Instant::now();
    let delay_margin = range.map(|i| match i.hi {
        Some(h) => serde_json::json!(h - d.tau),
        None => serde_json::json!("inf"),
    });
    let margins = if d.controller.kind == ControllerKind::Static {
        static_margins(d)?
    } else {
        let g = gain_robustness(&d.lp, &robust).map_err(err("design"))?;
        let iv = range.and_then(|_| g.intervals.iter().find(|i| i.contains(1.0)).copied());
        MarginsView {
            gain_margin: iv.map(|i| robust_interval(&i, g.range)),
            gain_margin_db: iv.map(|i| {
                let lo = (i.lo > g.range.0).then(|| 20.0 * i.lo.log10());
                let hi = i.hi.map(|h| 20.0 * h.log10());
                db_interval(lo, hi)
            }),
            phase_margin_deg: None,
            omega: None,
            delay_margin,
            ms: None,
            basis: "plant_gain_factor",
        }
    };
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
        margins,
        timings_us: vec![
            ("delay_range".into(), (t1 - t0).as_micros() as u64),
            ("margins".into(), (t2 - t1).as_micros() as u64),
        ],
    })
}

/// The static loop's exact margins ([`delaystab::freq::margins::margins`]: gain margin from the
/// exact set, phase and delay margins at the gain crossovers, certified Ms). In the slow
/// request: the certified sensitivity peak and disk margin take ~0.1 s.
fn static_margins(d: &Design) -> Res<MarginsView> {
    let k = d.controller.gain;
    let true_plant = d
        .plant
        .with_delay(d.tau)
        .map_err(|e| Rejection::from_error("delay", e))?;
    let m = delaystab::freq::margins::margins(&true_plant, k)
        .map_err(|e| Rejection::from_error("gain", e))?;
    let pm = m
        .phase_margins
        .iter()
        .min_by(|a, b| a.degrees.total_cmp(&b.degrees));
    Ok(MarginsView {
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
        ms: m.ms.map(|p| p.value),
        basis: "static_loop",
    })
}

fn db_interval(lo: Option<f64>, hi: Option<f64>) -> Interval {
    Interval {
        lo: lo.map_or(serde_json::json!("-inf"), |x| serde_json::json!(x)),
        hi: hi.map_or(serde_json::json!("inf"), |x| serde_json::json!(x)),
    }
}

/// The "tune" button ([`crate::pid::tune`]).
///
/// # Errors
/// The library's errors.
pub fn tune(d: &Design, objective: &str, ms: Option<f64>) -> Res<crate::pid::TuneAnswer> {
    crate::pid::tune(d, objective, ms)
}

/// The design as a scenario file (`delaystab simulate` reads it back to the same loop), at
/// the CLI's default tolerances and output step.
///
/// # Errors
/// Serialisation failure (not expected).
pub fn scenario_toml(d: &Design) -> Res<String> {
    crate::export::scenario_toml(&d.lp).map_err(|e| {
        Rejection::from_error(
            "design",
            Error::NotCertified {
                what: "scenario TOML export",
                detail: e,
            },
        )
    })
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
        ChartFigureOptions, NyquistData, ResponseOptions, ResponseRun, RootMapData, nyquist_figure,
        response_figure, root_map_figure, stability_chart_figure,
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
        figs.push((
            "nyquist",
            nyquist_figure(&NyquistData::compute(&p, k, None).map_err(err)?).map_err(err)?,
        ));
        figs.push((
            "roots",
            root_map_figure(&RootMapData::compute(&p, &[k], ROOT_COUNT).map_err(err)?)
                .map_err(err)?,
        ));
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
    let res = d.lp.simulate().map_err(err)?;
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
pub fn reference_run(d: &Design) -> Result<LoopRun, Error> {
    d.lp.run()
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
