//! `delaystab region [--zeta LO:HI:N] [--wn-over-a LO:HI:N] [--out DIR]`: the exact
//! stabilisability region of eq. (9) over a (ζ, ω_n/a) grid against Lemma 2's
//! `a·τ < 1 − 2ζa/ω_n` (issue 5, item 1). Numerics live in `delaystab::stability::region`;
//! this file parses, draws and prints. Only `delaystab::` paths are used, so the module can
//! also be compiled into the integration tests.

use std::fmt::Write as _;
use std::io::IsTerminal;
use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;
use delaystab::Error;
use delaystab::plot::{Annotation, Raster, RegionChart, Rgb, Style, region_chart};
use delaystab::stability::region::{RegionGrid, RegionPoint, region_sweep};

/// Exact stabilisability region of α/((s−a)(s²+2ζω_n s+ω_n²))e^(−τs) against Lemma 2.
#[derive(Args, Debug, Clone)]
pub struct RegionArgs {
    /// Damping ratios ζ ≥ 0 as LO:HI:N (N evenly spaced nodes, ends included) or one value.
    #[arg(long, value_name = "LO:HI:N", default_value = "0:1.5:61")]
    pub zeta: String,
    /// Normalised natural frequencies ω_n/a > 0 as LO:HI:N or one value.
    #[arg(long = "wn-over-a", value_name = "LO:HI:N", default_value = "1:10:4")]
    pub wn_over_a: String,
    /// Write DIR/region.csv and DIR/region.svg (and DIR/region_map.svg for a 2-D grid).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

/// A parsed `LO:HI:N` range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridSpec {
    /// Lower end.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
    /// Number of nodes.
    pub n: usize,
}

/// Parses `LO:HI:N` (LO < HI, N ≥ 1) or a single value `X` (= `X:X:1`).
///
/// # Errors
/// [`Error::InvalidParameter`] naming `flag` for anything else.
pub fn parse_grid(flag: &str, s: &str) -> Result<GridSpec, Error> {
    let bad = |why: String| Error::invalid(flag, why);
    let num = |t: &str| -> Result<f64, Error> {
        let x: f64 = t
            .trim()
            .parse()
            .map_err(|_| bad(format!("`{t}` is not a number (expected LO:HI:N)")))?;
        if x.is_finite() {
            Ok(x)
        } else {
            Err(bad(format!("`{t}` is not finite")))
        }
    };
    let parts: Vec<&str> = s.split(':').collect();
    match parts.as_slice() {
        [x] => {
            let x = num(x)?;
            Ok(GridSpec { lo: x, hi: x, n: 1 })
        }
        [lo, hi, n] => {
            let (lo, hi) = (num(lo)?, num(hi)?);
            let n: usize = n
                .trim()
                .parse()
                .map_err(|_| bad(format!("N = `{n}` must be an integer ≥ 1")))?;
            if n == 0 {
                return Err(bad("N must be ≥ 1".into()));
            }
            if lo >= hi {
                return Err(bad(format!("needs LO < HI, got {lo}:{hi}")));
            }
            Ok(GridSpec { lo, hi, n })
        }
        _ => Err(bad(format!("`{s}`: expected LO:HI:N or a single value"))),
    }
}

