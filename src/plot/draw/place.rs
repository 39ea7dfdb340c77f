//! Placing legend boxes and text labels where they hide no data.
//!
//! The data of a chart (every line sampled about once per pixel, every marker, the edges of
//! shaded rasters) is rasterised into an occupancy bitmap with a summed-area table, so the
//! number of occupied pixels under any candidate box is an O(1) query. A box goes to the first
//! candidate that covers nothing: the four corners first, then positions near the preferred
//! anchor, then a scan of the whole plotting area; when nothing inside is free the caller puts
//! the box outside the plotting area (in a band under the chart).

/// A rectangle in pixels, `[x0, x1] × [y0, y1]`, y growing downwards, relative to the
/// top-left corner of the chart's drawing area (a panel of a stacked figure has its own).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PxRect {
    /// Left edge.
    pub x0: f64,
    /// Top edge.
    pub y0: f64,
    /// Right edge.
    pub x1: f64,
    /// Bottom edge.
    pub y1: f64,
}

impl PxRect {
    /// The rectangle with top-left corner `(x, y)` and size `w × h`.
    pub fn at(x: f64, y: f64, w: f64, h: f64) -> PxRect {
        PxRect {
            x0: x,
            y0: y,
            x1: x + w,
            y1: y + h,
        }
    }
    /// Width.
    pub fn w(&self) -> f64 {
        self.x1 - self.x0
    }
    /// Height.
    pub fn h(&self) -> f64 {
        self.y1 - self.y0
    }
    /// True when `p` lies in the rectangle grown by `pad` on every side.
    pub fn contains(&self, p: (f64, f64), pad: f64) -> bool {
        p.0 >= self.x0 - pad && p.0 <= self.x1 + pad && p.1 >= self.y0 - pad && p.1 <= self.y1 + pad
    }
    /// True when the two rectangles overlap (touching edges do not count).
    pub fn intersects(&self, o: &PxRect) -> bool {
        self.x0 < o.x1 && o.x0 < self.x1 && self.y0 < o.y1 && o.y0 < self.y1
    }
    /// True when `o` lies inside this rectangle.
    pub fn encloses(&self, o: &PxRect) -> bool {
        o.x0 >= self.x0 && o.x1 <= self.x1 && o.y0 >= self.y0 && o.y1 <= self.y1
    }
}

/// An axis of a drawn chart: its range and scale, to map data to pixels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisLayout {
    /// Low end (data units).
    pub lo: f64,
    /// High end.
    pub hi: f64,
    /// Logarithmic.
    pub log: bool,
}

/// What a drawn chart put where, in pixels of its drawing area: the plotting area, the
/// axes, the legend box and the text-label boxes. Returned by the `*_layout` functions so
/// that a test can check from the data that no box hides a plotted point.
#[derive(Debug, Clone, PartialEq)]
pub struct ChartLayout {
    /// The plotting area (inside the axes).
    pub plot: PxRect,
    /// The x axis.
    pub x: AxisLayout,
    /// The y axis.
    pub y: AxisLayout,
    /// The legend box, if a legend was drawn.
    pub legend: Option<PxRect>,
    /// The boxes of the text labels, in the order of the chart's text annotations (labels
    /// whose anchor lies outside the axes are not drawn and not listed).
    pub labels: Vec<PxRect>,
}

impl ChartLayout {
    /// Pixel position of a data point, `None` when the axes cannot show it (non-finite, ≤ 0 on
    /// a log axis). Points outside the axis ranges map outside [`ChartLayout::plot`].
    pub fn to_px(&self, p: (f64, f64)) -> Option<(f64, f64)> {
        let f = |a: &AxisLayout, v: f64| -> Option<f64> {
            if !v.is_finite() || (a.log && v <= 0.0) {
                return None;
            }
            Some(if a.log {
                (v.log10() - a.lo.log10()) / (a.hi.log10() - a.lo.log10())
            } else {
                (v - a.lo) / (a.hi - a.lo)
            })
        };
        let (u, v) = (f(&self.x, p.0)?, f(&self.y, p.1)?);
        Some((
            self.plot.x0 + u * self.plot.w(),
            self.plot.y1 - v * self.plot.h(),
        ))
    }

    /// Every box drawn (legend first, then the labels).
    pub fn boxes(&self) -> Vec<PxRect> {
        self.legend
            .iter()
            .chain(self.labels.iter())
            .copied()
            .collect()
    }
}

/// Occupied pixels of a drawing area, with a summed-area table for box queries.
#[derive(Debug, Clone)]
pub(crate) struct Occupancy {
    w: usize,
    h: usize,
    bits: Vec<bool>,
    sat: Vec<u32>,
}

impl Occupancy {
    /// An empty bitmap of `w × h` pixels.
    pub fn new(w: u32, h: u32) -> Occupancy {
        let (w, h) = (w.max(1) as usize, h.max(1) as usize);
        Occupancy {
            w,
            h,
            bits: vec![false; w * h],
            sat: Vec::new(),
        }
    }

