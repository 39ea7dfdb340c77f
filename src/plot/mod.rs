//! Figures (SVG always, PNG on request). Plotting code draws data; it computes nothing.
//!
//! Every figure is described by plain data structs and drawn by one function that writes a
//! file (`.png` → PNG, any other extension → SVG) and a `*_svg` twin that returns the SVG as a
//! string (for inline SVG in the HTML report). All figures are built on one generic chart,
//! [`ChartSpec`]: x–y [`Series`], shaded [`Raster`]s and [`Annotation`]s (vertical lines,
//! segments, points, text), with linear or logarithmic axes.
//!
//! | figure | data | function |
//! |---|---|---|
//! | Nyquist diagram (paper, Figs. 1 and 4) | [`NyquistCurve`] | [`nyquist`] |
//! | time responses (Figs. 5–7) | [`ResponseFigure`] of [`Panel`]s | [`time_response`] |
//! | root map | [`RootSet`] | [`root_map`] |
//! | Bode diagram (magnitude, continuous phase) | [`BodeFigure`] | [`bode_plot`] |
//! | root locus in k | [`crate::stability::locus::RootLocus`] | [`locus_plot`] |
//! | stability chart in the (τ, k) plane | [`StabilityChart`] | [`stability_chart`] |
//! | exact region vs the paper's line | [`RegionChart`] | [`region_chart`] |
//! | line chart (optionally log axes) | [`ChartSpec`] | [`chart`] |
//!
//! Legends and text labels never cover data: [`chart_layout`] (and [`time_response_layout`],
//! [`bode_layout`]) tell where they went, chosen by [`place_box`]'s rule — a corner free of
//! plotted points, else any free spot, else a column right of the plotting area.
//!
//! Robustness: non-finite points (NaN, ±∞) break a polyline and are skipped; lines are clipped
//! to the axes; points that cannot be shown on a log axis (≤ 0) are skipped; an empty figure is
//! drawn with the note "no finite data to plot" rather than failing. Text is laid out with the
//! bundled DejaVu Sans font (`assets/fonts/`), so no system font library is needed.
//!
//! # Example
//! ```
//! use delaystab::plot::{chart_svg, ChartSpec, Series, Style};
//! let mut spec = ChartSpec::new("Spectral abscissa", "delay mismatch Δτ [h]", "α [1/h]");
//! spec.series.push(Series::new("α(Δτ)", vec![(0.0, -1.0), (0.1, -0.5), (0.2, 0.3)], Style::line()));
//! let svg = chart_svg(&spec).unwrap();
//! assert!(svg.starts_with("<svg") && svg.contains("Spectral abscissa"));
//! ```
//!
//! ## References
//! - plotters, a Rust drawing library: <https://github.com/plotters-rs/plotters>.
//! - DejaVu fonts (bundled, Bitstream Vera licence): <https://dejavu-fonts.github.io/>.

mod bode;
mod charts;
mod draw;
mod locus;
mod nyquist;
mod response;
mod roots;

use crate::error::Param;
use std::path::Path;

use crate::Result;

pub use bode::{BodeFigure, bode_layout, bode_plot, bode_svg};
pub use charts::{
    RegionChart, StabilityChart, region_chart, region_chart_svg, stability_chart,
    stability_chart_svg,
};
pub use draw::place::{AxisLayout, ChartLayout, PxRect, place_box};
pub use locus::{locus_plot, locus_spec, locus_svg};
pub use nyquist::{NyquistCurve, NyquistOptions, nyquist, nyquist_spec, nyquist_svg};
pub use response::{Panel, ResponseFigure, time_response, time_response_layout, time_response_svg};
pub use roots::{RootMapOptions, RootSet, root_map, root_map_spec, root_map_svg};

/// Default figure size in pixels (width, height): readable at 800 × 500.
pub const DEFAULT_SIZE: (u32, u32) = (800, 500);

/// A colour, 8-bit RGB.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rgb(pub u8, pub u8, pub u8);

