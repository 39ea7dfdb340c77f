//! The predictor–controller of the paper's Fig. 2 on random models, matched and mismatched,
//! against a characteristic function derived here in transfer-function form.
//!
//! With the model `N/D` (realised as `(A, B, C)`, `D = det(sI − A)`), the state feedback `F`
//! and `P_c = det(sI − A + BF) = Π(s − p_i)` (the requested poles), `F(sI − A)⁻¹B = (P_c −
//! D)/D`. Eliminating `x̂` from `x̂' = A x̂ + B u + B k (y − C x̂(t − τ̂))`, `u = −F x̂`, and
//! closing with the true plant `y = N_p/D_p e^(−τs) u` gives, after multiplying by `D·D_p`,
//!
//! `χ(s) = D_p P_c + k N D_p e^(−τ̂ s) + k (P_c − D) N_p e^(−τ s)`,
//!
//! of degree `m + n` (the loop's state dimension). Matched (`N_p/D_p = N/D`, `τ = τ̂`) it
//! factors as `P_c·(D + k N e^(−τs))`, the paper's separation. The oracle counts the roots of
//! χ in Re s > 0 by the argument principle; the library's verdict comes from the spectrum of
//! its state-space delay equation (`PredictorController::spectrum`).

use crate::Tally;
use crate::families::{describe, lib_error, par_cases, plant, sig, tally};
use crate::generate::{self, Case, log_uniform, uniform};
use crate::oracle::{self, Verdict, mul};
use delaystab::design::predictor::{PredictorController, ReferenceScaling};
use delaystab::lti::ss::{Realization, StateSpace};
use delaystab::num::rng::SplitMix64;
use num_complex::Complex64;

use crate::families::Outcome;

fn add(a: &[f64], b: &[f64]) -> Vec<f64> {
    let mut c = vec![0.0; a.len().max(b.len())];
    for (i, x) in a.iter().enumerate() {
        c[i] += x;
    }
    for (i, x) in b.iter().enumerate() {
        c[i] += x;
    }
    c
}

fn scaled(a: &[f64], k: f64) -> Vec<f64> {
    a.iter().map(|x| k * x).collect()
}

/// Stable closed-loop poles for `A − BF`: reals and well-damped pairs on the plant's scale;
/// returns the poles and `P_c` (ascending).
fn placed_poles(r: &mut SplitMix64, n: usize, rho: f64) -> (Vec<Complex64>, Vec<f64>) {
    let mut poles = Vec::new();
    let mut pc = vec![1.0];
    while poles.len() < n {
        let wn = sig(rho * log_uniform(r, -0.7, 0.5), 3);
        if n - poles.len() >= 2 && r.next_f64() < 0.4 {
            let zeta = sig(uniform(r, 0.3, 0.95), 2);
            let (re, im) = (-zeta * wn, wn * (1.0 - zeta * zeta).sqrt());
            poles.push(Complex64::new(re, im));
            poles.push(Complex64::new(re, -im));
            pc = mul(&pc, &[wn * wn, 2.0 * zeta * wn, 1.0]);
        } else {
            poles.push(Complex64::new(-wn, 0.0));
            pc = mul(&pc, &[wn, 1.0]);
        }
    }
    (poles, pc)
}

/// The oracle: roots of χ in Re s > 0 (see the module docs).
pub(crate) fn oracle_count(
    model: (&[f64], &[f64]),
    true_plant: (&[f64], &[f64]),
    pc: &[f64],
    k: f64,
    tau_hat: f64,
    tau: f64,
) -> Verdict {
    let (num, den) = model;
    let (num_p, den_p) = true_plant;
    let p = mul(den_p, pc);
    let q_hat = scaled(&mul(num, den_p), k);
    let q = scaled(&mul(&add(pc, &scaled(den, -1.0)), num_p), k);
    let mut terms = vec![(q_hat, tau_hat), (q, tau)];
    for (t, _) in &mut terms {
        while t.len() > 1 && *t.last().unwrap() == 0.0 {
            t.pop();
        }
    }
    if terms.iter().any(|(t, _)| t.len() >= p.len()) {
        return Verdict::Undecided;
    }
    if tau == 0.0 && tau_hat == 0.0 {
        let s = terms.iter().fold(p.clone(), |acc, (t, _)| add(&acc, t));
        return oracle::routh(&s);
    }
    oracle::rhp_count_delays(&p, &terms)
}

/// The library's verdict: stable flag and the RHP roots it returned (with multiplicity), and
/// whether every returned root lies in Re s > 0 (the count is then only a lower bound).
pub(crate) fn library(
    pc: &PredictorController,
    true_ss: &StateSpace,
    tau: f64,
) -> Result<(bool, usize, bool, f64), delaystab::Error> {
    let sp = crate::families::timed(
        || {
            format!(
                "PredictorController::spectrum(τ = {tau:e}, k = {:e}, F = {:?})",
                pc.k, pc.f
            )
        },
        || pc.spectrum(true_ss, tau, 6),
    )?;
    let rhp: usize = sp
        .rightmost
        .roots
        .iter()
        .filter(|z| z.s.re > 0.0)
        .map(|z| z.multiplicity)
        .sum();
    let all = sp.rightmost.roots.iter().all(|z| z.s.re > 0.0);
    Ok((sp.stable, rhp, all, sp.rightmost.spectral_abscissa))
}

