//! The reactor as the true plant of a loop: deviation variables around one steady state.

use super::*;
use crate::error::Param;
use crate::error::{Error, Result};
use crate::lti::Plant;
use crate::lti::ss::StateSpace;

/// The nonlinear CSTR of Section 4 as a plant, in deviation variables around one of its
/// steady states: state `x − x_ss` (C_A, T, T_j), input `u = T_jf − T_jf,ss`, measured output
/// `y(t) = C_A(t − τ) − C_A,ss`.
#[derive(Debug, Clone, PartialEq)]
pub struct CstrPlant {
    /// Parameters and steady inputs.
    pub params: CstrParams,
    /// The operating point (C_A, T, T_j).
    pub steady: [f64; 3],
    /// The measurement delay τ on C_A.
    pub delay: f64,
}

impl CstrPlant {
    /// The reactor at its steady state number `index` (0-based, by increasing T).
    ///
    /// # Errors
    /// Invalid parameters or delay; [`Error::InvalidParameter`] (`steady_state`) when there is
    /// no steady state `index`.
    ///
    /// # Example
    /// ```
    /// use delaystab::models::cstr::{CstrParams, CstrPlant};
    /// let p = CstrPlant::at_steady_state(CstrParams::default(), 0, 0.25)?;
    /// assert!(p.steady[1] > 60.0); // warmer than the feed
    /// # Ok::<(), delaystab::Error>(())
    /// ```
    pub fn at_steady_state(params: CstrParams, index: usize, delay: f64) -> Result<CstrPlant> {
        if !delay.is_finite() || delay < 0.0 {
            return Err(Error::invalid(
                Param::Delay,
                format!("must be a finite number ≥ 0, got {delay}"),
            ));
        }
        let states = steady_states(&params)?.steady_states;
        let st = states.get(index).ok_or_else(|| {
            Error::invalid(
                Param::SteadyState,
                format!(
                    "the reactor has {} steady state(s) for these inputs, got index {index}",
                    states.len()
                ),
            )
        })?;
        Ok(CstrPlant {
            params,
            steady: st.x(),
            delay,
        })
    }

    /// The linearisation T_jf → C_A at the operating point: the transfer function with the
    /// delay, and the Jacobian realisation (state C_A, T, T_j; output C_A).
    ///
    /// # Errors
    /// Invalid parameters or a non-finite operating point.
    pub fn linearization(&self) -> Result<(Plant, StateSpace)> {
        let x = self.steady;
        let tf = transfer_function(&self.params, &x, CstrInput::Tjf, CstrOutput::CA, self.delay)?;
        let j = jacobian(&self.params, &x);
        let a = faer::Mat::<f64>::from_fn(3, 3, |r, c| j[r][c]);
        let b = input_column(&self.params, &x, CstrInput::Tjf).to_vec();
        let ss = StateSpace::new(a, b, vec![1.0, 0.0, 0.0], 0.0)?;
        Ok((tf, ss))
    }

    /// Deviation dynamics with input offsets `off` (T_jf, F, F_jf, C_Af, T_f, in
    /// [`CstrInput::ALL`] order) plus `u` on T_jf.
    pub fn rhs(&self, off: &[f64; 5], u: f64, dx: &[f64]) -> [f64; 3] {
        let mut p = self.params;
        p.Tjf += u + off[0];
        p.F += off[1];
        p.Fjf += off[2];
        p.CAf += off[3];
        p.Tf += off[4];
        let x = [
            self.steady[0] + dx[0],
            self.steady[1] + dx[1],
            self.steady[2] + dx[2],
        ];
        rhs(&p, &x)
    }
}
