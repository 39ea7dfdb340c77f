//! `delaystab sweep SCENARIO.toml --samples N --spread S [--seed K] [--threads T] [--json]
//! [--no-sim]`: Monte Carlo over relative spreads of the plant's parameters
//! (`delaystab::analysis::sweep`), with a progress bar on stderr when it is a terminal.

use std::fmt::Write;
use std::io::IsTerminal;
use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use delaystab::analysis::sweep::{
    Distribution, MAX_SAMPLES, ParamSpread, Quantiles, SweepOptions, SweepReport, sweep,
};

/// Arguments of `delaystab sweep`.
#[derive(Args, Debug, Clone)]
pub struct SweepArgs {
    /// The scenario (TOML): nominal plant, controller, inputs, horizon.
    #[arg(value_name = "SCENARIO.toml")]
    pub scenario: PathBuf,
    /// Override a scenario key before it is read, KEY=VALUE (repeatable), e.g.
    /// --set simulation.t_end=60 --set controller.poles=[-1,-2,-3]; keys: docs/scenario.md.
    #[arg(long = "set", value_name = "KEY=VALUE", allow_hyphen_values = true)]
    pub set: Vec<String>,
    /// Number of samples (1 to 10⁹; statistics stream in bounded memory; quantiles exact up
    /// to 10 000 values, beyond within 2⁻¹¹ ≈ 0.049 % relative, from fixed log bins).
    #[arg(long, default_value_t = 1000)]
    pub samples: usize,
    /// Relative spread: each plant parameter uniform in [1 − S, 1 + S] × nominal (when no
    /// --param is given).
    #[arg(long, default_value_t = 0.16, allow_hyphen_values = true)]
    pub spread: f64,
    /// Seed of the random streams (results are identical for a seed, whatever the threads).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Vary this parameter with its own law (repeatable; then only the named parameters vary):
    /// NAME=uniform:LO:HI, NAME=normal:MEAN:SD, NAME=uniform±P% (nominal·[1−P%, 1+P%]) or
    /// NAME=normal±P% (mean nominal, SD P% of it); `+-` may replace `±`. NAME is plant.<p>
    /// (alpha, a, 2zeta_wn, wn2, tau or plant.delay for the paper's classes; n<i>, d<i> for
    /// other transfer functions) or controller.gain, controller.model_delay,
    /// controller.pid.kp, controller.pid.ki, controller.pid.kd.
    /// Example: --param plant.delay=uniform:0.2:0.3 --param controller.gain=normal:600:30
    #[arg(long = "param", value_name = "NAME=DIST")]
    pub params: Vec<String>,
    /// Skip the simulations (no settling times).
    #[arg(long)]
    pub no_sim: bool,
    /// Print JSON instead of the text report.
    #[arg(long)]
    pub json: bool,
    /// Exit with status 0 even when some samples are undecided (default: status 3; the report
    /// and its first-line warning are printed either way).
    #[arg(long)]
    pub allow_undecided: bool,
}

/// Runs the sweep and returns the text to print.
///
/// # Errors
/// Bad arguments ([`delaystab::Error::InvalidParameter`], exit status 2), scenario errors and
/// numerical failures.
pub fn run(args: &SweepArgs) -> Result<String> {
    if args.samples == 0 {
        return Err(delaystab::Error::invalid_input("--samples", "must be at least 1").into());
    }
    if args.samples as u64 > MAX_SAMPLES {
        return Err(delaystab::Error::invalid_input(
            "--samples",
            format!("at most {MAX_SAMPLES} samples, got {}", args.samples),
        )
        .into());
    }
    if !(args.spread.is_finite() && (0.0..1.0).contains(&args.spread)) {
        return Err(delaystab::Error::invalid_input(
            "--spread",
            format!("must be in [0, 1), got {}", args.spread),
        )
        .into());
    }
    if args.threads == Some(0) {
        return Err(delaystab::Error::invalid_input("--threads", "must be at least 1").into());
    }
    let params = args
        .params
        .iter()
        .map(|p| ParamSpread::parse(p))
        .collect::<Result<Vec<_>, _>>()?;
    let lp = crate::cli::load_scenario(&args.scenario, &args.set)?;
    let opts = SweepOptions {
        samples: args.samples,
        spread: args.spread,
        seed: args.seed,
        simulate: !args.no_sim,
        threads: args.threads,
        params,
    };
    let bar = if std::io::stderr().is_terminal() {
        let b = indicatif::ProgressBar::new(args.samples as u64);
        if let Ok(style) = indicatif::ProgressStyle::with_template(
            "{spinner} sweep [{bar:40}] {pos}/{len} samples, {elapsed} (eta {eta})",
        ) {
            b.set_style(style.progress_chars("=> "));
        }
        b
    } else {
        indicatif::ProgressBar::hidden()
    };
    let tick = |_: usize| bar.inc(1);
    let rep = sweep(&lp, &opts, Some(&tick));
    bar.finish_and_clear();
    let rep = rep?;
    if rep.undecided > 0 {
        crate::cli::undecided(args.allow_undecided);
    }
    if args.json {
        return Ok(serde_json::to_string_pretty(&rep)? + "\n");
    }
    text(&rep, !args.params.is_empty())
}