impl Rgb {
    /// The colour mixed with white: `amount = 0` is the colour, `1` is white.
    pub fn lighten(self, amount: f64) -> Rgb {
        let a = amount.clamp(0.0, 1.0);
        let f = |c: u8| (c as f64 + (255.0 - c as f64) * a).round() as u8;
        Rgb(f(self.0), f(self.1), f(self.2))
    }

    /// The `i`-th colour of the default palette (Tableau 10, cycled).
    pub fn palette(i: usize) -> Rgb {
        const P: [Rgb; 10] = [
            Rgb(31, 119, 180),
            Rgb(214, 39, 40),
            Rgb(44, 160, 44),
            Rgb(255, 127, 14),
            Rgb(148, 103, 189),
            Rgb(140, 86, 75),
            Rgb(227, 119, 194),
            Rgb(127, 127, 127),
            Rgb(188, 189, 34),
            Rgb(23, 190, 207),
        ];
        P[i % P.len()]
    }

    /// Black.
    pub const BLACK: Rgb = Rgb(0, 0, 0);
    /// Mid grey.
    pub const GREY: Rgb = Rgb(120, 120, 120);
    /// Red (the palette's second colour).
    pub const RED: Rgb = Rgb(214, 39, 40);
}

/// How a polyline is stroked.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LineKind {
    /// Continuous line.
    #[default]
    Solid,
    /// Dashes of about 8 px.
    Dashed,
    /// Dots.
    Dotted,
    /// No line (markers only).
    None,
}

/// Point markers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Marker {
    /// Filled circle.
    Circle,
    /// Diagonal cross ×.
    Cross,
    /// Upright cross +.
    Plus,
    /// Filled square.
    Square,
    /// Filled triangle.
    Triangle,
}

impl Marker {
    /// The `i`-th marker of the default cycle (×, ●, ▲, ■, +).
    pub fn cycle(i: usize) -> Marker {
        [
            Marker::Cross,
            Marker::Circle,
            Marker::Triangle,
            Marker::Square,
            Marker::Plus,
        ][i % 5]
    }
}

/// Drawing style of a series or annotation.
#[derive(Debug, Clone, PartialEq)]
pub struct Style {
    /// Colour; `None` takes the palette colour of the series' index.
    pub color: Option<Rgb>,
    /// Line kind.
    pub line: LineKind,
    /// Line width in pixels.
    pub width: u32,
    /// Marker drawn at every point, if any.
    pub marker: Option<Marker>,
    /// Marker half-size in pixels.
    pub marker_size: u32,
    /// Number of arrowheads drawn along the curve in the direction of the points' order
    /// (e.g. increasing ω on a Nyquist curve); 0 for none.
    pub arrows: usize,
}

impl Default for Style {
    fn default() -> Self {
        Style {
            color: None,
            line: LineKind::Solid,
            width: 2,
            marker: None,
            marker_size: 4,
            arrows: 0,
        }
    }
}

impl Style {
    /// A solid 2 px line in the palette colour.
    pub fn line() -> Style {
        Style::default()
    }
    /// A dashed 2 px line.
    pub fn dashed() -> Style {
        Style {
            line: LineKind::Dashed,
            ..Style::default()
        }
    }
    /// A dotted 2 px line.
    pub fn dotted() -> Style {
        Style {
            line: LineKind::Dotted,
            ..Style::default()
        }
    }
    /// Markers only, no line.
    pub fn markers(marker: Marker) -> Style {
        Style {
            line: LineKind::None,
            marker: Some(marker),
            ..Style::default()
        }
    }
    /// The same style with colour `c`.
    pub fn color(mut self, c: Rgb) -> Style {
        self.color = Some(c);
        self
    }
    /// The same style with line width `w` px.
    pub fn width(mut self, w: u32) -> Style {
        self.width = w;
        self
    }
    /// The same style with `n` direction arrows.
    pub fn arrows(mut self, n: usize) -> Style {
        self.arrows = n;
        self
    }
    /// The same style with a marker at every point.
    pub fn marker(mut self, m: Marker) -> Style {
        self.marker = Some(m);
        self
    }
}

