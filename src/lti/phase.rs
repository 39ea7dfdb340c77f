//! The continuous (unwrapped) phase of `G(jω)e^(−jωτ)` for `ω ≥ 0`, from the poles and zeros:
//! the one phase computation used by the gain sets, the stability chart and the PID crossings.
//!
//! `arg G(jω) = arg c_N + Σ_zeros arg(jω − z) − Σ_poles arg(jω − p)`, each term taken on a
//! continuous branch: `atan((ω − b)/(−σ))` for a root `σ + jb` left of the axis and
//! `π − atan((ω − b)/σ)` right of it (summing principal values of `arg` instead jumps by 2π
//! where `ω` passes the imaginary part of a right-half-plane root). A root on the axis adds
//! `±π/2`, constant on each side of its frequency; there the phase is undefined.
//!
//! ## References
//! - S.-I. Niculescu, *Delay Effects on Stability*, LNCIS 269, Springer, 2001, §3.2 (phase of
//!   `G(jω)e^(−jωτ)` in the frequency-sweeping test).

use crate::error::Result;
use crate::lti::Plant;
use crate::num::tol;
use num_complex::Complex64;
use std::f64::consts::PI;

/// The unwrapped phase of `G(jω)e^(−jωτ)`.
#[derive(Debug, Clone, PartialEq)]
pub struct PlantPhase {
    /// `arg c_N` of the numerator's leading coefficient: 0 or π.
    pub lead: f64,
    /// Off-axis roots `(σ, b, sign)`: sign +1 for zeros, −1 for poles.
    pub roots: Vec<(f64, f64, f64)>,
    /// Roots on the imaginary axis `(b, sign)`.
    pub axis: Vec<(f64, f64)>,
    /// The delay τ.
    pub tau: f64,
}

impl PlantPhase {
    /// The phase of `N/D·e^(−jωτ)` with the given roots; `|Re q| ≤ axis_tol` counts as on the
    /// axis.
    pub fn from_roots(
        poles: &[Complex64],
        zeros: &[Complex64],
        lead_negative: bool,
        tau: f64,
        axis_tol: f64,
    ) -> PlantPhase {
        let mut ph = PlantPhase {
            lead: if lead_negative { PI } else { 0.0 },
            roots: Vec::new(),
            axis: Vec::new(),
            tau,
        };
        for (list, sg) in [(zeros, 1.0), (poles, -1.0)] {
            for q in list {
                if q.re.abs() <= axis_tol {
                    ph.axis.push((q.im, sg));
                } else {
                    ph.roots.push((q.re, q.im, sg));
                }
            }
        }
        ph
    }

    /// The phase of a plant's `G(jω)e^(−jωτ)`; axis roots within
    /// [`tol::ON_AXIS`]` · (1 + max |root|)`.
    ///
    /// # Errors
    /// Failure of the polynomial root finder.
    ///
    /// # Example
    /// ```
    /// use delaystab::lti::{Plant, phase::PlantPhase};
    /// // 1/(s − 1)·e^(−s): arg(jω − 1) = π − atan ω, so the phase is atan ω − π − ω.
    /// let ph = PlantPhase::of(&Plant::first_order(1.0, 1.0, 1.0)?)?;
    /// let w = 2.0f64;
    /// assert!((ph.at(w) - (w.atan() - std::f64::consts::PI - w)).abs() < 1e-14);
    /// # Ok::<(), delaystab::Error>(())
    /// ```
    pub fn of(plant: &Plant) -> Result<PlantPhase> {
        let poles = plant.poles()?;
        let zeros = plant.zeros()?;
        let rmax = poles
            .iter()
            .chain(&zeros)
            .map(|q| q.norm())
            .fold(0.0, f64::max);
        Ok(PlantPhase::from_roots(
            &poles,
            &zeros,
            plant.num().leading() < 0.0,
            plant.delay(),
            tol::scaled(tol::ON_AXIS, rmax),
        ))
    }

