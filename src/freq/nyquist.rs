//! Nyquist data: samples of the loop `k·G(jω)e^(−jωτ)` on a logarithmic frequency grid.

use crate::error::{Error, Result};
use crate::lti::Plant;
use num_complex::Complex64;

/// `n` samples `(ω, k·G(jω)e^(−jωτ))` with ω log-spaced from `w_min` to `w_max` (both included).
///
/// # Errors
/// [`Error::InvalidParameter`] unless `0 < w_min < w_max` are finite, `n ≥ 2` and `k` is finite.
///
/// # Example
/// ```
/// use delaystab::{freq::nyquist::nyquist_points, lti::Plant};
/// let p = Plant::first_order(1.0, 1.0, 0.0).unwrap();
/// let pts = nyquist_points(&p, 2.0, 0.01, 100.0, 5).unwrap();
/// assert_eq!(pts.len(), 5);
/// assert!((pts[2].0 - 1.0).abs() < 1e-12); // the geometric midpoint
/// ```
pub fn nyquist_points(
    plant: &Plant,
    k: f64,
    w_min: f64,
    w_max: f64,
    n: usize,
) -> Result<Vec<(f64, Complex64)>> {
    if !k.is_finite() {
        return Err(Error::invalid("k", format!("must be finite, got {k}")));
    }
    if !(w_min.is_finite() && w_max.is_finite() && w_min > 0.0 && w_max > w_min) {
        return Err(Error::invalid(
            "w_min/w_max",
            format!("need 0 < w_min < w_max, got {w_min}, {w_max}"),
        ));
    }
    if n < 2 {
        return Err(Error::invalid(
            "n",
            format!("need at least 2 points, got {n}"),
        ));
    }
    let (l0, l1) = (w_min.ln(), w_max.ln());
    Ok((0..n)
        .map(|i| {
            let w = if i + 1 == n {
                w_max
            } else {
                (l0 + (l1 - l0) * i as f64 / (n - 1) as f64).exp()
            };
            (w, plant.freq_response(w) * k)
        })
        .collect())
}