/// One labelled x–y series. An empty label keeps it out of the legend.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend text ("" for none).
    pub label: String,
    /// The points, in drawing order; non-finite points break the line.
    pub points: Vec<(f64, f64)>,
    /// How to draw it.
    pub style: Style,
}

impl Series {
    /// A series from its label, points and style.
    pub fn new(label: impl Into<String>, points: Vec<(f64, f64)>, style: Style) -> Series {
        Series {
            label: label.into(),
            points,
            style,
        }
    }
}

/// A shaded boolean raster: the rectangle `x_range × y_range` split into `nx × ny` equal cells;
/// cell `(i, j)` (column `i` along x, row `j` along y) is shaded when `cells[j * nx + i]`.
///
/// A caller that evaluates a predicate at cell centres `x0 + (i + ½)·Δx` gets the cells right;
/// one that samples nodes `x0 + i·Δx/(nx − 1)` should widen the range by half a cell.
#[derive(Debug, Clone, PartialEq)]
pub struct Raster {
    /// Legend text ("" for none).
    pub label: String,
    /// Extent along x (low, high).
    pub x_range: (f64, f64),
    /// Extent along y (low, high).
    pub y_range: (f64, f64),
    /// Number of cells along x.
    pub nx: usize,
    /// Number of cells along y.
    pub ny: usize,
    /// Row-major flags, `ny` rows of `nx`.
    pub cells: Vec<bool>,
    /// Shade colour (drawn opaque, lightened; see [`Raster::lighten`]).
    pub color: Rgb,
    /// How much the colour is mixed with white, 0–1 (default 0.65).
    pub lighten: f64,
}

impl Raster {
    /// A raster from its flags; `cells.len()` must be `nx * ny`.
    ///
    /// # Errors
    /// [`crate::Error::InvalidParameter`] when the sizes disagree or a range is empty/non-finite.
    pub fn new(
        label: impl Into<String>,
        x_range: (f64, f64),
        y_range: (f64, f64),
        nx: usize,
        ny: usize,
        cells: Vec<bool>,
    ) -> Result<Raster> {
        let r = Raster {
            label: label.into(),
            x_range,
            y_range,
            nx,
            ny,
            cells,
            color: Rgb(44, 160, 44),
            lighten: 0.65,
        };
        r.validate()?;
        Ok(r)
    }

    /// A raster whose cell `(i, j)` is `flag(x_c, y_c)` at the cell centre.
    ///
    /// # Errors
    /// As [`Raster::new`].
    pub fn from_fn(
        label: impl Into<String>,
        x_range: (f64, f64),
        y_range: (f64, f64),
        nx: usize,
        ny: usize,
        mut flag: impl FnMut(f64, f64) -> bool,
    ) -> Result<Raster> {
        let dx = (x_range.1 - x_range.0) / nx.max(1) as f64;
        let dy = (y_range.1 - y_range.0) / ny.max(1) as f64;
        let mut cells = Vec::with_capacity(nx * ny);
        for j in 0..ny {
            for i in 0..nx {
                cells.push(flag(
                    x_range.0 + (i as f64 + 0.5) * dx,
                    y_range.0 + (j as f64 + 0.5) * dy,
                ));
            }
        }
        Raster::new(label, x_range, y_range, nx, ny, cells)
    }

    /// The same raster with colour `c`.
    pub fn color(mut self, c: Rgb) -> Raster {
        self.color = c;
        self
    }

    pub(crate) fn validate(&self) -> Result<()> {
        let ok_range = |r: (f64, f64)| r.0.is_finite() && r.1.is_finite() && r.1 > r.0;
        if !ok_range(self.x_range) || !ok_range(self.y_range) {
            return Err(crate::Error::invalid(
                Param::RasterRange,
                "must be finite with low < high",
            ));
        }
        if self.cells.len() != self.nx * self.ny {
            return Err(crate::Error::invalid(
                Param::RasterCells,
                format!(
                    "{} flags for a {} × {} grid",
                    self.cells.len(),
                    self.nx,
                    self.ny
                ),
            ));
        }
        Ok(())
    }
}

