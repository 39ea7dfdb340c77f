//! Every steady state: the heat balance in T, its exact search range, bracketing and
//! bisection (module docs of [`super`]).

use super::*;
use crate::error::Param;
use crate::error::{Error, Result, finite};
use crate::num::Complex64Json;
use crate::poly::sort_roots;
use num_complex::Complex64;
use serde::Serialize;

/// Heat generated and removed at temperature T along the steady-state relations of the
/// mass and jacket balances (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct HeatBalance {
    /// Q_g(T) (Btu/h).
    pub generation: f64,
    /// Q_r(T) (Btu/h).
    pub removal: f64,
    /// dQ_g/dT (Btu/(h °F)).
    pub generation_slope: f64,
    /// dQ_r/dT = Fρc_p + UA_eff (Btu/(h °F)).
    pub removal_slope: f64,
}

/// `Q_g(T)`, `Q_r(T)` and their slopes (van Heerden's picture).
pub fn heat_balance(p: &CstrParams, t: f64) -> HeatBalance {
    let k = rate_constant(p, t);
    let dk = rate_constant_slope(p, t);
    let d = p.F + p.V * k;
    let c = p.dH * p.F * p.CAf;
    let sr = p.F * p.rho_cp + p.ua_eff();
    HeatBalance {
        generation: c * p.V * k / d,
        removal: p.F * p.rho_cp * (t - p.Tf) + p.ua_eff() * (t - p.Tjf),
        generation_slope: c * p.F * p.V * dk / (d * d),
        removal_slope: sr,
    }
}

/// The state `[C_A(T), T, T_j(T)]` satisfying the mass and jacket balances at temperature T;
/// it is a steady state iff `Q_g(T) = Q_r(T)`.
pub fn state_at_temperature(p: &CstrParams, t: f64) -> [f64; 3] {
    let ca = p.F * p.CAf / (p.F + p.V * rate_constant(p, t));
    let wj = p.Fjf * p.rhoj_cpj;
    let ua = p.ua();
    let tj = (wj * p.Tjf + ua * t) / (wj + ua);
    [ca, t, tj]
}

/// The coolant inlet T_jf for which temperature T is a steady state (explicit from the heat
/// balance: `T_jf = T − (Q_g(T) − Fρc_p (T − T_f))/UA_eff`).
///
/// # Errors
/// [`Error::InvalidParameter`] when UA = 0 (the coolant does not act on the reactor).
pub fn coolant_inlet_for_temperature(p: &CstrParams, t: f64) -> Result<f64> {
    let ua_eff = p.ua_eff();
    if ua_eff <= 0.0 {
        return Err(Error::invalid(
            Param::CstrConductance,
            "must be > 0 for T_jf to set the reactor temperature",
        ));
    }
    let h = heat_balance(p, finite(Param::CstrTemperature, t)?);
    Ok(t - (h.generation - p.F * p.rho_cp * (t - p.Tf)) / ua_eff)
}

/// The closed interval of temperatures (°F) that contains every steady state.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TemperatureRange {
    /// Lower end (°F).
    pub lo: f64,
    /// Upper end (°F).
    pub hi: f64,
}

/// The exact steady-state range `[T₀, T₀ + ΔH F C_Af / s_r]` (module docs), for ΔH < 0
/// mirrored below T₀, clamped above absolute zero.
///
/// # Errors
/// Invalid parameters ([`CstrParams::validate`]).
pub fn steady_state_range(p: &CstrParams) -> Result<TemperatureRange> {
    p.validate()?;
    let sr = p.F * p.rho_cp + p.ua_eff();
    let t0 = (p.F * p.rho_cp * p.Tf + p.ua_eff() * p.Tjf) / sr;
    let rise = p.dH * p.F * p.CAf / sr;
    let (lo, hi) = if rise >= 0.0 {
        (t0, t0 + rise)
    } else {
        (t0 + rise, t0)
    };
    Ok(TemperatureRange {
        lo: lo.max(-RANKINE_OFFSET),
        hi,
    })
}

/// A steady state with its local stability.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SteadyState {
    /// Concentration C_A (lbmol/ft³).
    #[serde(rename = "CA")]
    pub ca: f64,
    /// Reactor temperature T (°F).
    #[serde(rename = "T")]
    pub t: f64,
    /// Jacket temperature T_j (°F).
    #[serde(rename = "Tj")]
    pub tj: f64,
    /// All eigenvalues of the Jacobian have real part < −1e-12·‖J‖ (a state at a fold,
    /// with an eigenvalue at 0 up to rounding, is reported unstable).
    pub stable: bool,
    /// Eigenvalues of the Jacobian (1/h), by decreasing real part, as `{re, im}`.
    pub eigenvalues: Vec<Complex64Json>,
    /// Relative residual of the full balances ([`relative_residual`]).
    pub residual: f64,
    /// `dQ_g/dT − dQ_r/dT` (Btu/(h °F)); > 0 (slope condition violated) implies instability.
    pub heat_slope: f64,
}

impl SteadyState {
    /// The state vector `[C_A, T, T_j]`.
    pub fn x(&self) -> [f64; 3] {
        [self.ca, self.t, self.tj]
    }
}

/// All steady states, serialised as `{"steady_states": [...]}` (the `--json` contract).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SteadyStates {
    /// By increasing T.
    pub steady_states: Vec<SteadyState>,
}

