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
    /// The N rightmost characteristic roots of the loop: a static gain u = r − k·y, a PID or
    /// any rational C(s) (every mode of C·G kept).
    Roots {
        #[command(flatten)]
        plant: PlantArg,
        #[command(flatten)]
        controller: crate::loop_args::LoopArgs,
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
    /// Gain, phase, delay and disk margins, Ms and Mt of the loop: a static gain, a PID or any
    /// rational C(s).
    Margins {
        #[command(flatten)]
        plant: PlantArg,
        #[command(flatten)]
        controller: crate::loop_args::LoopArgs,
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
    /// Bode data of k·G(jω)e^(−jωτ): magnitude (dB) and continuous phase with the delay; CSV,
    /// JSON and a figure.
    Bode(crate::bode_cmd::BodeArgs),
    /// Root locus in k: the rightmost roots of D(s) + k·N(s)e^(−τs) traced as k varies, with the
    /// imaginary-axis crossings at the exact stabilising-set boundaries.
    Locus(crate::locus_cmd::LocusArgs),
    /// Draw a figure (SVG, or PNG when FILE ends in .png).
    Plot(crate::plot_cmd::PlotCommand),
    /// Exact stable sets of the true delay, the unstable pole and the gain for a scenario's design.
    Robust(crate::robust_cmd::RobustArgs),
    /// Monte Carlo over relative spreads of the plant's parameters.
    Sweep(crate::sweep_cmd::SweepArgs),
    /// Exact stabilisability region of the paper's class in (ζ, ω_n/a, a·τ) against Lemma 2.
    Region(crate::region_cmd::RegionArgs),
    /// Exact PID stabilising set: (ki, kd) at fixed kp or (kp, ki) at fixed kd, regions by RHP root count.
    PidRegion(crate::pid_cmd::PidRegionArgs),
    /// Tune p | pi | pid | predictor over the exact stabilising set, with a certificate.
    Tune(crate::pid_cmd::TuneArgs),
    /// Regenerate every number and figure of the paper into DIR/index.html (the main job).
    Reproduce {
        /// Output folder.
        #[arg(long, default_value = "reproduce-out")]
        out: std::path::PathBuf,
    },
    /// The interactive designer in the browser: a local server with one page (no network).
    Designer(crate::designer_cmd::DesignerArgs),
    /// Run a closed-loop scenario (TOML) and summarise it.
    ///
    /// Every scenario key, its unit, default and allowed values: docs/scenario.md.
    Simulate {
        /// The scenario file (keys: docs/scenario.md).
        scenario: std::path::PathBuf,
        /// Override a scenario key before it is read, KEY=VALUE (repeatable), e.g.
        /// --set simulation.t_end=60 --set controller.poles=[-1,-2,-3]; keys: docs/scenario.md.
        #[arg(long = "set", value_name = "KEY=VALUE", allow_hyphen_values = true)]
        set: Vec<String>,
        /// Write the sampled signals to this CSV file.
        #[arg(long, conflicts_with = "basin")]
        csv: Option<std::path::PathBuf>,
        /// Instead of one run: the largest step of SIGNAL (reference, disturbance, measurement,
        /// or a reactor input Tjf, F, Fjf, CAf, Tf) for which the loop still converges, by
        /// doubling and bisection on the step size with simulation (the scenario's inputs are
        /// replaced by that one step at t = 0).
        #[arg(long, value_name = "SIGNAL")]
        basin: Option<String>,
        /// Horizon of each basin run.
        #[arg(
            long,
            value_name = "T",
            default_value_t = 80.0,
            requires = "basin",
            allow_hyphen_values = true
        )]
        basin_t_end: f64,
        /// First step size of the basin search (its sign gives the direction).
        #[arg(
            long,
            value_name = "V",
            default_value_t = 1e-5,
            requires = "basin",
            allow_hyphen_values = true
        )]
        basin_start: f64,
        /// Print the summary as JSON.
        #[arg(long)]
        json: bool,
    },
}

