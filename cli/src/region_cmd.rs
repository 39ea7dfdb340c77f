//! `delaystab region [--zeta LO:HI:N|X|X1,X2,…] [--wn-over-a …] [--out DIR]`: the exact
//! stabilisability region of eq. (9) over a (ζ, ω_n/a) grid against Lemma 2's
//! `a·τ < 1 − 2ζa/ω_n`. Numerics live in `delaystab::stability::region`;
//! this file parses, draws and prints. Only `delaystab::` paths are used, so the module can
//! also be compiled into the integration tests.

use std::fmt::Write as _;
use std::io::IsTerminal;
use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;
use delaystab::Error;
use delaystab::num::grid::Grid;
use delaystab::plot::region_chart;
use delaystab::report::region_figures::{
    region_csv, region_map_chart, region_set_text, region_theta_chart,
};
use delaystab::stability::region::{MAX_REGION_POINTS, RegionGrid, region_sweep_grid};

/// Exact stabilisability region of α/((s−a)(s²+2ζω_n s+ω_n²))e^(−τs) against Lemma 2.
#[derive(Args, Debug, Clone)]
pub struct RegionArgs {
    /// Damping ratios ζ ≥ 0 as LO:HI:N (N evenly spaced nodes, ends included; N = 1 with
    /// LO = HI), one value, or a comma list (e.g. 0.05,0.1,0.3).
    #[arg(
        long,
        value_name = "LO:HI:N",
        default_value = "0:1.5:61",
        allow_hyphen_values = true
    )]
    pub zeta: String,
    /// Normalised natural frequencies ω_n/a > 0, in the same forms as --zeta.
    #[arg(
        long = "wn-over-a",
        value_name = "LO:HI:N",
        default_value = "1:10:4",
        allow_hyphen_values = true
    )]
    pub wn_over_a: String,
    /// Write DIR/region.csv and DIR/region.svg (and DIR/region_map.svg for a 2-D grid).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Print one JSON object (the grid, its points and the summary) instead of the report.
    #[arg(long)]
    pub json: bool,
    /// Exit with status 0 even when some points are undecided (default: status 3; the report
    /// and its first-line warning are printed either way).
    #[arg(long)]
    pub allow_undecided: bool,
}

/// Runs the sweep, writes the files, and returns the text to print.
///
/// # Errors
/// Bad ranges ([`Error::InvalidParameter`], exit status 2), a numerical failure, or I/O.
pub fn run(args: &RegionArgs) -> Result<String> {
    let z = Grid::parse("--zeta", &args.zeta)?;
    let w = Grid::parse("--wn-over-a", &args.wn_over_a)?;
    if z.lo() < 0.0 {
        return Err(
            Error::invalid_input("--zeta", format!("ζ must be ≥ 0, got {}", z.lo())).into(),
        );
    }
    if w.lo() <= 0.0 {
        return Err(Error::invalid_input(
            "--wn-over-a",
            format!("ω_n/a must be > 0, got {}", w.lo()),
        )
        .into());
    }
    let total = z.len().saturating_mul(w.len());
    if total > MAX_REGION_POINTS {
        return Err(Error::invalid_input(
            "--zeta × --wn-over-a",
            format!(
                "{} × {} = {total} points is above the limit \
                 {MAX_REGION_POINTS}",
                z.len(),
                w.len()
            ),
        )
        .into());
    }
    if let Some(dir) = &args.out {
        crate::paths::output_dir("--out", dir)?;
    }
    let bar = if std::io::stderr().is_terminal() {
        indicatif::ProgressBar::new(total as u64)
    } else {
        indicatif::ProgressBar::hidden()
    };
    let grid = region_sweep_grid(&z, &w, &|d, _| bar.set_position(d as u64))?;
    bar.finish_and_clear();
    if !grid.undecided.is_empty() {
        crate::cli::undecided(args.allow_undecided);
    }
    let mut out = if args.json {
        format!("{}\n", serde_json::to_string_pretty(&grid)?)
    } else {
        report(&grid)?
    };
    if let Some(dir) = &args.out {
        let csv = dir.join("region.csv");
        std::fs::write(&csv, region_csv(&grid))
            .map_err(|e| Error::io(&csv, e))
            .with_context(|| format!("writing {}", csv.display()))?;
        let svg = dir.join("region.svg");
        region_chart(&region_theta_chart(&grid)?, &svg)?;
        let mut wrote = vec![csv, svg];
        if grid.zeta.len() >= 2 && grid.w.len() >= 2 {
            let map = dir.join("region_map.svg");
            region_chart(&region_map_chart(&grid)?, &map)?;
            wrote.push(map);
        }
        for f in &wrote {
            if args.json {
                eprintln!("wrote {}", f.display());
            } else {
                writeln!(out, "wrote {}", f.display())?;
            }
        }
    }
    Ok(out)
}

