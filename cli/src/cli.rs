//! Argument parsing and dispatch.

use anyhow::{Context, Result};
use clap::{Args, Parser, Subcommand};
use delaystab::lti::{Plant, parse_plant};
use std::process::ExitCode;

/// Analyse, stabilise and simulate unstable linear plants with time delay, G(s)·e^(−τs).
#[derive(Parser, Debug)]
#[command(name = "delaystab", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Plant summary, the paper's conditions, the exact stabilising gain set, the best gain.
    Analyze {
        #[command(flatten)]
        plant: PlantArg,
        /// Print one JSON object instead of the report.
        #[arg(long)]
        json: bool,
    },
    /// The N rightmost characteristic roots of the static loop u = r − k·y.
    Roots {
        #[command(flatten)]
        plant: PlantArg,
        /// Static feedback gain k.
        #[arg(long, allow_hyphen_values = true)]
        gain: f64,
        /// Number of roots; conjugates are both listed and a pair is never split, so one more
        /// root than asked may be printed.
        #[arg(long, default_value_t = 6)]
        count: usize,
        /// Chebyshev discretisation size N (default: automatic).
        #[arg(long)]
        nodes: Option<usize>,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// Gain, phase and delay margins of the static loop at gain k.
    Margins {
        #[command(flatten)]
        plant: PlantArg,
        /// Static feedback gain k.
        #[arg(long, allow_hyphen_values = true)]
        gain: f64,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// Design the predictor–controller: realisation, F by pole placement, its spectrum.
    Design {
        #[command(flatten)]
        plant: PlantArg,
        /// Predictor injection gain k.
        #[arg(long, allow_hyphen_values = true)]
        gain: f64,
        /// Closed-loop poles for F, comma separated; complex as RE+IMj / RE-IMj.
        #[arg(long, allow_hyphen_values = true)]
        poles: String,
        /// State-space realisation.
        #[arg(long, default_value = "controllable")]
        realization: String,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// The nonlinear CSTR of Section 4: steady states, linearisation, comparison with the paper.
    Cstr {
        /// Override a parameter or input: NAME=VALUE (V, E, U, dH, A, k0, R, Vj, rho_cp,
        /// rhoj_cpj, CAf, F, Fjf, Tf, Tjf).
        #[arg(long = "set", value_name = "NAME=VALUE")]
        set: Vec<String>,
        /// Which steady state (0-based, by increasing T) to linearise at.
        #[arg(long, default_value_t = 0)]
        state: usize,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// Draw a figure (SVG, or PNG when FILE ends in .png).
    Plot(crate::plot_cmd::PlotCommand),
    /// Exact stable sets of the true delay, the unstable pole and the gain for a scenario's design.
    Robust(crate::robust_cmd::RobustArgs),
    /// Monte Carlo over relative spreads of the plant's parameters.
    Sweep(crate::sweep_cmd::SweepArgs),
    /// Exact stabilisability region of the paper's class in (ζ, ω_n/a, a·τ) against Lemma 2.
    Region(crate::region_cmd::RegionArgs),
    /// Regenerate every number and figure of the paper into DIR/index.html (the main job).
    Reproduce {
        /// Output folder.
        #[arg(long, default_value = "reproduce-out")]
        out: std::path::PathBuf,
    },
    /// The interactive designer in the browser: a local server with one page (no network).
    Designer(crate::designer_cmd::DesignerArgs),
    /// Run a closed-loop scenario (TOML) and summarise it.
    Simulate {
        /// The scenario file.
        scenario: std::path::PathBuf,
        /// Write the sampled signals to this CSV file.
        #[arg(long)]
        csv: Option<std::path::PathBuf>,
        /// Print the summary as JSON.
        #[arg(long)]
        json: bool,
    },
}

/// A plant: an expression, or one of the paper's parametric forms.
#[derive(Args, Debug, Clone)]
pub struct PlantArg {
    /// The plant as an expression, e.g. "0.0646/((s-1.1772)*(s^2+10.51*s+29.26))*exp(-0.25*s)".
    #[arg(value_name = "PLANT", allow_hyphen_values = true)]
    pub expr: Option<String>,
    /// First-order form α/(s−a)·e^(−τs), eq. (5): ALPHA,A,TAU.
    #[arg(
        long,
        value_name = "ALPHA,A,TAU",
        conflicts_with = "expr",
        allow_hyphen_values = true
    )]
    pub first_order: Option<String>,
    /// Third-order form α/((s−a)(s²+2ζω_n s+ω_n²))·e^(−τs), eq. (9): ALPHA,A,ZETA,WN,TAU.
    #[arg(long, value_name = "ALPHA,A,ZETA,WN,TAU", conflicts_with_all = ["expr", "first_order"], allow_hyphen_values = true)]
    pub third_order: Option<String>,
}

impl PlantArg {
    pub fn plant(&self) -> Result<Plant> {
        match (&self.expr, &self.first_order, &self.third_order) {
            (Some(e), None, None) => {
                parse_plant(e).with_context(|| format!("in the plant expression {e:?}"))
            }
            (None, Some(f), None) => {
                delaystab::lti::parse::parse_first_order(f).context("in --first-order")
            }
            (None, None, Some(t)) => {
                delaystab::lti::parse::parse_third_order(t).context("in --third-order")
            }
            _ => Err(delaystab::Error::invalid(
                "PLANT",
                "give the plant as an expression or with --first-order / --third-order",
            )
            .into()),
        }
    }
}

pub fn run() -> ExitCode {
    let cli = Cli::parse();
    let mut out = String::new();
    match dispatch(&cli.command, &mut out) {
        Ok(()) => {
            print!("{out}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            for cause in e.chain().skip(1) {
                eprintln!("  caused by: {cause}");
            }
            let input = e
                .chain()
                .find_map(|c| c.downcast_ref::<delaystab::Error>())
                .is_some_and(|d| d.is_input_error());
            ExitCode::from(if input { 2 } else { 1 })
        }
    }
}

/// Runs one command, appending everything it prints to `out` (printed only on success:
/// no partial output on error).
fn dispatch(cmd: &Command, out: &mut String) -> Result<()> {
    use std::fmt::Write;
    match cmd {
        Command::Analyze { plant, json } => {
            let p = plant.plant()?;
            let a = delaystab::stability::gains::analyze(&p)?;
            if *json {
                writeln!(out, "{}", serde_json::to_string_pretty(&a)?)?;
            } else {
                crate::text::analysis(out, &p, &a)?;
            }
        }
        Command::Roots {
            plant,
            gain,
            count,
            nodes,
            json,
        } => {
            let p = plant.plant()?;
            check_gain(*gain)?;
            if *count == 0 {
                return Err(delaystab::Error::invalid("--count", "must be at least 1").into());
            }
            let opts = delaystab::stability::roots::RootsOptions {
                count: *count,
                nodes: *nodes,
            };
            let r = delaystab::stability::roots::closed_loop_roots(&p, *gain, &opts)?;
            if *json {
                writeln!(out, "{}", serde_json::to_string_pretty(&r)?)?;
            } else {
                crate::text::roots(out, &p, *gain, &r)?;
            }
        }
        Command::Margins { plant, gain, json } => {
            let p = plant.plant()?;
            check_gain(*gain)?;
            let m = delaystab::freq::margins::margins(&p, *gain)?;
            if *json {
                writeln!(out, "{}", serde_json::to_string_pretty(&m)?)?;
            } else {
                crate::text::margins(out, &p, &m)?;
            }
        }
        Command::Design {
            plant,
            gain,
            poles,
            realization,
            json,
        } => {
            let p = plant.plant()?;
            check_gain(*gain)?;
            let poles = parse_poles(poles)?;
            let r: delaystab::lti::ss::Realization = realization.parse()?;
            let d = delaystab::design::summary::design_report(&p, r, *gain, &poles)?;
            if *json {
                writeln!(out, "{}", serde_json::to_string_pretty(&d)?)?;
            } else {
                crate::text::design(out, &p, &d)?;
            }
        }
        Command::Cstr { set, state, json } => {
            let mut params = delaystab::sim::cstr::CstrParams::default();
            for a in set {
                params.apply_assignment(a)?;
            }
            let report = delaystab::sim::cstr::cstr_report(&params, *state)?;
            if *json {
                writeln!(out, "{}", serde_json::to_string_pretty(&report)?)?;
            } else {
                crate::text::cstr(out, &report)?;
            }
        }
        Command::Plot(c) => out.push_str(&crate::plot_cmd::run(c)?),
        Command::Robust(a) => out.push_str(&crate::robust_cmd::run(a)?),
        Command::Sweep(a) => out.push_str(&crate::sweep_cmd::run(a)?),
        Command::Region(a) => out.push_str(&crate::region_cmd::run(a)?),
        Command::Designer(a) => out.push_str(&crate::designer_cmd::run(a)?),
        Command::Reproduce { out: dir } => {
            let summary = delaystab::report::reproduce::reproduce(dir)?;
            crate::text::reproduce(out, dir, &summary)?;
        }
        Command::Simulate {
            scenario,
            csv,
            json,
        } => {
            let sc = delaystab::sim::scenario::Scenario::from_file(scenario)?;
            let run = delaystab::sim::closed_loop::run_scenario(&sc)?;
            if let Some(path) = csv {
                if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
                    std::fs::create_dir_all(dir).map_err(|e| {
                        delaystab::Error::Io(format!("cannot create {}: {e}", dir.display()))
                    })?;
                }
                std::fs::write(path, run.csv()).map_err(|e| {
                    delaystab::Error::Io(format!("cannot write {}: {e}", path.display()))
                })?;
            }
            if *json {
                writeln!(out, "{}", serde_json::to_string_pretty(&run.report())?)?;
            } else {
                crate::text::simulation(out, &run)?;
                if let Some(path) = csv {
                    writeln!(
                        out,
                        "wrote {} rows to {}",
                        run.result.samples.len(),
                        path.display()
                    )?;
                }
            }
        }
    }
    Ok(())
}