/// A plant: an expression, one of the paper's parametric forms, coefficient vectors,
/// zeros–poles–gain or state space. Exactly one form; `--delay` goes with the last three.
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
    /// Numerator coefficients, highest power first (with --den): --num 1,2 --den 1,3,2 is
    /// (s+2)/(s²+3s+2).
    #[arg(
        long,
        value_name = "C,C,…",
        requires = "den",
        allow_hyphen_values = true
    )]
    pub num: Option<String>,
    /// Denominator coefficients, highest power first (with --num).
    #[arg(
        long,
        value_name = "C,C,…",
        requires = "num",
        allow_hyphen_values = true
    )]
    pub den: Option<String>,
    /// Zeros, poles and gain K·Π(s−z)/Π(s−p) in one string "ZEROS;POLES;GAIN", complex as
    /// RE±IMj in conjugate pairs, e.g. --zpk ";1,-2+1j,-2-1j;3" (no zeros).
    #[arg(long, value_name = "ZEROS;POLES;GAIN", allow_hyphen_values = true)]
    pub zpk: Option<String>,
    /// Zeros of the split zpk form (with --zpk-poles and --zpk-gain; may be omitted for none).
    #[arg(
        long,
        value_name = "Z,Z,…",
        requires = "zpk_poles",
        allow_hyphen_values = true
    )]
    pub zpk_zeros: Option<String>,
    /// Poles of the split zpk form, e.g. --zpk-poles=1,-2+1j,-2-1j.
    #[arg(
        long,
        value_name = "P,P,…",
        requires = "zpk_gain",
        allow_hyphen_values = true
    )]
    pub zpk_poles: Option<String>,
    /// Gain K of the split zpk form.
    #[arg(
        long,
        value_name = "K",
        requires = "zpk_poles",
        allow_hyphen_values = true
    )]
    pub zpk_gain: Option<f64>,
    /// State space from a TOML file with keys a (rows), b, c, optional d = 0 and delay.
    #[arg(long, value_name = "FILE.toml")]
    pub ss: Option<std::path::PathBuf>,
    /// State matrix A by rows, e.g. --a "0,1;2,-1" (with --b and --c).
    #[arg(long = "a", value_name = "ROW;ROW", requires_all = ["ss_b", "ss_c"], allow_hyphen_values = true)]
    pub ss_a: Option<String>,
    /// Input vector B, as a row or a column ("0,1" or "0;1").
    #[arg(
        long = "b",
        value_name = "B",
        requires = "ss_a",
        allow_hyphen_values = true
    )]
    pub ss_b: Option<String>,
    /// Output vector C.
    #[arg(
        long = "c",
        value_name = "C",
        requires = "ss_a",
        allow_hyphen_values = true
    )]
    pub ss_c: Option<String>,
    /// Feedthrough D (must be 0: a plant with delay must be strictly proper).
    #[arg(
        long = "d",
        value_name = "D",
        requires = "ss_a",
        allow_hyphen_values = true
    )]
    pub ss_d: Option<f64>,
    /// Delay τ of a --num/--den, zpk or state-space plant (default 0; for --ss it replaces the
    /// file's delay).
    #[arg(long, value_name = "TAU", allow_hyphen_values = true)]
    pub delay: Option<f64>,
}

