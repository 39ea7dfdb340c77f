//! The feedback controller of a single loop, `u = r − C(s)·y`, and the loop transfer it makes
//! with the plant: the one way the frequency toolkit (margins, Bode, Nyquist, roots, locus)
//! and the tuner reach any controller.
//!
//! A static gain `k`, a PID (parallel form, derivative filter `T_f = kd/(kp·N)`) or any proper
//! rational `C(s) = N_c/D_c` (a lead–lag, a PI written by hand) gives the loop
//! `L(s) = k·R(s)·e^(−τs)` with `R = C·G` rational. So every certified kernel of the static
//! loop applies unchanged to `R` at the factor `k = 1`: the exact gain set of `R` is the set of
//! factors on the whole loop gain (the gain margin), its crossovers give the phase and delay
//! margins, its certified Ms, Mt and disk margin, and the roots of `D_c D + N_c N e^(−τs)` —
//! nothing is cancelled ([`Plant::series`]), so the controller's own modes are roots too.
//!
//! The predictor–controller's loop broken at the plant input is not of this form (its
//! transfer holds `e^(−τ̂s)` in a denominator); it is refused here with that reason.
//!
//! ## References
//! - K. J. Åström, R. M. Murray, *Feedback Systems*, 2nd ed., Princeton, 2021, §10–12 (loop
//!   transfer, margins of `L = CG`).

use crate::design::pid::Pid;
use crate::error::Param;
use crate::error::{Error, Result};
use crate::lti::Plant;
use crate::poly::Poly;

/// The controller in `u = r − C(s)·y`.
#[derive(Debug, Clone, PartialEq)]
pub enum Feedback {
    /// `C = k`.
    Gain(f64),
    /// `C = kp + ki/s + kd·s/(1 + T_f s)` (`T_f = 0` without a filter).
    Pid(Pid),
    /// `C = N_c(s)/D_c(s)`, proper or with one more zero than poles (the loop `C·G` must be
    /// strictly proper).
    Rational {
        /// `N_c`, ascending.
        num: Poly,
        /// `D_c`, ascending, monic.
        den: Poly,
    },
}

/// `L(s) = gain·R(s)·e^(−τs)`: the loop as a static loop on the plant `R·e^(−τs)`.
#[derive(Debug, Clone, PartialEq)]
pub struct LoopTransfer {
    /// `R(s)·e^(−τs) = C(s)·G(s)·e^(−τs)` (the plant itself for a static gain).
    pub plant: Plant,
    /// The factor on `R`: `k` for a static gain, 1 otherwise.
    pub gain: f64,
}

impl Feedback {
    /// `C(s) = N_c/D_c`, ascending. A PID over `s(1 + T_f s)`; without integral action the
    /// factor `s` is left out (it would be a mode the law does not have).
    pub fn transfer(&self) -> (Poly, Poly) {
        match self {
            Feedback::Gain(k) => (Poly::constant(*k), Poly::constant(1.0)),
            Feedback::Pid(p) => {
                let tf = p.filter_time().unwrap_or(0.0);
                // kp·s(1 + T_f s) + ki(1 + T_f s) + kd·s²
                let num = Poly::new(vec![p.ki, p.ki * tf + p.kp, p.kp * tf + p.kd]);
                let den = Poly::new(vec![0.0, 1.0, tf]);
                if p.ki == 0.0 {
                    (
                        Poly::new(num.coeffs()[1..].to_vec()),
                        Poly::new(den.coeffs()[1..].to_vec()),
                    )
                } else {
                    (num, den)
                }
            }
            Feedback::Rational { num, den } => (num.clone(), den.clone()),
        }
    }

    /// The loop with `plant`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] (`controller`) when `C·G` is not strictly proper (an ideal
    /// derivative or a PD term on a plant of relative degree 1: the loop would be a neutral
    /// equation; add a derivative filter); otherwise as [`Plant::series`] and
    /// [`Plant::check_loop_gain`].
    ///
    /// # Example
    /// ```
    /// use delaystab::design::{feedback::Feedback, pid::Pid};
    /// use delaystab::freq::margins::margins;
    /// use delaystab::lti::Plant;
    /// // PI on 1/(s − 1)e^(−0.1 s): margins of L = (2 + 1/s)·G.
    /// let g = Plant::first_order(1.0, 1.0, 0.1)?;
    /// let lt = Feedback::Pid(Pid::new(2.0, 1.0, 0.0)?).loop_transfer(&g)?;
    /// let m = margins(&lt.plant, lt.gain)?;
    /// assert!(m.stable && m.delay_margin.unwrap().delay.unwrap() > 0.0);
    /// # Ok::<(), delaystab::Error>(())
    /// ```
    pub fn loop_transfer(&self, plant: &Plant) -> Result<LoopTransfer> {
        if let Feedback::Gain(k) = self {
            plant.check_loop_gain(*k)?;
            return Ok(LoopTransfer {
                plant: plant.clone(),
                gain: *k,
            });
        }
        let (num, den) = self.transfer();
        if num.is_zero() {
            return Err(Error::invalid(
                Param::Controller,
                "C(s) is identically zero",
            ));
        }
        let lt = match plant.series(&num, &den) {
            Ok(p) => p,
            Err(Error::NotStrictlyProper { .. }) => {
                return Err(Error::invalid(
                    Param::Controller,
                    format!(
                        "the loop C(s)·G(s) is not strictly proper (C has {} more zero(s) than \
                         poles, G a relative degree of {}): its closed loop would be a neutral \
                         equation; add a derivative filter",
                        num.degree() as i64 - den.degree() as i64,
                        plant.den().degree() - plant.num().degree()
                    ),
                ));
            }
            Err(e) => return Err(e),
        };
        lt.check_loop_gain(1.0)?;
        Ok(LoopTransfer {
            plant: lt,
            gain: 1.0,
        })
    }
}
