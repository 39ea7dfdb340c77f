//! `delaystab bode`: magnitude and continuous phase of k·G(jω)e^(−jωτ), as text, JSON, CSV and
//! a figure.

use anyhow::Result;
use clap::Args;
use delaystab::freq::bode::{bode, default_band};
use std::fmt::Write;
use std::path::{Path, PathBuf};

#[derive(Args, Debug)]
pub struct BodeArgs {
    #[command(flatten)]
    pub plant: crate::cli::PlantArg,
    /// Static gain k of the loop L = k·G(s)e^(−τs).
    #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
    pub gain: f64,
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

/// Refuses an output file whose folder does not exist or whose extension is not one of `exts`.
pub fn check_output(flag: &str, path: &Path, exts: &[&str]) -> Result<()> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    if !ext.as_deref().is_some_and(|e| exts.contains(&e)) {
        return Err(delaystab::Error::invalid(
            flag,
            format!(
                "{}: the file name must end in {}",
                path.display(),
                exts.iter()
                    .map(|e| format!(".{e}"))
                    .collect::<Vec<_>>()
                    .join(" or ")
            ),
        )
        .into());
    }
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty())
        && !dir.is_dir()
    {
        return Err(delaystab::Error::invalid(
            flag,
            format!(
                "{}: the folder {} does not exist",
                path.display(),
                dir.display()
            ),
        )
        .into());
    }
    Ok(())
}

/// Writes `text` to `path`, naming `flag` in the error.
pub fn write_file(flag: &str, path: &Path, text: &str) -> Result<()> {
    std::fs::write(path, text).map_err(|e| {
        delaystab::Error::invalid(flag, format!("cannot write {}: {e}", path.display()))
    })?;
    Ok(())
}

pub fn run(a: &BodeArgs) -> Result<String> {
    let p = a.plant.plant()?;
    if let Some(c) = &a.csv {
        check_output("--csv", c, &["csv"])?;
    }
    if let Some(o) = &a.out {
        check_output("--out", o, &["svg", "png"])?;
    }
    let (lo, hi) = default_band(&p)?;
    let (w_min, w_max) = (a.w_min.unwrap_or(lo), a.w_max.unwrap_or(hi));
    let b = bode(&p, a.gain, w_min, w_max, a.points)?;
    if let Some(c) = &a.csv {
        write_file("--csv", c, &b.csv())?;
    }
    if let Some(o) = &a.out {
        let fig = delaystab::plot::BodeFigure::new(
            format!(
                "Bode diagram of k·G(jω)e^(−jωτ), k = {}, τ = {}",
                a.gain,
                p.delay()
            ),
            &b,
        );
        delaystab::plot::bode_plot(&fig, o)?;
    }
    let mut out = String::new();
    if a.json {
        writeln!(out, "{}", serde_json::to_string_pretty(&b)?)?;
        return Ok(out);
    }
    writeln!(
        out,
        "Bode data of L(jω) = k·G(jω)e^(−jωτ), k = {}, plant {p}: {} frequencies from {w_min:.4e} to {w_max:.4e}",
        a.gain,
        b.points.len()
    )?;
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
