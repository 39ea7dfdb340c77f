//! The exact stabilisability region of the paper's classes: the largest normalised delay
//! `θ = a·τ` for which some static gain `u = r − k·y` stabilises.
//!
//! # Normalisation
//! Scaling time by the unstable pole `a` (`s = a·σ`) turns
//! `α/((s − a)(s² + 2ζω_n s + ω_n²))·e^(−τs)` (eq. 9) into
//! `κ/((σ − 1)(σ² + 2ζwσ + w²))·e^(−θσ)` with `w = ω_n/a`, `θ = aτ` and the scaled gain
//! `κ = kα/a³`: stabilisability depends on `(ζ, w, θ)` only. The module treats the wider class
//! `1/((σ − 1)·Π_i F_i(σ))·e^(−θσ)` with stable factors `F_i` ([`StableFactor`]): no factor is
//! the first-order class (eq. 5), one pair is eq. (9), real factors `σ + p_i` are the
//! n-real-pole class of del Muro Cuéllar et al.
//!
//! # The gain set at fixed θ (D-subdivision, specialised)
//! With `D(σ) = (σ − 1)ΠF_i`, `F(σ) = D(σ) + κe^(−θσ)` and `F(0) = κ − |D(0)|`: for
//! `κ < κ₁ = |D(0)|` there is a positive real root (`F(0) < 0`, `F(+∞) = +∞`), so every
//! stabilising gain exceeds `κ₁` (Lemma 1's and Corollary 1's `k₁`). Write
//! `L(jω) = e^(−jθω)/D(jω) = −|L|e^(jφ(ω))` with the continuous phase
//! `φ(ω) = arctan ω − Σβ_i(ω) − θω` (`β_i = arg F_i(jω)`, `φ(0) = 0`). `L(jω)` meets the
//! negative real axis exactly where `φ ∈ 2πℤ`, at `−1/κ_c` with `κ_c = |D(jω)|`. For
//! `κ > κ₁` the Nyquist criterion (one open-loop RHP pole) gives the RHP root count
//! `Z(κ) = 1 − W(κ)`, where the winding number about `−1/κ`, counted on the ray to `−∞`, is
//!
//! `W(κ) = sign φ′(0) + 2·Σ_{ω_c > 0, φ(ω_c) ∈ 2πℤ, κ_c < κ} sign φ′(ω_c)`,
//!
//! so the loop is stable iff `W(κ) = 1`. Each crossing is found exactly: the critical points
//! of φ are the positive roots of a polynomial in `x = ω²` (`φ′ = 1/(1+x) − θ − Σ n_i/d_i`
//! with `n_i/d_i` rational in x; for one pair the polynomial is a cubic), so φ is monotone on
//! the pieces between them and each level `2πm` is crossed at most once per piece (Illinois
//! method). Up-crossings (`φ′ > 0`) need `1/(1 + ω²) > θ`, so they lie below
//! `ω = √(1/θ − 1)` at level 0; beyond the largest up-crossing gain `W` only decreases, which
//! ends the search. For `θ ≥ 1`, `φ′ < 0` everywhere: no gain stabilises, so the set of
//! stabilisable θ lies in `[0, 1)`. [`scaled_gain_set`] returns the κ intervals; the tests
//! check them against the general [`crate::stability::gains::stabilizing_gains`].
//!
//! # The boundary in θ
//! In the (θ, κ) plane the crossing curves are `ω ↦ ((ψ(ω) − 2πm)/ω, |D(jω)|)` with
//! `ψ = arctan ω − Σβ_i` and the line `κ = κ₁`. The set of stabilisable θ changes only where a
//! stable cell closes:
//! - [`LimitMechanism::InterlacingAtZero`]: the first crossing frequency tends to 0, at
//!   `φ′(0) = 0`, i.e. `θ = 1 − Σβ_i′(0)` — for eq. (9) `1 − 2ζ/w`, Lemma 2's bound;
//! - [`LimitMechanism::FiniteFrequency`]: a crossing's gain reaches `κ₁` at `ω > 0`:
//!   `|D(jω)| = |D(0)|` (for eq. 9 the quadratic
//!   `x² + (1 + (4ζ² − 2)w²)x + w²(w² + 4ζ² − 2) = 0` in `x = ω²`) and
//!   `θ = (ψ(ω) − 2πm)/ω` — closed form;
//! - [`LimitMechanism::GainCoincidence`]: two finite-frequency crossings reach the same gain;
//! - [`LimitMechanism::Tangency`]: a fold `φ = 2πm`, `φ′ = 0` creates or removes a crossing
//!   pair.
//!
//! [`class_limit`] evaluates the exact predicate "some κ stabilises" on a θ grid in `[0, 1)`
//! (with the closed-form candidates and their neighbours inserted), refines every change by
//! bisection to a few ulps, subdivides grid cells whose winding-number sequence differs at the
//! ends (to find islands), and snaps each boundary to the closed-form candidate when the two
//! agree (the difference is reported as [`Boundary::equation_gap`]).
//!
//! # Results (200 × 200 grid, ζ ∈ [0, 2], w ∈ [0.2, 20]; see the tests and `delaystab region`)
//! - Where θ = 0 is stabilisable — Routh–Hurwitz on `σ³ + (2ζw − 1)σ² + (w² − 2ζw)σ + κ − w²`:
//!   `2ζw > 1` and `w > 2ζ` — the exact set is `[0, 1 − 2ζ/w)`: Lemma 2 is exact there
//!   (mechanism `InterlacingAtZero`).
//! - Where `2ζw ≤ 1 < w/(2ζ)` Lemma 2 claims `[0, 1 − 2ζ/w)` but θ = 0 is not stabilisable:
//!   either no θ is (e.g. ζ = 0.3, w = 1) or only an interval `(θ_lo, θ_hi)` away from 0
//!   (delay helps; e.g. ζ = 0.1, w = 2: `(0.5589, 0.9)`), and for lightly damped pairs
//!   (ζ ≲ 0.07, large w) a union of up to four intervals (e.g. ζ = 0.02, w = 15). The lower
//!   ends are `FiniteFrequency` boundaries; the sup equals Lemma 2's bound except for
//!   ζ ≲ 0.07, where it is a `FiniteFrequency` limit below it (by up to 0.47 at ζ = 0,
//!   w ≈ 8.3). The paper is never conservative on the grid.
//! - The first-order class gives θ* = 1 (Lemma 1) and the n-real-pole class gives exactly
//!   `1 − Σ a/p_i` (`|D(jω)|` increases in ω, so only the interlacing mechanism occurs).
//!
//! ## References
//! - L. A. Márquez-Martínez et al., *Stabilization of third-order systems with possible complex
//!   conjugate poles and time delay*, Lemmas 1–2 (see `/work/shared/paper/`, ERRATA 4).
//! - B. del Muro Cuéllar, M. Velasco Villa, O. Jiménez Ramírez, G. Fernández Anaya,
//!   J. Álvarez Ramírez, *Observer-based stabilization of unstable systems with time delay*,
//!   Int. J. Control Autom. Syst. (2009): `τ < 1/a − Σ 1/p_i` for one unstable and n stable
//!   real poles.
//! - Yu. I. Neimark, *D-subdivisions and spaces of quasi-polynomials*, Prikl. Mat. Mekh. 13
//!   (1949) 349–380; W. Michiels, S.-I. Niculescu, *Stability, Control, and Computation for
//!   Time-Delay Systems*, 2nd ed., SIAM, 2014 (Nyquist criterion with delay).
//! - M. Dowell, P. Jarratt, *A modified regula falsi method*, BIT 11 (1971) (Illinois).

