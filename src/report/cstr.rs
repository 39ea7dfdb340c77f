//! The CSTR against the paper: Table 2 and the printed transfer function (ERRATA 6), and the
//! `delaystab cstr` report.

use crate::error::Param;
use crate::error::{Error, Result};
use crate::models::cstr::*;
use crate::num::Complex64Json;
use serde::Serialize;

/// The paper's printed plant `0.0646/((s − 1.1772)(s² + 10.51 s + 29.26)) e^(−0.25 s)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PaperTransferFunction {
    /// Numerator α.
    pub alpha: f64,
    /// Unstable pole a (1/h).
    pub a: f64,
    /// ω_n² of the stable pair (1/h²).
    pub wn2: f64,
    /// 2ζω_n of the stable pair (1/h).
    pub two_zeta_wn: f64,
    /// Delay τ (h).
    pub delay: f64,
}

impl Default for PaperTransferFunction {
    /// Source: paper, Section 4.
    fn default() -> Self {
        PaperTransferFunction {
            alpha: 0.0646,
            a: 1.1772,
            wn2: 29.26,
            two_zeta_wn: 10.51,
            delay: 0.25,
        }
    }
}

/// The linearisation T_jf → C_A at one operating point, in the paper's terms.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OperatingPointFit {
    /// What this point is.
    pub label: String,
    /// Coolant inlet T_jf of the operating point (°F).
    #[serde(rename = "Tjf")]
    pub tjf: f64,
    /// The steady state.
    pub state: SteadyState,
    /// Numerator of C_A/T_jf, ascending coefficients (monic denominator).
    pub num: Vec<f64>,
    /// Monic denominator, ascending coefficients.
    pub den: Vec<f64>,
    /// The plant as text, `(N)/(D)*exp(-τ*s)`.
    pub plant: String,
    /// Poles (1/h), by decreasing real part.
    pub poles: Vec<Complex64Json>,
    /// Constant numerator coefficient (the paper's α; negative here, ERRATA 6).
    pub alpha: f64,
    /// Static gain G(0) (lbmol/(ft³ °F)); `None` with a pole at 0.
    pub dc_gain: Option<f64>,
    /// Rightmost real pole a with the remaining quadratic `s² + 2ζω_n s + ω_n²`
    /// (deflated exactly from D); `None` if there is no real pole.
    pub a: Option<f64>,
    /// ω_n² of the remaining quadratic.
    pub wn2: Option<f64>,
    /// 2ζω_n of the remaining quadratic.
    pub two_zeta_wn: Option<f64>,
    /// Relative differences to the paper, `(value − paper)/|paper|`, for α, a, ω_n², 2ζω_n.
    pub relative_difference: ParameterDifferences,
}

/// Relative differences `(value − paper)/|paper|`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ParameterDifferences {
    /// For α.
    pub alpha: f64,
    /// For a (NaN when a is undefined).
    pub a: f64,
    /// For ω_n².
    pub wn2: f64,
    /// For 2ζω_n.
    pub two_zeta_wn: f64,
}

/// Balances evaluated at Table 2's printed point with Table 2's inputs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Table2Check {
    /// dC_A/dt at Table 2 (lbmol/(ft³ h)).
    #[serde(rename = "dCA_dt")]
    pub dca_dt: f64,
    /// dT/dt at Table 2 (°F/h).
    #[serde(rename = "dT_dt")]
    pub dt_dt: f64,
    /// dT_j/dt at Table 2 (°F/h): ERRATA 6's ≈ 250 °F/h.
    #[serde(rename = "dTj_dt")]
    pub dtj_dt: f64,
    /// C_A that the mass balance gives at Table 2's T = 101.1 °F.
    #[serde(rename = "CA_at_T")]
    pub ca_at_t: f64,
    /// T_j that the reactor energy balance needs at Table 2's printed (C_A, T) = (0.066, 101.1).
    #[serde(rename = "Tj_needed")]
    pub tj_needed: f64,
    /// T_jf that the jacket balance then needs (°F).
    #[serde(rename = "Tjf_needed")]
    pub tjf_needed: f64,
    /// UA that would make the reactor energy balance hold at Table 2's (C_A, T, T_j).
    pub ua_for_reactor_balance: f64,
    /// UA that would make the jacket balance hold at Table 2's (T, T_j, T_jf).
    pub ua_for_jacket_balance: f64,
}

