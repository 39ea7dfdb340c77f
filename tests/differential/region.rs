//! The stabilisability region of eq. (9) in normalised form,
//! `κ/((σ − 1)(σ² + 2ζwσ + w²))·e^(−θσ)`: `stabilizability_limit`'s θ set probed against the
//! argument-principle count. Inside each θ interval the specialised κ set
//! (`scaled_gain_set`) must be non-empty, its interior stable by the count and inside the
//! general `stabilizing_gains`; in each gap and above the set, the general set must be empty
//! and a 48-gain scan of κ above κ₁ = w² finds no stable loop. Far cases (ζ down to 0, w up
//! to 1e5) have sets of up to w/(2π) intervals: a sample of them is probed (the case counts
//! as bounded), and in CI a far case with w > 1000 is not run (bounded; the long run runs it).

use crate::Tally;
use crate::families::{
    Outcome, describe, full_run, lib_error, par_cases, plant, sig, tally, timed,
};
use crate::generate::{Case, log_uniform, uniform};
use crate::oracle::{self, Verdict, mul};
use delaystab::stability::region::{scaled_gain_set, stabilizability_limit};

fn den_of(zeta: f64, w: f64) -> Vec<f64> {
    mul(&[-1.0, 1.0], &[w * w, 2.0 * zeta * w, 1.0])
}

/// θ probes and whether some κ stabilises there by the region's set.
fn theta_probes(set: &[(f64, f64)]) -> Vec<(f64, bool)> {
    let mut out = Vec::new();
    let mut prev = 0.0;
    for &(lo, hi) in set {
        let w = hi - lo;
        out.push((lo + 0.5 * w, true));
        out.push((lo + 0.02 * w, true));
        out.push((hi - 0.02 * w, true));
        if lo > prev + 1e-9 {
            out.push((0.5 * (prev + lo), false));
            out.push((lo - 0.02 * (lo - prev), false));
        }
        prev = hi;
    }
    if prev < 1.0 {
        out.push((prev + 0.02 * (1.0 - prev), false));
        out.push((0.5 * (prev + 1.0), false));
    }
    out.retain(|&(t, _)| t > 1e-4);
    out
}

/// Probes of the intervals `keep` of a large set: inside each and in the gaps next to it.
fn sampled_probes(
    set: &[delaystab::stability::region::ThetaInterval],
    keep: &[usize],
) -> Vec<(f64, bool)> {
    let mut out = Vec::new();
    for &k in keep {
        let (lo, hi) = (set[k].lo, set[k].hi);
        let w = hi - lo;
        out.extend([
            (lo + 0.5 * w, true),
            (lo + 0.02 * w, true),
            (hi - 0.02 * w, true),
        ]);
        let prev = if k == 0 { 0.0 } else { set[k - 1].hi };
        if lo > prev + 1e-9 {
            out.push((0.5 * (prev + lo), false));
        }
        let next = set.get(k + 1).map_or(1.0, |i| i.lo);
        if next > hi + 1e-9 {
            out.push((0.5 * (hi + next), false));
        }
    }
    out.retain(|&(t, _)| t > 1e-4);
    out
}

fn check_theta(zeta: f64, w: f64, theta: f64, stabilisable: bool) -> Outcome {
    let den = den_of(zeta, w);
    let p = match plant(&[1.0], &den, theta) {
        Ok(p) => p,
        Err(e) => return lib_error(&e),
    };
    let general = match crate::families::gains_of(&p) {
        Ok(g) => g,
        Err(e) => return lib_error(&e),
    };
    if stabilisable {
        let set = match timed(
            || format!("scaled_gain_set({zeta}, {w}, {theta})"),
            || scaled_gain_set(zeta, w, theta),
        ) {
            Ok(s) => s,
            Err(e) => return lib_error(&e),
        };
        let Some(iv) = set.intervals.first() else {
            return Outcome::Fail {
                expected: "a stabilising κ (θ inside the region's set)".into(),
                got: "scaled_gain_set empty".into(),
            };
        };
        let kappa = iv.hi.map_or(2.0 * iv.lo, |h| 0.5 * (iv.lo + h));
        match oracle::rhp_count(&den, &[1.0], kappa, theta) {
            Verdict::Undecided => Outcome::OracleUndecided,
            Verdict::Stable if general.contains(kappa) => Outcome::Pass,
            v => Outcome::Fail {
                expected: format!("stable at κ = {kappa} inside the general set"),
                got: format!(
                    "count {}, general set contains κ: {}",
                    describe(v),
                    general.contains(kappa)
                ),
            },
        }
    } else {
        if general.stabilizable() {
            return Outcome::Fail {
                expected: "no stabilising κ (θ outside the region's set)".into(),
                got: format!("stabilizing_gains: {:?}", general.intervals),
            };
        }
        let k1 = w * w;
        let top = 100.0 * (k1 + 1.0) * (1.0 + w);
        let mut undecided = false;
        for j in 0..48 {
            let kappa = k1 * (top / k1).powf((j as f64 + 0.5) / 48.0);
            match oracle::rhp_count(&den, &[1.0], kappa, theta) {
                Verdict::Stable => {
                    return Outcome::Fail {
                        expected: format!("stable at κ = {kappa} (count)"),
                        got: "θ outside the region's set".into(),
                    };
                }
                Verdict::Undecided => undecided = true,
                Verdict::Unstable(_) => {}
            }
        }
        if undecided {
            Outcome::OracleUndecided
        } else {
            Outcome::Pass
        }
    }
}

