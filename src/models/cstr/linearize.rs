//! Linearisation: the characteristic polynomial and `c (sI − J)⁻¹ b` by Faddeev–LeVerrier.
//!
//! Not [`crate::lti::ss::StateSpace::to_transfer`]: that conversion takes the numerator as a
//! difference of two characteristic polynomials from eigenvalues, which on the CSTR's
//! Jacobian (entries up to ~10⁴) leaves a spurious `7.6·10⁻¹⁰ s` term in a numerator that is a
//! constant; Faddeev–LeVerrier's traces and products are exact to rounding for 3 × 3.

use super::*;
use crate::error::Result;
use crate::lti::Plant;
use crate::poly::Poly;

/// 3×3 matrix product.
fn matmul(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut c = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            c[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    c
}

fn trace(a: &[[f64; 3]; 3]) -> f64 {
    a[0][0] + a[1][1] + a[2][2]
}

/// Faddeev–LeVerrier for 3×3: `det(sI − J) = s³ + c₂s² + c₁s + c₀` and
/// `adj(sI − J) = M₁s² + M₂s + M₃`. Returns `([c₀, c₁, c₂, 1], [M₁, M₂, M₃])`.
fn faddeev_leverrier(j: &[[f64; 3]; 3]) -> ([f64; 4], [[[f64; 3]; 3]; 3]) {
    let eye = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let add_diag = |m: [[f64; 3]; 3], c: f64| {
        let mut m = m;
        for (i, row) in m.iter_mut().enumerate() {
            row[i] += c;
        }
        m
    };
    let m1 = eye;
    let c2 = -trace(j);
    let m2 = add_diag(*j, c2);
    let jm2 = matmul(j, &m2);
    let c1 = -trace(&jm2) / 2.0;
    let m3 = add_diag(jm2, c1);
    let c0 = -trace(&matmul(j, &m3)) / 3.0;
    ([c0, c1, c2, 1.0], [m1, m2, m3])
}

/// `det(sI − J)` as a monic polynomial (Faddeev–LeVerrier).
pub fn characteristic_polynomial(j: &[[f64; 3]; 3]) -> Poly {
    Poly::new(faddeev_leverrier(j).0.to_vec())
}

/// Linearised transfer function `output(s)/input(s) = c (sI − J)⁻¹ b`, in deviation
/// variables about the state `x` (normally a steady state), with `measurement_delay` applied
/// when the output is `C_A` (the measured variable; T and T_j are taken as measured without
/// delay). The numerator is `c adj(sI − J) b`, the denominator `det(sI − J)`.
///
/// # Errors
/// Invalid parameters, a non-finite state, or a negative/non-finite delay.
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
        if !v.is_finite() {
            return Err(crate::Error::invalid(
                crate::error::Param::CstrState,
                format!("{name} must be a finite number, got {v}"),
            ));
        }
    }
    let j = jacobian(p, x);
    let b = input_column(p, x, input);
    let (den, m) = faddeev_leverrier(&j);
    let o = output.index();
    // Coefficient of s^(2−k) in c adj(sI − J) b is row o of M_{k+1} times b.
    let coef = |mk: &[[f64; 3]; 3]| (0..3).map(|i| mk[o][i] * b[i]).sum::<f64>();
    let num = Poly::new(vec![coef(&m[2]), coef(&m[1]), coef(&m[0])]);
    let delay = if output == CstrOutput::CA {
        measurement_delay
    } else {
        0.0
    };
    Plant::new(num, Poly::new(den.to_vec()), delay)
}
