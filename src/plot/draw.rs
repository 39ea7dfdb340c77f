//! The drawing core shared by every figure: backends, the bundled font, axis ranges, clipping,
//! tick labels, and the generic chart body.

use std::path::Path;
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::prelude::*;

use super::{ChartSpec, LegendPos, LineKind, Marker, Raster, Rgb, Shape, Style};
use crate::{Error, Result};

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
    /// Draws on the whole `area`.
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<()>;
}

impl Figure for ChartSpec {
    fn size(&self) -> (u32, u32) {
        self.size
    }
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<()> {
        draw_chart(area, self, true, None)
    }
}

fn checked_size(size: (u32, u32)) -> Result<(u32, u32)> {
    let ok = |v: u32| (50..=20_000).contains(&v);
    if ok(size.0) && ok(size.1) {
        Ok(size)
    } else {
        Err(Error::invalid(
            "size",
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
    ensure_font()?;
    let size = checked_size(fig.size())?;
    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, size).into_drawing_area();
        root.fill(&WHITE).map_err(io)?;
        fig.draw(&root)?;
        root.present().map_err(io)?;
    }
    Ok(buf)
}

/// Renders a figure into `out`: PNG when it ends in `.png`, SVG otherwise. Creates missing
/// parent directories.
pub(crate) fn render_file<F: Figure>(out: &Path, fig: &F) -> Result<()> {
    let file_err = |e: &dyn std::fmt::Display| Error::io(out, std::io::Error::other(e.to_string()));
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

/// One axis: its range in data units and whether it is logarithmic.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Axis {
    pub lo: f64,
    pub hi: f64,
    pub log: bool,
}

impl Axis {
    /// Data value → axis space (log10 on a log axis); `None` when it cannot be shown.
    pub fn fwd(&self, v: f64) -> Option<f64> {
        // Beyond 1e250 differences overflow; such points are as good as infinite.
        if !v.is_finite() || v.abs() > 1e250 {
            return None;
        }
        if self.log {
            (v > 0.0).then(|| v.log10())
        } else {
            Some(v)
        }
    }
    /// Axis space → data value.
    pub fn back(&self, u: f64) -> f64 {
        if self.log { 10f64.powf(u) } else { u }
    }
    /// Low and high ends in axis space.
    fn bounds(&self) -> (f64, f64) {
        (
            self.fwd(self.lo).unwrap_or(0.0),
            self.fwd(self.hi).unwrap_or(1.0),
        )
    }
    /// True when `v` is inside the axis range.
    pub fn contains(&self, v: f64) -> bool {
        let (a, b) = self.bounds();
        let tol = 1e-9 * (b - a);
        self.fwd(v).is_some_and(|u| u >= a - tol && u <= b + tol)
    }
}

/// Validates a caller-fixed range.
pub(crate) fn check_range(name: &str, r: (f64, f64), log: bool) -> Result<(f64, f64)> {
    if !(r.0.is_finite() && r.1.is_finite() && r.1 > r.0) {
        return Err(Error::invalid(
            name,
            format!("({}, {}) must be finite with low < high", r.0, r.1),
        ));
    }
    if log && r.0 <= 0.0 {
        return Err(Error::invalid(
            name,
            format!("({}, {}) must be positive on a log axis", r.0, r.1),
        ));
    }
    Ok(r)
}

/// A range from a set of values: min/max padded by `pad` (a fraction) in axis space;
/// `None` without values.
pub(crate) fn auto_range(values: &[f64], log: bool, pad: f64) -> Option<(f64, f64)> {
    let ax = Axis {
        lo: 0.0,
        hi: 1.0,
        log,
    };
    let us: Vec<f64> = values.iter().filter_map(|&v| ax.fwd(v)).collect();
    let lo = us.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = us.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if !lo.is_finite() {
        return None;
    }
    let (lo, hi) = if hi - lo <= 1e-12 * lo.abs().max(hi.abs()).max(1e-300) {
        let h = if log { 0.5 } else { (0.1 * lo.abs()).max(1.0) };
        (lo - h, hi + h)
    } else {
        let h = pad * (hi - lo);
        (lo - h, hi + h)
    };
    Some((ax.back(lo), ax.back(hi)))
}

/// The axes of a chart: fixed ranges, else rasters' extents, else the padded data. The flag
/// tells whether there is anything to draw.
fn chart_axes(spec: &ChartSpec) -> Result<(Axis, Axis, bool)> {
    let mut xs = Vec::new();
    let mut ys = Vec::new();
    for s in &spec.series {
        for &(x, y) in &s.points {
            if x.is_finite() && y.is_finite() {
                xs.push(x);
                ys.push(y);
            }
        }
    }
    let has_data = !xs.is_empty() || !spec.rasters.is_empty();
    for a in &spec.annotations {
        match &a.shape {
            Shape::VLine(x) => xs.push(*x),
            Shape::HLine(y) => ys.push(*y),
            Shape::VBand(x0, x1) => xs.extend([*x0, *x1]),
            Shape::Segment(p, q) => {
                xs.extend([p.0, q.0]);
                ys.extend([p.1, q.1]);
            }
            Shape::Point(p) | Shape::Text(p, _) => {
                xs.push(p.0);
                ys.push(p.1);
            }
        }
    }
    let (rx, ry): (Vec<f64>, Vec<f64>) = spec
        .rasters
        .iter()
        .map(|r| ([r.x_range.0, r.x_range.1], [r.y_range.0, r.y_range.1]))
        .fold((Vec::new(), Vec::new()), |(mut a, mut b), (x, y)| {
            a.extend(x);
            b.extend(y);
            (a, b)
        });
    let pick = |fixed: Option<(f64, f64)>,
                raster: &[f64],
                data: &[f64],
                log: bool,
                name: &str|
     -> Result<(f64, f64)> {
        if let Some(r) = fixed {
            return check_range(name, r, log);
        }
        let r = if raster.is_empty() {
            auto_range(data, log, 0.05)
        } else {
            auto_range(raster, log, 0.0)
        };
        Ok(r.unwrap_or(if log { (1.0, 10.0) } else { (0.0, 1.0) }))
    };
    let (x0, x1) = pick(spec.x_range, &rx, &xs, spec.x_log, "x_range")?;
    let (y0, y1) = pick(spec.y_range, &ry, &ys, spec.y_log, "y_range")?;
    Ok((
        Axis {
            lo: x0,
            hi: x1,
            log: spec.x_log,
        },
        Axis {
            lo: y0,
            hi: y1,
            log: spec.y_log,
        },
        has_data,
    ))
}

use crate::num::clip_segment;

/// Splits a polyline into the pieces visible inside the axes (in data units). Non-finite
/// points and points a log axis cannot show break the line.
pub(crate) fn clip_polyline(points: &[(f64, f64)], xa: &Axis, ya: &Axis) -> Vec<Vec<(f64, f64)>> {
    let grow = |(a, b): (f64, f64)| {
        let e = 1e-9 * (b - a);
        (a - e, b + e)
    };
    let (bx, by) = (grow(xa.bounds()), grow(ya.bounds()));
    let back = |u: (f64, f64)| (xa.back(u.0), ya.back(u.1));
    let mut out = Vec::new();
    let mut cur: Vec<(f64, f64)> = Vec::new();
    let mut prev: Option<(f64, f64)> = None;
    let flush = |cur: &mut Vec<(f64, f64)>, out: &mut Vec<Vec<(f64, f64)>>| {
        if cur.len() >= 2 {
            out.push(std::mem::take(cur));
        } else {
            cur.clear();
        }
    };
    for &(x, y) in points {
        let p = xa.fwd(x).zip(ya.fwd(y));
        match (prev, p) {
            (Some(a), Some(b)) => match clip_segment(a, b, bx, by) {
                Some((t0, t1)) => {
                    let at = |t: f64| (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1));
                    if t0 > 0.0 || cur.is_empty() {
                        flush(&mut cur, &mut out);
                        cur.push(back(at(t0)));
                    }
                    cur.push(if t1 >= 1.0 { (x, y) } else { back(at(t1)) });
                    if t1 < 1.0 {
                        flush(&mut cur, &mut out);
                    }
                }
                None => flush(&mut cur, &mut out),
            },
            _ => flush(&mut cur, &mut out),
        }
        prev = p;
    }
    flush(&mut cur, &mut out);
    out
}

