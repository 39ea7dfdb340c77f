//! The three balances (Section 4, ERRATA 5) and their analytic Jacobians.

use super::{CstrInput, CstrParams, RANKINE_OFFSET};

/// Rate constant `k(T) = k₀ exp(−E/(R(T + 459.67)))` (1/h); 0 at or below absolute zero.
pub fn rate_constant(p: &CstrParams, t: f64) -> f64 {
    let ta = t + RANKINE_OFFSET;
    if ta <= 0.0 {
        0.0
    } else {
        p.k0 * (-p.E / (p.R * ta)).exp()
    }
}

/// `dk/dT = k E/(R T_abs²)` (1/(h °F)).
pub(crate) fn rate_constant_slope(p: &CstrParams, t: f64) -> f64 {
    let ta = t + RANKINE_OFFSET;
    if ta <= 0.0 {
        0.0
    } else {
        rate_constant(p, t) * p.E / (p.R * ta * ta)
    }
}

/// The three balances (Section 4 with ERRATA 5): `dx/dt` for `x = [C_A, T, T_j]`, with the
/// inputs taken from `p`.
///
/// # Example
/// ```
/// use delaystab::models::cstr::{CstrParams, rhs};
/// // ERRATA 6: Table 2 is not a steady state; the jacket balance is off by ≈ 250.8 °F/h.
/// let f = rhs(&CstrParams::default(), &[0.066, 101.1, 55.0]);
/// assert!((f[2] - 250.8).abs() < 0.1);
/// ```
pub fn rhs(p: &CstrParams, x: &[f64; 3]) -> [f64; 3] {
    let [ca, t, tj] = *x;
    let r = rate_constant(p, t) * ca;
    let ua = p.ua();
    [
        p.F / p.V * (p.CAf - ca) - r,
        p.F / p.V * (p.Tf - t) + p.dH / p.rho_cp * r - ua / (p.V * p.rho_cp) * (t - tj),
        p.Fjf / p.Vj * (p.Tjf - tj) + ua / (p.Vj * p.rhoj_cpj) * (t - tj),
    ]
}

/// Sum of the absolute values of the terms of each balance at `x`: the scale of
/// [`SteadyState::residual`].
fn rhs_scale(p: &CstrParams, x: &[f64; 3]) -> [f64; 3] {
    let [ca, t, tj] = *x;
    let r = rate_constant(p, t) * ca;
    let ua = p.ua();
    [
        (p.F / p.V * p.CAf).abs() + (p.F / p.V * ca).abs() + r.abs(),
        (p.F / p.V * (p.Tf - t)).abs()
            + (p.dH / p.rho_cp * r).abs()
            + (ua / (p.V * p.rho_cp) * (t - tj)).abs(),
        (p.Fjf / p.Vj * (p.Tjf - tj)).abs() + (ua / (p.Vj * p.rhoj_cpj) * (t - tj)).abs(),
    ]
}

/// Relative residual `maxᵢ |fᵢ(x)|/sᵢ` with `sᵢ` the sum of |terms| of balance i (see the
/// module docs); an exact zero scale counts as an absolute residual.
pub fn relative_residual(p: &CstrParams, x: &[f64; 3]) -> f64 {
    let f = rhs(p, x);
    let s = rhs_scale(p, x);
    (0..3)
        .map(|i| f[i].abs() / if s[i] > 0.0 { s[i] } else { 1.0 })
        .fold(0.0, f64::max)
}

/// Analytic Jacobian `∂f/∂x` (rows: balances, columns: `C_A, T, T_j`).
pub fn jacobian(p: &CstrParams, x: &[f64; 3]) -> [[f64; 3]; 3] {
    let [ca, t, _] = *x;
    let k = rate_constant(p, t);
    let dk = rate_constant_slope(p, t);
    let q = p.F / p.V;
    let ua = p.ua();
    let hr = ua / (p.V * p.rho_cp);
    let hj = ua / (p.Vj * p.rhoj_cpj);
    let g = p.dH / p.rho_cp;
    [
        [-q - k, -dk * ca, 0.0],
        [g * k, -q + g * dk * ca - hr, hr],
        [0.0, hj, -p.Fjf / p.Vj - hj],
    ]
}

/// Column `∂f/∂u` of the input matrix for input `u`.
pub fn input_column(p: &CstrParams, x: &[f64; 3], u: CstrInput) -> [f64; 3] {
    let [ca, t, tj] = *x;
    match u {
        CstrInput::Tjf => [0.0, 0.0, p.Fjf / p.Vj],
        CstrInput::F => [(p.CAf - ca) / p.V, (p.Tf - t) / p.V, 0.0],
        CstrInput::Fjf => [0.0, 0.0, (p.Tjf - tj) / p.Vj],
        CstrInput::CAf => [p.F / p.V, 0.0, 0.0],
        CstrInput::Tf => [0.0, p.F / p.V, 0.0],
    }
}

/// Analytic input Jacobian `B = ∂f/∂u` (3×5, columns in [`CstrInput::ALL`] order:
/// `T_jf, F, F_jf, C_Af, T_f`).
pub fn input_jacobian(p: &CstrParams, x: &[f64; 3]) -> [[f64; 5]; 3] {
    let mut b = [[0.0; 5]; 3];
    for (j, u) in CstrInput::ALL.into_iter().enumerate() {
        let col = input_column(p, x, u);
        for i in 0..3 {
            b[i][j] = col[i];
        }
    }
    b
}