/// The comparison of the physical model with the paper's printed transfer function.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PaperComparison {
    /// The paper's printed plant.
    pub paper: PaperTransferFunction,
    /// Table 2 against the balances.
    pub table2: Table2Check,
    /// Every steady state at Table 2's inputs (T_jf = 50 °F), by increasing T.
    pub at_table2_inputs: Vec<OperatingPointFit>,
    /// The operating point with Table 2's T = 101.1 °F (T_jf solved for; C_A ≈ 0.066).
    pub table2_temperature: OperatingPointFit,
    /// Among the open-loop unstable steady states over a sweep of T_jf, the one whose
    /// unstable pole is closest to (normally: equal to) the paper's a = 1.1772.
    pub closest_unstable_pole: Option<OperatingPointFit>,
    /// Short textual verdict.
    pub verdict: String,
}

fn rel(v: f64, paper: f64) -> f64 {
    (v - paper) / paper.abs()
}

/// Linearisation summary at steady state `state` for inputs `p`.
fn fit_at(
    p: &CstrParams,
    state: SteadyState,
    label: &str,
    delay: f64,
) -> Result<OperatingPointFit> {
    let paper = PaperTransferFunction::default();
    let g = transfer_function(p, &state.x(), CstrInput::Tjf, CstrOutput::CA, delay)?;
    let poles = g.poles()?;
    let alpha = g.num().coeff(0);
    let real = poles
        .iter()
        .filter(|z| z.im == 0.0)
        .map(|z| z.re)
        .fold(f64::NEG_INFINITY, f64::max);
    let (a, wn2, tzw) = if real.is_finite() && g.den().degree() == 3 {
        let c1 = g.den().coeff(2) + real;
        let c0 = g.den().coeff(1) + real * c1;
        (Some(real), Some(c0), Some(c1))
    } else {
        (None, None, None)
    };
    Ok(OperatingPointFit {
        label: label.to_string(),
        tjf: p.Tjf,
        num: g.num().coeffs().to_vec(),
        den: g.den().coeffs().to_vec(),
        plant: g.to_string(),
        poles: poles.into_iter().map(Complex64Json::from).collect(),
        alpha,
        dc_gain: g.dc_gain(),
        a,
        wn2,
        two_zeta_wn: tzw,
        relative_difference: ParameterDifferences {
            alpha: rel(alpha, paper.alpha),
            a: a.map_or(f64::NAN, |a| rel(a, paper.a)),
            wn2: wn2.map_or(f64::NAN, |v| rel(v, paper.wn2)),
            two_zeta_wn: tzw.map_or(f64::NAN, |v| rel(v, paper.two_zeta_wn)),
        },
        state,
    })
}

