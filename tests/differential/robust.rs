//! `robust` against single answers: the stable intervals of the true delay and of a gain
//! factor on the true plant (static gain or the predictor, the model fixed), probed by the
//! argument-principle count of the loop rebuilt here — inside each interval, just inside and
//! just outside each end the analysis located as a crossing, and in every gap.

use crate::Tally;
use crate::families::{Outcome, describe, lib_error, par_cases, sig, tally, timed};
use crate::generate::uniform;
use crate::oracle::{self, Verdict, mul};
use crate::predictor::oracle_count;
use delaystab::analysis::robust::{
    ParameterRobustness, RobustOptions, delay_robustness, gain_robustness,
};
use delaystab::sim::model::Loop;

/// The loop's verdict at true delay `tau` and true gain factor `g`.
struct Truth<'a> {
    num: &'a [f64],
    den: &'a [f64],
    k: f64,
    tau_hat: f64,
    /// `P_c` of the predictor's poles, or `None` for the static gain.
    pc: Option<Vec<f64>>,
}

impl Truth<'_> {
    fn at(&self, tau: f64, g: f64) -> Verdict {
        let num_p: Vec<f64> = self.num.iter().map(|c| g * c).collect();
        match &self.pc {
            Some(pc) => oracle_count(
                (self.num, self.den),
                (&num_p, self.den),
                pc,
                self.k,
                self.tau_hat,
                tau,
            ),
            None if tau == 0.0 => oracle::routh(&oracle::closed_poly(self.den, &num_p, self.k)),
            None => oracle::rhp_count(self.den, &num_p, self.k, tau),
        }
    }
}

/// Probe values of a robustness result with the verdict each must have.
fn probes(r: &ParameterRobustness) -> Vec<(f64, bool)> {
    let (lo, hi) = r.range;
    let rel = 5e-3;
    let mut out = Vec::new();
    let ivs = &r.intervals;
    for (j, iv) in ivs.iter().enumerate() {
        let end = iv.hi.unwrap_or(hi);
        out.push((0.5 * (iv.lo + end), true));
        let w = end - iv.lo;
        if iv.lo_omega.is_some() {
            out.push((iv.lo + rel * w, true));
            out.push((iv.lo - rel * w, false));
        }
        if let (Some(h), Some(_)) = (iv.hi, iv.hi_omega) {
            out.push((h - rel * w, true));
            // The gap beyond: its midpoint (to the next interval or the range's end).
            let next = ivs.get(j + 1).map_or(hi, |n| n.lo);
            out.push((h + rel * (next - h).min(w), false));
            out.push((0.5 * (h + next), false));
        }
    }
    if ivs.is_empty() && r.undecided.is_empty() {
        out.push((0.5 * (lo + hi), false));
    }
    // Values next to an undecided grid point are not claimed either way.
    out.retain(|&(x, _)| {
        x > lo
            && x < hi
            && r.undecided
                .iter()
                .all(|u| (u.value - x).abs() > (hi - lo) / r.curve.len().max(2) as f64)
    });
    out
}

fn check(r: &ParameterRobustness, truth: &Truth, delay: bool, nominal_tau: f64) -> Vec<Outcome> {
    probes(r)
        .into_iter()
        .map(|(x, stable)| {
            let v = if delay {
                truth.at(x, 1.0)
            } else {
                truth.at(nominal_tau, x)
            };
            match v {
                Verdict::Undecided => Outcome::OracleUndecided,
                v if v.stable() == Some(stable) => Outcome::Pass,
                v => Outcome::Fail {
                    expected: describe(v),
                    got: format!(
                        "{} = {x:e} {} a stable interval of {:?}",
                        if delay { "τ" } else { "gain factor" },
                        if stable { "inside" } else { "outside" },
                        r.intervals
                    ),
                },
            }
        })
        .collect()
}

/// Random stabilisable plants (order 1–4, τρ ∈ [10⁻², 2]) under a gain inside their set or
/// the predictor with real poles: `delay_robustness` and `gain_robustness` (41 points).
pub fn robust_family(seed: u64, cases: u64) -> Tally {
    par_cases(seed, cases, 0x0d, |i, r, t| {
        let picked = crate::families::stabilisable_case(r, -2.0, 0.3);
        let Some((c, nominal, Some(iv))) = picked else {
            return;
        };
        let scale = crate::families::gain_scale(&c);
        let k = sig(iv.interior_point(scale), 6);
        let (controller, pred_poles) = crate::families::static_or_predictor(r, &c, k);
        let predictor = pred_poles.is_some();
        let poles = pred_poles.unwrap_or_default();
        let lp = Loop::new(nominal, controller);
        // CI searches τ up to 4τ̂ (the default range, up to 10·max(τ̂, 1), takes up to 36 s a
        // call at small τ̂: listed as slow in the long run).
        let tau_max = (!crate::families::full_run()).then(|| 4.0 * c.tau.max(1e-3));
        let opts = RobustOptions {
            points: 41,
            tau_max,
            factor_range: (sig(uniform(r, 0.05, 0.8), 2), sig(uniform(r, 1.2, 3.0), 2)),
            ..Default::default()
        };
        let pc = predictor.then(|| poles.iter().fold(vec![1.0], |acc, p| mul(&acc, &[-p, 1.0])));
        let truth = Truth {
            num: &c.num,
            den: &c.den,
            k,
            tau_hat: c.tau,
            pc,
        };
        let mut cc = c.clone();
        cc.expr = format!(
            "{} under {}, k = {k}, factor range {:?}",
            c.expr,
            if predictor {
                format!("the predictor (poles {poles:?})")
            } else {
                "a static gain".into()
            },
            opts.factor_range
        );
        for (name, delay) in [("delay_intervals", true), ("gain_intervals", false)] {
            let res = timed(
                || format!("{name}({})", cc.expr),
                || {
                    if delay {
                        delay_robustness(&lp, &opts)
                    } else {
                        gain_robustness(&lp, &opts)
                    }
                },
            );
            match res {
                Ok(rep) => {
                    for o in check(&rep, &truth, delay, c.tau) {
                        tally(t, "robust", name, seed, i, &cc, k, o);
                    }
                }
                Err(e) => tally(t, "robust", name, seed, i, &cc, k, lib_error(&e)),
            }
        }
    })
}