    /// Marks the pixels within `r` of `p` (a square).
    pub fn mark(&mut self, p: (f64, f64), r: f64) {
        if !(p.0.is_finite() && p.1.is_finite()) {
            return;
        }
        let lo = |v: f64| (v - r).floor().max(0.0) as usize;
        let (x0, y0) = (lo(p.0), lo(p.1));
        let x1 = ((p.0 + r).ceil().max(-1.0) as i64).min(self.w as i64 - 1);
        let y1 = ((p.1 + r).ceil().max(-1.0) as i64).min(self.h as i64 - 1);
        if x1 < 0 || y1 < 0 {
            return;
        }
        for y in y0..=y1 as usize {
            for x in x0..=x1 as usize {
                self.bits[y * self.w + x] = true;
            }
        }
    }

    /// Marks a segment sampled at most every half pixel, each sample with radius `r`.
    pub fn mark_segment(&mut self, a: (f64, f64), b: (f64, f64), r: f64) {
        let len = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
        if !len.is_finite() {
            return;
        }
        let n = ((len * 2.0).ceil() as usize).clamp(1, 100_000);
        for k in 0..=n {
            let t = k as f64 / n as f64;
            self.mark((a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1)), r);
        }
    }

    /// Builds the summed-area table (call after marking, before [`Occupancy::count`]).
    pub fn finish(&mut self) {
        let (w, h) = (self.w, self.h);
        let mut sat = vec![0u32; (w + 1) * (h + 1)];
        for y in 0..h {
            let mut row = 0u32;
            for x in 0..w {
                row += u32::from(self.bits[y * w + x]);
                sat[(y + 1) * (w + 1) + x + 1] = sat[y * (w + 1) + x + 1] + row;
            }
        }
        self.sat = sat;
    }

    /// Occupied pixels under `r` (clamped to the bitmap).
    pub fn count(&self, r: &PxRect) -> u32 {
        let cx = |v: f64| (v.floor().max(0.0) as usize).min(self.w);
        let cy = |v: f64| (v.floor().max(0.0) as usize).min(self.h);
        let (x0, x1) = (cx(r.x0), cx(r.x1.ceil() + 1.0));
        let (y0, y1) = (cy(r.y0), cy(r.y1.ceil() + 1.0));
        if x1 <= x0 || y1 <= y0 || self.sat.is_empty() {
            return 0;
        }
        let s = |x: usize, y: usize| self.sat[y * (self.w + 1) + x];
        s(x1, y1) + s(x0, y0) - s(x0, y1) - s(x1, y0)
    }
}

/// Where to look first for a free spot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Prefer {
    /// The corners of the plotting area (a legend), this one first: 0 upper right, 1 upper
    /// left, 2 lower right, 3 lower left, 4 upper middle, 5 lower middle.
    Corners(u8),
    /// Near this pixel, the box's top-left corner there (a label of a point).
    Near((f64, f64)),
}

/// The first free position of a `size` box inside `within` (inset by `inset`): free of
/// occupied pixels and of every `taken` box (grown by `gap`). `None` when nothing inside is
/// free.
pub(crate) fn free_spot(
    occ: &Occupancy,
    size: (f64, f64),
    within: PxRect,
    inset: f64,
    taken: &[PxRect],
    gap: f64,
    prefer: Prefer,
) -> Option<PxRect> {
    let (w, h) = size;
    let (ax0, ay0) = (within.x0 + inset, within.y0 + inset);
    let (ax1, ay1) = (within.x1 - inset - w, within.y1 - inset - h);
    if ax1 < ax0 || ay1 < ay0 {
        return None;
    }
    let ok = |x: f64, y: f64| -> Option<PxRect> {
        let r = PxRect::at(x, y, w, h);
        let grown = PxRect {
            x0: r.x0 - gap,
            y0: r.y0 - gap,
            x1: r.x1 + gap,
            y1: r.y1 + gap,
        };
        (occ.count(&r) == 0 && !taken.iter().any(|t| t.intersects(&grown))).then_some(r)
    };
    let mut candidates: Vec<(f64, f64)> = Vec::new();
    match prefer {
        Prefer::Corners(first) => {
            let mid = (ax0 + ax1) / 2.0;
            let all = [
                (ax1, ay0),
                (ax0, ay0),
                (ax1, ay1),
                (ax0, ay1),
                (mid, ay0),
                (mid, ay1),
            ];
            candidates.push(all[usize::from(first).min(5)]);
            candidates.extend(all);
        }
        Prefer::Near(p) => {
            // The anchor's own spot (text to the lower right of it), then boxes touching the
            // point from each side at growing distances.
            candidates.push(p);
            for ring in 0..=12 {
                let d = 3.0 + 6.0 * ring as f64;
                candidates.extend([
                    (p.0 + d, p.1 - h - d),
                    (p.0 + d, p.1 + d),
                    (p.0 - w - d, p.1 - h - d),
                    (p.0 - w - d, p.1 + d),
                    (p.0 + d, p.1 - h / 2.0),
                    (p.0 - w - d, p.1 - h / 2.0),
                    (p.0 - w / 2.0, p.1 - h - d),
                    (p.0 - w / 2.0, p.1 + d),
                ]);
            }
        }
    }
    for &(x, y) in &candidates {
        if x >= ax0
            && x <= ax1
            && y >= ay0
            && y <= ay1
            && let Some(r) = ok(x, y)
        {
            return Some(r);
        }
    }
    // A scan of the whole area, nearest the first candidate first.
    let first = candidates.first().copied().unwrap_or((ax0, ay0));
    let step = 4.0;
    let mut scan = Vec::new();
    let mut y = ay0;
    while y <= ay1 {
        let mut x = ax0;
        while x <= ax1 {
            scan.push((x, y));
            x += step;
        }
        scan.push((ax1, y));
        y += step;
    }
    let mut x = ax0;
    while x <= ax1 {
        scan.push((x, ay1));
        x += step;
    }
    scan.sort_by(|a, b| {
        let d = |p: &(f64, f64)| (p.0 - first.0).powi(2) + (p.1 - first.1).powi(2);
        d(a).total_cmp(&d(b))
    });
    scan.into_iter().find_map(|(x, y)| ok(x, y))
}

