//! `delaystab bode`: magnitude and continuous phase of k·G(jω)e^(−jωτ), as text, JSON, CSV and
//! a figure.

use anyhow::Result;
use clap::Args;
use delaystab::freq::bode::{bode, default_band};
use std::fmt::Write;
use std::path::PathBuf;

use crate::paths::{FIGURE_EXTS, check_output, write_file};

#[derive(Args, Debug)]
pub struct BodeArgs {
    #[command(flatten)]
    pub plant: crate::cli::PlantArg,
    /// The loop's controller: --gain K (default 1: L = G(s)e^(−τs)), a PID or any C(s).
    #[command(flatten)]
    pub controller: crate::loop_args::LoopArgs,
    /// Lowest frequency (default: 10⁻² × the smallest pole/zero modulus or 1/τ).
    #[arg(long, allow_hyphen_values = true)]
    pub w_min: Option<f64>,
    /// Highest frequency (default: 10² × the largest pole/zero modulus or 1/τ).
    #[arg(long, allow_hyphen_values = true)]
    pub w_max: Option<f64>,
    /// Number of log-spaced frequencies.
    #[arg(long, default_value_t = 400)]
    pub points: usize,
    /// Write the samples to this CSV file (omega,magnitude,magnitude_db,phase_deg,re,im).
    #[arg(long, value_name = "FILE.csv")]
    pub csv: Option<PathBuf>,
    /// Print one JSON object instead of the summary.
    #[arg(long)]
    pub json: bool,
    /// Draw the Bode diagram (.svg, or .png for PNG).
    #[arg(long, value_name = "FILE.svg")]
    pub out: Option<PathBuf>,
}

pub fn run(a: &BodeArgs) -> Result<String> {
    let p = a.plant.plant()?;
    if let Some(c) = &a.csv {
        check_output("--csv", c, &["csv"])?;
    }
    if let Some(o) = &a.out {
        check_output("--out", o, &FIGURE_EXTS)?;
    }
    let (fb, lt) = a.controller.loop_transfer(&p, Some(1.0))?;
    let (lo, hi) = default_band(&lt.plant)?;
    let (w_min, w_max) = (a.w_min.unwrap_or(lo), a.w_max.unwrap_or(hi));
    let b = bode(&lt.plant, lt.gain, w_min, w_max, a.points)?;
    let what = crate::loop_args::describe(&fb);
    if let Some(c) = &a.csv {
        write_file("--csv", c, &b.csv())?;
    }
    if let Some(o) = &a.out {
        let fig = delaystab::plot::BodeFigure::new(
            match fb {
                delaystab::design::feedback::Feedback::Gain(k) => format!(
                    "Bode diagram of k·G(jω)e^(−jωτ), k = {k}, τ = {}",
                    p.delay()
                ),
                _ => format!(
                    "Bode diagram of C(jω)G(jω)e^(−jωτ), {what}, τ = {}",
                    p.delay()
                ),
            },
            &b,
        );
        delaystab::plot::bode_plot(&fig, o)?;
    }
    let mut out = String::new();
    if a.json {
        let text = serde_json::to_string_pretty(&b)?;
        writeln!(out, "{}", crate::loop_args::with_controller(text, &fb)?)?;
        return Ok(out);
    }
    match fb {
        delaystab::design::feedback::Feedback::Gain(k) => writeln!(
            out,
            "Bode data of L(jω) = k·G(jω)e^(−jωτ), k = {k}, plant {p}: {} frequencies from {w_min:.4e} to {w_max:.4e}",
            b.points.len()
        )?,
        _ => writeln!(
            out,
            "Bode data of L(jω) = C(jω)G(jω)e^(−jωτ), {what}, plant {p}: {} frequencies from {w_min:.4e} to {w_max:.4e}",
            b.points.len()
        )?,
    }
    writeln!(out, "  {:>14} {:>14} {:>14}", "ω", "|L| [dB]", "arg L [°]")?;
    let step = (b.points.len() / 12).max(1);
    for (i, pt) in b.points.iter().enumerate() {
        if i % step == 0 || i + 1 == b.points.len() {
            writeln!(
                out,
                "  {:>14.6e} {:>14.4} {:>14.4}",
                pt.omega, pt.magnitude_db, pt.phase_deg
            )?;
        }
    }
    writeln!(
        out,
        "  (phase continuous, the delay's −ωτ included; --csv/--json for every point)"
    )?;
    if let Some(c) = &a.csv {
        writeln!(out, "wrote {} rows to {}", b.points.len(), c.display())?;
    }
    if let Some(o) = &a.out {
        writeln!(out, "wrote {}", o.display())?;
    }
    Ok(out)
}