/// The geometry of an [`Annotation`].
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// Vertical line `x = c` across the plot.
    VLine(f64),
    /// Horizontal line `y = c` across the plot.
    HLine(f64),
    /// Straight segment between two points; with a marker style its ends are marked.
    Segment((f64, f64), (f64, f64)),
    /// A shaded vertical band `x0 ≤ x ≤ x1`.
    VBand(f64, f64),
    /// A single marked point (default marker +).
    Point((f64, f64)),
    /// Text whose left end is at the point (not in the legend).
    Text((f64, f64), String),
}

/// Something drawn on top of the data: a reference line, an interval, a point, a note.
#[derive(Debug, Clone, PartialEq)]
pub struct Annotation {
    /// What to draw.
    pub shape: Shape,
    /// Legend text ("" for none).
    pub label: String,
    /// Colour, line kind, width, marker. `color: None` means black.
    pub style: Style,
}

impl Annotation {
    /// A vertical line `x = c` (dashed, black unless restyled).
    pub fn vline(x: f64, label: impl Into<String>) -> Annotation {
        Annotation {
            shape: Shape::VLine(x),
            label: label.into(),
            style: Style::dashed(),
        }
    }
    /// A horizontal line `y = c` (dashed).
    pub fn hline(y: f64, label: impl Into<String>) -> Annotation {
        Annotation {
            shape: Shape::HLine(y),
            label: label.into(),
            style: Style::dashed(),
        }
    }
    /// A vertical interval at `x` from `y0` to `y1`, thick with marked ends (e.g. Corollary 1's
    /// gain interval at the nominal delay).
    pub fn interval(x: f64, y0: f64, y1: f64, label: impl Into<String>) -> Annotation {
        Annotation {
            shape: Shape::Segment((x, y0), (x, y1)),
            label: label.into(),
            style: Style {
                width: 4,
                marker: Some(Marker::Circle),
                ..Style::default()
            },
        }
    }
    /// A segment between two points (solid).
    pub fn segment(a: (f64, f64), b: (f64, f64), label: impl Into<String>) -> Annotation {
        Annotation {
            shape: Shape::Segment(a, b),
            label: label.into(),
            style: Style::line(),
        }
    }
    /// A marked point.
    pub fn point(p: (f64, f64), label: impl Into<String>) -> Annotation {
        Annotation {
            shape: Shape::Point(p),
            label: label.into(),
            style: Style::markers(Marker::Plus),
        }
    }
    /// A shaded vertical band.
    pub fn vband(x0: f64, x1: f64, label: impl Into<String>) -> Annotation {
        Annotation {
            shape: Shape::VBand(x0, x1),
            label: label.into(),
            style: Style::line(),
        }
    }
    /// A text at a point.
    pub fn text(p: (f64, f64), text: impl Into<String>) -> Annotation {
        Annotation {
            shape: Shape::Text(p, text.into()),
            label: String::new(),
            style: Style::line(),
        }
    }
    /// The same annotation with style `s`.
    pub fn styled(mut self, s: Style) -> Annotation {
        self.style = s;
        self
    }
}

/// Where the legend goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LegendPos {
    /// The corner (inside the axes) that hides the least of the curves and markers.
    #[default]
    Best,
    /// Top right, inside the axes.
    UpperRight,
    /// Top left.
    UpperLeft,
    /// Bottom right.
    LowerRight,
    /// Bottom left.
    LowerLeft,
    /// Top centre.
    UpperMiddle,
    /// Bottom centre.
    LowerMiddle,
    /// No legend.
    Hidden,
}