fn opt(x: Option<f64>) -> String {
    x.map_or_else(|| "none".into(), |v| format!("{v:.6}"))
}

/// The printed summary (and a per-point table for small grids).
fn report(g: &RegionGrid) -> Result<String> {
    let s = g.summary();
    let mut o = String::new();
    if s.undecided > 0 {
        writeln!(
            o,
            "warning: {} of {} points undecided ({:.2} %): their limits are not known and the \
             counts below are over the {} decided points",
            s.undecided,
            s.points,
            100.0 * s.undecided as f64 / s.points as f64,
            s.points - s.undecided
        )?;
    }
    let per_core = s.points as f64 / (g.seconds * g.threads as f64).max(1e-12);
    writeln!(
        o,
        "exact stabilisability region of α/((s−a)(s²+2ζω_n s+ω_n²))e^(−τs), θ = a·τ, w = ω_n/a"
    )?;
    writeln!(
        o,
        "  {} ζ × {} w = {} plants in {:.3} s on {} threads ({:.0} plants/s/core)",
        g.zeta.len(),
        g.w.len(),
        s.points,
        g.seconds,
        g.threads,
        per_core
    )?;
    writeln!(
        o,
        "Lemma 2 (stabilisable iff θ < 1 − 2ζ/w) against the exact set:"
    )?;
    writeln!(
        o,
        "  sup of the set agrees (1e-12):        {} of {}",
        s.sup_agrees, s.points
    )?;
    let ext = |e: Option<delaystab::stability::region::Extreme>| {
        e.map_or_else(
            || "—".to_string(),
            |e| format!("{:+.6} at ζ = {:.4}, w = {:.4}", e.difference, e.zeta, e.w),
        )
    };
    writeln!(
        o,
        "  paper optimistic (claims larger θ):   {} (max {})",
        s.optimistic,
        ext(s.max_optimistic)
    )?;
    writeln!(
        o,
        "  paper conservative (exact θ larger):  {} (max {})",
        s.conservative,
        ext(s.max_conservative)
    )?;
    writeln!(
        o,
        "  paper claims some θ, none stabilises: {}",
        s.paper_claims_but_never
    )?;
    writeln!(
        o,
        "  exact set not an interval [0, θ*):    {}",
        s.not_interval_from_zero
    )?;
    writeln!(
        o,
        "  θ measure where they disagree:        {} points (max {})",
        s.any_disagreement,
        ext(s.max_disagreement)
    )?;
    let mech: Vec<String> = s
        .by_mechanism
        .iter()
        .filter(|(_, n)| *n > 0)
        .map(|(m, n)| format!("{} {n}", m.name()))
        .collect();
    writeln!(o, "  mechanism at the limit: {}", mech.join(", "))?;
    for u in g.undecided.iter().take(12) {
        writeln!(
            o,
            "  undecided ({}): ζ = {}, w = {}: {}",
            u.reason, u.zeta, u.w, u.error
        )?;
    }
    if g.undecided.len() > 12 {
        writeln!(o, "  … {} more undecided points", g.undecided.len() - 12)?;
    }
    if g.points.len() <= 24 {
        writeln!(
            o,
            "{:>8} {:>9} {:>12} {:>12} {:>10}  {:<20} set",
            "zeta", "wn/a", "theta_exact", "theta_paper", "diff", "mechanism"
        )?;
        for p in &g.points {
            writeln!(
                o,
                "{:>8.4} {:>9.4} {:>12} {:>12.6} {:>+10.6}  {:<20} {}",
                p.zeta,
                p.w,
                opt(p.theta_exact),
                p.theta_paper,
                p.difference,
                p.mechanism.name(),
                region_set_text(p, ", ")
            )?;
        }
    }
    Ok(o)
}
