//! `delaystab pid-region` and `delaystab tune`: exact PID stabilising sets
//! and certified tuning. Numerics live in `delaystab::design::pid_region` and
//! `delaystab::analysis::tune`; this file parses, prints and writes files.

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use delaystab::Error;
use delaystab::analysis::tune::{ControllerKind, Objective, TuneOptions, Tuning, tune};
use delaystab::design::pid_region::{PidLoop, PidRegion, Plane, RegionOptions, Window, pid_region};
use delaystab::design::predictor::{PredictorController, ReferenceScaling};
use delaystab::lti::{Plant, ss::Realization};
use delaystab::num::grid::Interval;
use delaystab::report::pid_section::{pid_region_chart, pid_region_csv};

use crate::cli::PlantArg;

/// Where the PID sits and the predictor it wraps.
#[derive(Args, Debug, Clone)]
pub struct LoopArgs {
    /// alone (u = PID(r − y)) or around-predictor (the PID's output is the predictor's reference).
    #[arg(long, default_value = "alone")]
    pub structure: String,
    /// Predictor injection gain k (around-predictor).
    #[arg(long, allow_hyphen_values = true)]
    pub gain: Option<f64>,
    /// Poles placed by F, comma separated (around-predictor), e.g. -1,-3,-5.
    #[arg(long, allow_hyphen_values = true)]
    pub poles: Option<String>,
    /// The predictor's model delay τ̂ (default: the plant's delay).
    #[arg(long)]
    pub model_delay: Option<f64>,
    /// Reference scaling of the predictor: none (the paper's u = v − F x̂) or unity-dc.
    #[arg(long, default_value = "none")]
    pub reference_gain: String,
    /// Derivative filter N: kd·s/(1 + s·kd/(N·kp)).
    #[arg(long)]
    pub filter: Option<f64>,
}

impl LoopArgs {
    fn predictor(&self, plant: &Plant) -> Result<Option<PredictorController>> {
        match self.structure.as_str() {
            "alone" => {
                if self.gain.is_some() || self.poles.is_some() || self.model_delay.is_some() {
                    return Err(Error::invalid_input(
                        "--structure",
                        "--gain/--poles/--model-delay need --structure around-predictor",
                    )
                    .into());
                }
                Ok(None)
            }
            "around-predictor" => {
                let k = self.gain.ok_or_else(|| {
                    Error::invalid_input(
                        "--gain",
                        "around-predictor needs the predictor gain --gain K",
                    )
                })?;
                crate::cli::check_gain(plant, k)?;
                let poles = self.poles.as_deref().ok_or_else(|| {
                    Error::invalid_input(
                        "--poles",
                        "around-predictor needs the poles of F, e.g. --poles -1,-3,-5",
                    )
                })?;
                let poles = crate::cli::parse_poles(poles)?;
                let scaling: ReferenceScaling = self.reference_gain.parse()?;
                let mut pc = PredictorController::design(
                    plant,
                    Realization::Controllable,
                    k,
                    &poles,
                    scaling,
                )?;
                if let Some(t) = self.model_delay {
                    pc = pc.with_model_delay(t)?;
                }
                Ok(Some(pc))
            }
            o => Err(Error::invalid_input(
                "--structure",
                format!("`{o}`: expected alone|around-predictor"),
            )
            .into()),
        }
    }

    fn pid_loop(&self, plant: &Plant) -> Result<PidLoop> {
        let mut lp = match self.predictor(plant)? {
            None => PidLoop::alone(plant)?,
            Some(pc) => PidLoop::around_predictor(plant, &pc)?,
        };
        if let Some(n) = self.filter {
            lp = lp.with_filter(n)?;
        }
        Ok(lp)
    }
}