use crate::error::Param;
use crate::error::{Error, Result};
use crate::num::bracketed_root;
use crate::poly::Poly;
use rayon::prelude::*;
use std::f64::consts::PI;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

mod class;
mod limit;
mod sweep;

pub use class::*;
pub use limit::*;
pub use sweep::*;

const TWO_PI: f64 = 2.0 * PI;

/// A stable factor of the normalised denominator `(σ − 1)·ΠF_i(σ)`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum StableFactor {
    /// `σ + p`, `p > 0` (a stable real pole at `−p`, in units of a).
    Real {
        /// The pole's magnitude `p_i/a`.
        p: f64,
    },
    /// `σ² + 2ζwσ + w²`, `ζ ≥ 0`, `w > 0` (the pair of eq. 9 with `w = ω_n/a`).
    Pair {
        /// Damping ratio ζ.
        zeta: f64,
        /// Normalised natural frequency `ω_n/a`.
        w: f64,
    },
}

impl StableFactor {
    fn check(&self) -> Result<()> {
        match *self {
            StableFactor::Real { p } => {
                if !(p.is_finite() && p > 0.0) {
                    return Err(Error::invalid(
                        Param::RegionP,
                        format!("stable pole must be > 0, got {p}"),
                    ));
                }
            }
            StableFactor::Pair { zeta, w } => {
                if !(zeta.is_finite() && zeta >= 0.0) {
                    return Err(Error::invalid(
                        Param::Zeta,
                        format!("must be ≥ 0, got {zeta}"),
                    ));
                }
                if !(w.is_finite() && w > 0.0) {
                    return Err(Error::invalid(
                        Param::RegionWnOverA,
                        format!("ω_n/a must be > 0, got {w}"),
                    ));
                }
            }
        }
        Ok(())
    }