pub(crate) fn compare(v: Verdict, lib: (bool, usize, bool, f64)) -> Outcome {
    let (stable, rhp, all_rhp, sa) = lib;
    let want = match v {
        Verdict::Undecided => return Outcome::OracleUndecided,
        Verdict::Stable => 0,
        Verdict::Unstable(m) => m,
    };
    let count_ok = rhp == want || (all_rhp && want > rhp);
    if stable == (want == 0) && count_ok {
        Outcome::Pass
    } else {
        Outcome::Fail {
            expected: describe(v),
            got: format!(
                "spectrum: stable = {stable}, {rhp} roots in Re s > 0 returned, abscissa {sa:e}"
            ),
        }
    }
}

/// A perturbed copy of the model: each coefficient (the monic leading one kept) scaled by
/// `1 + ε`, |ε| ≤ `rel`.
fn perturbed(r: &mut SplitMix64, c: &[f64], rel: f64, keep_lead: bool) -> Vec<f64> {
    let n = c.len();
    c.iter()
        .enumerate()
        .map(|(i, x)| {
            if keep_lead && i + 1 == n {
                *x
            } else {
                sig(x * (1.0 + uniform(r, -rel, rel)), 5)
            }
        })
        .collect()
}

/// The predictor on random models of order 1–4 (τρ ∈ [10⁻³, 3]), `k` inside the model's
/// stabilising set (and anywhere in a third of the cases), poles placed on the plant's scale:
/// the matched scheme, and the scheme on a plant whose coefficients differ by up to 10 % and
/// whose delay differs by up to 20 %.
pub fn predictor(seed: u64, cases: u64) -> Tally {
    par_cases(seed, cases, 0x0b, |i, r, t| {
        let tau_rel = log_uniform(r, -3.0, 0.5);
        let c = generate::plant(r, 4, tau_rel);
        let model = match plant(&c.num, &c.den, c.tau) {
            Ok(p) => p,
            Err(e) => {
                return tally(
                    t,
                    "predictor",
                    "predictor_matched",
                    seed,
                    i,
                    &c,
                    f64::NAN,
                    lib_error(&e),
                );
            }
        };
        let n = c.den.len() - 1;
        let (poles, pc) = placed_poles(r, n, c.rho.max(0.1));
        let set = crate::families::gains_of(&model);
        let scale = crate::families::gain_scale(&c);
        let inside = set
            .as_ref()
            .ok()
            .and_then(|s| s.intervals.first())
            .map(|iv| iv.interior_point(scale));
        let k = match inside {
            Some(k) if r.next_f64() < 0.67 => sig(k, 6),
            _ => {
                let s = if r.next_f64() < 0.8 { 1.0 } else { -1.0 };
                sig(s * scale * log_uniform(r, -2.0, 1.0), 4)
            }
        };
        let real = match r.next_u64() % 3 {
            0 => Realization::Controllable,
            1 => Realization::Observable,
            _ => Realization::MatlabTf2ss,
        };
        let describe_case = |cc: &Case, num_p: &[f64], den_p: &[f64], tau: f64| {
            let mut cc = cc.clone();
            cc.expr = format!(
                "model {} ({real:?}), poles {poles:?}, k = {k}; true plant num {num_p:?}, den {den_p:?}, τ = {tau}",
                c.expr
            );
            cc
        };
        let pcn = match PredictorController::design(&model, real, k, &poles, ReferenceScaling::None)
        {
            Ok(p) => p,
            Err(e) => {
                let cc = describe_case(&c, &c.num, &c.den, c.tau);
                return tally(
                    t,
                    "predictor",
                    "predictor_matched",
                    seed,
                    i,
                    &cc,
                    k,
                    lib_error(&e),
                );
            }
        };
        // Matched.
        let v = oracle_count((&c.num, &c.den), (&c.num, &c.den), &pc, k, c.tau, c.tau);
        let o = match library(&pcn, &pcn.ss, c.tau) {
            Ok(l) => compare(v, l),
            Err(e) => lib_error(&e),
        };
        let cc = describe_case(&c, &c.num, &c.den, c.tau);
        tally(t, "predictor", "predictor_matched", seed, i, &cc, k, o);
        // Lemma 3 / Theorem 1's exact verdict against the same oracle.
        let o = match crate::families::timed(
            || "PredictorController::existence()".to_string(),
            || pcn.existence(),
        ) {
            Ok(ex) => match v {
                Verdict::Undecided => Outcome::OracleUndecided,
                v if v.stable() == Some(ex.nominal_stable) => Outcome::Pass,
                v => Outcome::Fail {
                    expected: describe(v),
                    got: format!("existence().nominal_stable = {}", ex.nominal_stable),
                },
            },
            Err(e) => lib_error(&e),
        };
        tally(t, "predictor", "existence_nominal", seed, i, &cc, k, o);
        // Mismatched plant and delay.
        let num_p = perturbed(r, &c.num, 0.1, false);
        let den_p = perturbed(r, &c.den, 0.1, true);
        let tau = sig(c.tau * (1.0 + uniform(r, -0.2, 0.2)), 4);
        let cc = describe_case(&c, &num_p, &den_p, tau);
        let true_ss = match plant(&num_p, &den_p, tau)
            .and_then(|p| StateSpace::from_plant(&p, Realization::Controllable))
        {
            Ok(s) => s,
            Err(e) => {
                return tally(
                    t,
                    "predictor",
                    "predictor_mismatch",
                    seed,
                    i,
                    &cc,
                    k,
                    lib_error(&e),
                );
            }
        };
        let v = oracle_count((&c.num, &c.den), (&num_p, &den_p), &pc, k, c.tau, tau);
        let o = match library(&pcn, &true_ss, tau) {
            Ok(l) => compare(v, l),
            Err(e) => lib_error(&e),
        };
        tally(t, "predictor", "predictor_mismatch", seed, i, &cc, k, o);
    })
}