/// Intervals of a large set probed (first two, last two and a random sample); the rest are
/// not, and the case counts as bounded.
const SAMPLED_INTERVALS: usize = 8;
/// In CI, a far case with a larger w is not run and counts as bounded (the long run runs it):
/// the general `stabilizing_gains` of such a plant takes 1–4 s a probe.
const CI_FAR_W: f64 = 1000.0;

/// ζ ∈ [0, 2] (a third lightly damped, ζ < 0.1), w = ω_n/a ∈ [0.2, 20]; an eighth far off the
/// tabulated range: ζ = 0 or log-uniform in [1e-6, 0.1], w log-uniform in [20, 1e5].
pub fn region_family(seed: u64, cases: u64) -> Tally {
    par_cases(seed, cases, 0x0e, |i, r, t| {
        let u = r.next_f64();
        let far = u < 0.125;
        let (zeta, w) = if far {
            let z = if r.next_f64() < 0.3 {
                0.0
            } else {
                sig(log_uniform(r, -6.0, -1.0), 3)
            };
            (z, sig(log_uniform(r, 1.3, 5.0), 3))
        } else if u < 0.42 {
            (
                sig(uniform(r, 0.0, 0.1), 3),
                sig(log_uniform(r, -0.7, 1.3), 3),
            )
        } else {
            (
                sig(uniform(r, 0.0, 2.0), 3),
                sig(log_uniform(r, -0.7, 1.3), 3),
            )
        };
        if far && !full_run() && w > CI_FAR_W {
            t.bounded += 1;
            return;
        }
        let c = Case {
            num: vec![1.0],
            den: den_of(zeta, w),
            tau: 0.0,
            expr: format!("region point ζ = {zeta}, w = {w}"),
            rho: w.max(1.0),
        };
        let pt = match timed(
            || format!("stabilizability_limit({zeta}, {w})"),
            || stabilizability_limit(zeta, w),
        ) {
            Ok(p) => p,
            Err(e) => {
                return tally(
                    t,
                    "region",
                    "theta_set",
                    seed,
                    i,
                    &c,
                    f64::NAN,
                    lib_error(&e),
                );
            }
        };
        let mut set: Vec<(f64, f64)> = pt.set.iter().map(|s| (s.lo, s.hi)).collect();
        if set.len() > SAMPLED_INTERVALS {
            // Gaps between sampled intervals are probed only next to them (theta_probes'
            // gap probes lie between consecutive entries, so they are dropped here).
            let n = set.len();
            let mut keep = vec![0, 1, n - 2, n - 1];
            while keep.len() < SAMPLED_INTERVALS {
                keep.push((r.next_f64() * n as f64) as usize % n);
            }
            keep.sort_unstable();
            keep.dedup();
            set = keep.iter().map(|&k| set[k]).collect();
            t.bounded += 1;
            for (theta, stabilisable) in sampled_probes(&pt.set, &keep) {
                let mut cc = c.clone();
                cc.tau = theta;
                cc.expr = format!("{}, θ = {theta} (interval sample {set:?})", c.expr);
                let o = check_theta(zeta, w, theta, stabilisable);
                tally(t, "region", "theta_set", seed, i, &cc, f64::NAN, o);
            }
            return;
        }
        for (theta, stabilisable) in theta_probes(&set) {
            let mut cc = c.clone();
            cc.tau = theta;
            cc.expr = format!("{}, θ = {theta} (set {set:?})", c.expr);
            let o = check_theta(zeta, w, theta, stabilisable);
            tally(t, "region", "theta_set", seed, i, &cc, f64::NAN, o);
        }
    })
}