impl PlantArg {
    pub fn plant(&self) -> Result<Plant> {
        use delaystab::lti::forms;
        let split_zpk = self.zpk_poles.is_some() || self.zpk_zeros.is_some();
        let given = [
            ("PLANT", self.expr.is_some()),
            ("--first-order", self.first_order.is_some()),
            ("--third-order", self.third_order.is_some()),
            ("--num/--den", self.num.is_some() || self.den.is_some()),
            ("--zpk", self.zpk.is_some()),
            ("--zpk-poles", split_zpk),
            ("--ss", self.ss.is_some()),
            ("--a/--b/--c", self.ss_a.is_some()),
        ];
        let forms_given: Vec<&str> = given.iter().filter(|g| g.1).map(|g| g.0).collect();
        if forms_given.len() != 1 {
            return Err(delaystab::Error::invalid_input(
                "PLANT",
                if forms_given.is_empty() {
                    "give the plant as an expression, or with --first-order / --third-order, \
                     --num/--den, --zpk (or --zpk-poles/--zpk-gain), --ss FILE or --a/--b/--c"
                        .to_string()
                } else {
                    format!("give one plant form, not {}", forms_given.join(" and "))
                },
            )
            .into());
        }
        let form = forms_given[0];
        let takes_delay = !matches!(form, "PLANT" | "--first-order" | "--third-order");
        if self.delay.is_some() && !takes_delay {
            return Err(delaystab::Error::invalid_input(
                "--delay",
                format!(
                    "applies to --num/--den, --zpk and state-space plants; with {form} write the \
                     delay in the plant itself"
                ),
            )
            .into());
        }
        let tau = self.delay.unwrap_or(0.0);
        match form {
            "PLANT" => {
                let e = self.expr.as_deref().unwrap_or_default();
                parse_plant(e).with_context(|| format!("in the plant expression {e:?}"))
            }
            "--first-order" => {
                forms_first(self.first_order.as_deref(), true).context("in --first-order")
            }
            "--third-order" => {
                forms_first(self.third_order.as_deref(), false).context("in --third-order")
            }
            "--num/--den" => {
                let n = forms::parse_real_list("--num", self.num.as_deref().unwrap_or_default())?;
                let d = forms::parse_real_list("--den", self.den.as_deref().unwrap_or_default())?;
                Ok(Plant::from_coeffs(&n, &d, tau).context("in --num/--den")?)
            }
            "--zpk" => {
                let (z, p, k) = forms::parse_zpk("--zpk", self.zpk.as_deref().unwrap_or_default())?;
                Ok(Plant::from_zpk(&z, &p, k, tau).context("in --zpk")?)
            }
            "--zpk-poles" => {
                let z = forms::parse_complex_list(
                    "--zpk-zeros",
                    self.zpk_zeros.as_deref().unwrap_or_default(),
                )?;
                let p = forms::parse_complex_list(
                    "--zpk-poles",
                    self.zpk_poles.as_deref().unwrap_or_default(),
                )?;
                let k = self.zpk_gain.ok_or_else(|| {
                    delaystab::Error::invalid_input("--zpk-gain", "is required with --zpk-poles")
                })?;
                Ok(Plant::from_zpk(&z, &p, k, tau)
                    .context("in --zpk-zeros/--zpk-poles/--zpk-gain")?)
            }
            "--ss" => {
                let path = self.ss.as_ref().expect("form checked");
                let text = std::fs::read_to_string(path).map_err(|e| {
                    delaystab::Error::invalid_input(
                        "--ss",
                        format!("cannot read {}: {e}", path.display()),
                    )
                })?;
                Ok(forms::state_space_from_toml_str(&text, self.delay)
                    .with_context(|| format!("in --ss {}", path.display()))?)
            }
            _ => {
                let a = forms::parse_matrix("--a", self.ss_a.as_deref().unwrap_or_default())?;
                let b = forms::parse_vector("--b", self.ss_b.as_deref().unwrap_or_default())?;
                let c = forms::parse_vector("--c", self.ss_c.as_deref().unwrap_or_default())?;
                Ok(
                    Plant::from_state_space(&a, &b, &c, self.ss_d.unwrap_or(0.0), tau)
                        .context("in --a/--b/--c/--d")?,
                )
            }
        }
    }
}

/// The paper's forms: `--first-order` (true) or `--third-order` (false).
fn forms_first(spec: Option<&str>, first: bool) -> delaystab::Result<Plant> {
    let spec = spec.unwrap_or_default();
    if first {
        delaystab::lti::parse::parse_first_order(spec)
    } else {
        delaystab::lti::parse::parse_third_order(spec)
    }
}

/// Exit status of a command whose result holds undecided samples or points (printed in full,
/// with a warning on its first line); `--allow-undecided` keeps 0.
pub const EXIT_UNDECIDED: u8 = 3;

static UNDECIDED: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Marks the run as holding undecided results (exit status [`EXIT_UNDECIDED`]) unless
/// `allowed`.
pub fn undecided(allowed: bool) {
    if !allowed {
        UNDECIDED.store(true, std::sync::atomic::Ordering::Relaxed);
    }
}

pub fn run() -> ExitCode {
    let cli = Cli::parse();
    let mut out = String::new();
    match dispatch(&cli.command, &mut out) {
        Ok(()) => {
            print!("{out}");
            if UNDECIDED.load(std::sync::atomic::Ordering::Relaxed) {
                ExitCode::from(EXIT_UNDECIDED)
            } else {
                ExitCode::SUCCESS
            }
        }
        Err(e) => {
            eprintln!("error: {e}");
            // Each cause once: a wrapper whose message already holds its source's (e.g.
            // "design: …" around the design error) does not repeat it.
            let mut said = e.to_string();
            for cause in e.chain().skip(1) {
                let c = cause.to_string();
                if !said.contains(&c) {
                    eprintln!("  caused by: {c}");
                }
                said = c;
            }
            let input = e
                .chain()
                .find_map(|c| c.downcast_ref::<delaystab::Error>())
                .is_some_and(|d| d.is_input_error());
            ExitCode::from(if input { 2 } else { 1 })
        }
    }
}

