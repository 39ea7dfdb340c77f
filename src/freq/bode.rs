//! Bode data of the delayed loop `L(jω) = k·G(jω)·e^(−jωτ)`: magnitude in dB and the
//! **continuous** phase in degrees, the delay's `−ωτ` included.
//!
//! The phase is not unwrapped from samples (which fails when the delay turns the phase by more
//! than π between two grid points): it is the exact sum of continuous per-factor phases,
//!
//! `φ(ω) = arg(k·c) + Σ_z arg(jω − z) − Σ_p arg(jω − p) − ωτ`,
//!
//! each `arg(jω − q)` continuous in ω (`atan` for a root off the axis; a root on the axis,
//! `q = jb`, contributes the ±90° jump that `L` itself has at `ω = b`). The whole curve is then
//! shifted by a multiple of 360° so that the phase at the first frequency lies in
//! `(−180°, 180°]` — the value unwrapping the sampled angle from there would give (MATLAB's
//! `bode`, python-control's `bode_plot` with `wrap_phase=False`), without its sampling error.
//!
//! ## References
//! - K. J. Åström, R. M. Murray, *Feedback Systems*, 2nd ed., Princeton, 2021, §9.2 (Bode
//!   plots, the phase of a time delay).
//! - H. W. Bode, *Network Analysis and Feedback Amplifier Design*, Van Nostrand, 1945.

use crate::error::Param;
use crate::error::{Error, Result};
use crate::lti::Plant;
use num_complex::Complex64;
use std::f64::consts::PI;

/// One frequency of a Bode diagram.

/// Most frequencies of one Bode computation (the samples are kept, about 48 bytes each);
/// more is refused as an input error naming this limit.
pub const MAX_BODE_POINTS: usize = 1_000_000;

#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct BodePoint {
    /// Frequency ω (rad per time unit).
    pub omega: f64,
    /// `L(jω) = k·G(jω)e^(−jωτ)`, as `{re, im}`.
    #[serde(serialize_with = "crate::num::complex_json::serialize")]
    pub response: Complex64,
    /// `|L(jω)|`.
    pub magnitude: f64,
    /// `20·log10 |L(jω)|`.
    pub magnitude_db: f64,
    /// Continuous phase of `L(jω)` in degrees (module docs).
    pub phase_deg: f64,
}

/// A Bode diagram's data.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Bode {
    /// The static gain k of the loop.
    pub k: f64,
    /// The plant's delay τ (its phase `−ωτ` is included).
    pub delay: f64,
    /// Samples at log-spaced frequencies, ascending.
    pub points: Vec<BodePoint>,
}

impl Bode {
    /// CSV with the header `omega,magnitude,magnitude_db,phase_deg,re,im` (full precision).
    pub fn csv(&self) -> String {
        let mut s = String::from("omega,magnitude,magnitude_db,phase_deg,re,im\n");
        for p in &self.points {
            s.push_str(&format!(
                "{},{},{},{},{},{}\n",
                p.omega, p.magnitude, p.magnitude_db, p.phase_deg, p.response.re, p.response.im
            ));
        }
        s
    }
}

/// The continuous phase of `k·G(jω)e^(−jωτ)` (radians), before the 360° shift of the module
/// docs: `arg(k·c) + Σ_z arg(jω − z) − Σ_p arg(jω − p) − ωτ` with `arg(−1) = π`.
struct RootPhase {
    constant: f64,
    /// `(Re q, Im q, +1 zero / −1 pole)`.
    roots: Vec<(f64, f64, f64)>,
    tau: f64,
}

impl RootPhase {
    fn new(plant: &Plant, k: f64) -> Result<RootPhase> {
        let mut roots = Vec::new();
        for (list, sg) in [(plant.zeros()?, 1.0), (plant.poles()?, -1.0)] {
            roots.extend(list.iter().map(|q| (q.re, q.im, sg)));
        }
        let lead = k * plant.num().leading();
        Ok(RootPhase {
            constant: if lead < 0.0 { PI } else { 0.0 },
            roots,
            tau: plant.delay(),
        })
    }