/// Chooses a spot for a `size` box inside `within` that covers none of `points` (each taken
/// as a disc of radius `radius`) and meets none of `taken`: the corners first, then the whole
/// area. `None` when no such spot exists (the caller then puts the box outside).
///
/// # Example
/// ```
/// use delaystab::plot::{place_box, PxRect};
/// let area = PxRect::at(0.0, 0.0, 400.0, 300.0);
/// // A curve along the top edge: the box goes to a lower corner.
/// let curve: Vec<(f64, f64)> = (0..400).map(|x| (x as f64, 5.0)).collect();
/// let b = place_box((100.0, 40.0), area, &curve, 2.0, &[]).unwrap();
/// assert!(b.y0 > 5.0 + 2.0 && curve.iter().all(|&p| !b.contains(p, 2.0)));
/// ```
pub fn place_box(
    size: (f64, f64),
    within: PxRect,
    points: &[(f64, f64)],
    radius: f64,
    taken: &[PxRect],
) -> Option<PxRect> {
    let mut occ = Occupancy::new(
        within.x1.ceil().max(1.0) as u32 + 1,
        within.y1.ceil().max(1.0) as u32 + 1,
    );
    for &p in points {
        occ.mark(p, radius);
    }
    occ.finish();
    free_spot(&occ, size, within, 0.0, taken, 0.0, Prefer::Corners(0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_match_brute_force() {
        let mut occ = Occupancy::new(50, 40);
        let pts = [(3.0, 4.0), (10.5, 20.2), (49.0, 39.0), (25.0, 0.0)];
        for p in pts {
            occ.mark(p, 0.0);
        }
        occ.finish();
        // Pixels under the box [0, 12] × [0, 25], counted one by one.
        let brute = |x0: usize, x1: usize, y0: usize, y1: usize| {
            (y0..=y1)
                .flat_map(|y| (x0..=x1).map(move |x| (x, y)))
                .filter(|&(x, y)| occ.bits[y * 50 + x])
                .count() as u32
        };
        assert_eq!(
            occ.count(&PxRect::at(0.0, 0.0, 12.0, 25.0)),
            brute(0, 12, 0, 25)
        );
        assert_eq!(
            occ.count(&PxRect::at(20.0, 0.0, 10.0, 10.0)),
            brute(20, 30, 0, 10)
        );
        assert_eq!(
            occ.count(&PxRect::at(0.0, 0.0, 50.0, 40.0)),
            brute(0, 49, 0, 39)
        );
        // (10.5, 20.2) with radius 0 marks the 2 × 2 pixels around it; the others one each.
        assert_eq!(brute(0, 49, 0, 39), 7);
    }

    #[test]
    fn no_free_spot_when_the_area_is_full() {
        let area = PxRect::at(0.0, 0.0, 100.0, 100.0);
        let pts: Vec<(f64, f64)> = (0..100)
            .flat_map(|i| (0..10).map(move |j| (i as f64, 10.0 * j as f64 + 5.0)))
            .collect();
        assert!(place_box((30.0, 30.0), area, &pts, 1.0, &[]).is_none());
        let b = place_box((30.0, 5.0), area, &pts, 1.0, &[]);
        assert!(b.is_some_and(|b| pts.iter().all(|&p| !b.contains(p, 1.0))));
    }
}