/// Compares the model (parameters and inputs `p`, normally the defaults) with the paper's
/// Table 2 and printed transfer function (ERRATA 6), using `measurement_delay` on C_A.
///
/// # Errors
/// Invalid parameters or delay; [`Error::NoConvergence`] or [`Error::NotCertified`] from the steady-state search.
///
/// # Example
/// ```
/// use delaystab::models::cstr::*;
/// use delaystab::report::cstr::*;
/// let c = compare_with_paper(&CstrParams::default(), MEASUREMENT_DELAY).unwrap();
/// assert!(c.table2.dtj_dt > 200.0);           // Table 2 is not a steady state
/// assert!(c.table2_temperature.alpha < 0.0);  // the physical gain is negative
/// ```
pub fn compare_with_paper(p: &CstrParams, measurement_delay: f64) -> Result<PaperComparison> {
    p.validate()?;
    let paper = PaperTransferFunction::default();
    let [ca2, t2, tj2] = TABLE2_STATE;
    let f = rhs(p, &TABLE2_STATE);
    let ua = p.ua();
    // Reactor energy balance at Table 2's (C_A, T): UA (T − T_j) = Fρc_p(T_f − T) + V ΔH k C_A.
    let q_net = p.F * p.rho_cp * (p.Tf - t2) + p.V * p.dH * rate_constant(p, t2) * ca2;
    let tj_needed = if ua > 0.0 { t2 - q_net / ua } else { f64::NAN };
    let wj = p.Fjf * p.rhoj_cpj;
    let table2 = Table2Check {
        dca_dt: f[0],
        dt_dt: f[1],
        dtj_dt: f[2],
        ca_at_t: state_at_temperature(p, t2)[0],
        tj_needed,
        tjf_needed: tj_needed - ua * (t2 - tj_needed) / wj,
        ua_for_reactor_balance: q_net / (t2 - tj2),
        ua_for_jacket_balance: wj * (tj2 - p.Tjf) / (t2 - tj2),
    };
    let at_table2_inputs = steady_states(p)?
        .steady_states
        .into_iter()
        .enumerate()
        .map(|(i, s)| {
            fit_at(
                p,
                s,
                &format!("steady state {} at Table 2's inputs", i + 1),
                measurement_delay,
            )
        })
        .collect::<Result<Vec<_>>>()?;
    // Table 2's temperature: solve the heat balance for T_jf.
    let mut q = *p;
    q.set("Tjf", coolant_inlet_for_temperature(p, t2)?)?;
    let s2 = steady_states(&q)?
        .steady_states
        .into_iter()
        .min_by(|a, b| (a.t - t2).abs().total_cmp(&(b.t - t2).abs()))
        .ok_or_else(|| Error::NoConvergence {
            method: "steady-state search",
            detail: "no steady state at the fitted T_jf".into(),
        })?;
    let table2_temperature = fit_at(
        &q,
        s2,
        "T = 101.1 °F (Table 2), T_jf solved for",
        measurement_delay,
    )?;
    // Sweep the steady-state curve in T (each T is a steady state for T_jf(T)) for the
    // rightmost real eigenvalue a(T) > 0, then refine a(T) = 1.1772 by bisection.
    let range = steady_state_range(p)?;
    let (lo, hi) = (range.lo - 100.0, range.hi + 100.0);
    let unstable_pole = |t: f64| -> Option<f64> {
        let mut r = *p;
        r.set("Tjf", coolant_inlet_for_temperature(p, t).ok()?)
            .ok()?;
        let ev = eigenvalues(&jacobian(&r, &state_at_temperature(&r, t))).ok()?;
        (ev[0].re > 0.0 && ev[0].im == 0.0).then_some(ev[0].re)
    };
    let n = 2000;
    let ts: Vec<f64> = (0..=n)
        .map(|i| lo + (hi - lo) * i as f64 / n as f64)
        .collect();
    let mut best: Option<(f64, f64)> = None;
    for w in ts.windows(2) {
        let (Some(a0), Some(a1)) = (unstable_pole(w[0]), unstable_pole(w[1])) else {
            continue;
        };
        let t = if (a0 - paper.a) * (a1 - paper.a) <= 0.0 {
            // Bisection to adjacent floats (not the Illinois method, which stops 10⁻¹¹ off
            // in a on this noisy function and would change the printed comparison).
            crate::models::cstr::bisect(
                |t| unstable_pole(t).map_or(f64::NAN, |a| a - paper.a),
                w[0],
                w[1],
            )
        } else if (a0 - paper.a).abs() < (a1 - paper.a).abs() {
            w[0]
        } else {
            w[1]
        };
        if let Some(a) = unstable_pole(t) {
            let d = (a - paper.a).abs();
            if best.is_none_or(|(_, bd)| d < bd) {
                best = Some((t, d));
            }
        }
    }
    let closest_unstable_pole = match best {
        Some((t, _)) => {
            let mut r = *p;
            r.set("Tjf", coolant_inlet_for_temperature(p, t)?)?;
            let s = crate::models::cstr::steady_state_at(&r, t)?;
            Some(fit_at(
                &r,
                s,
                "unstable pole a = 1.1772 (T_jf swept)",
                measurement_delay,
            )?)
        }
        None => None,
    };
    let t2f = &table2_temperature;
    let mut verdict = format!(
        "Table 2 is not a steady state of the model with Table 1's parameters (UA = {:.0} Btu/(h °F)): \
         at Table 2's point dT/dt = {:.1} °F/h and dTj/dt = {:.1} °F/h; no single UA fixes both \
         balances (the reactor balance needs UA = {:.0}, the jacket balance UA = {:.0}). ",
        ua,
        table2.dt_dt,
        table2.dtj_dt,
        table2.ua_for_reactor_balance,
        table2.ua_for_jacket_balance,
    );
    for s in &at_table2_inputs {
        verdict += &format!(
            "At Table 2's inputs (T_jf = {} °F) the reactor has a {} steady state at T = {:.1} °F, \
             C_A = {:.4}: G = {}. ",
            p.Tjf,
            if s.state.stable { "stable" } else { "unstable" },
            s.state.t,
            s.state.ca,
            paper_form(s),
        );
    }
    verdict += &format!(
        "Table 2's T = 101.1 °F is a steady state only for T_jf = {:.2} °F (C_A = {:.5}, Tj = {:.1} °F, \
         not 55): G = {}, against the paper's 0.0646/((s - 1.1772)(s^2 + 10.51 s + 29.26)). ",
        t2f.tjf,
        t2f.state.ca,
        t2f.state.tj,
        paper_form(t2f),
    );
    if let Some(c) = &closest_unstable_pole {
        verdict += &format!(
            "Matching the unstable pole exactly (T_jf = {:.2} °F, T = {:.2} °F) gives G = {}. ",
            c.tjf,
            c.state.t,
            paper_form(c)
        );
    }
    verdict += "The pole locations can be approached, but the numerator is J12·J23·Fjf/Vj < 0 at every \
        operating point (warmer coolant → faster reaction → less A), while the paper prints +0.0646: \
        no consistent operating point reproduces the printed transfer function. The project designs \
        on the printed one, as the paper does.";
    Ok(PaperComparison {
        paper,
        table2,
        at_table2_inputs,
        table2_temperature,
        closest_unstable_pole,
        verdict,
    })
}

