//! `delaystab locus`: the root locus in k of the delayed loop, as text, JSON and a figure.

use anyhow::Result;
use clap::Args;
use delaystab::stability::locus::{LocusOptions, root_locus};
use std::fmt::Write;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct LocusArgs {
    #[command(flatten)]
    pub plant: crate::cli::PlantArg,
    /// Lowest gain (default: 0, or 1.5 × the stabilising set's lowest end when negative).
    #[arg(long, allow_hyphen_values = true)]
    pub k_min: Option<f64>,
    /// Highest gain (default: 1.5 × the stabilising set's largest finite end, or × the
    /// smallest crossing gain when no gain stabilises).
    #[arg(long, allow_hyphen_values = true)]
    pub k_max: Option<f64>,
    /// Number of equally spaced gains (the exact crossing gains are added).
    #[arg(long, default_value_t = 200)]
    pub points: usize,
    /// Rightmost roots traced per gain.
    #[arg(long, default_value_t = 6)]
    pub count: usize,
    /// The loop's structure: k times a PID (--kp/--ki/--kd [--filter]) or any C(s)
    /// (--controller); default a static gain. The locus varies the factor k on the loop.
    #[command(flatten)]
    pub controller: crate::loop_args::LoopArgs,
    /// Print one JSON object instead of the summary.
    #[arg(long)]
    pub json: bool,
    /// Draw the locus (.svg, or .png for PNG).
    #[arg(long, value_name = "FILE.svg")]
    pub out: Option<PathBuf>,
}

pub fn run(a: &LocusArgs) -> Result<String> {
    let g = a.plant.plant()?;
    if a.controller.gain.is_some() {
        anyhow::bail!(delaystab::Error::invalid_input(
            "--gain",
            "the locus varies the gain (use --k-min/--k-max); --kp/--ki/--kd or --controller set \
             the loop's structure"
        ));
    }
    let (fb, lt) = a.controller.loop_transfer(&g, Some(1.0))?;
    let p = lt.plant;
    if let Some(o) = &a.out {
        crate::paths::check_output("--out", o, &crate::paths::FIGURE_EXTS)?;
    }
    let (k_min, k_max) = match (a.k_min, a.k_max) {
        (Some(lo), Some(hi)) => (lo, hi),
        (lo, hi) => {
            // Default: 1.5 × the stabilising set's largest finite end (or the smallest crossing
            // gain when nothing stabilises), from 0 unless the set has negative ends.
            let set = delaystab::stability::gains::stabilizing_gains(&p)?;
            let ends: Vec<f64> = set
                .intervals
                .iter()
                .flat_map(|i| [i.lo, i.hi])
                .flatten()
                .collect();
            let scale = if ends.is_empty() {
                set.crossings
                    .iter()
                    .map(|c| c.gain.abs())
                    .filter(|g| *g > 0.0)
                    .fold(f64::INFINITY, f64::min)
            } else {
                ends.iter().fold(0.0f64, |m, e| m.max(e.abs()))
            };
            let scale = if scale.is_finite() && scale > 0.0 {
                scale
            } else {
                1.0
            };
            let neg = ends.iter().copied().fold(0.0f64, f64::min);
            (lo.unwrap_or(1.5 * neg), hi.unwrap_or(1.5 * scale))
        }
    };
    let opts = LocusOptions {
        k_min,
        k_max,
        points: a.points,
        count: a.count,
    };
    let l = root_locus(&p, &opts)?;
    if let Some(o) = &a.out {
        delaystab::plot::locus_plot(
            &l,
            &format!("Root locus of D(s) + k·N(s)e^(−τs), k from {k_min:.4} to {k_max:.4}"),
            o,
        )?;
    }
    let mut out = String::new();
    if a.json {
        let text = serde_json::to_string_pretty(&l)?;
        writeln!(out, "{}", crate::loop_args::with_controller(text, &fb)?)?;
        return Ok(out);
    }
    if matches!(fb, delaystab::design::feedback::Feedback::Gain(_)) {
        writeln!(
            out,
            "Root locus of D(s) + k·N(s)e^(−τs), plant {p}: {} gains from {k_min:.6} to {k_max:.6}, {} branches",
            l.samples.len(),
            l.branches.len()
        )?;
    } else {
        writeln!(
            out,
            "Root locus of D_c(s)D(s) + k·N_c(s)N(s)e^(−τs), k times {}, plant {g}: {} gains from {k_min:.6} to {k_max:.6}, {} branches",
            crate::loop_args::describe(&fb).trim_start_matches("the "),
            l.samples.len(),
            l.branches.len()
        )?;
    }
    let fmt_end = |x: f64| {
        if x.is_finite() {
            format!("{x:.6}")
        } else if x > 0.0 {
            "+∞".into()
        } else {
            "−∞".into()
        }
    };
    if l.stabilizing_gains.is_empty() {
        writeln!(out, "  no gain stabilises the loop")?;
    }
    for r in &l.stabilizing_gains {
        writeln!(
            out,
            "  stable for {} < k < {}",
            fmt_end(r.lo),
            fmt_end(r.hi)
        )?;
    }
    for c in &l.crossings {
        writeln!(
            out,
            "  crossing at k = {:.9}: roots at ±{:.6}j, {:+} RHP roots as k increases{}",
            c.k,
            c.omega,
            c.rhp_change,
            if c.boundary {
                " (end of a stabilising interval)"
            } else {
                ""
            }
        )?;
    }
    if let Some(o) = &a.out {
        writeln!(out, "wrote {}", o.display())?;
    }
    Ok(out)
}
