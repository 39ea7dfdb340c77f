//! The legend and the text labels of a chart, placed by [`super::place`] where they hide no
//! data, inside the plotting area when there is room and in a column to its right otherwise.

use super::place::{ChartLayout, Occupancy, Prefer, PxRect, free_spot};
use super::*;

/// Legend font size and text-label font size, in pixels.
const LEGEND_FONT: u32 = 16;
const LABEL_FONT: u32 = 14;
/// Padding inside the legend box, the sample's width, and the gap kept around boxes.
const PAD: f64 = 10.0;
const SAMPLE_W: f64 = 30.0;
const GAP: f64 = 3.0;

/// How a legend entry is shown.
#[derive(Debug, Clone, Copy)]
pub(super) enum Sample {
    Fill(Rgb),
    Line(LineKind, Rgb, u32),
    Marker(Marker, Rgb, u32),
}

/// One legend row.
#[derive(Debug, Clone)]
pub(super) struct Entry {
    pub label: String,
    pub sample: Sample,
}

/// The legend rows of a chart, in drawing order (rasters, bands, series, annotations).
pub(super) fn legend_entries(spec: &ChartSpec) -> Vec<Entry> {
    let mut out = Vec::new();
    for r in &spec.rasters {
        if !r.label.is_empty() {
            out.push(Entry {
                label: r.label.clone(),
                sample: Sample::Fill(r.color.lighten(r.lighten)),
            });
        }
    }
    for a in &spec.annotations {
        if let Shape::VBand(..) = a.shape
            && !a.label.is_empty()
        {
            out.push(Entry {
                label: a.label.clone(),
                sample: Sample::Fill(a.style.color.unwrap_or(Rgb::GREY).lighten(0.75)),
            });
        }
    }
    let line_sample = |st: &Style, c: Rgb| match (st.line, st.marker) {
        (LineKind::None, Some(m)) => Sample::Marker(m, c, st.marker_size.clamp(3, 5)),
        (LineKind::None, None) => Sample::Marker(Marker::Plus, c, 4),
        (k, _) => Sample::Line(k, c, st.width.max(1)),
    };
    for (i, s) in spec.series.iter().enumerate() {
        if !s.label.is_empty() {
            let c = s.style.color.unwrap_or(Rgb::palette(i));
            out.push(Entry {
                label: s.label.clone(),
                sample: line_sample(&s.style, c),
            });
        }
    }
    for a in &spec.annotations {
        if a.label.is_empty() {
            continue;
        }
        let c = a.style.color.unwrap_or(Rgb::BLACK);
        let sample = match a.shape {
            Shape::VLine(_) | Shape::HLine(_) | Shape::Segment(..) => {
                Sample::Line(a.style.line, c, a.style.width.max(1))
            }
            Shape::Point(_) => Sample::Marker(
                a.style.marker.unwrap_or(Marker::Plus),
                c,
                a.style.marker_size.clamp(3, 5),
            ),
            Shape::VBand(..) | Shape::Text(..) => continue,
        };
        out.push(Entry {
            label: a.label.clone(),
            sample,
        });
    }
    out
}

