//! The tuner's frequency certificates, from [`crate::freq`]: the tuned controller's loop
//! transfer ([`crate::design::feedback`]) through [`crate::freq::margins::margins`] — the
//! exact gain set of `C·H` for the gain margin, exact crossovers for the phase and delay
//! margins, certified Ms, Mt and disk margin. No grid of the tuner's own.
//!
//! Around the predictor–controller the PID sees `H(s) = N̄·C(sI − A + BF)⁻¹B·e^(−τs)` when the
//! controller's model is the plant and `τ̂ = τ` (the inner loop's separation, eq. (15)), a
//! rational `H` times the delay; a mismatched model is refused (its `H` is not rational).
//!
//! ## References
//! - K. J. Åström, T. Hägglund, *Advanced PID Control*, ISA, 2006, §4.2 (Ms), §7.3 (MIGO).

use crate::design::feedback::{Feedback, LoopTransfer};
use crate::design::pid::Pid;
use crate::design::pid_region::{PidLoop, Structure};
use crate::design::place::closed_loop_matrix;
use crate::design::predictor::PredictorController;
use crate::error::Param;
use crate::error::{Error, Result};
use crate::freq::margins::{Margins, margins as loop_margins_of};
use crate::freq::sensitivity::{ms_at_most, ms_sampled, sensitivity_peaks};
use crate::lti::Plant;
use crate::lti::ss::StateSpace;

/// The loop transfer `C(s)·H(s)` of the PID `(kp, ki, kd)` in `lp`.
///
/// # Errors
/// A predictor whose model is not the plant; otherwise as [`Feedback::loop_transfer`].
pub(crate) fn loop_transfer(lp: &PidLoop, kp: f64, ki: f64, kd: f64) -> Result<LoopTransfer> {
    let mut pid = Pid::new(kp, ki, kd)?;
    if let Some(n) = lp.filter_n()
        && kd != 0.0
    {
        pid = pid.with_filter(n)?;
    }
    let h = match lp.structure() {
        Structure::Alone => lp.plant().clone(),
        Structure::AroundPredictor(pc) => inner_transfer(pc, lp.plant())?,
    };
    Feedback::Pid(pid).loop_transfer(&h)
}

/// `H = N̄·C(sI − A + BF)⁻¹B·e^(−τs)` of the nominal predictor–controller.
fn inner_transfer(pc: &PredictorController, plant: &Plant) -> Result<Plant> {
    let model = pc.model_plant()?;
    let same = |a: &[f64], b: &[f64]| {
        a.len() == b.len()
            && a.iter()
                .zip(b)
                .all(|(x, y)| (x - y).abs() <= 1e-9 * (1.0 + x.abs().max(y.abs())))
    };
    if pc.model_delay != plant.delay()
        || !same(model.num().coeffs(), plant.num().coeffs())
        || !same(model.den().coeffs(), plant.den().coeffs())
    {
        return Err(Error::invalid(
            Param::TuneAround,
            "the frequency certificate of a PID around the predictor needs the predictor's \
             model to be the plant (τ̂ = τ): otherwise the inner loop is not rational",
        ));
    }
    let inner = StateSpace {
        a: closed_loop_matrix(&pc.ss, &pc.f),
        b: pc.ss.b.iter().map(|b| b * pc.reference_gain).collect(),
        c: pc.ss.c.clone(),
        d: 0.0,
    };
    inner.to_plant(plant.delay())
}

/// Margins of the PID loop, exactly as `margins --json` reports them.
///
/// # Errors
/// As [`loop_transfer`] and [`crate::freq::margins::margins`].
pub(crate) fn margins(lp: &PidLoop, kp: f64, ki: f64, kd: f64) -> Result<Margins> {
    let lt = loop_transfer(lp, kp, ki, kd)?;
    loop_margins_of(&lt.plant, lt.gain)
}

/// The certified upper bound on Ms of a stable loop.
///
/// # Errors
/// As [`loop_transfer`] and [`crate::freq::sensitivity::sensitivity_peaks`].
pub(crate) fn max_sensitivity(lp: &PidLoop, kp: f64, ki: f64, kd: f64) -> Result<f64> {
    let lt = loop_transfer(lp, kp, ki, kd)?;
    Ok(sensitivity_peaks(&lt.plant, lt.gain)?.ms.upper_bound)
}

/// Ms sampled on a grid (no certificate: for ranking points in the search only).
///
/// # Errors
/// As [`loop_transfer`] and [`ms_sampled`].
pub(crate) fn ms_estimate(lp: &PidLoop, kp: f64, ki: f64, kd: f64) -> Result<f64> {
    let lt = loop_transfer(lp, kp, ki, kd)?;
    ms_sampled(&lt.plant, lt.gain)
}

/// `Ms ≤ bound`, certified ([`ms_at_most`]); undecided counts as not (the constraint is
/// never claimed on a value the certificate does not cover).
///
/// # Errors
/// As [`loop_transfer`] and [`ms_at_most`].
pub(crate) fn ms_within(lp: &PidLoop, kp: f64, ki: f64, kd: f64, bound: f64) -> Result<bool> {
    let lt = loop_transfer(lp, kp, ki, kd)?;
    Ok(ms_at_most(&lt.plant, lt.gain, bound)? == Some(true))
}
