//! Figure builders: the data behind each figure of the paper (and the ones it leaves out),
//! turned into drawable [`Figure`]s with captions. Library code: nothing is printed, every
//! plant, gain and data set is a parameter, so `delaystab reproduce` and `delaystab plot`
//! call the same functions.
//!
//! | figure | builder | data |
//! |---|---|---|
//! | Fig. 1: Nyquist as β grows | [`beta_family_nyquist`] ([`BetaFamily::fig1`]) | [`crate::freq::nyquist::nyquist_points`], crossings from [`stabilizing_gains`](crate::stability::gains::stabilizing_gains) |
//! | Fig. 4: Nyquist of `k·G(jω)e^(−jωτ)` | [`nyquist_figure`] | the same |
//! | root map | [`root_map_figure`] | [`closed_loop_roots`](crate::stability::roots::closed_loop_roots) |
//! | (τ, k) stability chart | [`stability_chart_figure`] | [`crate::stability::chart`] |
//! | Figs. 5–7: time responses | [`response_figure`] | [`Sample`](crate::sim::run::Sample)s of the scenario runner |
//!
//! A [`Figure`] draws to SVG ([`Figure::svg`]), to a file (`.png` → PNG, else SVG,
//! [`Figure::write`]) and exports its plotted data as CSV ([`Figure::csv`]).
//!
//! ## References
//! - L. A. Márquez-Martínez et al., *Stabilization of third-order systems with possible complex
//!   conjugate poles and time delay*, Figs. 1, 4–7 and Section 4 (see `/work/shared/paper/`
//!   and `ERRATA.md`).
//! - H. Nyquist, *Regeneration theory*, Bell Syst. Tech. J. 11 (1932) 126–147.

mod charts;
mod nyquist;
mod response;
mod root_map;

use crate::error::Param;
use std::path::Path;

use crate::error::{Error, Result};
use crate::lti::Plant;
use crate::plot::{
    ChartSpec, ResponseFigure, Series, chart, chart_svg, time_response, time_response_svg,
};
use crate::report::csv::Table;

pub use charts::{ChartFigureOptions, robustness_chart, robustness_csv, stability_chart_figure};
pub use nyquist::{
    BetaCurve, BetaFamily, BetaFamilyData, BetaMember, NyquistData, beta_family_figure,
    beta_family_nyquist, nyquist_figure,
};
pub use response::{ResponseOptions, ResponseRun, response_figure};
pub use root_map::{RootMapData, root_map_figure};

/// What is drawn: one chart, or stacked time-response panels.
#[derive(Debug, Clone, PartialEq)]
pub enum FigureBody {
    /// A single chart (Nyquist, root map, stability chart, ...).
    Chart(ChartSpec),
    /// Time-response panels on a shared t axis.
    Response(ResponseFigure),
    /// Drawn elsewhere with the plot module (e.g. [`crate::report::pid_section`]): the SVG
    /// text; no PNG and no curve CSV.
    Svg(String),
}

/// A figure with its caption (what it shows and how it was made).
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// The drawing.
    pub body: FigureBody,
    /// One or two sentences for the report, saying which data and parameters are shown.
    pub caption: String,
}

impl Figure {
    /// The figure as an SVG document.
    ///
    /// # Errors
    /// Drawing errors of [`crate::plot`] (invalid ranges).
    pub fn svg(&self) -> Result<String> {
        match &self.body {
            FigureBody::Chart(s) => chart_svg(s),
            FigureBody::Response(r) => time_response_svg(r),
            FigureBody::Svg(s) => Ok(s.clone()),
        }
    }

    /// Writes the figure to `out`: PNG when the name ends in `.png`, SVG otherwise.
    ///
    /// # Errors
    /// Drawing errors; [`Error::Io`] when the file cannot be written.
    pub fn write(&self, out: &Path) -> Result<()> {
        match &self.body {
            FigureBody::Chart(s) => chart(s, out),
            FigureBody::Response(r) => time_response(r, out),
            FigureBody::Svg(s) => {
                if out
                    .extension()
                    .is_some_and(|e| e.eq_ignore_ascii_case("png"))
                {
                    return Err(Error::invalid(
                        Param::FigureFile,
                        "this figure is drawn as SVG only; use a .svg file name",
                    ));
                }
                std::fs::write(out, s).map_err(|e| Error::io(out, e))
            }
        }
    }

    /// The plotted curves as CSV, long format with the header `panel,series,x,y` (one row per
    /// point; rasters and annotations are not included), written by [`crate::report::csv`]
    /// (labels quoted where RFC 4180 needs it).
    pub fn csv(&self) -> String {
        let mut out = Table::new(&["panel", "series", "x", "y"]);
        let mut rows = |panel: &str, series: &[Series]| {
            for (i, s) in series.iter().enumerate() {
                let name = if s.label.is_empty() {
                    format!("series {i}")
                } else {
                    s.label.clone()
                };
                for &(x, y) in &s.points {
                    out.row([
                        panel.to_string(),
                        name.clone(),
                        x.to_string(),
                        y.to_string(),
                    ]);
                }
            }
        };
        match &self.body {
            FigureBody::Chart(s) => rows(&s.title, &s.series),
            FigureBody::Response(r) => {
                for p in &r.panels {
                    rows(&p.y_label, &p.series);
                }
            }
            FigureBody::Svg(_) => {}
        }
        out.into_string()
    }
}

/// `N(s)/D(s)·e^(−τs)` with 6 significant digits, descending powers.
pub fn plant_label(plant: &Plant) -> String {
    let poly = |c: &[f64]| -> String {
        let mut out = String::new();
        for (i, &a) in c.iter().enumerate().rev() {
            if a == 0.0 {
                continue;
            }
            let mag = fmt_g(a.abs());
            let sign = if a < 0.0 {
                "−"
            } else if out.is_empty() {
                ""
            } else {
                "+"
            };
            let term = match (i, mag.as_str()) {
                (0, m) => m.to_string(),
                (1, "1") => "s".to_string(),
                (1, m) => format!("{m}s"),
                (_, "1") => format!("s^{i}"),
                (_, m) => format!("{m}s^{i}"),
            };
            if out.is_empty() {
                out = format!("{sign}{term}");
            } else {
                out = format!("{out} {sign} {term}");
            }
        }
        if out.is_empty() { "0".into() } else { out }
    };
    let (n, d) = (plant.num().coeffs(), plant.den().coeffs());
    let num = poly(n);
    let num = if n.iter().filter(|c| **c != 0.0).count() > 1 {
        format!("({num})")
    } else {
        num
    };
    let delay = if plant.delay() > 0.0 {
        format!("·e^(−{}s)", fmt_g(plant.delay()))
    } else {
        String::new()
    };
    format!("{num}/({}){delay}", poly(d))
}

/// A label with typographic minus signs.
fn minus(s: &str) -> String {
    s.replace('-', "−")
}

/// Compact number for labels: up to 6 significant digits, no trailing zeros.
fn fmt_g(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let d = (6 - 1 - x.abs().log10().floor() as i32).clamp(0, 12) as usize;
    let s = format!("{x:.d$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}