/// Marks everything the chart plots (lines, markers, raster edges) in pixels of the area.
pub(super) fn occupancy(
    spec: &ChartSpec,
    xa: &Axis,
    ya: &Axis,
    layout: &ChartLayout,
    size: (u32, u32),
) -> Occupancy {
    let mut occ = Occupancy::new(size.0, size.1);
    let px = |p: (f64, f64)| layout.to_px(p);
    let line = |occ: &mut Occupancy, pts: &[(f64, f64)], width: u32| {
        let r = width as f64 / 2.0 + 1.5;
        for piece in clip_polyline(pts, xa, ya) {
            let q: Vec<(f64, f64)> = piece.iter().filter_map(|&p| px(p)).collect();
            if q.len() == 1 {
                occ.mark(q[0], r);
            }
            for w in q.windows(2) {
                occ.mark_segment(w[0], w[1], r);
            }
        }
    };
    let inside = |p: &(f64, f64)| xa.contains(p.0) && ya.contains(p.1);
    for s in &spec.series {
        if s.style.line != LineKind::None {
            line(&mut occ, &s.points, s.style.width);
        }
        if s.style.marker.is_some() {
            for p in s.points.iter().filter(|p| inside(p)) {
                if let Some(q) = px(*p) {
                    occ.mark(q, s.style.marker_size as f64 + 2.0);
                }
            }
        }
    }
    for a in &spec.annotations {
        let w = a.style.width;
        match &a.shape {
            Shape::VLine(x) => line(&mut occ, &[(*x, ya.lo), (*x, ya.hi)], w),
            Shape::HLine(y) => line(&mut occ, &[(xa.lo, *y), (xa.hi, *y)], w),
            Shape::VBand(x0, x1) => {
                line(&mut occ, &[(*x0, ya.lo), (*x0, ya.hi)], 1);
                line(&mut occ, &[(*x1, ya.lo), (*x1, ya.hi)], 1);
            }
            Shape::Segment(p, q) => {
                line(&mut occ, &[*p, *q], w);
                if a.style.marker.is_some() {
                    for e in [p, q].into_iter().filter(|e| inside(e)) {
                        if let Some(e) = px(*e) {
                            occ.mark(e, a.style.marker_size as f64 + 2.0);
                        }
                    }
                }
            }
            Shape::Point(p) => {
                if inside(p)
                    && let Some(q) = px(*p)
                {
                    occ.mark(q, a.style.marker_size as f64 + 2.0);
                }
            }
            Shape::Text(..) => {}
        }
    }
    // Raster edges: the borders between shaded and unshaded cells.
    for r in &spec.rasters {
        let dx = (r.x_range.1 - r.x_range.0) / r.nx.max(1) as f64;
        let dy = (r.y_range.1 - r.y_range.0) / r.ny.max(1) as f64;
        let at = |i: usize, j: usize| r.cells[j * r.nx + i];
        let (x0, y0) = (r.x_range.0, r.y_range.0);
        for j in 0..r.ny {
            for i in 0..r.nx {
                if i + 1 < r.nx && at(i, j) != at(i + 1, j) {
                    let x = x0 + (i + 1) as f64 * dx;
                    line(
                        &mut occ,
                        &[(x, y0 + j as f64 * dy), (x, y0 + (j + 1) as f64 * dy)],
                        1,
                    );
                }
                if j + 1 < r.ny && at(i, j) != at(i, j + 1) {
                    let y = y0 + (j + 1) as f64 * dy;
                    line(
                        &mut occ,
                        &[(x0 + i as f64 * dx, y), (x0 + (i + 1) as f64 * dx, y)],
                        1,
                    );
                }
            }
        }
    }
    occ.finish();
    occ
}

/// Text width and height in pixels at `size` (estimated with the bundled font).
pub(super) fn text_size<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    text: &str,
    size: u32,
) -> (f64, f64) {
    let style: TextStyle = (FAMILY, size).into_font().into();
    area.estimate_text_size(text, &style).map_or_else(
        |_| (0.6 * size as f64 * text.chars().count() as f64, size as f64),
        |(w, h)| (w as f64, h as f64),
    )
}

/// Legend box size and row height.
pub(super) fn legend_size<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[Entry],
) -> ((f64, f64), f64) {
    let mut w: f64 = 0.0;
    let mut h: f64 = LEGEND_FONT as f64;
    for e in entries {
        let (tw, th) = text_size(area, &e.label, LEGEND_FONT);
        w = w.max(tw);
        h = h.max(th);
    }
    let row = h + 6.0;
    (
        (
            PAD + SAMPLE_W + 8.0 + w + PAD,
            2.0 * PAD + row * entries.len() as f64 - 6.0,
        ),
        row,
    )
}

/// Where the legend and the labels go.
#[derive(Debug, Clone)]
pub(super) struct Placement {
    pub legend: Option<PxRect>,
    /// Per text annotation drawn: its index in `spec.annotations` and its box.
    pub labels: Vec<(usize, PxRect)>,
    /// Height of the band under the chart taken by the boxes that found no free spot inside
    /// (0 when everything fits inside).
    pub band_h: f64,
}

/// Places the legend (size `legend`) and the labels (`labels`: index, anchor pixel, size)
/// inside `layout.plot` where they cover nothing, the legend trying corner `corner` first (see
/// [`Prefer::Corners`]); what does not fit flows in rows through a band under the chart that
/// starts at `band.1` and spans `band.0` (x from, x to).
pub(super) fn place(
    occ: &Occupancy,
    layout: &ChartLayout,
    legend: Option<(f64, f64)>,
    labels: &[(usize, (f64, f64), (f64, f64))],
    band: ((f64, f64), f64),
    corner: u8,
) -> Placement {
    let mut taken: Vec<PxRect> = Vec::new();
    let mut outside: Vec<(Option<usize>, (f64, f64))> = Vec::new();
    let mut out = Placement {
        legend: None,
        labels: Vec::new(),
        band_h: 0.0,
    };
    if let Some(size) = legend {
        match free_spot(
            occ,
            size,
            layout.plot,
            6.0,
            &taken,
            GAP,
            Prefer::Corners(corner),
        ) {
            Some(r) => {
                taken.push(r);
                out.legend = Some(r);
            }
            None => outside.push((None, size)),
        }
    }
    for &(i, anchor, size) in labels {
        match free_spot(
            occ,
            size,
            layout.plot,
            2.0,
            &taken,
            GAP,
            Prefer::Near(anchor),
        ) {
            Some(r) => {
                taken.push(r);
                out.labels.push((i, r));
            }
            None => outside.push((Some(i), size)),
        }
    }
    // Rows, left to right, wrapping at the band's right end.
    let ((bx0, bx1), by0) = band;
    let (mut x, mut y, mut row_h) = (bx0, by0, 0.0f64);
    for (which, size) in outside {
        if x > bx0 && x + size.0 > bx1 {
            x = bx0;
            y += row_h + 6.0;
            row_h = 0.0;
        }
        let r = PxRect::at(x, y, size.0, size.1);
        x += size.0 + 12.0;
        row_h = row_h.max(size.1);
        out.band_h = out.band_h.max(y + size.1 - by0);
        match which {
            None => out.legend = Some(r),
            Some(i) => out.labels.push((i, r)),
        }
    }
    out.labels.sort_by_key(|l| l.0);
    out
}

