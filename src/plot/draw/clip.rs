//! Clipping polylines and rectangles to the plot area (the segment kernel is
//! [`crate::num::clip_segment`]).

use super::*;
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

/// Intersection of a data-space rectangle with the axes, if not empty.
pub(super) fn clip_rect(
    x: (f64, f64),
    y: (f64, f64),
    xa: &Axis,
    ya: &Axis,
) -> Option<[(f64, f64); 2]> {
    let (x0, x1) = (x.0.max(xa.lo), x.1.min(xa.hi));
    let (y0, y1) = (y.0.max(ya.lo), y.1.min(ya.hi));
    (x1 > x0 && y1 > y0).then_some([(x0, y0), (x1, y1)])
}