/// Tick label formatter for an axis: fixed decimals matched to the tick spacing, scientific
/// notation for very large or very small magnitudes.
pub(crate) fn tick_format(ax: &Axis, max_ticks: usize) -> impl Fn(&f64) -> String + use<> {
    let (lo, hi, log) = (ax.lo, ax.hi, ax.log);
    let step = nice_step(hi - lo, max_ticks);
    move |v: &f64| {
        let v = *v;
        if log {
            let a = v.abs();
            return if (1e-3..1e5).contains(&a) {
                let s = format!("{:.4}", v);
                let s = s.trim_end_matches('0').trim_end_matches('.').to_string();
                if s.is_empty() { "0".into() } else { s }
            } else {
                let s = format!("{:.1e}", v);
                s.replace(".0e", "e")
            };
        }
        let span = hi - lo;
        let mag = lo.abs().max(hi.abs());
        if step > 0.0 && v.abs() < 1e-9 * span {
            return "0".into();
        }
        if mag >= 1e5 || (mag < 1e-3 && mag > 0.0) {
            let d = ((mag / step).log10().ceil() as i64).clamp(1, 5) as usize;
            let s = format!("{:.*e}", d, v);
            // Trim "1.50e5" → "1.5e5".
            match s.split_once('e') {
                Some((m, e)) if m.contains('.') => {
                    let m = m.trim_end_matches('0').trim_end_matches('.');
                    format!("{m}e{e}")
                }
                _ => s,
            }
        } else {
            let d = if step > 0.0 {
                ((-step.log10()).ceil().max(0.0) as usize).min(8)
            } else {
                2
            };
            format!("{:.*}", d, v)
        }
    }
}