    fn at(&self, w: f64) -> f64 {
        let mut t = self.constant - w * self.tau;
        for &(s, b, sg) in &self.roots {
            // arg(−s + j(ω − b)), continuous in ω for s ≠ 0.
            let x = w - b;
            let a = if s < 0.0 {
                (x / -s).atan()
            } else if s > 0.0 {
                PI - (x / s).atan()
            } else if x >= 0.0 {
                PI / 2.0
            } else {
                -PI / 2.0
            };
            t += sg * a;
        }
        t
    }
}

/// A default frequency band for `plant`: two decades below the smallest nonzero pole or zero
/// modulus (and `1/τ`) to two decades above the largest; `(0.01, 100)` without any
/// ([`crate::freq::nyquist::dynamics_band`] with the delay).
///
/// # Errors
/// Numerical failure of the root finder.
pub fn default_band(plant: &Plant) -> Result<(f64, f64)> {
    crate::freq::nyquist::dynamics_band(plant, 0.01, 100.0, true)
}

/// Bode data of `k·G(jω)e^(−jωτ)` at `n` log-spaced frequencies from `w_min` to `w_max`
/// (both included): magnitude, dB and the continuous phase (module docs).
///
/// # Errors
/// [`Error::InvalidParameter`] unless `k` is finite, nonzero and inside the loop-gain limits
/// ([`Plant::check_gain_range`]), `0 < w_min < w_max` are finite and
/// `2 ≤ n ≤ `[`MAX_BODE_POINTS`]; numerical failure of the root finder.
///
/// # Example
/// ```
/// use delaystab::{freq::bode::bode, lti::Plant};
/// // 2/(s + 1)·e^(−0.5 s): |L(j)| = √2, phase −45° − 0.5 rad.
/// let p = Plant::new(delaystab::poly::Poly::constant(2.0), delaystab::poly::Poly::new(vec![1.0, 1.0]), 0.5)?;
/// let b = bode(&p, 1.0, 0.1, 10.0, 3)?;
/// assert!((b.points[1].magnitude - 2f64.sqrt()).abs() < 1e-12);
/// assert!((b.points[1].phase_deg - (-45.0 - 0.5f64.to_degrees())).abs() < 1e-10);
/// # Ok::<(), delaystab::Error>(())
/// ```
pub fn bode(plant: &Plant, k: f64, w_min: f64, w_max: f64, n: usize) -> Result<Bode> {
    if !k.is_finite() || k == 0.0 {
        return Err(Error::invalid(
            Param::Gain,
            format!("must be a finite nonzero number, got {k}"),
        ));
    }
    if !(w_min.is_finite() && w_max.is_finite() && w_min > 0.0 && w_max > w_min) {
        return Err(Error::invalid(
            Param::FrequencyRange,
            format!("need 0 < w-min < w-max, got {w_min}, {w_max}"),
        ));
    }
    if !(2..=MAX_BODE_POINTS).contains(&n) {
        return Err(Error::invalid(
            Param::BodePoints,
            format!("need 2 to {MAX_BODE_POINTS} points, got {n}"),
        ));
    }
    plant.check_gain_range(k)?;
    let phase = RootPhase::new(plant, k)?;
    let (l0, l1) = (w_min.ln(), w_max.ln());
    let omegas: Vec<f64> = (0..n)
        .map(|i| match i {
            0 => w_min,
            i if i + 1 == n => w_max,
            i => (l0 + (l1 - l0) * i as f64 / (n - 1) as f64).exp(),
        })
        .collect();
    // The 360° shift that puts the first phase in (−180°, 180°].
    let p0 = phase.at(omegas[0]);
    let shift = -2.0 * PI * ((p0 - PI) / (2.0 * PI)).ceil();
    let points = omegas
        .iter()
        .map(|&w| {
            let l = plant.freq_response(w) * k;
            let m = l.norm();
            BodePoint {
                omega: w,
                response: l,
                magnitude: m,
                magnitude_db: 20.0 * m.log10(),
                phase_deg: (phase.at(w) + shift).to_degrees(),
            }
        })
        .collect();
    Ok(Bode {
        k,
        delay: plant.delay(),
        points,
    })
}
