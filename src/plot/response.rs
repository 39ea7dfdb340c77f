//! Time responses (the paper's Figs. 5–7): series on a shared t axis, in stacked panels.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::draw::{self, Figure, check_range};
use super::{Annotation, ChartSpec, LegendPos, Series};
use crate::Result;

/// One panel of a time-response figure (e.g. y and r in one, u in another).
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    /// y label with units, e.g. `"C_A [lbmol/ft³]"`.
    pub y_label: String,
    /// The series, points `(t, value)`.
    pub series: Vec<Series>,
    /// Extra lines (e.g. a vertical line at the disturbance time).
    pub annotations: Vec<Annotation>,
    /// Fixed y range; `None` for automatic.
    pub y_range: Option<(f64, f64)>,
    /// Legend position.
    pub legend: LegendPos,
}

impl Panel {
    /// A panel with a y label and series.
    pub fn new(y_label: impl Into<String>, series: Vec<Series>) -> Panel {
        Panel {
            y_label: y_label.into(),
            series,
            annotations: Vec::new(),
            y_range: None,
            legend: LegendPos::Best,
        }
    }
}

/// A time-response figure: panels stacked top to bottom on one t axis.
#[derive(Debug, Clone, PartialEq)]
pub struct ResponseFigure {
    /// Title above the first panel.
    pub title: String,
    /// t label with units, e.g. `"t [h]"`, shown under the bottom panel.
    pub x_label: String,
    /// The panels, top to bottom.
    pub panels: Vec<Panel>,
    /// Fixed t range; `None`: all panels' finite t values.
    pub x_range: Option<(f64, f64)>,
    /// Size in pixels; `None`: 800 × 500 for one panel, 800 × (120 + 260·n) for more.
    pub size: Option<(u32, u32)>,
}

impl ResponseFigure {
    /// A figure with a title, t label and panels.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        panels: Vec<Panel>,
    ) -> ResponseFigure {
        ResponseFigure {
            title: title.into(),
            x_label: x_label.into(),
            panels,
            x_range: None,
            size: None,
        }
    }

    fn shared_x(&self) -> Result<Option<(f64, f64)>> {
        if let Some(r) = self.x_range {
            return check_range(crate::error::Param::XRange, r, false).map(Some);
        }
        let ts: Vec<f64> = self
            .panels
            .iter()
            .flat_map(|p| p.series.iter())
            .flat_map(|s| s.points.iter())
            .filter(|p| p.0.is_finite() && p.1.is_finite())
            .map(|p| p.0)
            .collect();
        Ok(draw::auto_range(&ts, false, 0.0))
    }

    fn panel_specs(&self) -> Result<Vec<ChartSpec>> {
        let x = self.shared_x()?;
        let n = self.panels.len();
        let specs = self
            .panels
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let title = if i == 0 {
                    self.title.clone()
                } else {
                    String::new()
                };
                let mut s = ChartSpec::new(title, self.x_label.clone(), p.y_label.clone());
                s.series = p.series.clone();
                s.annotations = p.annotations.clone();
                s.x_range = x;
                s.y_range = p.y_range;
                s.legend = p.legend;
                if i + 1 < n {
                    s.x_label.clear();
                }
                s
            })
            .collect();
        Ok(specs)
    }
}

impl Figure for ResponseFigure {
    fn size(&self) -> (u32, u32) {
        self.size.unwrap_or(match self.panels.len() {
            0 | 1 => super::DEFAULT_SIZE,
            n => (800, 120 + 260 * n as u32),
        })
    }

    fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
    ) -> Result<Vec<draw::place::ChartLayout>> {
        let specs = self.panel_specs()?;
        if specs.is_empty() {
            let mut s = ChartSpec::new(self.title.clone(), self.x_label.clone(), "");
            s.x_range = self.shared_x()?;
            return Ok(vec![draw::draw_chart(area, &s, true, None, None, false)?.0]);
        }
        let (_, h) = area.dim_in_pixel();
        // The first panel also holds the title, the last the t label.
        let n = specs.len();
        let title_h = if self.title.is_empty() { 0 } else { 34 };
        let body = (h as i32 - title_h - 22).max(n as i32);
        // One y label width for all panels, so their plot areas line up.
        let mut yw = 0;
        for s in &specs {
            yw = yw.max(draw::chart_y_label_width(s)?);
        }
        let mut rest = area.clone();
        let mut areas = Vec::new();
        for i in 0..n {
            let ph = if i == 0 {
                body / n as i32 + title_h
            } else {
                body / n as i32
            } + if i + 1 == n { 22 } else { 0 };
            let (top, bottom) = if i + 1 == n {
                (rest.clone(), rest.clone())
            } else {
                rest.split_vertically(ph)
            };
            areas.push(top);
            rest = bottom;
        }
        let mut out = Vec::new();
        for (i, (s, a)) in specs.iter().zip(&areas).enumerate() {
            out.push(draw::draw_chart(a, s, i + 1 == n, Some(yw), None, false)?.0);
        }
        Ok(out)
    }
}

/// Draws a time-response figure into `out` (`.png` → PNG, else SVG).
///
/// # Errors
/// [`crate::Error::InvalidParameter`] for an invalid fixed range; [`crate::Error::Io`] when
/// the file cannot be written.
///
/// # Example
/// ```
/// use delaystab::plot::{time_response_svg, Panel, ResponseFigure, Series, Style};
/// let t: Vec<f64> = (0..100).map(|i| i as f64 * 0.1).collect();
/// let y = Series::new("y", t.iter().map(|&t| (t, 1.0 - (-t).exp())).collect(), Style::line());
/// let u = Series::new("u", t.iter().map(|&t| (t, (-t).exp())).collect(), Style::line());
/// let fig = ResponseFigure::new("Step response", "t [h]", vec![Panel::new("y [-]", vec![y]), Panel::new("u [°F]", vec![u])]);
/// assert!(time_response_svg(&fig).unwrap().contains("u [°F]"));
/// ```
pub fn time_response(fig: &ResponseFigure, out: &Path) -> Result<()> {
    draw::render_file(out, fig)
}

/// [`time_response`] as an SVG string.
///
/// # Errors
/// As [`time_response`], without the I/O.
pub fn time_response_svg(fig: &ResponseFigure) -> Result<String> {
    draw::render_svg(fig)
}

/// The layout of each panel of a ResponseFigure (top to bottom), as [`super::chart_layout`].
///
/// # Errors
/// As [`time_response_svg`].
pub fn time_response_layout(fig: &ResponseFigure) -> Result<Vec<super::ChartLayout>> {
    Ok(draw::render_svg_layout(fig)?.1)
}
