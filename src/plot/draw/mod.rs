//! The drawing core shared by every figure: backends, the bundled font, axis ranges, clipping,
//! tick labels, and the generic chart body.

use crate::error::Param;
use std::path::Path;
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::prelude::*;

use super::{ChartSpec, LegendPos, LineKind, Marker, Raster, Rgb, Shape, Style};
use crate::{Error, Result};

mod axis;
mod body;
mod clip;
mod overlay;
pub(crate) mod place;

pub(crate) use axis::*;
use body::*;
pub(crate) use clip::*;
use overlay::*;
use place::{AxisLayout, ChartLayout, PxRect};

/// The bundled font (DejaVu Sans, see `assets/fonts/LICENSE-DejaVu.txt`).
static FONT: &[u8] = include_bytes!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/assets/fonts/DejaVuSans.ttf"
));

/// Maximum number of tick labels on the x and y axes.
const X_TICKS: usize = 9;
const Y_TICKS: usize = 7;

/// Font family name used by every text.
pub(crate) const FAMILY: &str = "sans-serif";

/// Registers the bundled font with plotters once per process.
fn ensure_font() -> Result<()> {
    static OK: OnceLock<bool> = OnceLock::new();
    let ok =
        *OK.get_or_init(|| plotters::style::register_font(FAMILY, FontStyle::Normal, FONT).is_ok());
    if ok {
        Ok(())
    } else {
        Err(Error::io(
            FAMILY,
            std::io::Error::other("the bundled font could not be loaded"),
        ))
    }
}

/// Converts any drawing error into the crate's I/O error (on the figure being drawn).
pub(crate) fn io<E: std::fmt::Display>(e: E) -> Error {
    Error::io("plot", std::io::Error::other(e.to_string()))
}

/// Something that can draw itself on any backend.
pub(crate) trait Figure {
    /// Size in pixels.
    fn size(&self) -> (u32, u32);
    /// Draws on the whole `area`; returns the layout of each chart panel, top to bottom.
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<Vec<ChartLayout>>;
}

impl Figure for ChartSpec {
    fn size(&self) -> (u32, u32) {
        self.size
    }
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<Vec<ChartLayout>> {
        Ok(vec![draw_chart(area, self, true, None, None, false)?.0])
    }
}

fn checked_size(size: (u32, u32)) -> Result<(u32, u32)> {
    let ok = |v: u32| (50..=20_000).contains(&v);
    if ok(size.0) && ok(size.1) {
        Ok(size)
    } else {
        Err(Error::invalid(
            Param::PlotSize,
            format!("{} × {} px: each side must be 50–20000", size.0, size.1),
        ))
    }
}

/// True when `path` ends in `.png` (any case).
pub(crate) fn is_png(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("png"))
}

/// Renders a figure to an SVG string.
pub(crate) fn render_svg<F: Figure>(fig: &F) -> Result<String> {
    Ok(render_svg_layout(fig)?.0)
}

/// Renders a figure to an SVG string with the layout of its panels.
pub(crate) fn render_svg_layout<F: Figure>(fig: &F) -> Result<(String, Vec<ChartLayout>)> {
    ensure_font()?;
    let size = checked_size(fig.size())?;
    let mut buf = String::new();
    let layout;
    {
        let root = SVGBackend::with_string(&mut buf, size).into_drawing_area();
        root.fill(&WHITE).map_err(io)?;
        layout = fig.draw(&root)?;
        root.present().map_err(io)?;
    }
    Ok((buf, layout))
}

/// Renders a figure into `out`: PNG when it ends in `.png`, SVG otherwise. Creates missing
/// parent directories.
pub(crate) fn render_file<F: Figure>(out: &Path, fig: &F) -> Result<()> {
    let file_err = |e: &dyn std::fmt::Display| Error::io(out, std::io::Error::other(e.to_string()));
    let svg = out
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("svg"));
    if !svg && !is_png(out) {
        return Err(Error::invalid(
            Param::PlotFile,
            format!(
                "{}: unsupported extension; a figure is written as .svg or .png",
                out.display()
            ),
        ));
    }
    if let Some(parent) = out.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).map_err(|e| Error::io(parent, e))?;
    }
    if is_png(out) {
        ensure_font()?;
        let size = checked_size(fig.size())?;
        let root = BitMapBackend::new(out, size).into_drawing_area();
        root.fill(&WHITE).map_err(io)?;
        fig.draw(&root)?;
        root.present().map_err(|e| file_err(&e))?;
        Ok(())
    } else {
        let svg = render_svg(fig)?;
        std::fs::write(out, svg).map_err(|e| Error::io(out, e))
    }
}

/// Draws a [`ChartSpec`] on `area`; `show_x_desc` false hides the x-axis label (stacked
/// panels share the bottom one); `y_label_w` fixes the y label area's width and `right` the
/// room right of the plotting area (to align stacked panels); `dry` only plans. Returns the
/// layout and the room on the right it used.
pub(crate) fn draw_chart<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    spec: &ChartSpec,
    show_x_desc: bool,
    y_label_w: Option<u32>,
    right: Option<u32>,
    dry: bool,
) -> Result<(ChartLayout, u32)> {
    for r in &spec.rasters {
        r.validate()?;
    }
    let (xa, ya, has_data) = chart_axes(spec)?;
    let yw = y_label_w.unwrap_or_else(|| y_label_width(&ya));
    let show = (show_x_desc, yw);
    match (xa.log, ya.log) {
        (false, false) => draw_body(
            area,
            spec,
            &xa,
            &ya,
            xa.lo..xa.hi,
            ya.lo..ya.hi,
            show,
            has_data,
            right,
            dry,
        ),
        (true, false) => draw_body(
            area,
            spec,
            &xa,
            &ya,
            (xa.lo..xa.hi).log_scale(),
            ya.lo..ya.hi,
            show,
            has_data,
            right,
            dry,
        ),
        (false, true) => draw_body(
            area,
            spec,
            &xa,
            &ya,
            xa.lo..xa.hi,
            (ya.lo..ya.hi).log_scale(),
            show,
            has_data,
            right,
            dry,
        ),
        (true, true) => draw_body(
            area,
            spec,
            &xa,
            &ya,
            (xa.lo..xa.hi).log_scale(),
            (ya.lo..ya.hi).log_scale(),
            show,
            has_data,
            right,
            dry,
        ),
    }
}