/// The tick spacing plotters chooses on a linear axis: the smallest 1, 2 or 5 × 10^k with at
/// most `max_ticks` ticks in the span.
fn nice_step(span: f64, max_ticks: usize) -> f64 {
    if !(span.is_finite() && span > 0.0) {
        return 1.0;
    }
    let e = span.log10().floor() as i32;
    let mut best = 10f64.powi(e + 1);
    for k in (e - 3..=e + 1).rev() {
        for m in [1.0, 0.5, 0.2] {
            let cand = m * 10f64.powi(k);
            if 1.0 + (span / cand).floor() <= max_ticks as f64 {
                best = cand;
            } else {
                return best;
            }
        }
    }
    best
}

/// Plotters colour of an [`Rgb`].
pub(crate) fn rgb(c: Rgb) -> RGBColor {
    RGBColor(c.0, c.1, c.2)
}

/// Draws markers at data points (all inside the axes).
fn draw_markers<DB, X, Y>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<X, Y>>,
    pts: Vec<(f64, f64)>,
    m: Marker,
    size: u32,
    c: RGBColor,
) -> Result<()>
where
    DB: DrawingBackend,
    X: plotters::coord::ranged1d::Ranged<ValueType = f64>,
    Y: plotters::coord::ranged1d::Ranged<ValueType = f64>,
{
    let s = size as i32;
    let thin = c.stroke_width(2);
    let it = pts.into_iter();
    match m {
        Marker::Circle => chart
            .draw_series(it.map(|p| Circle::new(p, size, c.filled())))
            .map(|_| ()),
        Marker::Cross => chart
            .draw_series(it.map(|p| Cross::new(p, size, thin)))
            .map(|_| ()),
        Marker::Plus => chart
            .draw_series(it.map(|p| {
                EmptyElement::at(p)
                    + PathElement::new(vec![(-s, 0), (s, 0)], thin)
                    + PathElement::new(vec![(0, -s), (0, s)], thin)
            }))
            .map(|_| ()),
        Marker::Square => chart
            .draw_series(
                it.map(|p| EmptyElement::at(p) + Rectangle::new([(-s, -s), (s, s)], c.filled())),
            )
            .map(|_| ()),
        Marker::Triangle => chart
            .draw_series(it.map(|p| TriangleMarker::new(p, size + 1, c.filled())))
            .map(|_| ()),
    }
    .map_err(io)
}

/// Draws a [`ChartSpec`] on `area`; `show_x_desc` false hides the x-axis label (stacked
/// panels share the bottom one); `y_label_w` fixes the y label area's width (to align
/// stacked panels).
pub(crate) fn draw_chart<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    spec: &ChartSpec,
    show_x_desc: bool,
    y_label_w: Option<u32>,
) -> Result<()> {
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
        ),
    }
}

/// Width in pixels of the y label area of a chart (see [`draw_chart`]).
pub(crate) fn chart_y_label_width(spec: &ChartSpec) -> Result<u32> {
    Ok(y_label_width(&chart_axes(spec)?.1))
}

