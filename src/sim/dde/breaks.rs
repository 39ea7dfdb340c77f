//! Breaking points: the discontinuities of a DDE solution and their propagation by the delays
//! (Bellen & Zennaro 2003, §4.1).
//!
//! ## References
//! - A. Bellen, M. Zennaro, *Numerical Methods for Delay Differential Equations*, Oxford
//!   University Press (2003), §4.1.

use crate::error::{Error, Result};

/// Breaking points `t_b + Σ n_j τ_j` (`Σ n_j ≤ depth`) in `(t0, t_end]`, sorted and merged,
/// `t_end` last. The flag marks declared input steps (`Σ n_j = 0`, `t_b > t0`).
pub(super) fn breaking_points(
    jumps: &[f64],
    delays: &[f64],
    t0: f64,
    t_end: f64,
    depth: usize,
    tol: f64,
) -> Result<Vec<(f64, bool)>> {
    let mut sources = vec![(t0, false)];
    for (i, &d) in jumps.iter().enumerate() {
        if !d.is_finite() {
            return Err(Error::invalid(
                crate::error::Param::Discontinuities,
                format!("entry {i} must be finite, got {d}"),
            ));
        }
        if d > t0 + tol && d < t_end {
            sources.push((d, true));
        }
    }
    let mut pts: Vec<(f64, bool)> = Vec::new();
    // Enumerate multi-indices with Σ n_j ≤ depth (recursively over the delays).
    fn rec(delays: &[f64], t: f64, left: usize, t_end: f64, out: &mut Vec<(f64, bool)>) {
        let Some((&tau, rest)) = delays.split_first() else {
            out.push((t, false));
            return;
        };
        let mut s = t;
        for k in 0..=left {
            if s > t_end {
                break;
            }
            rec(rest, s, left - k, t_end, out);
            s += tau;
        }
    }
    for &(tb, jump) in &sources {
        let start = pts.len();
        rec(delays, tb, depth, t_end, &mut pts);
        // The source itself comes first in enumeration order (all n_j = 0).
        if let Some(p) = pts.get_mut(start) {
            p.1 = jump;
        }
    }
    pts.retain(|p| p.0 > t0 + tol && p.0 < t_end - tol);
    pts.push((t_end, false));
    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut merged: Vec<(f64, bool)> = Vec::with_capacity(pts.len());
    for p in pts {
        match merged.last_mut() {
            Some(last) if p.0 - last.0 <= tol => {
                last.1 |= p.1;
                // Keep an input step's own time (or t_end) as the representative.
                if p.1 || p.0 == t_end {
                    last.0 = p.0;
                }
            }
            _ => merged.push(p),
        }
    }
    Ok(merged)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// depth 2, the points are n₁·1 + n₂·1.5 with n₁ + n₂ ∈ {1, 2}: 1, 1.5, 2, 2.5, 3; an
    /// input step at 0.2 adds 0.2, 1.2, 1.7, 2.2, 2.7, 3.2 (all ≤ t_end = 3.5).
    #[test]
    fn breaking_points_enumerated_merged_and_flagged() {
        let (delays, jumps) = ([1.0, 1.5], [0.2, -1.0, 9.0]);
        let b = breaking_points(&jumps, &delays, 0.0, 3.5, 2, 1e-12).unwrap();
        let t: Vec<f64> = b.iter().map(|p| p.0).collect();
        let want = [0.2, 1.0, 1.2, 1.5, 1.7, 2.0, 2.2, 2.5, 2.7, 3.0, 3.2, 3.5];
        assert_eq!(t.len(), want.len(), "{t:?}");
        for (a, w) in t.iter().zip(want) {
            assert!((a - w).abs() < 1e-14, "{t:?}");
        }
        // only the declared input step is flagged
        assert!(b[0].1 && b.iter().skip(1).all(|p| !p.1));
        // a duplicate within tolerance is merged
        let (delays, jumps) = ([1.0], [1.0 + 1e-15]);
        let b = breaking_points(&jumps, &delays, 0.0, 1.5, 3, 1e-12).unwrap();
        assert_eq!(b.len(), 2);
        assert!(b[0].1);
    }
}
