//! Legend placement: the requested corner, or the one that hides the least data.

use super::*;

/// Plotters position of a legend.
pub(super) fn legend_position(p: LegendPos) -> SeriesLabelPosition {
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
pub(super) fn best_legend(
    spec: &ChartSpec,
    xa: &Axis,
    ya: &Axis,
    plot_px: (u32, u32),
) -> SeriesLabelPosition {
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