    /// `arg c_N + Σ sign·arg(jω − q)` over the off-axis roots (no axis terms, no delay).
    pub fn off_axis(&self, w: f64) -> f64 {
        let mut t = self.lead;
        for &(s, b, sg) in &self.roots {
            let x = w - b;
            t += sg
                * if s < 0.0 {
                    (x / -s).atan()
                } else {
                    PI - (x / s).atan()
                };
        }
        t
    }

    /// The axis roots' contribution `Σ sign·(±π/2)` at `w` (constant between their frequencies).
    pub fn axis_offset(&self, w: f64) -> f64 {
        self.axis
            .iter()
            .map(|&(b, sg)| sg * if w > b { PI / 2.0 } else { -PI / 2.0 })
            .sum()
    }

    /// `arg G(jω)` (no delay), continuous between axis-root frequencies.
    pub fn rational(&self, w: f64) -> f64 {
        self.off_axis(w) + self.axis_offset(w)
    }

    /// `arg G(jω) − ωτ`, continuous between axis-root frequencies.
    pub fn at(&self, w: f64) -> f64 {
        self.rational(w) - w * self.tau
    }

    /// `d arg G(jω)/dω` (no delay), off the axis roots.
    pub fn rational_derivative(&self, w: f64) -> f64 {
        self.roots
            .iter()
            .map(|&(s, b, sg)| sg * (-s / (s * s + (w - b) * (w - b))))
            .sum()
    }

    /// `d/dω (arg G(jω) − ωτ)`.
    pub fn derivative(&self, w: f64) -> f64 {
        self.rational_derivative(w) - self.tau
    }

    /// `(sup |θ'|, sup |θ''|)` of `θ(ω) = arg G(jω) − ωτ` on `[a, b]` (upper bounds).
    pub fn derivative_bounds(&self, a: f64, b: f64) -> (f64, f64) {
        let mut l1 = self.tau;
        let mut m2 = 0.0;
        for &(s, c, _) in &self.roots {
            let dmin = if c < a {
                a - c
            } else if c > b {
                c - b
            } else {
                0.0
            };
            let dmax = (a - c).abs().max((b - c).abs());
            let q = s * s + dmin * dmin;
            l1 += s.abs() / q;
            m2 += 2.0 * s.abs() * dmax / (q * q);
        }
        (l1, m2)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Source: a second method — for G = 1/((s − 1)² + 4) (poles 1 ± 2j), the principal value
    /// −arg D(jω) unwrapped by continuity on a fine grid; the kernel must agree (it is
    /// continuous at ω = 2, where the per-root principal values jump).
    #[test]
    fn unwrapped_phase_is_continuous_and_matches_arg() {
        let poles = [Complex64::new(1.0, 2.0), Complex64::new(1.0, -2.0)];
        let ph = PlantPhase::from_roots(&poles, &[], false, 0.5, 1e-12);
        let d = |w: f64| {
            let s = Complex64::new(0.0, w);
            (s - poles[0]) * (s - poles[1])
        };
        let mut prev = -d(0.0).arg();
        let mut unwrapped = prev;
        let n = 40_000;
        for i in 1..=n {
            let w = 6.0 * i as f64 / n as f64;
            let p = -d(w).arg();
            let mut dp = p - prev;
            dp -= 2.0 * PI * (dp / (2.0 * PI)).round();
            unwrapped += dp;
            prev = p;
            if i % 1000 == 0 {
                let got = ph.at(w) + 0.5 * w;
                // Same branch up to a constant multiple of 2π fixed at ω = 0.
                let k = ((ph.at(0.0) - (-d(0.0).arg())) / (2.0 * PI)).round();
                assert!((got - unwrapped - 2.0 * PI * k).abs() < 1e-9, "ω = {w}");
            }
        }
        // Derivative against a central difference.
        let h = 1e-6;
        for w in [0.3, 2.0, 4.5] {
            let fd = (ph.at(w + h) - ph.at(w - h)) / (2.0 * h);
            assert!((ph.derivative(w) - fd).abs() < 1e-6);
        }
    }
}
