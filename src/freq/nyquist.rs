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

/// The default frequency band of a Nyquist plot of `plant`: from `10⁻³·r_min` to `10²·r_max`,
/// with `r_min`, `r_max` the smallest and largest non-zero modulus of a pole or zero (1 when
/// there is none, e.g. a pure integrator): three decades below the slowest dynamics, two above
/// the fastest (where `|G|` has fallen by two decades per pole–zero excess).
///
/// # Errors
/// Failure of the polynomial root finder.
///
/// # Example
/// ```
/// use delaystab::{freq::nyquist::default_band, lti::parse_plant};
/// let (lo, hi) = default_band(&parse_plant("(s+2)/((s+1)*(s+10))")?)?;
/// assert!((lo - 1e-3).abs() < 1e-15 && (hi - 1e3).abs() < 1e-9);
/// # Ok::<(), delaystab::Error>(())
/// ```
pub fn default_band(plant: &Plant) -> Result<(f64, f64)> {
    let mods: Vec<f64> = plant
        .poles()?
        .iter()
        .chain(plant.zeros()?.iter())
        .map(|q| q.norm())
        .filter(|m| *m > 0.0)
        .collect();
    let lo = mods.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = mods.iter().copied().fold(0.0, f64::max);
    Ok(if lo.is_finite() && hi > 0.0 {
        (1e-3 * lo, 1e2 * hi)
    } else {
        (1e-3, 1e2)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Source: closed forms — poles 1 and 10, zero 0.5 give (5·10⁻⁴, 10³); an integrator
    /// alone gives the unit band (10⁻³, 10²).
    #[test]
    fn default_band_closed_forms() {
        let p = crate::lti::parse_plant("(s+0.5)/((s+1)*(s+10))").unwrap();
        let (lo, hi) = default_band(&p).unwrap();
        assert!((lo - 5e-4).abs() < 1e-16 && (hi - 1e3).abs() < 1e-9);
        let i = crate::lti::parse_plant("1/s").unwrap();
        assert_eq!(default_band(&i).unwrap(), (1e-3, 1e2));
    }
}
