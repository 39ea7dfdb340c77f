//! Linearisation: `c (sI − J)⁻¹ b` of the Jacobian, by the crate's one state-space →
//! transfer-function conversion ([`StateSpace::to_transfer`]).

use super::*;
use crate::error::{Result, finite};
use crate::lti::Plant;
use crate::lti::ss::StateSpace;
use faer::Mat;

/// Linearised transfer function `output(s)/input(s) = c (sI − J)⁻¹ b`, in deviation
/// variables about the state `x` (normally a steady state), with `measurement_delay` applied
/// when the output is `C_A` (the measured variable; T and T_j are taken as measured without
/// delay). The numerator is `c adj(sI − J) b`, the denominator `det(sI − J)`
/// ([`StateSpace::to_plant`]).
///
/// # Errors
/// Invalid parameters, a non-finite state, or a negative/non-finite delay;
/// [`crate::Error::NoConvergence`] if the eigenvalue solver fails.
///
/// # Example
/// ```
/// use delaystab::models::cstr::*;
/// let p = CstrParams::default();
/// let ss = steady_states(&p).unwrap();
/// let g = transfer_function(&p, &ss.steady_states[0].x(), CstrInput::Tjf, CstrOutput::CA,
///     MEASUREMENT_DELAY).unwrap();
/// assert_eq!(g.order(), 3);
/// assert!(g.num().coeff(0) < 0.0); // warmer coolant → less A (ERRATA 6)
/// ```
pub fn transfer_function(
    p: &CstrParams,
    x: &[f64; 3],
    input: CstrInput,
    output: CstrOutput,
    measurement_delay: f64,
) -> Result<Plant> {
    p.validate()?;
    for (name, v) in ["CA", "T", "Tj"].iter().zip(x) {
        finite(name, *v)?;
    }
    let j = jacobian(p, x);
    let b = input_column(p, x, input);
    let mut c = vec![0.0; 3];
    c[output.index()] = 1.0;
    let ss = StateSpace::new(Mat::from_fn(3, 3, |r, k| j[r][k]), b.to_vec(), c, 0.0)?;
    let delay = if output == CstrOutput::CA {
        measurement_delay
    } else {
        0.0
    };
    ss.to_plant(delay)
}