/// Width in pixels of the y label area: the widest tick label plus the axis description.
fn y_label_width(ya: &Axis) -> u32 {
    let f = tick_format(ya, Y_TICKS);
    let (a, b) = ya.bounds();
    let widest = (0..=8)
        .map(|i| f(&ya.back(a + (b - a) * i as f64 / 8.0)).chars().count())
        .max()
        .unwrap_or(4);
    (36 + 8 * widest as u32).clamp(56, 140)
}

/// Plotters position of a legend.
fn legend_position(p: LegendPos) -> SeriesLabelPosition {
    match p {
        LegendPos::UpperRight | LegendPos::Hidden | LegendPos::Best => {
            SeriesLabelPosition::UpperRight
        }
        LegendPos::UpperLeft => SeriesLabelPosition::UpperLeft,
        LegendPos::LowerRight => SeriesLabelPosition::LowerRight,
        LegendPos::LowerLeft => SeriesLabelPosition::LowerLeft,
        LegendPos::UpperMiddle => SeriesLabelPosition::UpperMiddle,
        LegendPos::LowerMiddle => SeriesLabelPosition::LowerMiddle,
    }
}

/// The corner whose legend box covers the fewest curve points (upper right on ties).
fn best_legend(spec: &ChartSpec, xa: &Axis, ya: &Axis, plot_px: (u32, u32)) -> SeriesLabelPosition {
    let mut labels: Vec<&str> = spec.rasters.iter().map(|r| r.label.as_str()).collect();
    labels.extend(spec.series.iter().map(|s| s.label.as_str()));
    labels.extend(
        spec.annotations
            .iter()
            .filter(|a| !matches!(a.shape, Shape::Text(..)))
            .map(|a| a.label.as_str()),
    );
    labels.retain(|l| !l.is_empty());
    let chars = labels.iter().map(|l| l.chars().count()).max().unwrap_or(0) as f64;
    let (pw, ph) = (plot_px.0.max(1) as f64, plot_px.1.max(1) as f64);
    // Legend box in plot fractions (font 14 px ≈ 7.5 px per character, 20 px per row).
    let bw = ((chars * 8.5 + 70.0) / pw).min(1.0);
    let bh = ((labels.len() as f64 * 22.0 + 24.0) / ph).min(1.0);
    let (bx, by) = (xa.bounds(), ya.bounds());
    let norm = |p: (f64, f64)| -> Option<(f64, f64)> {
        let (u, v) = (xa.fwd(p.0)?, ya.fwd(p.1)?);
        Some(((u - bx.0) / (bx.1 - bx.0), (v - by.0) / (by.1 - by.0)))
    };
    // Sample every visible piece finely enough to see lines crossing the box.
    let mut pts: Vec<(f64, f64)> = Vec::new();
    let mut add_line = |line: &[(f64, f64)]| {
        for piece in clip_polyline(line, xa, ya) {
            let q: Vec<(f64, f64)> = piece.iter().filter_map(|&p| norm(p)).collect();
            for w in q.windows(2) {
                let n = (((w[1].0 - w[0].0).abs() + (w[1].1 - w[0].1).abs()) / 0.01)
                    .ceil()
                    .min(200.0) as usize;
                for k in 0..=n.max(1) {
                    let t = k as f64 / n.max(1) as f64;
                    pts.push((
                        w[0].0 + t * (w[1].0 - w[0].0),
                        w[0].1 + t * (w[1].1 - w[0].1),
                    ));
                }
            }
        }
    };
    for s in &spec.series {
        if s.style.line == LineKind::None {
            continue;
        }
        add_line(&s.points);
    }
    for a in &spec.annotations {
        match &a.shape {
            Shape::VLine(x) => add_line(&[(*x, ya.lo), (*x, ya.hi)]),
            Shape::HLine(y) => add_line(&[(xa.lo, *y), (xa.hi, *y)]),
            Shape::Segment(p, q) => add_line(&[*p, *q]),
            _ => {}
        }
    }
    let mut marks: Vec<(f64, f64)> = spec
        .series
        .iter()
        .filter(|s| s.style.marker.is_some())
        .flat_map(|s| s.points.iter().filter_map(|&p| norm(p)))
        .collect();
    marks.extend(spec.annotations.iter().filter_map(|a| match &a.shape {
        Shape::Point(p) | Shape::Text(p, _) => norm(*p),
        _ => None,
    }));
    let corners = [
        (
            SeriesLabelPosition::UpperRight,
            (1.0 - bw, 1.0),
            (1.0 - bh, 1.0),
        ),
        (SeriesLabelPosition::UpperLeft, (0.0, bw), (1.0 - bh, 1.0)),
        (SeriesLabelPosition::LowerRight, (1.0 - bw, 1.0), (0.0, bh)),
        (SeriesLabelPosition::LowerLeft, (0.0, bw), (0.0, bh)),
    ];
    let inside = |p: &(f64, f64), x: (f64, f64), y: (f64, f64)| {
        p.0 >= x.0 && p.0 <= x.1 && p.1 >= y.0 && p.1 <= y.1
    };
    let mut best = (SeriesLabelPosition::UpperRight, usize::MAX);
    for (pos, x, y) in corners {
        // A hidden marker costs as much as a long stretch of line.
        let cost = pts.iter().filter(|p| inside(p, x, y)).count()
            + 50 * marks.iter().filter(|p| inside(p, x, y)).count();
        if cost < best.1 {
            best = (pos, cost);
        }
    }
    best.0
}