/// Exact PID stabilising set in the (ki, kd) plane at fixed kp or the (kp, ki) plane at fixed kd.
#[derive(Args, Debug, Clone)]
pub struct PidRegionArgs {
    #[command(flatten)]
    pub plant: PlantArg,
    /// Fixed proportional gain: the (ki, kd) plane.
    #[arg(
        long,
        allow_hyphen_values = true,
        conflicts_with = "kd",
        required_unless_present = "kd"
    )]
    pub kp: Option<f64>,
    /// Fixed derivative gain: the (kp, ki) plane.
    #[arg(long, allow_hyphen_values = true)]
    pub kd: Option<f64>,
    #[command(flatten)]
    pub lp: LoopArgs,
    /// Plotted window XLO:XHI,YLO:YHI in the plane's coordinates (default: around the stable set).
    #[arg(long, allow_hyphen_values = true)]
    pub range: Option<String>,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
    /// Write DIR/pid_region.csv and DIR/pid_region.svg.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

/// Tune a controller over its exact stabilising set, with a certificate.
#[derive(Args, Debug, Clone)]
pub struct TuneArgs {
    #[command(flatten)]
    pub plant: PlantArg,
    /// p | pi | pid | predictor.
    #[arg(long)]
    pub controller: String,
    /// abscissa | ki-ms | delay-margin.
    #[arg(long)]
    pub objective: String,
    /// Largest admissible maximum sensitivity for ki-ms.
    #[arg(long, default_value_t = 1.4)]
    pub ms: f64,
    #[command(flatten)]
    pub lp: LoopArgs,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

/// Parses `XLO:XHI,YLO:YHI` (each half by [`Interval::parse`]).
fn parse_range(s: &str) -> Result<Window, Error> {
    let (x, y) = s.split_once(',').ok_or_else(|| {
        Error::invalid_input("--range", format!("`{s}`: expected XLO:XHI,YLO:YHI"))
    })?;
    let x = Interval::parse("--range (x)", x)?;
    let y = Interval::parse("--range (y)", y)?;
    Window::new((x.lo, x.hi), (y.lo, y.hi))
}

/// Runs `pid-region`.
pub fn run_region(a: &PidRegionArgs) -> Result<String> {
    let plant = a.plant.plant()?;
    let plane = match (a.kp, a.kd) {
        (Some(kp), None) => Plane::KiKd { kp },
        (None, Some(kd)) => Plane::KpKi { kd },
        _ => {
            return Err(
                Error::invalid_input("--kp/--kd", "give exactly one of --kp or --kd").into(),
            );
        }
    };
    let (name, v) = plane.fixed();
    if !v.is_finite() {
        return Err(Error::invalid_input(format!("--{name}"), "must be finite").into());
    }
    let lp = a.lp.pid_loop(&plant)?;
    let window = a.range.as_deref().map(parse_range).transpose()?;
    let opts = RegionOptions {
        window,
        kp_range: true,
        ..RegionOptions::default()
    };
    if let Some(dir) = &a.out {
        crate::paths::output_dir("--out", dir)?;
    }
    let set = pid_region(&lp, plane, &opts)?;
    let mut out = if a.json {
        format!("{}\n", serde_json::to_string_pretty(&set)?)
    } else {
        region_text(&set)?
    };
    if let Some(dir) = &a.out {
        let csv = dir.join("pid_region.csv");
        std::fs::write(&csv, pid_region_csv(&set)).map_err(|e| Error::io(&csv, e))?;
        let svg = dir.join("pid_region.svg");
        delaystab::plot::chart(
            &pid_region_chart(&set, "Exact PID stabilising set", &[])?,
            &svg,
        )?;
        if !a.json {
            writeln!(out, "wrote {}", csv.display())?;
            writeln!(out, "wrote {}", svg.display())?;
        }
    }
    Ok(out)
}

fn region_text(set: &PidRegion) -> Result<String> {
    let mut o = String::new();
    let [x, y] = set.plane.axes();
    let (name, v) = set.plane.fixed();
    writeln!(
        o,
        "exact PID stabilising set in the ({x}, {y}) plane at {name} = {v}"
    )?;
    writeln!(
        o,
        "  window {x} ∈ [{:.6}, {:.6}], {y} ∈ [{:.6}, {:.6}]",
        set.window.x.0, set.window.x.1, set.window.y.0, set.window.y.1
    )?;
    match set.kp_range {
        Some((lo, hi)) => writeln!(
            o,
            "  kp range with some stabilising (ki, kd): ({lo:.6}, {hi:.6})"
        )?,
        None => writeln!(o, "  no kp admits a stabilising (ki, kd)")?,
    }
    let stable: Vec<_> = set.regions.iter().filter(|r| r.stable).collect();
    writeln!(
        o,
        "  {} regions, {} stable{}",
        set.regions.len(),
        stable.len(),
        if set.confirmed {
            " (confirmed by the spectral method)"
        } else {
            " (spectral check disagreed somewhere: see --json)"
        }
    )?;
    for r in &stable {
        writeln!(
            o,
            "  stable region: {} vertices, sample ({:.6}, {:.6}), spectral abscissa {:.6}",
            r.boundary.len(),
            r.sample[0],
            r.sample[1],
            r.spectral_abscissa.unwrap_or(f64::NAN)
        )?;
    }
    if stable.is_empty() {
        writeln!(o, "  the stabilising set is empty in this window")?;
    }
    Ok(o)
}

/// Runs `tune`.
pub fn run_tune(a: &TuneArgs) -> Result<String> {
    let plant = a.plant.plant()?;
    let controller: ControllerKind = a.controller.parse()?;
    let objective = Objective::parse(&a.objective, a.ms)?;
    let around = a.lp.predictor(&plant)?;
    if around.is_some() && controller == ControllerKind::Predictor {
        return Err(
            Error::invalid_input("--structure", "the predictor itself is tuned alone").into(),
        );
    }
    let opts = TuneOptions {
        filter_n: a.lp.filter,
        around,
        step: true,
    };
    let t = tune(&plant, controller, objective, &opts)?;
    if a.json {
        Ok(format!("{}\n", serde_json::to_string_pretty(&t)?))
    } else {
        tune_text(&t)
    }
}

fn tune_text(t: &Tuning) -> Result<String> {
    let mut o = String::new();
    for w in &t.warnings {
        writeln!(o, "warning: {w}")?;
    }
    writeln!(
        o,
        "tuned controller: {}",
        serde_json::to_string(&t.controller)?
    )?;
    writeln!(
        o,
        "  objective {}: {:.6}{}",
        t.objective,
        t.value,
        if t.attained {
            ""
        } else {
            " (not attained: on the stability boundary)"
        }
    )?;
    writeln!(o, "certificate")?;
    writeln!(o, "  spectral abscissa  {:.6}", t.spectral_abscissa)?;
    let f = |x: Option<f64>| x.map_or("none".to_string(), |v| format!("{v:.4}"));
    writeln!(
        o,
        "  Ms (exact, delay)  {}",
        f(t.margins.ms.map(|p| p.value))
    )?;
    let gm = t.margins.gain_margin.as_ref();
    writeln!(
        o,
        "  gain margin        factors ({}, {})",
        f(gm.and_then(|g| g.lower_factor)),
        f(gm.and_then(|g| g.upper_factor))
    )?;
    let pm = t
        .margins
        .phase_margins
        .iter()
        .min_by(|a, b| a.degrees.abs().total_cmp(&b.degrees.abs()));
    writeln!(o, "  phase margin       {} deg", f(pm.map(|p| p.degrees)))?;
    let dm = t.margins.delay_margin.as_ref().map(|d| d.delay);
    writeln!(
        o,
        "  delay margin       {}",
        match dm {
            Some(Some(d)) => format!("{d:.4}"),
            Some(None) => "∞".into(),
            None => "none".into(),
        }
    )?;
    if let Some(d) = t.delay_tolerated {
        writeln!(o, "  true delay tolerated up to {d:.4}")?;
    }
    writeln!(
        o,
        "  step: peak {:.4}, final {:.4}, 2 % settling {}",
        t.step.peak,
        t.step.final_value,
        f(t.step.settling_time)
    )?;
    Ok(o)
}
