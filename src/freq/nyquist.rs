//! Nyquist data: samples of the loop `k·G(jω)e^(−jωτ)` on a logarithmic frequency grid.

use crate::error::Param;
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
        return Err(Error::invalid(
            Param::Gain,
            format!("must be finite, got {k}"),
        ));
    }
    if !(w_min.is_finite() && w_max.is_finite() && w_min > 0.0 && w_max > w_min) {
        return Err(Error::invalid(
            Param::FrequencyRange,
            format!("need 0 < ω_min < ω_max, got {w_min}, {w_max}"),
        ));
    }
    if n < 2 {
        return Err(Error::invalid(
            Param::NyquistPoints,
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

/// The frequency band `(below·r_min, above·r_max)` around a plant's dynamics: `r_min`,
/// `r_max` are the smallest and largest non-zero modulus of a pole or zero, and of `1/τ` too
/// when `with_delay` (a delay-free plant adds nothing); with none of these (e.g. a pure
/// integrator) `r_min = r_max = 1`, i.e. `(below, above)`. The one band heuristic of the
/// crate: [`default_band`] (Nyquist) and [`crate::freq::bode::default_band`] are its two
/// settings.
///
/// # Errors
/// Failure of the polynomial root finder.
///
/// # Example
/// ```
/// use delaystab::{freq::nyquist::dynamics_band, lti::parse_plant};
/// let p = parse_plant("(s+2)/((s+1)*(s+10))*exp(-0.5*s)")?;
/// let near = |(lo, hi): (f64, f64)| (lo - 0.1).abs() < 1e-14 && (hi - 100.0).abs() < 1e-11;
/// assert!(near(dynamics_band(&p, 0.1, 10.0, false)?));
/// assert!(near(dynamics_band(&p, 0.1, 10.0, true)?)); // 1/τ = 2 is inside
/// # Ok::<(), delaystab::Error>(())
/// ```
pub fn dynamics_band(
    plant: &Plant,
    below: f64,
    above: f64,
    with_delay: bool,
) -> Result<(f64, f64)> {
    let mut mods: Vec<f64> = plant
        .poles()?
        .iter()
        .chain(plant.zeros()?.iter())
        .map(|q| q.norm())
        .filter(|m| *m > 0.0 && m.is_finite())
        .collect();
    if with_delay && plant.delay() > 0.0 {
        mods.push(1.0 / plant.delay());
    }
    let lo = mods.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = mods.iter().copied().fold(0.0, f64::max);
    Ok(if lo.is_finite() && hi > 0.0 {
        (below * lo, above * hi)
    } else {
        (below, above)
    })
}

/// The default frequency band of a Nyquist plot of `plant`: from `10⁻³·r_min` to `10²·r_max`,
/// with `r_min`, `r_max` the smallest and largest non-zero modulus of a pole or zero (1 when
/// there is none, e.g. a pure integrator): three decades below the slowest dynamics, two above
/// the fastest (where `|G|` has fallen by two decades per pole–zero excess). The delay's
/// spiral needs no extra band: [`dynamics_band`] without `1/τ`.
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
    dynamics_band(plant, 1e-3, 1e2, false)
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

    /// Source: closed forms — poles 1 and 2, delay 0.01 (1/τ = 100): the Bode setting (two
    /// decades each side, with the delay) gives (10⁻², 10⁴), the Nyquist one (10⁻³, 200).
    #[test]
    fn dynamics_band_with_and_without_delay() {
        let p = crate::lti::parse_plant("1/((s-1)*(s+2))*exp(-0.01*s)").unwrap();
        let (lo, hi) = dynamics_band(&p, 1e-2, 1e2, true).unwrap();
        assert!((lo - 1e-2).abs() < 1e-16 && (hi - 1e4).abs() < 1e-9);
        let (lo, hi) = default_band(&p).unwrap();
        assert!((lo - 1e-3).abs() < 1e-16 && (hi - 200.0).abs() < 1e-11);
    }
}