/// Merges the shaded cells of a raster into rectangles (runs along x, stacked along y while
/// the runs repeat); returns cell-index rectangles `(i0, i1, j0, j1)`, ends exclusive.
pub(crate) fn raster_rects(r: &Raster) -> Vec<(usize, usize, usize, usize)> {
    let mut done = Vec::new();
    let mut open: Vec<(usize, usize, usize)> = Vec::new();
    for j in 0..=r.ny {
        let mut runs = Vec::new();
        if j < r.ny {
            let row = &r.cells[j * r.nx..(j + 1) * r.nx];
            let mut i = 0;
            while i < r.nx {
                if row[i] {
                    let i0 = i;
                    while i < r.nx && row[i] {
                        i += 1;
                    }
                    runs.push((i0, i));
                } else {
                    i += 1;
                }
            }
        }
        let mut next = Vec::new();
        for &(i0, i1, j0) in &open {
            if runs.contains(&(i0, i1)) {
                next.push((i0, i1, j0));
            } else {
                done.push((i0, i1, j0, j));
            }
        }
        for &(i0, i1) in &runs {
            if !open.iter().any(|&(a, b, _)| (a, b) == (i0, i1)) {
                next.push((i0, i1, j));
            }
        }
        open = next;
    }
    done
}

/// Intersection of a data-space rectangle with the axes, if not empty.
fn clip_rect(x: (f64, f64), y: (f64, f64), xa: &Axis, ya: &Axis) -> Option<[(f64, f64); 2]> {
    let (x0, x1) = (x.0.max(xa.lo), x.1.min(xa.hi));
    let (y0, y1) = (y.0.max(ya.lo), y.1.min(ya.hi));
    (x1 > x0 && y1 > y0).then_some([(x0, y0), (x1, y1)])
}

/// Pixel-space arrowheads along the visible pieces of a curve: anchor (data) and unit
/// direction (pixels).
fn arrow_sites(
    pieces: &[Vec<(f64, f64)>],
    n: usize,
    to_px: &dyn Fn((f64, f64)) -> (f64, f64),
) -> Vec<((f64, f64), (f64, f64))> {
    let px: Vec<Vec<(f64, f64)>> = pieces
        .iter()
        .map(|p| p.iter().map(|&q| to_px(q)).collect())
        .collect();
    let seg_len = |a: (f64, f64), b: (f64, f64)| ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
    let total: f64 = px
        .iter()
        .map(|p| p.windows(2).map(|w| seg_len(w[0], w[1])).sum::<f64>())
        .sum();
    if n == 0 || total < 40.0 {
        return Vec::new();
    }
    // Position at arclength s along piece k: (segment index, fraction).
    let mut out = Vec::new();
    for a in 0..n {
        let target = total * (a as f64 + 0.5) / n as f64;
        let mut acc = 0.0;
        'find: for (k, p) in px.iter().enumerate() {
            for (i, w) in p.windows(2).enumerate() {
                let l = seg_len(w[0], w[1]);
                if acc + l >= target && l > 0.0 {
                    let t = (target - acc) / l;
                    let d = pieces[k][i];
                    let e = pieces[k][i + 1];
                    let anchor = (d.0 + t * (e.0 - d.0), d.1 + t * (e.1 - d.1));
                    // Direction: chord over about ±8 px of the pixel polyline.
                    let at = |s: f64| -> (f64, f64) {
                        let mut acc2 = 0.0;
                        for v in p.windows(2) {
                            let l2 = seg_len(v[0], v[1]);
                            if acc2 + l2 >= s && l2 > 0.0 {
                                let u = (s - acc2) / l2;
                                return (
                                    v[0].0 + u * (v[1].0 - v[0].0),
                                    v[0].1 + u * (v[1].1 - v[0].1),
                                );
                            }
                            acc2 += l2;
                        }
                        *p.last().unwrap_or(&(0.0, 0.0))
                    };
                    let local: f64 = p
                        .windows(2)
                        .take(i)
                        .map(|v| seg_len(v[0], v[1]))
                        .sum::<f64>()
                        + t * l;
                    let (p0, p1) = (at((local - 8.0).max(0.0)), at(local + 8.0));
                    let dl = seg_len(p0, p1);
                    if dl > 1e-9 {
                        out.push((anchor, ((p1.0 - p0.0) / dl, (p1.1 - p0.1) / dl)));
                    }
                    break 'find;
                }
                acc += l;
            }
        }
    }
    out
}