/// The flag that sets each library parameter: the command line's one map from
/// [`delaystab::Param`] to its names (errors name the user's flags, never internal names).
pub(crate) fn flag(p: delaystab::Param) -> Option<&'static str> {
    use delaystab::Param::*;
    Some(match p {
        FrequencyRange => "--w-min/--w-max",
        LocusGainRange | ChartGainRange => "--k-min/--k-max",
        ChartDelayRange | TauMax => "--tau-max",
        FactorRange => "--factor-range",
        PidRangeX | PidRangeY => "--range",
        Gain => "--gain",
        LocusCount | RootsCount => "--count",
        RootsNodes => "--nodes",
        BodePoints | LocusPoints | NyquistPoints | CrossingPoints => "--points",
        Realization => "--realization",
        Ms => "--ms",
        Controller => "--controller",
        Objective => "--objective",
        ReferenceGain => "--reference-gain",
        ModelDelay => "--model-delay",
        FilterN => "--filter",
        Zeros => "--zpk-zeros",
        Poles => "--zpk-poles",
        ZpkGain => "--zpk-gain",
        BasinStart => "--basin-start",
        BasinTEnd => "--basin-t-end",
        Samples => "--samples",
        Threads => "--threads",
        SweepParameter => "--param",
        Override => "--set",
        ScenarioFile => "SCENARIO",
        FigureFile => "--out",
        ReportState => "--state",
        _ => return None,
    })
}

/// Names the library parameter of an [`delaystab::Error::InvalidParameter`] by its flag (for
/// scenario commands by its scenario key first).
fn to_flags(mut e: anyhow::Error, scenario: bool) -> anyhow::Error {
    if let Some(d) = e.downcast_mut::<delaystab::Error>() {
        let named = d.clone().renamed(|p| {
            let key = if scenario {
                delaystab::sim::scenario::key_of(p)
            } else {
                None
            };
            key.or_else(|| flag(p))
        });
        *d = named;
    }
    e
}

/// Runs one command, appending everything it prints to `out` (printed only on success:
/// no partial output on error).
fn dispatch(cmd: &Command, out: &mut String) -> Result<()> {
    let scenario = matches!(
        cmd,
        Command::Simulate { .. } | Command::Robust(_) | Command::Sweep(_)
    );
    let r = dispatch_inner(cmd, out);
    r.map_err(|e| to_flags(e, scenario))
}

