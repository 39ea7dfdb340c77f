//! `sweep` against single answers: every Monte Carlo sample's verdict (static gain or the
//! predictor, its plant and delay perturbed) against the argument-principle count of that
//! sample's loop, rebuilt here from the sample's parameter values; and the report's stable /
//! unstable / undecided counts against its samples.

use crate::Tally;
use crate::families::{Outcome, describe, lib_error, par_cases, sig, tally, timed};
use crate::generate::{log_uniform, uniform};
use crate::oracle::{self, Verdict, mul};
use crate::predictor::oracle_count;
use delaystab::analysis::sweep::{
    SweepOptions, SweepSample, sweep, sweep_parameters, sweep_samples,
};
use delaystab::sim::model::Loop;

/// The sample's plant `(num, den, τ)` (ascending) from its named values: the coefficient
/// parametrisation (`n{i}`, `d{i}`, monic denominator of degree `m`), the paper's third-order
/// class (`alpha`, `a`, `2zeta_wn`, `wn2`) or its first-order class (`alpha`, `a`).
fn sample_plant(names: &[String], values: &[f64], m: usize) -> Option<(Vec<f64>, Vec<f64>, f64)> {
    let get = |n: &str| names.iter().position(|x| x == n).map(|i| values[i]);
    let tau = get("tau")?;
    if let (Some(alpha), Some(a)) = (get("alpha"), get("a")) {
        return Some(match (get("2zeta_wn"), get("wn2")) {
            (Some(c1), Some(c0)) => (vec![alpha], mul(&[-a, 1.0], &[c0, c1, 1.0]), tau),
            _ => (vec![alpha], vec![-a, 1.0], tau),
        });
    }
    let mut den = vec![0.0; m + 1];
    den[m] = 1.0;
    let mut num = vec![0.0; m];
    for (n, v) in names.iter().zip(values) {
        if let Some(i) = n.strip_prefix('n') {
            num[i.parse::<usize>().ok()?] = *v;
        } else if let Some(i) = n.strip_prefix('d') {
            den[i.parse::<usize>().ok()?] = *v;
        }
    }
    while num.len() > 1 && *num.last()? == 0.0 {
        num.pop();
    }
    Some((num, den, tau))
}