#[allow(clippy::too_many_arguments)]
fn draw_body<DB, X, Y>(
    area: &DrawingArea<DB, Shift>,
    spec: &ChartSpec,
    xa: &Axis,
    ya: &Axis,
    xs: X,
    ys: Y,
    (show_x_desc, y_label_w): (bool, u32),
    has_data: bool,
) -> Result<()>
where
    DB: DrawingBackend,
    X: AsRangedCoord<Value = f64>,
    Y: AsRangedCoord<Value = f64>,
    X::CoordDescType: ValueFormatter<f64>,
    Y::CoordDescType: ValueFormatter<f64>,
{
    let mut b = ChartBuilder::on(area);
    b.margin(10).margin_right(24);
    if !spec.title.is_empty() {
        b.caption(&spec.title, (FAMILY, 24));
    }
    b.x_label_area_size(if show_x_desc { 46 } else { 26 })
        .y_label_area_size(y_label_w);
    let mut chart = b.build_cartesian_2d(xs, ys).map_err(io)?;
    let mut labelled = false;

    // Shaded rasters and bands under everything.
    for r in &spec.rasters {
        let fill = rgb(r.color.lighten(r.lighten));
        let dx = (r.x_range.1 - r.x_range.0) / r.nx.max(1) as f64;
        let dy = (r.y_range.1 - r.y_range.0) / r.ny.max(1) as f64;
        let rects: Vec<[(f64, f64); 2]> = raster_rects(r)
            .into_iter()
            .filter_map(|(i0, i1, j0, j1)| {
                let x = (r.x_range.0 + i0 as f64 * dx, r.x_range.0 + i1 as f64 * dx);
                let y = (r.y_range.0 + j0 as f64 * dy, r.y_range.0 + j1 as f64 * dy);
                clip_rect(x, y, xa, ya)
            })
            .collect();
        // An outline of the fill colour hides anti-aliasing seams between rectangles.
        chart
            .draw_series(
                rects
                    .iter()
                    .map(|&c| Rectangle::new(c, fill.stroke_width(1))),
            )
            .map_err(io)?;
        let anno = chart
            .draw_series(rects.iter().map(|&c| Rectangle::new(c, fill.filled())))
            .map_err(io)?;
        if !r.label.is_empty() {
            labelled = true;
            anno.label(r.label.clone())
                .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 22, y + 6)], fill.filled()));
        }
    }
    for a in &spec.annotations {
        if let Shape::VBand(x0, x1) = a.shape {
            let c = a.style.color.unwrap_or(Rgb::GREY);
            let fill = rgb(c.lighten(0.75));
            let rect = clip_rect((x0.min(x1), x0.max(x1)), (ya.lo, ya.hi), xa, ya);
            let anno = chart
                .draw_series(rect.into_iter().map(|c| Rectangle::new(c, fill.filled())))
                .map_err(io)?;
            if !a.label.is_empty() {
                labelled = true;
                anno.label(a.label.clone()).legend(move |(x, y)| {
                    Rectangle::new([(x, y - 6), (x + 22, y + 6)], fill.filled())
                });
            }
        }
    }

    let (fx, fy) = (tick_format(xa, X_TICKS), tick_format(ya, Y_TICKS));
    let mut mesh = chart.configure_mesh();
    mesh.x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .x_labels(X_TICKS)
        .y_labels(Y_TICKS)
        .max_light_lines(0)
        .label_style((FAMILY, 15))
        .axis_desc_style((FAMILY, 18))
        .bold_line_style(RGBColor(205, 205, 205))
        .light_line_style(RGBColor(238, 238, 238))
        .y_desc(spec.y_label.clone());
    if show_x_desc {
        mesh.x_desc(spec.x_label.clone());
    }
    mesh.draw().map_err(io)?;

    // Series.
    for (idx, s) in spec.series.iter().enumerate() {
        let c = rgb(s.style.color.unwrap_or(Rgb::palette(idx)));
        labelled |= draw_series_like(&mut chart, &s.points, &s.style, c, &s.label, xa, ya)?;
    }

    // Annotations.
    for a in &spec.annotations {
        let c = rgb(a.style.color.unwrap_or(Rgb::BLACK));
        let label = &a.label;
        match &a.shape {
            Shape::VBand(..) => {}
            Shape::VLine(x) => {
                let pts = if xa.contains(*x) {
                    vec![(*x, ya.lo), (*x, ya.hi)]
                } else {
                    vec![]
                };
                let st = Style {
                    marker: None,
                    arrows: 0,
                    ..a.style.clone()
                };
                labelled |= draw_series_like(&mut chart, &pts, &st, c, label, xa, ya)?;
            }
            Shape::HLine(y) => {
                let pts = if ya.contains(*y) {
                    vec![(xa.lo, *y), (xa.hi, *y)]
                } else {
                    vec![]
                };
                let st = Style {
                    marker: None,
                    arrows: 0,
                    ..a.style.clone()
                };
                labelled |= draw_series_like(&mut chart, &pts, &st, c, label, xa, ya)?;
            }
            Shape::Segment(p, q) => {
                let st = Style {
                    marker: None,
                    ..a.style.clone()
                };
                labelled |= draw_series_like(&mut chart, &[*p, *q], &st, c, label, xa, ya)?;
                if let Some(m) = a.style.marker {
                    let ends = [*p, *q]
                        .into_iter()
                        .filter(|e| xa.contains(e.0) && ya.contains(e.1))
                        .collect();
                    draw_markers(&mut chart, ends, m, a.style.marker_size, c)?;
                }
            }
            Shape::Point(p) => {
                let st = Style {
                    line: LineKind::None,
                    marker: Some(a.style.marker.unwrap_or(Marker::Plus)),
                    ..a.style.clone()
                };
                labelled |= draw_series_like(&mut chart, &[*p], &st, c, label, xa, ya)?;
            }
            Shape::Text(p, text) => {
                if xa.contains(p.0) && ya.contains(p.1) {
                    let font = (FAMILY, 14).into_font().color(&c);
                    chart
                        .draw_series(std::iter::once(Text::new(text.clone(), *p, font)))
                        .map_err(io)?;
                }
            }
        }
    }

    if !has_data {
        let mid = (
            xa.back((xa.bounds().0 + xa.bounds().1) / 2.0),
            ya.back((ya.bounds().0 + ya.bounds().1) / 2.0),
        );
        let font = (FAMILY, 18).into_font().color(&RGBColor(150, 0, 0)).pos(
            plotters::style::text_anchor::Pos::new(
                plotters::style::text_anchor::HPos::Center,
                plotters::style::text_anchor::VPos::Center,
            ),
        );
        chart
            .draw_series(std::iter::once(Text::new(
                "no finite data to plot",
                mid,
                font,
            )))
            .map_err(io)?;
    }

    let (xa_c, ya_c) = (*xa, *ya);
    let plot_px = chart.plotting_area().dim_in_pixel();
    if labelled && spec.legend != LegendPos::Hidden {
        chart
            .configure_series_labels()
            .position(match spec.legend {
                LegendPos::Best => best_legend(spec, &xa_c, &ya_c, plot_px),
                p => legend_position(p),
            })
            .background_style(WHITE.mix(0.88))
            .border_style(RGBColor(150, 150, 150))
            .label_font((FAMILY, 16))
            .margin(12)
            .legend_area_size(30)
            .draw()
            .map_err(io)?;
    }
    Ok(())
}