fn dispatch_inner(cmd: &Command, out: &mut String) -> Result<()> {
    use std::fmt::Write;
    match cmd {
        Command::Analyze { plant, json } => {
            let p = plant.plant()?;
            let a = delaystab::stability::gains::analyze(&p)?;
            warn(a.plant.conditioning.warning.as_deref());
            if *json {
                writeln!(out, "{}", serde_json::to_string_pretty(&a)?)?;
            } else {
                crate::text::analysis(out, &p, &a)?;
            }
        }
        Command::Roots {
            plant,
            controller,
            count,
            nodes,
            json,
        } => {
            let p = plant.plant()?;
            let (fb, lt) = controller.loop_transfer(&p, None)?;
            let opts = delaystab::stability::roots::RootsOptions {
                count: *count,
                nodes: *nodes,
            };
            let r = delaystab::stability::roots::closed_loop_roots_available(
                &lt.plant, lt.gain, &opts,
            )?;
            warn(r.conditioning.as_ref().and_then(|c| c.warning.as_deref()));
            if r.roots.len() < *count {
                let last = r.roots.last().map_or(0.0, |c| c.s.re);
                warn(Some(&format!(
                    "only {} of the {count} roots asked for could be certified (N = {}): the \
                     next ones lie far left (small delay: Re s ≈ −ln(·)/τ); the {} listed are all \
                     the roots right of Re s = {last:.6}",
                    r.roots.len(),
                    r.nodes,
                    r.roots.len()
                )));
            }
            if *json {
                let text = serde_json::to_string_pretty(&r)?;
                writeln!(out, "{}", crate::loop_args::with_controller(text, &fb)?)?;
            } else {
                let what = crate::loop_args::describe(&fb);
                crate::text::roots(out, &p, &fb, &what, &r)?;
            }
        }
        Command::Margins {
            plant,
            controller,
            json,
        } => {
            let p = plant.plant()?;
            let (fb, lt) = controller.loop_transfer(&p, None)?;
            let m = delaystab::freq::margins::margins(&lt.plant, lt.gain)?;
            if *json {
                let text = serde_json::to_string_pretty(&m)?;
                writeln!(out, "{}", crate::loop_args::with_controller(text, &fb)?)?;
            } else {
                let what = crate::loop_args::describe(&fb);
                crate::text::margins(out, &p, &what, &fb, &m)?;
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
            check_gain(&p, *gain)?;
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
            let mut params = delaystab::models::cstr::CstrParams::default();
            for a in set {
                params.apply_assignment(a)?;
            }
            let report = delaystab::report::cstr::cstr_report(&params, *state)?;
            if *json {
                writeln!(out, "{}", serde_json::to_string_pretty(&report)?)?;
            } else {
                crate::text::cstr(out, &report)?;
            }
        }
        Command::Bode(a) => out.push_str(&crate::bode_cmd::run(a)?),
        Command::Locus(a) => out.push_str(&crate::locus_cmd::run(a)?),
        Command::Plot(c) => out.push_str(&crate::plot_cmd::run(c)?),
        Command::Robust(a) => out.push_str(&crate::robust_cmd::run(a)?),
        Command::Sweep(a) => out.push_str(&crate::sweep_cmd::run(a)?),
        Command::Region(a) => out.push_str(&crate::region_cmd::run(a)?),
        Command::Designer(a) => out.push_str(&crate::designer_cmd::run(a)?),
        Command::PidRegion(a) => out.push_str(&crate::pid_cmd::run_region(a)?),
        Command::Tune(a) => out.push_str(&crate::pid_cmd::run_tune(a)?),
        Command::Reproduce { out: dir } => {
            let summary = delaystab::report::reproduce::reproduce(dir)?;
            crate::text::reproduce(out, dir, &summary)?;
        }
        Command::Simulate {
            scenario,
            set,
            basin: Some(signal),
            basin_t_end,
            basin_start,
            json,
            ..
        } => {
            let signal = basin_signal(signal)?;
            let lp = load_scenario(scenario, set)?;
            let opts = delaystab::analysis::basin::BasinOptions {
                start: *basin_start,
                t_end: *basin_t_end,
                ..Default::default()
            };
            let b = delaystab::analysis::basin::basin_limit(&lp, signal, &opts)?;
            if *json {
                writeln!(out, "{}", serde_json::to_string_pretty(&b)?)?;
            } else {
                crate::text::basin(out, &b, &opts)?;
            }
        }
        Command::Simulate {
            scenario,
            set,
            csv,
            json,
            ..
        } => {
            if let Some(path) = csv {
                crate::paths::check_output("--csv", path, &["csv"])?;
            }
            let run = load_scenario(scenario, set)?.run()?;
            if let Some(path) = csv {
                crate::paths::write_file("--csv", path, &delaystab::report::csv::simulation(&run))?;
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

/// The signal named by `--basin`.
fn basin_signal(name: &str) -> Result<delaystab::sim::model::Signal> {
    use delaystab::models::cstr::CstrInput;
    use delaystab::sim::model::Signal;
    Ok(match name {
        "reference" => Signal::Reference,
        "disturbance" => Signal::Disturbance,
        "measurement" => Signal::Measurement,
        _ => match name.parse::<CstrInput>() {
            Ok(CstrInput::Tjf) => Signal::Disturbance,
            Ok(u) => Signal::Reactor(u),
            Err(_) => {
                return Err(delaystab::Error::invalid_input(
                    "--basin",
                    format!(
                        "unknown signal `{name}`; known: reference, disturbance, measurement, \
                         Tjf, F, Fjf, CAf, Tf"
                    ),
                )
                .into());
            }
        },
    })
}

/// `-1,-3,-5` or `-1+2j,-1-2j,-3`, each entry by [`delaystab::lti::forms::parse_complex`].
pub(crate) fn parse_poles(text: &str) -> Result<Vec<num_complex::Complex64>> {
    text.split(',')
        .enumerate()
        .map(|(i, item)| {
            delaystab::lti::forms::parse_complex("--poles", item).map_err(|_| {
                delaystab::Error::invalid_input(
                    "--poles",
                    format!("entry {} ({item:?}) is not a number or RE±IMj", i + 1),
                )
                .into()
            })
        })
        .collect()
}

/// A scenario file with its `--set KEY=VALUE` overrides.
pub(crate) fn load_scenario(
    path: &std::path::Path,
    sets: &[String],
) -> Result<delaystab::sim::model::Loop> {
    let sets = sets
        .iter()
        .map(|s| delaystab::sim::scenario::Override::parse(s))
        .collect::<delaystab::Result<Vec<_>>>()?;
    Ok(delaystab::sim::model::Loop::from_file_with(path, &sets)?)
}

/// A conditioning warning goes to stderr (stdout keeps the report or the JSON).
fn warn(w: Option<&str>) {
    if let Some(w) = w {
        eprintln!("warning: {w}");
    }
}

pub(crate) fn check_gain(p: &Plant, k: f64) -> Result<()> {
    if !k.is_finite() {
        return Err(delaystab::Error::invalid_input(
            "--gain",
            format!("must be a finite number, got {k}"),
        )
        .into());
    }
    p.check_gain_range(k)?;
    Ok(())
}