/// Random plants (order 1–4, τρ ∈ [10⁻², 3]) under a static gain or the predictor with real
/// poles, swept by ±(5–30) % over every plant parameter (12 samples, no simulation).
pub fn sweep_family(seed: u64, cases: u64) -> Tally {
    par_cases(seed, cases, 0x0c, |i, r, t| {
        // A stabilisable plant (redrawn up to 20 times), k inside its first interval: at the
        // midpoint or within 10 % of an end, so samples fall on both sides of the boundary.
        let picked = crate::families::stabilisable_case(r, -2.0, 0.5);
        let Some((c, nominal, iv)) = picked else {
            return;
        };
        let scale = crate::families::gain_scale(&c);
        let u = uniform(r, 0.0, 0.1);
        let k = match (iv, r.next_u64() % 3) {
            (Some(iv), 0) => iv.interior_point(scale),
            (Some(iv), 1) => iv.lo.map_or(iv.interior_point(scale), |l| {
                l + u * (iv.interior_point(scale) - l)
            }),
            (Some(iv), _) => iv.hi.map_or(iv.interior_point(scale), |h| {
                h - u * (h - iv.interior_point(scale))
            }),
            (None, _) => scale * log_uniform(r, -1.0, 1.0),
        };
        let k = sig(k, 6);
        let n = c.den.len() - 1;
        let (controller, pred_poles) = crate::families::static_or_predictor(r, &c, k);
        let predictor = pred_poles.is_some();
        let poles = pred_poles.unwrap_or_default();
        let lp = Loop::new(nominal, controller);
        let opts = SweepOptions {
            samples: 12,
            spread: sig(uniform(r, 0.05, 0.3), 2),
            seed: r.next_u64() % 1000,
            simulate: false,
            ..Default::default()
        };
        let mut cc = c.clone();
        cc.expr = format!(
            "{} under {}, k = {k}, spread {}, sweep seed {}",
            c.expr,
            if predictor {
                format!("the predictor (poles {poles:?})")
            } else {
                "a static gain".into()
            },
            opts.spread,
            opts.seed
        );
        let (params, samples) = match timed(
            || format!("sweep({})", cc.expr),
            || {
                Ok::<_, delaystab::Error>((
                    sweep_parameters(&lp, &opts)?,
                    sweep_samples(&lp, &opts, 0..12)?,
                ))
            },
        ) {
            Ok(x) => x,
            Err(e) => {
                return tally(
                    t,
                    "sweep",
                    "sample_vs_count",
                    seed,
                    i,
                    &cc,
                    k,
                    lib_error(&e),
                );
            }
        };
        let names: Vec<String> = params.iter().map(|p| p.name.clone()).collect();
        let mut pc = vec![1.0];
        for p in &poles {
            pc = mul(&pc, &[-p, 1.0]);
        }
        for s in &samples {
            let o = check_sample(
                s,
                &names,
                n,
                k,
                predictor.then_some((&c.num[..], &c.den[..], &pc[..], c.tau)),
            );
            let mut sc = cc.clone();
            sc.expr = format!("{}, sample {} = {:?}", cc.expr, s.index, s.values);
            tally(t, "sweep", "sample_vs_count", seed, i, &sc, k, o);
        }
        // The report's accounting against its samples.
        let o = match sweep(&lp, &opts, None) {
            Ok(rep) => {
                let stable = samples
                    .iter()
                    .filter(|s| s.error.is_none() && s.stable)
                    .count();
                let undecided = samples.iter().filter(|s| s.error.is_some()).count();
                let unstable = samples.len() - stable - undecided;
                if (rep.stable, rep.unstable, rep.undecided) == (stable, unstable, undecided)
                    && rep.stable + rep.unstable + rep.undecided == rep.samples
                {
                    Outcome::Pass
                } else {
                    Outcome::Fail {
                        expected: format!(
                            "{stable} stable, {unstable} unstable, {undecided} undecided (its samples)"
                        ),
                        got: format!(
                            "report {} stable, {} unstable, {} undecided of {}",
                            rep.stable, rep.unstable, rep.undecided, rep.samples
                        ),
                    }
                }
            }
            Err(e) => lib_error(&e),
        };
        tally(t, "sweep", "report_counts", seed, i, &cc, k, o);
    })
}

fn check_sample(
    s: &SweepSample,
    names: &[String],
    m: usize,
    k: f64,
    predictor: Option<(&[f64], &[f64], &[f64], f64)>,
) -> Outcome {
    if s.error.is_some() {
        // Counted as undecided by the report (checked there), with its reason.
        return if s.reason.is_some() {
            Outcome::Refused
        } else {
            Outcome::Fail {
                expected: "an undecided sample with a reason".into(),
                got: format!("{s:?}"),
            }
        };
    }
    let Some((num, den, tau)) = sample_plant(names, &s.values, m) else {
        return Outcome::Fail {
            expected: "parameters naming the plant".into(),
            got: format!("{names:?}"),
        };
    };
    let v = match predictor {
        Some((mn, md, pc, tau_hat)) => oracle_count((mn, md), (&num, &den), pc, k, tau_hat, tau),
        None if tau == 0.0 => oracle::routh(&oracle::closed_poly(&den, &num, k)),
        None => oracle::rhp_count(&den, &num, k, tau),
    };
    match v {
        Verdict::Undecided => Outcome::OracleUndecided,
        v if v.stable() == Some(s.stable) && (s.spectral_abscissa < 0.0) == s.stable => {
            Outcome::Pass
        }
        v => Outcome::Fail {
            expected: describe(v),
            got: format!(
                "sample stable = {}, abscissa {:e}",
                s.stable, s.spectral_abscissa
            ),
        },
    }
}