/// `α/((s − a)(s² + c₁s + c₀))·e^(−τs)` with four significant digits, or the plain plant.
fn paper_form(f: &OperatingPointFit) -> String {
    match (f.a, f.wn2, f.two_zeta_wn) {
        (Some(a), Some(c0), Some(c1)) => format!(
            "{:.4}/((s {} {:.4})(s^2 + {:.3} s + {:.3}))",
            f.alpha,
            if a >= 0.0 { "-" } else { "+" },
            a.abs(),
            c1,
            c0
        ),
        _ => f.plant.clone(),
    }
}

/// What `delaystab cstr` prints: the steady states, the linearisation T_jf → C_A at the chosen
/// one, and the comparison with the paper's printed transfer function.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CstrReport {
    /// The parameters and inputs used.
    pub parameters: CstrParams,
    /// All steady states, by increasing T.
    pub steady_states: Vec<SteadyState>,
    /// Index of the steady state linearised.
    pub chosen: usize,
    /// `T_jf → C_A` at the chosen state, with the measurement delay.
    pub transfer_function: String,
    /// Its numerator (ascending).
    pub num: Vec<f64>,
    /// Its denominator (ascending, monic).
    pub den: Vec<f64>,
    /// Comparison with the paper's printed transfer function (at the Table values).
    pub paper_comparison: PaperComparison,
}

/// Builds the `delaystab cstr` report.
///
/// # Errors
/// [`Error::InvalidParameter`] when `chosen` is not a steady state index; numerical failures.
pub fn cstr_report(p: &CstrParams, chosen: usize) -> Result<CstrReport> {
    let ss = steady_states(p)?;
    let n = ss.steady_states.len();
    let st = ss.steady_states.get(chosen).cloned().ok_or_else(|| {
        Error::invalid(
            Param::ReportState,
            format!(
                "there are {n} steady states (0..{}), got {chosen}",
                n.saturating_sub(1)
            ),
        )
    })?;
    let g = transfer_function(
        p,
        &st.x(),
        CstrInput::Tjf,
        CstrOutput::CA,
        MEASUREMENT_DELAY,
    )?;
    Ok(CstrReport {
        parameters: *p,
        steady_states: ss.steady_states,
        chosen,
        transfer_function: g.pretty(5),
        num: g.num().coeffs().to_vec(),
        den: g.den().coeffs().to_vec(),
        paper_comparison: compare_with_paper(&CstrParams::default(), MEASUREMENT_DELAY)?,
    })
}