/// Runs the sweep, writes the files, and returns the text to print.
///
/// # Errors
/// Bad ranges ([`Error::InvalidParameter`], exit status 2), a numerical failure, or I/O.
pub fn run(args: &RegionArgs) -> Result<String> {
    let z = parse_grid("--zeta", &args.zeta)?;
    let w = parse_grid("--wn-over-a", &args.wn_over_a)?;
    if z.lo < 0.0 {
        return Err(Error::invalid("--zeta", format!("ζ must be ≥ 0, got {}", z.lo)).into());
    }
    if w.lo <= 0.0 {
        return Err(
            Error::invalid("--wn-over-a", format!("ω_n/a must be > 0, got {}", w.lo)).into(),
        );
    }
    let total = z.n * w.n;
    let bar = if std::io::stderr().is_terminal() {
        indicatif::ProgressBar::new(total as u64)
    } else {
        indicatif::ProgressBar::hidden()
    };
    let grid = region_sweep(z.lo..=z.hi, w.lo..=w.hi, z.n, w.n, &|d, _| {
        bar.set_position(d as u64)
    })?;
    bar.finish_and_clear();
    let mut out = report(&grid)?;
    if let Some(dir) = &args.out {
        std::fs::create_dir_all(dir)
            .map_err(Error::from)
            .with_context(|| format!("creating {}", dir.display()))?;
        let csv = dir.join("region.csv");
        std::fs::write(&csv, csv_text(&grid))
            .map_err(Error::from)
            .with_context(|| format!("writing {}", csv.display()))?;
        let svg = dir.join("region.svg");
        region_chart(&theta_chart(&grid)?, &svg)?;
        writeln!(out, "wrote {}", csv.display())?;
        writeln!(out, "wrote {}", svg.display())?;
        if grid.zeta.len() >= 2 && grid.w.len() >= 2 {
            let map = dir.join("region_map.svg");
            region_chart(&map_chart(&grid)?, &map)?;
            writeln!(out, "wrote {}", map.display())?;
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
                set_text(p, ", ")
            )?;
        }
    }
    Ok(o)
}

fn set_text(p: &RegionPoint, sep: &str) -> String {
    if p.set.is_empty() {
        return "empty".into();
    }
    p.set
        .iter()
        .map(|i| format!("[{:.6} {:.6})", i.lo, i.hi))
        .collect::<Vec<_>>()
        .join(sep)
}

/// `region.csv`: the contract columns, then details.
fn csv_text(g: &RegionGrid) -> String {
    let mut s = String::from(
        "zeta,wn_over_a,theta_exact,theta_paper,difference,mechanism,omega_at_limit,disagreement,set\n",
    );
    for p in &g.points {
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{}",
            p.zeta,
            p.w,
            p.theta_exact.map_or(String::new(), |v| v.to_string()),
            p.theta_paper,
            p.difference,
            p.mechanism.name(),
            p.omega_at_limit.map_or(String::new(), |v| v.to_string()),
            p.disagreement,
            set_text(p, " ")
        );
    }
    s
}

/// Indices of at most four w nodes, evenly spread.
fn shown_w(n: usize) -> Vec<usize> {
    if n <= 4 {
        (0..n).collect()
    } else {
        let mut v: Vec<usize> = (0..4).map(|i| i * (n - 1) / 3).collect();
        v.dedup();
        v
    }
}

/// Half-cell-widened range of nodes (rasters are sampled at cell centres).
fn cell_range(nodes: &[f64]) -> (f64, f64) {
    let (lo, hi) = (nodes[0], nodes[nodes.len() - 1]);
    if nodes.len() < 2 {
        return (lo - 0.5, hi + 0.5);
    }
    let h = 0.5 * (hi - lo) / (nodes.len() - 1) as f64;
    (lo - h, hi + h)
}

