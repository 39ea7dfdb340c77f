//! `delaystab robust SCENARIO.toml [--tau-max T] [--points N] [--factor-range LO:HI]
//! [--out DIR] [--json]`: the exact stable sets of the true delay and of factors on the plant's
//! unstable pole and gain, with the controller (and the predictor's model and τ̂) fixed
//! (`delaystab::analysis::robust`). Writes `robust_{delay,pole,gain}.svg` (spectral abscissa
//! against the mismatch, boundaries marked) and `robust.csv` into DIR.

use std::fmt::Write;
use std::path::{Path, PathBuf};

use anyhow::Result;
use clap::Args;
use delaystab::analysis::robust::{
    Mismatch, ParameterRobustness, RobustOptions, RobustnessReport, parameter_robustness,
    robustness,
};
use delaystab::analysis::sweep::{Distribution, ParamSpread, ParameterFamily};
use delaystab::plot::chart;
use delaystab::report::figures::{robustness_chart, robustness_csv};

/// Arguments of `delaystab robust`.
#[derive(Args, Debug, Clone)]
pub struct RobustArgs {
    /// The scenario (TOML); its controller is the design under test.
    #[arg(value_name = "SCENARIO.toml")]
    pub scenario: PathBuf,
    /// Override a scenario key before it is read, KEY=VALUE (repeatable), e.g.
    /// --set simulation.t_end=60 --set controller.poles=[-1,-2,-3]; keys: docs/scenario.md.
    #[arg(long = "set", value_name = "KEY=VALUE", allow_hyphen_values = true)]
    pub set: Vec<String>,
    /// Largest true delay searched (default: the delay beyond which instability is proven).
    #[arg(long, allow_hyphen_values = true)]
    pub tau_max: Option<f64>,
    /// Grid points per parameter.
    #[arg(long, default_value_t = 401)]
    pub points: usize,
    /// Range of the pole and gain factors, LO:HI with 0 < LO < HI.
    #[arg(
        long,
        value_name = "LO:HI",
        default_value = "0.05:3",
        allow_hyphen_values = true
    )]
    pub factor_range: String,
    /// Also compute the exact stable intervals of a named parameter over the support of a
    /// law (repeatable; `sweep --param`'s syntax): uniform:LO:HI and uniform±P% search that
    /// interval, normal laws MEAN ± 4 SD. NAME is plant.<p> or controller.gain,
    /// controller.model_delay, controller.pid.kp/ki/kd (see `sweep --help`).
    /// Example: --param controller.gain=uniform:300:900
    #[arg(long = "param", value_name = "NAME=DIST")]
    pub params: Vec<String>,
    /// Write the SVG charts robust_{delay,pole,gain}.svg and robust.csv into this folder
    /// (nothing is written without it).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Print JSON instead of the text report.
    #[arg(long)]
    pub json: bool,
    /// Exit with status 0 even when some grid points are undecided (default: status 3; the
    /// report and its first-line warning are printed either way).
    #[arg(long)]
    pub allow_undecided: bool,
}

/// Runs the analysis, writes the charts and the CSV, and returns the text to print.
///
/// # Errors
/// Bad arguments ([`delaystab::Error::InvalidParameter`], exit status 2), scenario errors,
/// numerical failures and I/O errors.
pub fn run(args: &RobustArgs) -> Result<String> {
    let opts = options(args)?;
    if let Some(dir) = &args.out {
        crate::paths::output_dir("--out", dir)?;
    }
    let specs = args
        .params
        .iter()
        .map(|p| ParamSpread::parse(p))
        .collect::<Result<Vec<_>, _>>()?;
    let lp = crate::cli::load_scenario(&args.scenario, &args.set)?;
    let mut rep = robustness(&lp, &opts)?;
    for s in &specs {
        let nominal = ParameterFamily::new(&lp, &s.name)?.nominal();
        let range = match s.spread.law(nominal) {
            Distribution::Uniform { lo, hi } => (lo, hi),
            Distribution::Normal { mean, sd } => (mean - 4.0 * sd, mean + 4.0 * sd),
        };
        rep.parameters
            .push(parameter_robustness(&lp, &s.name, range, &opts)?);
    }
    if let Some(dir) = &args.out {
        write_outputs(&rep, dir)?;
    }
    if sections(&rep).iter().any(|p| !p.undecided.is_empty()) {
        crate::cli::undecided(args.allow_undecided);
    }
    if args.json {
        if let Some(dir) = &args.out {
            eprintln!(
                "wrote {}/robust_{{delay,pole,gain}}.svg and robust.csv",
                dir.display()
            );
        }
        return Ok(serde_json::to_string_pretty(&rep)? + "\n");
    }
    text(&rep, args.out.as_deref())
}