fn quant(o: &mut String, name: &str, q: &Quantiles) -> std::fmt::Result {
    writeln!(
        o,
        "{name}: min {:.6}, p5 {:.6}, median {:.6}, p95 {:.6}, max {:.6}, mean {:.6}",
        q.min, q.p5, q.p50, q.p95, q.max, q.mean
    )?;
    if q.relative_error > 0.0 {
        writeln!(
            o,
            "  ({} values: quantiles from log bins, within {:.3} % of |value|; min, max, mean exact)",
            q.count,
            100.0 * q.relative_error
        )?;
    }
    Ok(())
}

fn text(r: &SweepReport, custom: bool) -> Result<String> {
    let mut o = String::new();
    if r.undecided > 0 {
        writeln!(
            o,
            "warning: {} of {} samples undecided ({:.2} %): the stable fraction is not known \
             better than [{:.2} %, {:.2} %]",
            r.undecided,
            r.samples,
            100.0 * r.fraction_undecided,
            100.0 * r.fraction_stable,
            100.0 * (r.fraction_stable + r.fraction_undecided)
        )?;
    }
    if custom {
        writeln!(
            o,
            "Monte Carlo sweep: {} samples, seed {}",
            r.samples, r.seed
        )?;
        let names: Vec<String> = r
            .parameters
            .iter()
            .map(|p| {
                let law = match p.distribution {
                    Distribution::Uniform { lo, hi } => format!("uniform on [{lo}, {hi}]"),
                    Distribution::Normal { mean, sd } => format!("normal({mean}, sd {sd})"),
                };
                format!("{} (nominal {}) ~ {law}", p.name, p.nominal)
            })
            .collect();
        writeln!(o, "varied parameters: {}", names.join("; "))?;
    } else {
        writeln!(
            o,
            "Monte Carlo sweep: {} samples, spread ±{} %, seed {}",
            r.samples,
            r.spread * 100.0,
            r.seed
        )?;
        let names: Vec<String> = r
            .parameters
            .iter()
            .map(|p| format!("{} = {}", p.name, p.nominal))
            .collect();
        writeln!(o, "uncertain parameters: {}", names.join(", "))?;
    }
    writeln!(
        o,
        "nominal spectral abscissa: {:.6}",
        r.nominal_spectral_abscissa
    )?;
    writeln!(
        o,
        "stable: {} / {} ({:.2} %), unstable: {} ({:.2} %), undecided: {} ({:.2} %)",
        r.stable,
        r.samples,
        100.0 * r.fraction_stable,
        r.unstable,
        100.0 * r.fraction_unstable,
        r.undecided,
        100.0 * r.fraction_undecided
    )?;
    for u in &r.undecided_reasons {
        let ix: Vec<String> = u.indices.iter().map(|i| i.to_string()).collect();
        let more = if u.count as usize > u.indices.len() {
            ", …"
        } else {
            ""
        };
        writeln!(
            o,
            "  undecided ({}): {} (samples {}{more}); e.g. sample {}: {}",
            u.count,
            u.reason,
            ix.join(", "),
            u.indices.first().copied().unwrap_or_default(),
            u.example
        )?;
    }
    let q = if r.undecided > 0 {
        "spectral abscissa (decided samples)"
    } else {
        "spectral abscissa"
    };
    quant(&mut o, q, &r.spectral_abscissa)?;
    match &r.settling_time {
        Some(q) => quant(&mut o, "settling time (2 %)", q)?,
        None => writeln!(o, "settling time (2 %): none")?,
    }
    if r.unsettled > 0 {
        writeln!(o, "stable but not settled by t_end: {}", r.unsettled)?;
    }
    let w: Vec<String> = r
        .worst_case
        .parameters
        .iter()
        .map(|p| format!("{} = {:.6} (×{:.4})", p.name, p.value, p.factor))
        .collect();
    writeln!(
        o,
        "worst case (sample {}, σ = {:.6}): {}",
        r.worst_case.index,
        r.worst_case.spectral_abscissa,
        w.join(", ")
    )?;
    Ok(o)
}