/// Draws one polyline/marker set (clipped) with its legend entry and arrows; returns whether
/// a legend entry was added.
fn draw_series_like<'a, DB, X, Y>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
    points: &[(f64, f64)],
    st: &Style,
    c: RGBColor,
    label: &str,
    xa: &Axis,
    ya: &Axis,
) -> Result<bool>
where
    DB: DrawingBackend,
    X: plotters::coord::ranged1d::Ranged<ValueType = f64>,
    Y: plotters::coord::ranged1d::Ranged<ValueType = f64>,
    DB: 'a,
{
    let line = c.stroke_width(st.width.max(1));
    let pieces = if st.line == LineKind::None {
        Vec::new()
    } else {
        clip_polyline(points, xa, ya)
    };
    for p in &pieces {
        match st.line {
            LineKind::Solid => chart.draw_series(LineSeries::new(p.iter().copied(), line)),
            LineKind::Dashed => {
                chart.draw_series(DashedLineSeries::new(p.iter().copied(), 9, 6, line))
            }
            LineKind::Dotted => {
                chart.draw_series(DashedLineSeries::new(p.iter().copied(), 2, 5, line))
            }
            LineKind::None => unreachable!("no pieces without a line"),
        }
        .map_err(io)?;
    }
    if let Some(m) = st.marker {
        let inside: Vec<(f64, f64)> = points
            .iter()
            .copied()
            .filter(|p| xa.contains(p.0) && ya.contains(p.1))
            .collect();
        draw_markers(chart, inside, m, st.marker_size, c)?;
    }
    if st.arrows > 0 && !pieces.is_empty() {
        let to_px = |q: (f64, f64)| {
            let b = chart.backend_coord(&q);
            (b.0 as f64, b.1 as f64)
        };
        let sites = arrow_sites(&pieces, st.arrows, &to_px);
        let sz = 4.0 + st.width as f64 * 2.0;
        chart
            .draw_series(sites.into_iter().map(|(anchor, (ux, uy))| {
                let (nx, ny) = (-uy, ux);
                let tip = ((ux * sz) as i32, (uy * sz) as i32);
                let b1 = (
                    (-ux * sz * 0.6 + nx * sz * 0.6) as i32,
                    (-uy * sz * 0.6 + ny * sz * 0.6) as i32,
                );
                let b2 = (
                    (-ux * sz * 0.6 - nx * sz * 0.6) as i32,
                    (-uy * sz * 0.6 - ny * sz * 0.6) as i32,
                );
                EmptyElement::at(anchor) + Polygon::new(vec![tip, b1, b2], c.filled())
            }))
            .map_err(io)?;
    }
    if label.is_empty() {
        return Ok(false);
    }
    // Legend sample: a 22 px line (dashed/dotted as the series), or the marker alone.
    let anno = chart
        .draw_series(std::iter::empty::<PathElement<(f64, f64)>>())
        .map_err(io)?;
    let anno = anno.label(label.to_string());
    let size = st.marker_size.clamp(3, 5);
    let s = size as i32;
    let thin = c.stroke_width(2);
    match (st.line, st.marker) {
        (LineKind::None, Some(Marker::Circle)) => {
            anno.legend(move |(x, y)| Circle::new((x + 11, y), size, c.filled()))
        }
        (LineKind::None, Some(Marker::Cross)) => {
            anno.legend(move |(x, y)| Cross::new((x + 11, y), size, thin))
        }
        (LineKind::None, Some(Marker::Square)) => anno.legend(move |(x, y)| {
            Rectangle::new([(x + 11 - s, y - s), (x + 11 + s, y + s)], c.filled())
        }),
        (LineKind::None, Some(Marker::Triangle)) => {
            anno.legend(move |(x, y)| TriangleMarker::new((x + 11, y), size + 1, c.filled()))
        }
        (LineKind::None, Some(Marker::Plus)) => anno.legend(move |(x, y)| {
            PathElement::new(
                vec![
                    (x + 11 - s, y),
                    (x + 11 + s, y),
                    (x + 11, y),
                    (x + 11, y - s),
                    (x + 11, y + s),
                ],
                thin,
            )
        }),
        (LineKind::Dashed, _) => anno.legend(move |(x, y)| {
            plotters::element::DashedPathElement::new(vec![(x, y), (x + 22, y)], 6, 3, line)
        }),
        (LineKind::Dotted, _) => anno.legend(move |(x, y)| {
            plotters::element::DashedPathElement::new(vec![(x, y), (x + 22, y)], 2, 4, line)
        }),
        _ => anno.legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], line)),
    };
    Ok(true)
}