/// The generic chart every figure is built on: curves, shaded rasters and annotations.
///
/// Axis ranges default to the data (rasters define the range exactly when present; otherwise
/// the finite data plus 5 % padding).
#[derive(Debug, Clone, PartialEq)]
pub struct ChartSpec {
    /// Title above the chart ("" for none).
    pub title: String,
    /// x-axis label, with units, e.g. `"τ [h]"`.
    pub x_label: String,
    /// y-axis label, with units.
    pub y_label: String,
    /// Curves and point sets, drawn in order after the rasters.
    pub series: Vec<Series>,
    /// Shaded regions, drawn first.
    pub rasters: Vec<Raster>,
    /// Reference lines, intervals, points and texts, drawn last.
    pub annotations: Vec<Annotation>,
    /// Fixed x range; `None` for automatic.
    pub x_range: Option<(f64, f64)>,
    /// Fixed y range; `None` for automatic.
    pub y_range: Option<(f64, f64)>,
    /// Logarithmic x axis (points with x ≤ 0 are skipped).
    pub x_log: bool,
    /// Logarithmic y axis (points with y ≤ 0 are skipped).
    pub y_log: bool,
    /// Legend position.
    pub legend: LegendPos,
    /// Size in pixels (width, height).
    pub size: (u32, u32),
}

impl ChartSpec {
    /// An empty chart with a title and axis labels, default size and legend.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> ChartSpec {
        ChartSpec {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            series: Vec::new(),
            rasters: Vec::new(),
            annotations: Vec::new(),
            x_range: None,
            y_range: None,
            x_log: false,
            y_log: false,
            legend: LegendPos::default(),
            size: DEFAULT_SIZE,
        }
    }
}

/// Draws a [`ChartSpec`] (line chart, shaded chart) into `out` (`.png` → PNG, else SVG).
///
/// # Errors
/// [`crate::Error::InvalidParameter`] for an empty or non-finite fixed range, a log range
/// that is not positive, or a raster whose sizes disagree; [`crate::Error::Io`] when the file
/// cannot be written.
///
/// # Example
/// ```
/// use delaystab::plot::{chart, ChartSpec, Series, Style};
/// let mut spec = ChartSpec::new("decay", "t [h]", "|e| [-]");
/// spec.y_log = true;
/// spec.series.push(Series::new("|e(t)|", vec![(0.0, 1.0), (1.0, 0.1), (2.0, 0.01)], Style::line()));
/// let dir = tempfile::TempDir::new().unwrap();
/// let out = dir.path().join("decay.svg");
/// chart(&spec, &out).unwrap();
/// assert!(std::fs::metadata(&out).unwrap().len() > 0);
/// ```
pub fn chart(spec: &ChartSpec, out: &Path) -> Result<()> {
    draw::render_file(out, spec)
}

/// [`chart`] as an SVG string.
///
/// # Errors
/// As [`chart`], without the I/O.
pub fn chart_svg(spec: &ChartSpec) -> Result<String> {
    draw::render_svg(spec)
}

/// Where [`chart`] puts the plotting area, the legend and the text labels of `spec`, in
/// pixels: legends and labels go where they cover no plotted point (inside the axes when
/// there is room, in a column right of them otherwise).
///
/// # Errors
/// As [`chart_svg`].
///
/// # Example
/// ```
/// use delaystab::plot::{chart_layout, ChartSpec, Series, Style};
/// let mut spec = ChartSpec::new("", "x", "y");
/// let pts: Vec<(f64, f64)> = (0..50).map(|i| (i as f64, (i as f64 / 8.0).sin())).collect();
/// spec.series.push(Series::new("sin", pts.clone(), Style::line()));
/// let l = chart_layout(&spec).unwrap();
/// let legend = l.legend.unwrap();
/// assert!(pts.iter().all(|&p| !legend.contains(l.to_px(p).unwrap(), 0.0)));
/// ```
pub fn chart_layout(spec: &ChartSpec) -> Result<ChartLayout> {
    let mut l = draw::render_svg_layout(spec)?.1;
    Ok(l.remove(0))
}

/// A line chart: the same as [`chart`] (named for the caller's convenience).
///
/// # Errors
/// As [`chart`].
pub fn line_chart(spec: &ChartSpec, out: &Path) -> Result<()> {
    chart(spec, out)
}
