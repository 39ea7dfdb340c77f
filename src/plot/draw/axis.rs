//! Axes: ranges (checked, automatic), tick steps and labels, label widths.

use super::*;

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
    pub(super) fn bounds(&self) -> (f64, f64) {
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
pub(crate) fn check_range(
    name: crate::error::Param,
    r: (f64, f64),
    log: bool,
) -> Result<(f64, f64)> {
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
pub(super) fn chart_axes(spec: &ChartSpec) -> Result<(Axis, Axis, bool)> {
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
                name: crate::error::Param|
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
    let (x0, x1) = pick(
        spec.x_range,
        &rx,
        &xs,
        spec.x_log,
        crate::error::Param::XRange,
    )?;
    let (y0, y1) = pick(
        spec.y_range,
        &ry,
        &ys,
        spec.y_log,
        crate::error::Param::YRange,
    )?;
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
pub(super) fn nice_step(span: f64, max_ticks: usize) -> f64 {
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

/// Width in pixels of the y label area of a chart (see [`draw_chart`]).
pub(crate) fn chart_y_label_width(spec: &ChartSpec) -> Result<u32> {
    Ok(y_label_width(&chart_axes(spec)?.1))
}

/// Width in pixels of the y label area: the widest tick label plus the axis description.
pub(super) fn y_label_width(ya: &Axis) -> u32 {
    let f = tick_format(ya, Y_TICKS);
    let (a, b) = ya.bounds();
    let widest = (0..=8)
        .map(|i| f(&ya.back(a + (b - a) * i as f64 / 8.0)).chars().count())
        .max()
        .unwrap_or(4);
    (36 + 8 * widest as u32).clamp(56, 140)
}