/// The (ζ, θ) chart: exact sup θ*(ζ) and Lemma 2's line for up to four w, the θ where the
/// paper claims stabilisability but no gain stabilises shaded red, the reverse green.
fn theta_chart(g: &RegionGrid) -> Result<RegionChart> {
    let nz = g.zeta.len();
    let ws = shown_w(g.w.len());
    let mut exact = Vec::new();
    let mut paper = Vec::new();
    let mut notes = Vec::new();
    for (c, &iw) in ws.iter().enumerate() {
        let pts: Vec<&RegionPoint> = (0..nz).filter_map(|iz| g.point(iz, iw)).collect();
        exact.push(
            pts.iter()
                .map(|p| (p.zeta, p.theta_exact.unwrap_or(f64::NAN)))
                .collect::<Vec<_>>(),
        );
        paper.push(
            pts.iter()
                .map(|p| (p.zeta, p.theta_paper.max(0.0)))
                .collect::<Vec<_>>(),
        );
        let w = g.w[iw];
        let z0 = g.zeta[0];
        notes.push(
            Annotation::text(
                (z0, (1.0 - 2.0 * z0 / w).clamp(0.03, 0.97) - 0.03 * c as f64),
                format!("w = {w:.3}"),
            )
            .styled(Style::line().color(Rgb::palette(c + 2))),
        );
    }
    let (ny, xr) = (120usize, cell_range(&g.zeta));
    let mut opt_cells = vec![false; nz * ny];
    let mut cons_cells = vec![false; nz * ny];
    for j in 0..ny {
        let th = (j as f64 + 0.5) / ny as f64;
        for iz in 0..nz {
            for &iw in &ws {
                if let Some(p) = g.point(iz, iw) {
                    let exact_in = p.set.iter().any(|i| th > i.lo && th < i.hi);
                    let paper_in = th < p.theta_paper;
                    opt_cells[j * nz + iz] |= paper_in && !exact_in;
                    cons_cells[j * nz + iz] |= exact_in && !paper_in;
                }
            }
        }
    }
    let mut shaded = Vec::new();
    if opt_cells.iter().any(|&c| c) {
        shaded.push(
            Raster::new(
                "paper claims stabilisable, no gain stabilises",
                xr,
                (0.0, 1.0),
                nz,
                ny,
                opt_cells,
            )?
            .color(Rgb::RED),
        );
    }
    if cons_cells.iter().any(|&c| c) {
        shaded.push(
            Raster::new(
                "stabilisable, paper says not",
                xr,
                (0.0, 1.0),
                nz,
                ny,
                cons_cells,
            )?
            .color(Rgb(44, 160, 44)),
        );
    }
    Ok(RegionChart {
        title: "Largest stabilisable a·τ: exact vs Lemma 2".into(),
        x_label: "ζ".into(),
        y_label: "a·τ".into(),
        exact,
        exact_label: "exact sup a·τ (D-subdivision)".into(),
        paper,
        paper_label: "Lemma 2: 1 − 2ζa/ω_n".into(),
        shaded,
        annotations: notes,
        x_range: Some(xr),
        y_range: Some((0.0, 1.0)),
        ..RegionChart::default()
    })
}

/// The (ζ, w) map: cells where the paper's θ set differs from the exact one, darker where no
/// θ is stabilisable although the paper claims some; the paper's existence line w = 2ζ.
fn map_chart(g: &RegionGrid) -> Result<RegionChart> {
    let (nz, nw) = (g.zeta.len(), g.w.len());
    let xr = cell_range(&g.zeta);
    let yr = cell_range(&g.w);
    let differs: Vec<bool> = g.points.iter().map(|p| p.disagreement > 1e-9).collect();
    let never: Vec<bool> = g
        .points
        .iter()
        .map(|p| p.theta_exact.is_none() && p.theta_paper > 0.0)
        .collect();
    let sup_low: Vec<bool> = g.points.iter().map(|p| p.difference > 1e-9).collect();
    let mut shaded = vec![
        Raster::new("θ sets differ", xr, yr, nz, nw, differs)?.color(Rgb(255, 127, 14)),
        Raster::new("paper claims θ, none stabilisable", xr, yr, nz, nw, never)?.color(Rgb::RED),
    ];
    if sup_low.iter().any(|&c| c) {
        let mut r = Raster::new("exact sup below paper's", xr, yr, nz, nw, sup_low)?
            .color(Rgb(148, 103, 189));
        r.lighten = 0.3;
        shaded.push(r);
    }
    let line: Vec<(f64, f64)> = g.zeta.iter().map(|&z| (z, 2.0 * z)).collect();
    let routh: Vec<(f64, f64)> = g
        .zeta
        .iter()
        .filter(|&&z| z > 0.0)
        .map(|&z| (z, 0.5 / z))
        .collect();
    Ok(RegionChart {
        title: "Where Lemma 2 is wrong".into(),
        x_label: "ζ".into(),
        y_label: "ω_n/a".into(),
        exact: vec![routh],
        exact_label: "2ζω_n = a (θ = 0 stabilisable only above)".into(),
        paper: vec![line],
        paper_label: "Lemma 2: ω_n = 2ζa (paper: stabilisable above)".into(),
        shaded,
        x_range: Some(xr),
        y_range: Some(yr),
        ..RegionChart::default()
    })
}
