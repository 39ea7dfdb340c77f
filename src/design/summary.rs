//! The `delaystab design` summary: realisation, F, and the predictor's exact verdict.

use crate::design::place::{PlacementMethod, place};
use crate::design::predictor::{Existence, PredictorController, ReferenceScaling};
use crate::error::Result;
use crate::lti::Plant;
use crate::lti::ss::{Realization, StateSpace};
use crate::num::Complex64Json;
use num_complex::Complex64;

/// A predictor–controller design as printed by `delaystab design` (JSON keys are a contract:
/// `a`, `b`, `c`, `feedback_gain`, `reference_gain`, `closed_loop_poles`, `predictor_stable`;
/// docs/json.md).
#[derive(Debug, Clone, serde::Serialize)]
pub struct DesignReport {
    /// Realisation used (state order documented in [`crate::lti::ss`]).
    pub realization: Realization,
    /// State matrix, row by row.
    pub a: Vec<Vec<f64>>,
    /// Input vector.
    pub b: Vec<f64>,
    /// Output row.
    pub c: Vec<f64>,
    /// State feedback `u = v − F x̂`.
    #[serde(rename = "feedback_gain")]
    pub f: Vec<f64>,
    /// `eig(A − BF)` computed back from F.
    pub closed_loop_poles: Vec<Complex64Json>,
    /// Reference gain N̄ for unit DC gain.
    pub reference_gain: f64,
    /// Injection gain k.
    pub k: f64,
    /// The nominal scheme (τ̂ = τ) is stable: k stabilises the error dynamics (15) and
    /// A − BF is Hurwitz (exact).
    pub predictor_stable: bool,
    /// The paper's condition and the exact checks behind `predictor_stable`.
    pub existence: Existence,
    /// Rightmost roots of the whole scheme (plant + predictor, τ̂ = τ).
    pub spectrum: crate::stability::roots::RightmostRoots,
}

/// Designs the predictor–controller for `plant` with injection gain `k` and F placing `poles`.
///
/// # Errors
/// Realisation and placement errors ([`crate::Error::Design`] for uncontrollable models or
/// poles that are not conjugate-closed), spectral failures; [`crate::Error::InvalidParameter`]
/// for a gain beyond the loop-gain limit ([`Plant::check_loop_gain`]).
///
/// # Example
/// ```
/// use delaystab::{lti::Plant, lti::ss::Realization, design::summary::design_report};
/// use num_complex::Complex64;
/// let p = Plant::first_order(1.0, 1.0, 0.2).unwrap();
/// let d = design_report(&p, Realization::Controllable, 2.0, &[Complex64::new(-2.0, 0.0)]).unwrap();
/// assert!((d.f[0] - 3.0).abs() < 1e-12 && d.predictor_stable);
/// ```
pub fn design_report(
    plant: &Plant,
    realization: Realization,
    k: f64,
    poles: &[Complex64],
) -> Result<DesignReport> {
    plant.check_loop_gain(k)?;
    let ss = StateSpace::from_plant(plant, realization)?;
    let placed = place(&ss, poles, PlacementMethod::Auto)?;
    let pc = PredictorController::design(plant, realization, k, poles, ReferenceScaling::UnityDc)?;
    let existence = pc.existence()?;
    let spectrum = pc.spectrum(&ss, plant.delay(), 6)?.rightmost;
    let n = ss.order();
    Ok(DesignReport {
        realization,
        a: (0..n)
            .map(|i| (0..n).map(|j| ss.a[(i, j)]).collect())
            .collect(),
        b: ss.b.clone(),
        c: ss.c.clone(),
        f: placed.f,
        closed_loop_poles: placed.achieved,
        reference_gain: pc.reference_gain,
        k,
        predictor_stable: existence.nominal_stable,
        existence,
        spectrum,
    })
}
