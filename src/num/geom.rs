//! 2-D geometry: clipping a segment to an axis-aligned box.
//!
//! ## References
//! - Y.-D. Liang, B. A. Barsky, "A new concept and method for line clipping", *ACM Trans.
//!   Graphics* 3(1), 1–22, 1984.

/// Liang–Barsky: the parameter interval `(t0, t1) ⊆ [0, 1]` of the segment `a → b`
/// (`p(t) = a + t (b − a)`) that lies inside the box `bx.0 ≤ x ≤ bx.1`, `by.0 ≤ y ≤ by.1`;
/// `None` when the segment misses the box.
///
/// # Example
/// ```
/// use delaystab::num::clip_segment;
/// let (t0, t1) = clip_segment((-1.0, 0.5), (3.0, 0.5), (0.0, 1.0), (0.0, 1.0)).unwrap();
/// assert!((t0 - 0.25).abs() < 1e-15 && (t1 - 0.5).abs() < 1e-15);
/// ```
///
/// ## References
/// Liang & Barsky, *ACM Trans. Graphics* 3(1), 1984.
pub fn clip_segment(
    a: (f64, f64),
    b: (f64, f64),
    bx: (f64, f64),
    by: (f64, f64),
) -> Option<(f64, f64)> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let mut t0 = 0.0f64;
    let mut t1 = 1.0f64;
    for (p, q) in [
        (-dx, a.0 - bx.0),
        (dx, bx.1 - a.0),
        (-dy, a.1 - by.0),
        (dy, by.1 - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
        }
    }
    (t0 <= t1).then_some((t0, t1))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Source: closed forms — intersections of lines with the unit square computed by hand.
    #[test]
    fn clip_segment_closed_forms() {
        let unit = ((0.0, 1.0), (0.0, 1.0));
        // Diagonal from (−1, −1) to (2, 2): inside for t ∈ [1/3, 2/3].
        let (t0, t1) = clip_segment((-1.0, -1.0), (2.0, 2.0), unit.0, unit.1).unwrap();
        assert!((t0 - 1.0 / 3.0).abs() < 1e-15 && (t1 - 2.0 / 3.0).abs() < 1e-15);
        // Wholly inside: the whole segment.
        assert_eq!(
            clip_segment((0.2, 0.2), (0.8, 0.4), unit.0, unit.1),
            Some((0.0, 1.0))
        );
        // Misses the box (passes above the corner (1, 1)).
        assert_eq!(clip_segment((0.5, 2.0), (2.0, 0.5), unit.0, unit.1), None);
        // Vertical outside, horizontal on the edge.
        assert_eq!(clip_segment((1.5, 0.0), (1.5, 1.0), unit.0, unit.1), None);
        assert_eq!(
            clip_segment((-1.0, 1.0), (1.0, 1.0), unit.0, unit.1),
            Some((0.5, 1.0))
        );
    }
}
