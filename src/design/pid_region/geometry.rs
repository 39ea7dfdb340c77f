//! Small plane geometry for the region polygons (private; replaceable by `num`'s 2-D
//! clipping when it lands): Sutherland–Hodgman clipping to a rectangle, area, containment.

/// Clips a simple polygon (any orientation, possibly non-convex) to the rectangle
/// `x ∈ xr`, `y ∈ yr` (Sutherland–Hodgman; a non-convex polygon that leaves and re-enters
/// the rectangle keeps zero-width bridges along its edges, harmless for filling).
pub(crate) fn clip_to_rect(poly: &[[f64; 2]], xr: (f64, f64), yr: (f64, f64)) -> Vec<[f64; 2]> {
    let mut out: Vec<[f64; 2]> = poly.to_vec();
    let planes: [(usize, f64, bool); 4] = [
        (0, xr.0, true),
        (0, xr.1, false),
        (1, yr.0, true),
        (1, yr.1, false),
    ];
    for (axis, c, keep_ge) in planes {
        if out.is_empty() {
            break;
        }
        let inside = |v: &[f64; 2]| if keep_ge { v[axis] >= c } else { v[axis] <= c };
        let input = std::mem::take(&mut out);
        for i in 0..input.len() {
            let a = input[i];
            let b = input[(i + 1) % input.len()];
            let (ia, ib) = (inside(&a), inside(&b));
            if ia {
                out.push(a);
            }
            if ia != ib {
                let t = (c - a[axis]) / (b[axis] - a[axis]);
                let mut q = [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
                q[axis] = c;
                out.push(q);
            }
        }
    }
    out.dedup_by(|a, b| (a[0] - b[0]).abs() <= 0.0 && (a[1] - b[1]).abs() <= 0.0);
    while out.len() > 1 && out.first() == out.last() {
        out.pop();
    }
    out
}

/// Absolute area (shoelace).
pub(crate) fn polygon_area(poly: &[[f64; 2]]) -> f64 {
    let n = poly.len();
    let mut a = 0.0;
    for i in 0..n {
        let (p, q) = (poly[i], poly[(i + 1) % n]);
        a += p[0] * q[1] - q[0] * p[1];
    }
    0.5 * a.abs()
}

/// Point in polygon (even–odd rule).
pub(crate) fn contains(poly: &[[f64; 2]], pt: [f64; 2]) -> bool {
    let n = poly.len();
    let mut inside = false;
    let mut j = n.wrapping_sub(1);
    for i in 0..n {
        let (a, b) = (poly[i], poly[j]);
        if (a[1] > pt[1]) != (b[1] > pt[1]) {
            let x = a[0] + (pt[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
            if pt[0] < x {
                inside = !inside;
            }
        }
        j = i;
    }
    inside
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Source: elementary geometry (unit square clipped to its right half has area ½).
    #[test]
    fn clip_square() {
        let sq = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        let c = clip_to_rect(&sq, (0.5, 2.0), (-1.0, 2.0));
        assert!((polygon_area(&c) - 0.5).abs() < 1e-15);
        assert!(contains(&c, [0.75, 0.5]) && !contains(&c, [0.25, 0.5]));
    }
}
