//! Stability charts in the (τ, k) plane and region charts in a parameter plane: curves over a
//! shaded raster, both built on [`ChartSpec`].

use std::path::Path;

use super::{Annotation, ChartSpec, LegendPos, Raster, Rgb, Series, Style};
use crate::Result;

/// A stability chart in the (τ, k) plane: D-subdivision curves, the stable region shaded,
/// and annotations such as the paper's delay bound τ* (a vertical line, [`Annotation::vline`])
/// and Corollary 1's gain interval at the nominal delay ([`Annotation::interval`]).
#[derive(Debug, Clone, PartialEq)]
pub struct StabilityChart {
    /// Title.
    pub title: String,
    /// x label, e.g. `"delay τ [h]"`.
    pub x_label: String,
    /// y label, e.g. `"gain k [-]"`.
    pub y_label: String,
    /// D-subdivision curves (root crossings of the imaginary axis), each a (τ, k) polyline.
    pub boundaries: Vec<Vec<(f64, f64)>>,
    /// Legend text of the curves.
    pub boundary_label: String,
    /// The stable cells (drawn green unless recoloured); its extent is the chart's range.
    pub stable: Option<Raster>,
    /// Extra lines, intervals, points and texts.
    pub annotations: Vec<Annotation>,
    /// Legend position.
    pub legend: LegendPos,
    /// Size in pixels.
    pub size: (u32, u32),
}

impl Default for StabilityChart {
    fn default() -> Self {
        StabilityChart {
            title: "Stability chart".into(),
            x_label: "delay τ".into(),
            y_label: "gain k".into(),
            boundaries: Vec::new(),
            boundary_label: "D-subdivision curves".into(),
            stable: None,
            annotations: Vec::new(),
            legend: LegendPos::Best,
            size: super::DEFAULT_SIZE,
        }
    }
}

impl StabilityChart {
    /// The generic chart (to adjust ranges or add series before [`super::chart`]).
    pub fn spec(&self) -> ChartSpec {
        let mut spec = ChartSpec::new(
            self.title.clone(),
            self.x_label.clone(),
            self.y_label.clone(),
        );
        spec.legend = self.legend;
        spec.size = self.size;
        spec.rasters.extend(self.stable.clone());
        push_curves(
            &mut spec,
            &self.boundaries,
            &self.boundary_label,
            Style::line().width(2).color(Rgb::BLACK),
        );
        spec.annotations.extend(self.annotations.iter().cloned());
        spec
    }
}

/// A region chart in a 2-D parameter plane: the exact boundary against the paper's
/// line, the cells where they disagree shaded.
#[derive(Debug, Clone, PartialEq)]
pub struct RegionChart {
    /// Title.
    pub title: String,
    /// x label with units.
    pub x_label: String,
    /// y label with units.
    pub y_label: String,
    /// The exact boundary, one or more polylines.
    pub exact: Vec<Vec<(f64, f64)>>,
    /// Legend text of the exact boundary.
    pub exact_label: String,
    /// The paper's line (Lemma 2), one or more polylines.
    pub paper: Vec<Vec<(f64, f64)>>,
    /// Legend text of the paper's line.
    pub paper_label: String,
    /// Shaded rasters, e.g. "paper says stabilisable, exact says not" (drawn in order).
    pub shaded: Vec<Raster>,
    /// Extra annotations.
    pub annotations: Vec<Annotation>,
    /// Fixed x range (`None`: the rasters', else the curves').
    pub x_range: Option<(f64, f64)>,
    /// Fixed y range.
    pub y_range: Option<(f64, f64)>,
    /// Legend position.
    pub legend: LegendPos,
    /// Size in pixels.
    pub size: (u32, u32),
}

impl Default for RegionChart {
    fn default() -> Self {
        RegionChart {
            title: "Stabilisability region".into(),
            x_label: "ζ".into(),
            y_label: "a·τ".into(),
            exact: Vec::new(),
            exact_label: "exact boundary".into(),
            paper: Vec::new(),
            paper_label: "paper's bound".into(),
            shaded: Vec::new(),
            annotations: Vec::new(),
            x_range: None,
            y_range: None,
            legend: LegendPos::Best,
            size: super::DEFAULT_SIZE,
        }
    }
}

impl RegionChart {
    /// The generic chart.
    pub fn spec(&self) -> ChartSpec {
        let mut spec = ChartSpec::new(
            self.title.clone(),
            self.x_label.clone(),
            self.y_label.clone(),
        );
        spec.legend = self.legend;
        spec.size = self.size;
        spec.x_range = self.x_range;
        spec.y_range = self.y_range;
        spec.rasters.extend(self.shaded.iter().cloned());
        push_curves(
            &mut spec,
            &self.exact,
            &self.exact_label,
            Style::line().width(3).color(Rgb::palette(0)),
        );
        push_curves(
            &mut spec,
            &self.paper,
            &self.paper_label,
            Style::dashed().width(3).color(Rgb::RED),
        );
        spec.annotations.extend(self.annotations.iter().cloned());
        spec
    }
}

/// Adds polylines in one style, the label on the first only.
fn push_curves(spec: &mut ChartSpec, curves: &[Vec<(f64, f64)>], label: &str, style: Style) {
    for (i, c) in curves.iter().enumerate() {
        let l = if i == 0 { label } else { "" };
        spec.series.push(Series::new(l, c.clone(), style.clone()));
    }
    if curves.is_empty() && !label.is_empty() {
        spec.series.push(Series::new(label, Vec::new(), style));
    }
}

/// Draws a stability chart into `out` (`.png` → PNG, else SVG).
///
/// # Errors
/// [`crate::Error::InvalidParameter`] for a raster whose sizes disagree;
/// [`crate::Error::Io`] when the file cannot be written.
///
/// # Example
/// ```
/// use delaystab::plot::{stability_chart_svg, Annotation, Raster, StabilityChart};
/// let stable = Raster::from_fn("stable", (0.0, 1.0), (0.0, 1000.0), 40, 40, |t, k| k > 500.0 && t < 0.5).unwrap();
/// let chart = StabilityChart {
///     stable: Some(stable),
///     annotations: vec![Annotation::vline(0.49, "paper's bound τ* = 0.49")],
///     ..Default::default()
/// };
/// assert!(stability_chart_svg(&chart).unwrap().contains("τ* = 0.49"));
/// ```
pub fn stability_chart(chart: &StabilityChart, out: &Path) -> Result<()> {
    super::chart(&chart.spec(), out)
}

/// [`stability_chart`] as an SVG string.
///
/// # Errors
/// As [`stability_chart`], without the I/O.
pub fn stability_chart_svg(chart: &StabilityChart) -> Result<String> {
    super::chart_svg(&chart.spec())
}

/// Draws a region chart into `out` (`.png` → PNG, else SVG).
///
/// # Errors
/// As [`stability_chart`].
pub fn region_chart(chart: &RegionChart, out: &Path) -> Result<()> {
    super::chart(&chart.spec(), out)
}

/// [`region_chart`] as an SVG string.
///
/// # Errors
/// As [`stability_chart`], without the I/O.
pub fn region_chart_svg(chart: &RegionChart) -> Result<String> {
    super::chart_svg(&chart.spec())
}