    /// `arg F(jω)`, continuous for ω ≥ 0 (an undamped pair jumps from 0 to π at ω = w; `right`
    /// selects the right limit there).
    fn phase(&self, om: f64, right: bool) -> f64 {
        match *self {
            StableFactor::Real { p } => (om / p).atan(),
            StableFactor::Pair { zeta, w } => {
                if zeta == 0.0 {
                    if om > w || (om == w && right) {
                        PI
                    } else {
                        0.0
                    }
                } else {
                    (2.0 * zeta * w * om).atan2(w * w - om * om)
                }
            }
        }
    }

    /// `|F(jω)|²` with `x = ω²`.
    fn mag2(&self, x: f64) -> f64 {
        match *self {
            StableFactor::Real { p } => p * p + x,
            StableFactor::Pair { zeta, w } => {
                let w2 = w * w;
                (w2 - x) * (w2 - x) + 4.0 * zeta * zeta * w2 * x
            }
        }
    }

    /// `dβ/dω = n(x)/d(x)` as polynomials in `x` (ascending); an undamped pair gives `0/1`.
    fn rational(&self) -> (Vec<f64>, Vec<f64>) {
        match *self {
            StableFactor::Real { p } => (vec![p], vec![p * p, 1.0]),
            StableFactor::Pair { zeta, w } => {
                if zeta == 0.0 {
                    (vec![0.0], vec![1.0])
                } else {
                    let w2 = w * w;
                    (
                        vec![2.0 * zeta * w * w2, 2.0 * zeta * w],
                        vec![w2 * w2, (4.0 * zeta * zeta - 2.0) * w2, 1.0],
                    )
                }
            }
        }
    }

    /// `|F(j·0)|²` as a polynomial in x (for the `|D(jω)| = |D(0)|` equation).
    fn mag2_poly(&self) -> Vec<f64> {
        match *self {
            StableFactor::Real { p } => vec![p * p, 1.0],
            StableFactor::Pair { zeta, w } => {
                let w2 = w * w;
                vec![w2 * w2, (4.0 * zeta * zeta - 2.0) * w2, 1.0]
            }
        }
    }
}
