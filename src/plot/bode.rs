//! Bode diagrams: magnitude (dB) above the continuous phase (degrees), on one log-ω axis.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::draw::{self, Figure};
use super::{Annotation, ChartSpec, LegendPos, Rgb, Series, Style};
use crate::Result;
use crate::freq::bode::Bode;

/// A Bode figure of one or more loops (e.g. several gains), drawn from [`Bode`] data.
#[derive(Debug, Clone, PartialEq)]
pub struct BodeFigure {
    /// Title above the magnitude panel.
    pub title: String,
    /// `(label, data)` per curve.
    pub curves: Vec<(String, Bode)>,
    /// Size in pixels.
    pub size: (u32, u32),
}

impl BodeFigure {
    /// A figure of one loop, labelled `k = …`.
    pub fn new(title: impl Into<String>, bode: &Bode) -> BodeFigure {
        BodeFigure {
            title: title.into(),
            curves: vec![(format!("k = {}", bode.k), bode.clone())],
            size: (800, 640),
        }
    }

    fn panels(&self) -> [ChartSpec; 2] {
        let mut mag = ChartSpec::new(self.title.clone(), "", "|L(jω)| [dB]");
        let mut ph = ChartSpec::new("", "ω [rad/time unit]", "arg L(jω) [°]");
        for (i, (label, b)) in self.curves.iter().enumerate() {
            let style = Style::line().color(Rgb::palette(i));
            mag.series.push(Series::new(
                label.clone(),
                b.points.iter().map(|p| (p.omega, p.magnitude_db)).collect(),
                style.clone(),
            ));
            ph.series.push(Series::new(
                label.clone(),
                b.points.iter().map(|p| (p.omega, p.phase_deg)).collect(),
                style,
            ));
        }
        let omegas: Vec<f64> = self
            .curves
            .iter()
            .flat_map(|(_, b)| b.points.iter().map(|p| p.omega))
            .collect();
        let x = draw::auto_range(&omegas, true, 0.0);
        for s in [&mut mag, &mut ph] {
            s.x_log = true;
            s.x_range = x;
            s.legend = LegendPos::Best;
        }
        mag.annotations
            .push(Annotation::hline(0.0, "0 dB").styled(Style::dashed().width(1).color(Rgb::GREY)));
        ph.annotations.push(
            Annotation::hline(-180.0, "−180°").styled(Style::dashed().width(1).color(Rgb::GREY)),
        );
        if self.curves.len() < 2 {
            ph.legend = LegendPos::Hidden;
        }
        [mag, ph]
    }
}

impl Figure for BodeFigure {
    fn size(&self) -> (u32, u32) {
        self.size
    }

    fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
    ) -> Result<Vec<draw::place::ChartLayout>> {
        let specs = self.panels();
        let yw = draw::chart_y_label_width(&specs[0])?.max(draw::chart_y_label_width(&specs[1])?);
        let (_, h) = area.dim_in_pixel();
        let (top, bottom) = area.split_vertically(h as i32 / 2);
        Ok(vec![
            draw::draw_chart(&top, &specs[0], false, Some(yw), None, false)?.0,
            draw::draw_chart(&bottom, &specs[1], true, Some(yw), None, false)?.0,
        ])
    }
}

/// Draws a Bode figure into `out` (`.png` → PNG, else SVG).
///
/// # Errors
/// [`crate::Error::Io`] when the file cannot be written.
///
/// # Example
/// ```
/// use delaystab::{freq::bode::bode, lti::parse_plant, plot::{bode_svg, BodeFigure}};
/// let b = bode(&parse_plant("1/(s+1)*exp(-0.5*s)")?, 2.0, 0.01, 100.0, 200)?;
/// let svg = bode_svg(&BodeFigure::new("Bode diagram", &b))?;
/// assert!(svg.contains("arg L(jω)"));
/// # Ok::<(), delaystab::Error>(())
/// ```
pub fn bode_plot(fig: &BodeFigure, out: &Path) -> Result<()> {
    draw::render_file(out, fig)
}

/// [`bode_plot`] as an SVG string.
///
/// # Errors
/// As [`bode_plot`], without the I/O.
pub fn bode_svg(fig: &BodeFigure) -> Result<String> {
    draw::render_svg(fig)
}

/// The layout of each panel of a BodeFigure (top to bottom), as [`super::chart_layout`].
///
/// # Errors
/// As [`bode_svg`].
pub fn bode_layout(fig: &BodeFigure) -> Result<Vec<super::ChartLayout>> {
    Ok(draw::render_svg_layout(fig)?.1)
}