/// `-1,-3,-5` or `-1+2j,-1-2j,-3`.
fn parse_poles(text: &str) -> Result<Vec<num_complex::Complex64>> {
    let mut out = Vec::new();
    for (i, item) in text.split(',').enumerate() {
        let t: String = item.chars().filter(|c| !c.is_whitespace()).collect();
        let bad = || {
            delaystab::Error::invalid(
                "--poles",
                format!("entry {} ({item:?}) is not a number or RE±IMj", i + 1),
            )
        };
        let z = if let Some(body) = t.strip_suffix(['j', 'i']) {
            let split = body
                .char_indices()
                .skip(1)
                .filter(|(_, c)| *c == '+' || *c == '-')
                .map(|(k, _)| k)
                .filter(|&k| !body[..k].ends_with(['e', 'E']))
                .last();
            match split {
                Some(k) => {
                    let re: f64 = body[..k].parse().map_err(|_| bad())?;
                    let im: f64 = match &body[k..] {
                        "+" => 1.0,
                        "-" => -1.0,
                        s => s.parse().map_err(|_| bad())?,
                    };
                    num_complex::Complex64::new(re, im)
                }
                None => num_complex::Complex64::new(
                    0.0,
                    match body {
                        "" | "+" => 1.0,
                        "-" => -1.0,
                        s => s.parse().map_err(|_| bad())?,
                    },
                ),
            }
        } else {
            num_complex::Complex64::new(t.parse().map_err(|_| bad())?, 0.0)
        };
        if !(z.re.is_finite() && z.im.is_finite()) {
            return Err(bad().into());
        }
        out.push(z);
    }
    Ok(out)
}

fn check_gain(k: f64) -> Result<()> {
    if !k.is_finite() {
        return Err(delaystab::Error::invalid(
            "--gain",
            format!("must be a finite number, got {k}"),
        )
        .into());
    }
    Ok(())
}