/// Eigenvalues of a 3×3 matrix (faer), by decreasing real part.
///
/// # Errors
/// [`Error::NoConvergence`] if the eigenvalue solver fails.
pub fn eigenvalues(j: &[[f64; 3]; 3]) -> Result<Vec<Complex64>> {
    if j.iter().flatten().any(|v| !v.is_finite()) {
        return Err(Error::NoConvergence {
            method: "eigenvalues",
            detail: "the Jacobian has non-finite entries".into(),
        });
    }
    let m = faer::Mat::<f64>::from_fn(3, 3, |r, c| j[r][c]);
    let mut ev = m.eigenvalues().map_err(|e| Error::NoConvergence {
        method: "eigenvalues",
        detail: format!("of the Jacobian: {e:?}"),
    })?;
    sort_roots(&mut ev);
    Ok(ev)
}

/// Builds the reported steady state at temperature `t`.
pub(crate) fn steady_state_at(p: &CstrParams, t: f64) -> Result<SteadyState> {
    let x = state_at_temperature(p, t);
    let j = jacobian(p, &x);
    let ev = eigenvalues(&j)?;
    let norm = j.iter().flatten().map(|v| v.abs()).fold(0.0, f64::max);
    let stable = ev.iter().all(|z| z.re < -1e-12 * norm);
    let h = heat_balance(p, t);
    Ok(SteadyState {
        ca: x[0],
        t: x[1],
        tj: x[2],
        stable,
        eigenvalues: ev.into_iter().map(Complex64Json::from).collect(),
        residual: relative_residual(p, &x),
        heat_slope: h.generation_slope - h.removal_slope,
    })
}

/// Roots of the heat balance by [`bisect_sign`], not [`crate::num::bracketed_root`]: the
/// steady states are printed to full precision (`cstr --json`, `summary.json`), and the
/// Illinois method lands a few ulps away on this noisy balance (T by 6 ulps, the Jacobian's
/// eigenvalues by 4·10⁻¹⁰), which would change those outputs.
pub(crate) use crate::num::root::bisect_sign as bisect;

/// Number of grid intervals used to bracket roots of the heat balance and its slope.
const GRID: usize = 4096;

/// All steady states for the inputs in `p`, by increasing T (module docs: reduction to
/// the heat balance, exact search range, monotone pieces, bisection).
///
/// # Errors
/// Invalid parameters; [`Error::NoConvergence`] if the eigenvalue solver fails.
///
/// # Example
/// ```
/// use delaystab::models::cstr::{CstrParams, steady_states};
/// let ss = steady_states(&CstrParams::default()).unwrap();
/// assert!(!ss.steady_states.is_empty());
/// assert!(ss.steady_states.iter().all(|s| s.residual < 1e-9));
/// ```
pub fn steady_states(p: &CstrParams) -> Result<SteadyStates> {
    let range = steady_state_range(p)?;
    let g = |t: f64| {
        let h = heat_balance(p, t);
        h.generation - h.removal
    };
    let dg = |t: f64| {
        let h = heat_balance(p, t);
        h.generation_slope - h.removal_slope
    };
    // Pad so that g has strict, opposite signs at the ends.
    let pad = 1e-6 * (1.0 + range.lo.abs().max(range.hi.abs()) + (range.hi - range.lo));
    let lo = (range.lo - pad).max(-RANKINE_OFFSET + f64::EPSILON * RANKINE_OFFSET);
    let hi = range.hi + pad;
    let h = (hi - lo) / GRID as f64;
    let grid: Vec<f64> = (0..=GRID)
        .map(|i| if i == GRID { hi } else { lo + h * i as f64 })
        .collect();
    // Break points: the ends and the extrema of g (zeros of g').
    let mut breaks = vec![lo];
    let dvals: Vec<f64> = grid.iter().map(|&t| dg(t)).collect();
    for i in 0..GRID {
        if dvals[i] == 0.0 {
            breaks.push(grid[i]);
        } else if (dvals[i] > 0.0) != (dvals[i + 1] > 0.0) && dvals[i + 1] != 0.0 {
            breaks.push(bisect(dg, grid[i], grid[i + 1]));
        }
    }
    breaks.push(hi);
    breaks.dedup();
    let mut temps: Vec<f64> = Vec::new();
    for w in breaks.windows(2) {
        let (a, b) = (w[0], w[1]);
        let (ga, gb) = (g(a), g(b));
        if ga == 0.0 {
            temps.push(a);
        } else if gb != 0.0 && (ga > 0.0) != (gb > 0.0) {
            temps.push(bisect(g, a, b));
        }
    }
    if g(hi) == 0.0 {
        temps.push(hi);
    }
    temps.sort_by(f64::total_cmp);
    temps.dedup();
    let steady_states = temps
        .into_iter()
        .map(|t| steady_state_at(p, t))
        .collect::<Result<Vec<_>>>()?;
    if let Some(bad) = steady_states
        .iter()
        .find(|s| s.residual.is_nan() || s.residual >= 1e-9)
    {
        return Err(Error::NotCertified {
            what: "steady state",
            detail: format!(
                "at T = {} °F the relative residual is {:e}",
                bad.t, bad.residual
            ),
        });
    }
    Ok(SteadyStates { steady_states })
}