/// Draws the legend box at `r`.
pub(super) fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[Entry],
    r: PxRect,
    row: f64,
) -> Result<()> {
    let c = |x: f64, y: f64| (x.round() as i32, y.round() as i32);
    area.draw(&Rectangle::new(
        [c(r.x0, r.y0), c(r.x1, r.y1)],
        WHITE.mix(0.9).filled(),
    ))
    .map_err(io)?;
    area.draw(&Rectangle::new(
        [c(r.x0, r.y0), c(r.x1, r.y1)],
        RGBColor(150, 150, 150),
    ))
    .map_err(io)?;
    let font = (FAMILY, LEGEND_FONT).into_font().color(&BLACK).pos(
        plotters::style::text_anchor::Pos::new(
            plotters::style::text_anchor::HPos::Left,
            plotters::style::text_anchor::VPos::Center,
        ),
    );
    for (k, e) in entries.iter().enumerate() {
        let yc = r.y0 + PAD + row * k as f64 + (row - 6.0) / 2.0;
        let (x0, x1) = (r.x0 + PAD, r.x0 + PAD + SAMPLE_W);
        match e.sample {
            Sample::Fill(col) => area
                .draw(&Rectangle::new(
                    [c(x0, yc - 6.0), c(x1, yc + 6.0)],
                    body::rgb(col).filled(),
                ))
                .map_err(io)?,
            Sample::Line(kind, col, w) => {
                let st = body::rgb(col).stroke_width(w);
                let pts = vec![c(x0, yc), c(x1, yc)];
                match kind {
                    LineKind::Dashed => area
                        .draw(&plotters::element::DashedPathElement::new(pts, 6, 3, st))
                        .map_err(io)?,
                    LineKind::Dotted => area
                        .draw(&plotters::element::DashedPathElement::new(pts, 2, 4, st))
                        .map_err(io)?,
                    _ => area.draw(&PathElement::new(pts, st)).map_err(io)?,
                }
            }
            Sample::Marker(m, col, size) => {
                let p = c((x0 + x1) / 2.0, yc);
                let col = body::rgb(col);
                let s = size as i32;
                let thin = col.stroke_width(2);
                match m {
                    Marker::Circle => area.draw(&Circle::new(p, size, col.filled())),
                    Marker::Cross => area.draw(&Cross::new(p, size, thin)),
                    Marker::Square => area.draw(&Rectangle::new(
                        [(p.0 - s, p.1 - s), (p.0 + s, p.1 + s)],
                        col.filled(),
                    )),
                    Marker::Triangle => area.draw(&TriangleMarker::new(p, size + 1, col.filled())),
                    Marker::Plus => area
                        .draw(&PathElement::new(
                            vec![(p.0 - s, p.1), (p.0 + s, p.1)],
                            thin,
                        ))
                        .and_then(|_| {
                            area.draw(&PathElement::new(
                                vec![(p.0, p.1 - s), (p.0, p.1 + s)],
                                thin,
                            ))
                        }),
                }
                .map_err(io)?
            }
        }
        area.draw(&Text::new(e.label.clone(), c(x1 + 8.0, yc), font.clone()))
            .map_err(io)?;
    }
    Ok(())
}

/// Draws a text label with its top-left corner at `r`'s.
pub(super) fn draw_label<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    text: &str,
    color: Rgb,
    r: PxRect,
) -> Result<()> {
    let font = (FAMILY, LABEL_FONT).into_font().color(&body::rgb(color));
    area.draw(&Text::new(
        text.to_string(),
        (r.x0.round() as i32, r.y0.round() as i32),
        font,
    ))
    .map_err(io)
}

/// The label font size (for measuring).
pub(super) const fn label_font() -> u32 {
    LABEL_FONT
}
