//! The chart body: series, markers, rasters, arrows.

use super::*;

/// Plotters colour of an [`Rgb`].
pub(crate) fn rgb(c: Rgb) -> RGBColor {
    RGBColor(c.0, c.1, c.2)
}

/// Draws markers at data points (all inside the axes).
pub(super) fn draw_markers<DB, X, Y>(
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

/// Pixel-space arrowheads along the visible pieces of a curve: anchor (data) and unit
/// direction (pixels).
pub(super) fn arrow_sites(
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

/// The plotting area of a chart built like [`draw_body`] on an area of `size` with
/// `reserve` extra pixels at the bottom, measured on a scratch SVG canvas.
fn plot_rect<X, Y>(
    size: (u32, u32),
    spec: &ChartSpec,
    xs: X,
    ys: Y,
    (show_x_desc, y_label_w): (bool, u32),
    reserve: u32,
) -> Result<PxRect>
where
    X: AsRangedCoord<Value = f64>,
    Y: AsRangedCoord<Value = f64>,
{
    let mut buf = String::new();
    let root = SVGBackend::with_string(&mut buf, size).into_drawing_area();
    let chart = builder(&root, spec, show_x_desc, y_label_w, reserve)
        .build_cartesian_2d(xs, ys)
        .map_err(io)?;
    let (x, y) = chart.plotting_area().get_pixel_range();
    Ok(PxRect {
        x0: x.start as f64,
        y0: y.start as f64,
        x1: x.end as f64,
        y1: y.end as f64,
    })
}

fn builder<'a, 'b, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    spec: &'b ChartSpec,
    show_x_desc: bool,
    y_label_w: u32,
    reserve: u32,
) -> ChartBuilder<'a, 'b, DB> {
    let mut b = ChartBuilder::on(area);
    b.margin(10).margin_right(24).margin_bottom(10 + reserve);
    if !spec.title.is_empty() {
        b.caption(&spec.title, (FAMILY, 24));
    }
    b.x_label_area_size(if show_x_desc { 46 } else { 26 })
        .y_label_area_size(y_label_w);
    b
}

/// Draws the chart body; with `dry` only plans it. Boxes (legend, labels) that find no free
/// spot inside the plotting area go to a band under the chart, `right` pixels high if given,
/// else as high as they need. Returns the layout and the band height used.
#[allow(clippy::too_many_arguments)]
pub(super) fn draw_body<DB, X, Y>(
    area: &DrawingArea<DB, Shift>,
    spec: &ChartSpec,
    xa: &Axis,
    ya: &Axis,
    xs: X,
    ys: Y,
    (show_x_desc, y_label_w): (bool, u32),
    has_data: bool,
    right: Option<u32>,
    dry: bool,
) -> Result<(ChartLayout, u32)>
where
    DB: DrawingBackend,
    X: AsRangedCoord<Value = f64> + Clone,
    Y: AsRangedCoord<Value = f64> + Clone,
    X::CoordDescType: ValueFormatter<f64>,
    Y::CoordDescType: ValueFormatter<f64>,
{
    let size = area.dim_in_pixel();
    let entries = legend_entries(spec);
    let legend_dims = (!entries.is_empty() && spec.legend != LegendPos::Hidden)
        .then(|| legend_size(area, &entries));
    // Text labels whose anchor is inside the axes: (index, anchor, text, colour, box size).
    let texts: Vec<(usize, (f64, f64), &str, Rgb, (f64, f64))> = spec
        .annotations
        .iter()
        .enumerate()
        .filter_map(|(i, a)| match &a.shape {
            Shape::Text(p, t) if xa.contains(p.0) && ya.contains(p.1) => {
                let (w, h) = text_size(area, t, label_font());
                Some((
                    i,
                    *p,
                    t.as_str(),
                    a.style.color.unwrap_or(Rgb::BLACK),
                    (w + 2.0, h + 2.0),
                ))
            }
            _ => None,
        })
        .collect();
    let corner = match spec.legend {
        LegendPos::UpperLeft => 1,
        LegendPos::LowerRight => 2,
        LegendPos::LowerLeft => 3,
        LegendPos::UpperMiddle => 4,
        LegendPos::LowerMiddle => 5,
        _ => 0,
    };
    let mut reserve = right.unwrap_or(0);
    let mut passes = 0;
    let (layout, plan) = loop {
        let plot = plot_rect(
            size,
            spec,
            xs.clone(),
            ys.clone(),
            (show_x_desc, y_label_w),
            reserve,
        )?;
        let layout = ChartLayout {
            plot,
            x: AxisLayout {
                lo: xa.lo,
                hi: xa.hi,
                log: xa.log,
            },
            y: AxisLayout {
                lo: ya.lo,
                hi: ya.hi,
                log: ya.log,
            },
            legend: None,
            labels: Vec::new(),
        };
        let occ = occupancy(spec, xa, ya, &layout, size);
        let anchors: Vec<(usize, (f64, f64), (f64, f64))> = texts
            .iter()
            .filter_map(|t| layout.to_px(t.1).map(|a| (t.0, a, t.4)))
            .collect();
        let band = (
            (plot.x0, size.0 as f64 - 10.0),
            size.1 as f64 - 4.0 - reserve as f64,
        );
        let plan = place(
            &occ,
            &layout,
            legend_dims.map(|d| d.0),
            &anchors,
            band,
            corner,
        );
        let need = if plan.band_h > 0.0 {
            (plan.band_h + 6.0).ceil() as u32
        } else {
            0
        };
        let cap = size.1 / 2;
        passes += 1;
        if right.is_some() || need <= reserve || reserve >= cap || passes >= 4 {
            break (layout, plan);
        }
        reserve = need.min(cap);
    };
    let layout = ChartLayout {
        legend: plan.legend,
        labels: plan.labels.iter().map(|l| l.1).collect(),
        ..layout
    };
    if dry {
        return Ok((layout, reserve));
    }
    let mut chart = builder(area, spec, show_x_desc, y_label_w, reserve)
        .build_cartesian_2d(xs, ys)
        .map_err(io)?;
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
            Shape::Text(..) => {}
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

    let _ = labelled;
    if let (Some(r), Some((_, row))) = (layout.legend, legend_dims) {
        draw_legend(area, &entries, r, row)?;
    }
    for &(i, r) in &plan.labels {
        if let Some(t) = texts.iter().find(|t| t.0 == i) {
            draw_label(area, t.2, t.3, r)?;
        }
    }
    Ok((layout, reserve))
}

/// Draws one polyline/marker set (clipped) with its legend entry and arrows; returns whether
/// a legend entry was added.
pub(super) fn draw_series_like<'a, DB, X, Y>(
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