fn options(args: &RobustArgs) -> Result<RobustOptions> {
    if let Some(t) = args.tau_max
        && !(t.is_finite() && t > 0.0)
    {
        return Err(
            delaystab::Error::invalid_input("--tau-max", format!("must be > 0, got {t}")).into(),
        );
    }
    let max = delaystab::analysis::robust::MAX_ROBUST_POINTS;
    if !(3..=max).contains(&args.points) {
        return Err(delaystab::Error::invalid_input(
            "--points",
            format!("must be between 3 and {max}, got {}", args.points),
        )
        .into());
    }
    let r = delaystab::num::grid::Interval::parse("--factor-range", &args.factor_range)?;
    if r.lo <= 0.0 {
        return Err(delaystab::Error::invalid_input(
            "--factor-range",
            format!("the factors must be > 0, got LO = {}", r.lo),
        )
        .into());
    }
    let (lo, hi) = (r.lo, r.hi);
    Ok(RobustOptions {
        tau_max: args.tau_max,
        points: args.points,
        factor_range: (lo, hi),
    })
}

fn sections(rep: &RobustnessReport) -> Vec<&ParameterRobustness> {
    let mut v = vec![&rep.delay];
    v.extend(rep.pole.as_ref());
    v.push(&rep.gain);
    v.extend(&rep.parameters);
    v
}

fn symbol(p: &ParameterRobustness) -> &str {
    match p.parameter {
        Mismatch::Delay => "τ",
        Mismatch::Pole => "a/a₀",
        Mismatch::Gain => "α/α₀",
        Mismatch::Parameter => p.name.as_deref().unwrap_or("parameter"),
    }
}

fn file_stem(p: &ParameterRobustness) -> String {
    match p.parameter {
        Mismatch::Parameter => p.name.clone().unwrap_or_default(),
        m => m.name().to_string(),
    }
}

fn write_outputs(rep: &RobustnessReport, dir: &Path) -> Result<()> {
    for p in sections(rep) {
        let file = dir.join(format!("robust_{}.svg", file_stem(p)));
        chart(&robustness_chart(p, rep.tau_hat), &file)?;
    }
    let path = dir.join("robust.csv");
    std::fs::write(&path, robustness_csv(&sections(rep)))
        .map_err(|e| delaystab::Error::io(&path, e))?;
    Ok(())
}

fn text(rep: &RobustnessReport, dir: Option<&Path>) -> Result<String> {
    let mut o = String::new();
    let undecided: usize = sections(rep).iter().map(|p| p.undecided.len()).sum();
    if undecided > 0 {
        writeln!(
            o,
            "warning: {undecided} grid point(s) undecided (listed below): no stable interval \
             is claimed across them"
        )?;
    }
    writeln!(
        o,
        "Robustness of the loop: true delay τ = {}, model delay τ̂ = {}",
        rep.tau, rep.tau_hat
    )?;
    for p in sections(rep) {
        let sym = symbol(p);
        writeln!(
            o,
            "\n{} mismatch ({sym} searched in [{}, {}]):",
            file_stem(p),
            p.range.0,
            p.range.1
        )?;
        if p.intervals.is_empty() {
            writeln!(o, "  unstable on the whole range")?;
        }
        for iv in &p.intervals {
            let lo = match iv.lo_omega {
                Some(w) => format!("{:.12} (ω = {w:.6})", iv.lo),
                None => format!("{} (range start)", iv.lo),
            };
            let hi = match (iv.hi, iv.hi_omega) {
                (Some(h), Some(w)) => format!("{h:.12} (ω = {w:.6})"),
                (Some(h), None) => format!("{h:.12}"),
                _ => "end of range (stable there)".into(),
            };
            writeln!(o, "  stable for {sym} in [{lo}, {hi}]")?;
        }
        if let Some(iv) = p.nominal_interval {
            let n = p.nominal;
            let down = (n - iv.lo) / n * 100.0;
            match iv.hi {
                Some(h) => writeln!(
                    o,
                    "  around the nominal {n}: −{down:.2} % … +{:.2} %",
                    (h - n) / n * 100.0
                )?,
                None => writeln!(o, "  around the nominal {n}: −{down:.2} % … (end of range)")?,
            }
        } else if p.undecided.is_empty() {
            writeln!(o, "  the nominal value {} is not stable", p.nominal)?;
        } else {
            writeln!(
                o,
                "  the nominal value {} is not shown stable (undecided points)",
                p.nominal
            )?;
        }
        for u in &p.undecided {
            writeln!(o, "  undecided at {sym} = {}: {}", u.value, u.error)?;
        }
        if let Some(t) = p.unstable_beyond {
            writeln!(
                o,
                "  unstable for every τ ≥ {t:.4} (a certified bound: an argument-principle count on a circle around the rightmost unstable open-loop pole; delaystab::analysis::robust docs)"
            )?;
        }
    }
    if rep.pole.is_none() {
        writeln!(o, "\npole mismatch: the plant has no real unstable pole")?;
    }
    if let Some(dir) = dir {
        let extra: String = rep
            .parameters
            .iter()
            .map(|p| format!(", robust_{}.svg", file_stem(p)))
            .collect();
        writeln!(
            o,
            "\nwrote {}/robust_{{delay,pole,gain}}.svg{extra} and robust.csv",
            dir.display()
        )?;
    }
    Ok(o)
}
