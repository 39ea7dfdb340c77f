//! Root-locus figures: branches of the rightmost roots in the complex plane as k varies, the
//! exact axis crossings marked.

use std::path::Path;

use super::{Annotation, ChartSpec, LegendPos, Marker, Rgb, Series, Style};
use crate::Result;
use crate::stability::locus::RootLocus;

/// The chart of a root locus: one line per branch, the start (lowest k) of each branch marked
/// ×, the axis crossings marked ● in red and labelled with their gain.
///
/// # Errors
/// Never for data (kept fallible like the other `*_spec` builders).
pub fn locus_spec(locus: &RootLocus, title: &str) -> Result<ChartSpec> {
    let mut spec = ChartSpec::new(title, "Re s", "Im s");
    spec.legend = LegendPos::Best;
    spec.annotations
        .push(Annotation::hline(0.0, "").styled(Style::line().width(1).color(Rgb::GREY)));
    spec.annotations.push(
        Annotation::vline(0.0, "imaginary axis").styled(Style::line().width(2).color(Rgb::BLACK)),
    );
    let blue = Rgb::palette(0);
    for (i, b) in locus.branches.iter().enumerate() {
        let pts: Vec<(f64, f64)> = b.roots.iter().map(|r| (r.0.re, r.0.im)).collect();
        let label = if i == 0 { "root branches" } else { "" };
        spec.series
            .push(Series::new(label, pts, Style::line().width(2).color(blue)));
    }
    let starts: Vec<(f64, f64)> = locus
        .samples
        .first()
        .map(|s| s.roots.iter().map(|r| (r.0.re, r.0.im)).collect())
        .unwrap_or_default();
    if let Some(k0) = locus.samples.first().map(|s| s.k) {
        spec.series.push(Series::new(
            format!("roots at k = {k0}"),
            starts,
            Style::markers(Marker::Cross).color(Rgb::BLACK),
        ));
    }
    let mut cross = Vec::new();
    for c in &locus.crossings {
        cross.push((0.0, c.omega));
        cross.push((0.0, -c.omega));
        spec.annotations
            .push(Annotation::text((0.0, c.omega), format!(" k = {:.6}", c.k)));
    }
    if !cross.is_empty() {
        spec.series.push(Series::new(
            "axis crossings (exact)",
            cross,
            Style {
                marker_size: 6,
                ..Style::markers(Marker::Circle).color(Rgb::RED)
            },
        ));
    }
    Ok(spec)
}

/// Draws a root locus into `out` (`.png` → PNG, else SVG).
///
/// # Errors
/// [`crate::Error::Io`] when the file cannot be written.
///
/// # Example
/// ```
/// use delaystab::{lti::Plant, plot::locus_svg, stability::locus::{root_locus, LocusOptions}};
/// let p = Plant::first_order(1.0, 1.0, 0.5)?;
/// let l = root_locus(&p, &LocusOptions { k_min: 0.0, k_max: 3.0, points: 31, count: 4 })?;
/// assert!(locus_svg(&l, "Root locus")?.contains("axis crossings"));
/// # Ok::<(), delaystab::Error>(())
/// ```
pub fn locus_plot(locus: &RootLocus, title: &str, out: &Path) -> Result<()> {
    super::chart(&locus_spec(locus, title)?, out)
}

/// [`locus_plot`] as an SVG string.
///
/// # Errors
/// As [`locus_plot`], without the I/O.
pub fn locus_svg(locus: &RootLocus, title: &str) -> Result<String> {
    super::chart_svg(&locus_spec(locus, title)?)
}
