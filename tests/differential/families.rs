//! The families of generated problems, the pointwise checks they run, and shrinking.

use crate::generate::{self, Case, log_uniform, uniform};
use crate::oracle::{self, Verdict};
use crate::{Failure, Tally};
use delaystab::design::pid_region::{PidLoop, PidRegion, Plane, RegionOptions, pid_region};
use delaystab::lti::Plant;
use delaystab::num::rng::SplitMix64;
use delaystab::poly::Poly;
use delaystab::stability::gains::{GainSet, stabilizing_gains};
use rayon::prelude::*;

pub struct Family {
    pub name: &'static str,
    pub run: fn(u64, u64) -> Tally,
}

pub const ALL: &[Family] = &[
    Family {
        name: "delay_free",
        run: delay_free,
    },
    Family {
        name: "small_delay",
        run: small_delay,
    },
    Family {
        name: "any_delay",
        run: any_delay,
    },
    Family {
        name: "first_order",
        run: first_order,
    },
    Family {
        name: "integrator",
        run: integrator,
    },
    Family {
        name: "scaling",
        run: scaling,
    },
    Family {
        name: "pid",
        run: pid,
    },
    Family {
        name: "pid_planes",
        run: pid_planes,
    },
    Family {
        name: "cli",
        run: cli,
    },
    Family {
        name: "predictor",
        run: crate::predictor::predictor,
    },
    Family {
        name: "sweep",
        run: crate::sweep::sweep_family,
    },
    Family {
        name: "robust",
        run: crate::robust::robust_family,
    },
    Family {
        name: "region",
        run: crate::region::region_family,
    },
];

/// The result of one check.
pub enum Outcome {
    Pass,
    Fail { expected: String, got: String },
    OracleUndecided,
    Refused,
}

/// A plant's numbers, for a report.
pub fn p_desc(num: &[f64], den: &[f64], tau: f64) -> String {
    format!("num {num:?}, den {den:?}, τ = {tau:e}")
}

/// `stabilizing_gains`, timed.
pub fn gains_of(p: &Plant) -> delaystab::Result<GainSet> {
    timed(
        || {
            format!(
                "stabilizing_gains({})",
                p_desc(p.num().coeffs(), p.den().coeffs(), p.delay())
            )
        },
        || stabilizing_gains(p),
    )
}

pub fn plant(num: &[f64], den: &[f64], tau: f64) -> delaystab::Result<Plant> {
    Plant::new(Poly::new(num.to_vec()), Poly::new(den.to_vec()), tau)
}

/// The oracle of the loop `u = −k y`: Routh at τ = 0, the argument principle otherwise.
pub fn oracle_verdict(num: &[f64], den: &[f64], tau: f64, k: f64) -> Verdict {
    if tau == 0.0 {
        oracle::routh(&oracle::closed_poly(den, num, k))
    } else {
        oracle::rhp_count(den, num, k, tau)
    }
}

pub(crate) fn describe(v: Verdict) -> String {
    match v {
        Verdict::Stable => "stable (0 roots in Re s > 0)".into(),
        Verdict::Unstable(n) => format!("unstable ({n} roots in Re s > 0)"),
        Verdict::Undecided => "undecided".into(),
    }
}

pub(crate) fn lib_error(e: &delaystab::Error) -> Outcome {
    if e.is_input_error() {
        Outcome::Refused
    } else {
        Outcome::Fail {
            expected: "an answer".into(),
            got: format!("error: {e}"),
        }
    }
}

/// The set's verdict at `k` against the oracle; `None` beyond the set's gain limit.
fn set_at(set: &GainSet, k: f64) -> Option<bool> {
    if set.gain_limit.is_some_and(|l| k.abs() >= l) {
        return None;
    }
    Some(set.contains(k))
}

fn show_set(set: &GainSet) -> String {
    if set.intervals.is_empty() {
        return "no stabilising gain".into();
    }
    set.intervals
        .iter()
        .map(|i| {
            format!(
                "({}, {})",
                i.lo.map_or("-inf".into(), |x| format!("{x:.6e}")),
                i.hi.map_or("inf".into(), |x| format!("{x:.6e}"))
            )
        })
        .collect::<Vec<_>>()
        .join(" ∪ ")
}

/// Pointwise: the exact set's verdict at k against the oracle.
fn compare_set(set: &GainSet, num: &[f64], den: &[f64], tau: f64, k: f64) -> Outcome {
    let Some(lib) = set_at(set, k) else {
        return Outcome::Refused;
    };
    match oracle_verdict(num, den, tau, k) {
        Verdict::Undecided => Outcome::OracleUndecided,
        v if v.stable() == Some(lib) => Outcome::Pass,
        v => Outcome::Fail {
            expected: describe(v),
            got: format!(
                "set {} says {}",
                show_set(set),
                if lib { "stable" } else { "unstable" }
            ),
        },
    }
}

/// Pointwise: the sign of `spectral_abscissa` against the oracle.
fn compare_abscissa(p: &Plant, num: &[f64], den: &[f64], tau: f64, k: f64) -> Outcome {
    if p.check_loop_gain(k).is_err() {
        return Outcome::Refused;
    }
    let v = oracle_verdict(num, den, tau, k);
    if v == Verdict::Undecided {
        return Outcome::OracleUndecided;
    }
    match timed(
        || format!("spectral_abscissa({}, k = {k:e})", p_desc(num, den, tau)),
        || delaystab::stability::roots::spectral_abscissa(p, k),
    ) {
        Ok(a) if a.is_finite() && (a < 0.0) == (v == Verdict::Stable) => Outcome::Pass,
        Ok(a) => Outcome::Fail {
            expected: describe(v),
            got: format!("spectral abscissa {a:e}"),
        },
        Err(e) => lib_error(&e),
    }
}

/// Pointwise: `margins`' verdict against the oracle.
fn compare_margins(p: &Plant, num: &[f64], den: &[f64], tau: f64, k: f64) -> Outcome {
    if p.check_loop_gain(k).is_err() {
        return Outcome::Refused;
    }
    let v = oracle_verdict(num, den, tau, k);
    if v == Verdict::Undecided {
        return Outcome::OracleUndecided;
    }
    match timed(
        || format!("margins({}, k = {k:e})", p_desc(num, den, tau)),
        || delaystab::freq::margins::margins(p, k),
    ) {
        Ok(m) if m.stable == (v == Verdict::Stable) => Outcome::Pass,
        Ok(m) => Outcome::Fail {
            expected: describe(v),
            got: format!("margins says stable = {}", m.stable),
        },
        Err(e) => lib_error(&e),
    }
}

/// Re-runs one check from its numbers alone (shrinking, regression replay). For the scaling
/// checks `k` is the scale factor c; for `ends_converge` the delay-free end.
pub fn recheck(check: &str, num: &[f64], den: &[f64], tau: f64, k: f64) -> Outcome {
    let p = match plant(num, den, tau) {
        Ok(p) => p,
        Err(e) => return lib_error(&e),
    };
    match check {
        "set_vs_routh" | "set_vs_count" => match gains_of(&p) {
            Ok(set) => compare_set(&set, num, den, tau, k),
            Err(e) => lib_error(&e),
        },
        "abscissa_vs_count" => compare_abscissa(&p, num, den, tau, k),
        "margins_vs_count" => compare_margins(&p, num, den, tau, k),
        "ends_converge" => match gains_of(&p) {
            Ok(set) => ends_converge(&set, k),
            Err(e) => lib_error(&e),
        },
        "first_order_closed_form" => first_order_check(&p, num[0], -den[0], tau),
        "analyze_answers" => analyze_answers(&p),
        "integrator_closed_form" => integrator_check(&p, num[0], tau),
        "time_scaling" => time_scaling(num, den, tau, k),
        "gain_scaling" => gain_scaling(num, den, tau, k),
        other => panic!("unknown check {other:?}"),
    }
}

/// The plant of a predictor regression: the model, its realisation and placed poles, and the
/// true plant (`None`: matched).
pub struct PredictorCase<'a> {
    pub realization: &'a str,
    pub poles: &'a [[f64; 2]],
    pub true_plant: Option<(&'a [f64], &'a [f64], f64)>,
}

/// Re-runs `predictor_matched` / `predictor_mismatch` on the model `num/den e^(−τs)` with gain
/// `k`: the spectrum of `PredictorController::closed_loop` against the count of χ's roots in
/// Re s > 0 (`predictor::oracle_count`).
pub fn predictor_recheck(
    num: &[f64],
    den: &[f64],
    tau: f64,
    k: f64,
    pc: &PredictorCase,
) -> Outcome {
    use delaystab::design::predictor::{PredictorController, ReferenceScaling};
    use delaystab::lti::ss::{Realization, StateSpace};
    use num_complex::Complex64;
    let real = match pc.realization {
        "Controllable" => Realization::Controllable,
        "Observable" => Realization::Observable,
        "MatlabTf2ss" => Realization::MatlabTf2ss,
        other => panic!("unknown realization {other:?}"),
    };
    let poles: Vec<Complex64> = pc
        .poles
        .iter()
        .map(|p| Complex64::new(p[0], p[1]))
        .collect();
    // P_c = Π(s − p), pairs taken once (from the member with Im > 0).
    let mut pcoef = vec![1.0];
    for p in &poles {
        if p.im == 0.0 {
            pcoef = oracle::mul(&pcoef, &[-p.re, 1.0]);
        } else if p.im > 0.0 {
            pcoef = oracle::mul(&pcoef, &[p.norm_sqr(), -2.0 * p.re, 1.0]);
        }
    }
    let model = match plant(num, den, tau) {
        Ok(p) => p,
        Err(e) => return lib_error(&e),
    };
    let ctl = match PredictorController::design(&model, real, k, &poles, ReferenceScaling::None) {
        Ok(c) => c,
        Err(e) => return lib_error(&e),
    };
    let (num_p, den_p, tau_p) = pc.true_plant.unwrap_or((num, den, tau));
    let true_ss = match pc.true_plant {
        None => ctl.ss.clone(),
        Some(_) => match plant(num_p, den_p, tau_p)
            .and_then(|p| StateSpace::from_plant(&p, Realization::Controllable))
        {
            Ok(s) => s,
            Err(e) => return lib_error(&e),
        },
    };
    let v = crate::predictor::oracle_count((num, den), (num_p, den_p), &pcoef, k, tau, tau_p);
    match crate::predictor::library(&ctl, &true_ss, tau_p) {
        Ok(l) => crate::predictor::compare(v, l),
        Err(e) => lib_error(&e),
    }
}

/// Gains to probe: each finite end of `sets` just inside and outside (relative 10⁻³), each
/// interval's interior point, and a log grid of both signs about the plant's gain scale.
fn probe_gains(sets: &[&GainSet], scale: f64) -> Vec<f64> {
    let mut ks = Vec::new();
    for set in sets {
        for i in &set.intervals {
            for e in [i.lo, i.hi].into_iter().flatten() {
                let d = 1e-3 * e.abs().max(1e-6 * scale);
                ks.extend([e - d, e + d]);
            }
            ks.push(i.interior_point(scale));
        }
    }
    let ends: Vec<f64> = sets
        .iter()
        .flat_map(|s| s.intervals.iter().flat_map(|i| [i.lo, i.hi]))
        .flatten()
        .collect();
    for j in -3..=3 {
        let g = scale * 10f64.powi(j);
        // A grid gain on an end of the set (e.g. −a/α = −scale for α/(s + a)) is a boundary
        // point where the loop has a root on the axis: not probed.
        for k in [g, -g] {
            if !ends.iter().any(|e| (k - e).abs() <= 1e-9 * e.abs()) {
                ks.push(k);
            }
        }
    }
    ks.retain(|k| k.is_finite() && *k != 0.0);
    ks
}

pub(crate) fn tally(
    t: &mut Tally,
    fam: &'static str,
    check: &'static str,
    seed: u64,
    index: u64,
    c: &Case,
    k: f64,
    o: Outcome,
) {
    t.checks += 1;
    match o {
        Outcome::Pass => {}
        Outcome::OracleUndecided => t.oracle_undecided += 1,
        Outcome::Refused => t.refused += 1,
        Outcome::Fail { expected, got } => t.failures.push(Failure {
            family: fam,
            check,
            seed,
            index,
            expr: c.expr.clone(),
            num: c.num.clone(),
            den: c.den.clone(),
            tau: c.tau,
            k,
            expected,
            got,
        }),
    }
}

/// The long run (`scripts/verify`): no case is bounded for cost.
pub fn full_run() -> bool {
    std::env::var("DELAYSTAB_VERIFY_FULL").is_ok_and(|v| v == "1")
}

thread_local! {
    static SLOW: std::cell::RefCell<Vec<(f64, String)>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// Runs one library call, recording it when it takes over [`crate::SLOW_CALL`] seconds.
pub fn timed<T>(what: impl FnOnce() -> String, f: impl FnOnce() -> T) -> T {
    let t0 = std::time::Instant::now();
    let out = f();
    let secs = t0.elapsed().as_secs_f64();
    if secs > crate::SLOW_CALL {
        SLOW.with(|v| v.borrow_mut().push((secs, what())));
    }
    out
}

pub(crate) fn par_cases(
    seed: u64,
    cases: u64,
    salt: u64,
    f: impl Fn(u64, &mut SplitMix64, &mut Tally) + Sync,
) -> Tally {
    // DELAYSTAB_VERIFY_INDEX: that one case alone (a failure's or a slow case's rerun).
    let only: Option<u64> = std::env::var("DELAYSTAB_VERIFY_INDEX")
        .ok()
        .and_then(|v| v.trim().parse().ok());
    (0..cases)
        .into_par_iter()
        .filter(|i| only.is_none_or(|o| o == *i))
        .map(|i| {
            let mut r = SplitMix64::for_sample(seed ^ salt, i);
            let mut t = Tally {
                cases: 1,
                ..Tally::default()
            };
            let t0 = std::time::Instant::now();
            f(i, &mut r, &mut t);
            let secs = t0.elapsed().as_secs_f64();
            SLOW.with(|v| {
                t.slow_calls
                    .extend(v.borrow_mut().drain(..).map(|(s, w)| (s, i, w)));
            });
            if secs > 20.0 {
                eprintln!("slow case: seed {seed} salt {salt} index {i}: {secs:.1} s");
            }
            t.slowest = Some((secs, i));
            t
        })
        .reduce(Tally::default, |mut a, b| {
            a.merge(b);
            a
        })
}

pub(crate) fn gain_scale(c: &Case) -> f64 {
    let lead = c.num.last().copied().unwrap_or(1.0).abs();
    let rel = (c.den.len() - c.num.len()) as i32;
    c.rho.max(0.1).powi(rel) / lead
}

/// τ = 0: the exact set against Routh–Hurwitz on D + kN.
fn delay_free(seed: u64, cases: u64) -> Tally {
    par_cases(seed, cases, 0x01, |i, r, t| {
        let c = generate::plant(r, 8, 0.0);
        let p = match plant(&c.num, &c.den, 0.0) {
            Ok(p) => p,
            Err(e) => {
                return tally(
                    t,
                    "delay_free",
                    "set_vs_routh",
                    seed,
                    i,
                    &c,
                    f64::NAN,
                    lib_error(&e),
                );
            }
        };
        match gains_of(&p) {
            Ok(set) => {
                for k in probe_gains(&[&set], gain_scale(&c)) {
                    let o = compare_set(&set, &c.num, &c.den, 0.0, k);
                    tally(t, "delay_free", "set_vs_routh", seed, i, &c, k, o);
                }
            }
            Err(e) => tally(
                t,
                "delay_free",
                "set_vs_routh",
                seed,
                i,
                &c,
                f64::NAN,
                lib_error(&e),
            ),
        }
    })
}

/// An end of the delay-free set is approached by an end of the delayed set.
fn ends_converge(set: &GainSet, e: f64) -> Outcome {
    if set.gain_limit.is_some_and(|l| e.abs() >= l) {
        return Outcome::Refused;
    }
    let near = set
        .intervals
        .iter()
        .flat_map(|i| [i.lo, i.hi])
        .flatten()
        .map(|x| ((x - e) / e).abs())
        .fold(f64::INFINITY, f64::min);
    if near <= 1e-2 {
        Outcome::Pass
    } else {
        Outcome::Fail {
            expected: format!("an end within 1 % of the delay-free end {e:.6e}"),
            got: format!("set {}", show_set(set)),
        }
    }
}

/// τ·ρ ∈ [10⁻⁹, 10⁻⁴]: the delayed set converges to the delay-free one; pointwise against the
/// argument principle at the gains of both sets.
fn small_delay(seed: u64, cases: u64) -> Tally {
    par_cases(seed, cases, 0x02, |i, r, t| {
        let tau_rel = log_uniform(r, -9.0, -4.0);
        let c = generate::plant(r, 8, tau_rel);
        let (Ok(p0), Ok(p)) = (plant(&c.num, &c.den, 0.0), plant(&c.num, &c.den, c.tau)) else {
            t.refused += 1;
            return;
        };
        let (set0, set) = match (gains_of(&p0), gains_of(&p)) {
            (Ok(a), Ok(b)) => (a, b),
            (Err(e), _) | (_, Err(e)) => {
                return tally(
                    t,
                    "small_delay",
                    "set_vs_count",
                    seed,
                    i,
                    &c,
                    f64::NAN,
                    lib_error(&e),
                );
            }
        };
        for iv in &set0.intervals {
            for e in [iv.lo, iv.hi].into_iter().flatten() {
                if e != 0.0
                    && oracle::routh(&oracle::closed_poly(
                        &c.den,
                        &c.num,
                        e * (1.0 - 1e-3 * e.signum()),
                    )) != Verdict::Undecided
                {
                    tally(
                        t,
                        "small_delay",
                        "ends_converge",
                        seed,
                        i,
                        &c,
                        e,
                        ends_converge(&set, e),
                    );
                }
            }
        }
        for k in probe_gains(&[&set0, &set], gain_scale(&c)) {
            let o = compare_set(&set, &c.num, &c.den, c.tau, k);
            tally(t, "small_delay", "set_vs_count", seed, i, &c, k, o);
        }
    })
}

/// τ·ρ ∈ [10⁻³, 10³]: the exact set, the spectral abscissa and `margins` against the argument
/// principle.
fn any_delay(seed: u64, cases: u64) -> Tally {
    par_cases(seed, cases, 0x03, |i, r, t| {
        let tau_rel = log_uniform(r, -3.0, 3.0);
        let c = generate::plant(r, 6, tau_rel);
        // CI bound: at τρ > 1000 each spectral check is an N = 512 eigenproblem (0.1–0.25 s,
        // several per call); such cases run in the long run (DELAYSTAB_VERIFY_FULL=1) and are
        // counted here.
        if !full_run() && c.tau * c.rho > 1000.0 {
            t.bounded += 1;
            return;
        }
        let p = match plant(&c.num, &c.den, c.tau) {
            Ok(p) => p,
            Err(e) => {
                return tally(
                    t,
                    "any_delay",
                    "set_vs_count",
                    seed,
                    i,
                    &c,
                    f64::NAN,
                    lib_error(&e),
                );
            }
        };
        let set = match gains_of(&p) {
            Ok(s) => s,
            Err(e) => {
                return tally(
                    t,
                    "any_delay",
                    "set_vs_count",
                    seed,
                    i,
                    &c,
                    f64::NAN,
                    lib_error(&e),
                );
            }
        };
        let ks = probe_gains(&[&set], gain_scale(&c));
        for &k in &ks {
            let o = compare_set(&set, &c.num, &c.den, c.tau, k);
            tally(t, "any_delay", "set_vs_count", seed, i, &c, k, o);
        }
        // Roots and margins at a few of the same gains (the ends' neighbours first).
        for &k in ks.iter().take(6) {
            let o = compare_abscissa(&p, &c.num, &c.den, c.tau, k);
            tally(t, "any_delay", "abscissa_vs_count", seed, i, &c, k, o);
            let o = compare_margins(&p, &c.num, &c.den, c.tau, k);
            tally(t, "any_delay", "margins_vs_count", seed, i, &c, k, o);
        }
    })
}

fn close(a: Option<f64>, b: f64, rel: f64) -> bool {
    match a {
        Some(x) => (x - b).abs() <= rel * b.abs(),
        None => b.is_infinite(),
    }
}

/// Lemma 1 against the exact set of α/(s − a)·e^(−τs).
fn first_order_check(p: &Plant, alpha: f64, a: f64, tau: f64) -> Outcome {
    let set = match gains_of(p) {
        Ok(s) => s,
        Err(e) => return lib_error(&e),
    };
    let want = oracle::first_order_set(alpha, a, tau);
    let ok = match want {
        None => set.intervals.is_empty(),
        Some((lo, hi)) => {
            set.intervals.len() == 1
                && close(set.intervals[0].lo, lo, 1e-8)
                && close(set.intervals[0].hi, hi, 1e-8)
        }
    };
    if ok {
        Outcome::Pass
    } else {
        Outcome::Fail {
            expected: match want {
                None => "empty (aτ ≥ 1)".into(),
                Some((lo, hi)) => format!("({lo:.10e}, {hi:.10e})"),
            },
            got: show_set(&set),
        }
    }
}

/// `analyze` (the exact set with the paper's conditions beside it) answers every valid plant.
fn analyze_answers(p: &Plant) -> Outcome {
    match timed(
        || {
            format!(
                "analyze({})",
                p_desc(p.num().coeffs(), p.den().coeffs(), p.delay())
            )
        },
        || delaystab::stability::gains::analyze(p),
    ) {
        Ok(_) => Outcome::Pass,
        Err(e) => lib_error(&e),
    }
}

fn first_order_case(alpha: f64, a: f64, tau: f64) -> Case {
    Case {
        num: vec![alpha],
        den: vec![-a, 1.0],
        tau,
        expr: format!("{alpha}/(s-{a})*exp(-{tau}*s)"),
        rho: a,
    }
}

/// α/(s − a)·e^(−τs), aτ from 10⁻⁹ to 1.5 (both sides of the existence bound aτ < 1).
fn first_order(seed: u64, cases: u64) -> Tally {
    par_cases(seed, cases, 0x04, |i, r, t| {
        let alpha = log_uniform(r, -2.0, 2.0);
        let a = log_uniform(r, -2.0, 2.0);
        let at = if r.next_f64() < 0.2 {
            uniform(r, 0.5, 1.5)
        } else {
            log_uniform(r, -9.0, 0.0)
        };
        let c = first_order_case(alpha, a, at / a);
        let o = match plant(&c.num, &c.den, c.tau) {
            Ok(p) => first_order_check(&p, alpha, a, c.tau),
            Err(e) => lib_error(&e),
        };
        tally(
            t,
            "first_order",
            "first_order_closed_form",
            seed,
            i,
            &c,
            f64::NAN,
            o,
        );
        let o = match plant(&c.num, &c.den, c.tau) {
            Ok(p) => analyze_answers(&p),
            Err(e) => lib_error(&e),
        };
        tally(
            t,
            "first_order",
            "analyze_answers",
            seed,
            i,
            &c,
            f64::NAN,
            o,
        );
    })
}

/// α/s·e^(−τs): 0 < k < π/(2τα).
fn integrator_check(p: &Plant, alpha: f64, tau: f64) -> Outcome {
    let set = match gains_of(p) {
        Ok(s) => s,
        Err(e) => return lib_error(&e),
    };
    let hi = std::f64::consts::FRAC_PI_2 / (tau * alpha);
    let ok = set.intervals.len() == 1
        && set.intervals[0].lo.is_some_and(|l| l.abs() <= 1e-12 * hi)
        && close(set.intervals[0].hi, hi, 1e-8);
    if ok {
        Outcome::Pass
    } else {
        Outcome::Fail {
            expected: format!("(0, {hi:.10e})"),
            got: show_set(&set),
        }
    }
}

fn integrator(seed: u64, cases: u64) -> Tally {
    par_cases(seed, cases, 0x05, |i, r, t| {
        let alpha = log_uniform(r, -3.0, 3.0);
        let tau = log_uniform(r, -6.0, 3.0);
        let c = Case {
            num: vec![alpha],
            den: vec![0.0, 1.0],
            tau,
            expr: format!("{alpha}/s*exp(-{tau}*s)"),
            rho: 1.0,
        };
        let o = match plant(&c.num, &c.den, tau) {
            Ok(p) => integrator_check(&p, alpha, tau),
            Err(e) => lib_error(&e),
        };
        tally(
            t,
            "integrator",
            "integrator_closed_form",
            seed,
            i,
            &c,
            f64::NAN,
            o,
        );
    })
}

fn same_sets(a: &GainSet, b: &GainSet, scale: f64) -> bool {
    let end = |x: Option<f64>, y: Option<f64>| match (x, y) {
        (Some(x), Some(y)) => {
            (x - y * scale).abs() <= 1e-6 * (x.abs() + (y * scale).abs()) + 1e-300
        }
        (None, None) => true,
        _ => false,
    };
    a.intervals.len() == b.intervals.len()
        && a.intervals
            .iter()
            .zip(&b.intervals)
            .all(|(x, y)| end(x.lo, y.lo) && end(x.hi, y.hi))
}

/// s → c·s: `D(cs) + k N(cs) e^(−τcs)` has the roots of the original divided by c, so the
/// plant G(cs) with delay τ·c has the same set.
fn time_scaling(num: &[f64], den: &[f64], tau: f64, c: f64) -> Outcome {
    let scale = |p: &[f64]| -> Vec<f64> {
        p.iter()
            .enumerate()
            .map(|(i, x)| x * c.powi(i as i32))
            .collect()
    };
    let (num2, den2) = (scale(num), scale(den));
    let (Ok(p1), Ok(p2)) = (plant(num, den, tau), plant(&num2, &den2, tau * c)) else {
        return Outcome::Refused;
    };
    match (gains_of(&p1), gains_of(&p2)) {
        (Ok(a), Ok(b)) if same_sets(&b, &a, 1.0) => Outcome::Pass,
        (Ok(a), Ok(b)) => Outcome::Fail {
            expected: format!("the set of G(s): {}", show_set(&a)),
            got: format!("G(cs), τc: {}", show_set(&b)),
        },
        (Err(e), _) | (_, Err(e)) => lib_error(&e),
    }
}

/// G → c·G: the set divided by c.
fn gain_scaling(num: &[f64], den: &[f64], tau: f64, c: f64) -> Outcome {
    let num2: Vec<f64> = num.iter().map(|x| x * c).collect();
    let (Ok(p1), Ok(p2)) = (plant(num, den, tau), plant(&num2, den, tau)) else {
        return Outcome::Refused;
    };
    match (gains_of(&p1), gains_of(&p2)) {
        (Ok(a), Ok(b)) => {
            // (lo, hi) of G ↦ (lo/c, hi/c) of cG, reversed when c < 0 — c > 0 here.
            if same_sets(&b, &a, 1.0 / c) {
                Outcome::Pass
            } else {
                Outcome::Fail {
                    expected: format!("the set of G divided by c: {}", show_set(&a)),
                    got: format!("c·G: {}", show_set(&b)),
                }
            }
        }
        (Err(e), _) | (_, Err(e)) => lib_error(&e),
    }
}

fn scaling(seed: u64, cases: u64) -> Tally {
    par_cases(seed, cases, 0x06, |i, r, t| {
        let tau_rel = if r.next_f64() < 0.2 {
            0.0
        } else {
            log_uniform(r, -6.0, 1.0)
        };
        let c = generate::plant(r, 5, tau_rel);
        let f = log_uniform(r, -1.0, 1.0);
        tally(
            t,
            "scaling",
            "time_scaling",
            seed,
            i,
            &c,
            f,
            time_scaling(&c.num, &c.den, c.tau, f),
        );
        let g = log_uniform(r, -2.0, 2.0);
        tally(
            t,
            "scaling",
            "gain_scaling",
            seed,
            i,
            &c,
            g,
            gain_scaling(&c.num, &c.den, c.tau, g),
        );
    })
}

/// Rounded to `d` significant digits.
pub(crate) fn sig(x: f64, d: i32) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let e = x.abs().log10().floor() as i32 - (d - 1);
    let m = 10f64.powi(-e);
    (x * m).round() / m
}

/// The simplest delay, then gain, that still fail the same check (a few tries each).
pub fn shrink(f: &Failure) -> Failure {
    let mut best = f.clone();
    // Checks whose controller lives in the case text: reported as found.
    if matches!(
        f.family,
        "pid" | "pid_planes" | "cli" | "predictor" | "sweep" | "robust" | "region"
    ) {
        return best;
    }
    let fails = |tau: f64, k: f64| {
        matches!(
            recheck(f.check, &f.num, &f.den, tau, k),
            Outcome::Fail { .. }
        )
    };
    if f.tau > 0.0 {
        for tau in [
            10f64.powf(f.tau.log10().round()),
            sig(f.tau, 1),
            sig(f.tau, 2),
        ] {
            if tau != best.tau && tau > 0.0 && fails(tau, best.k) {
                best.tau = tau;
                break;
            }
        }
    }
    let pointwise = matches!(
        f.check,
        "set_vs_routh" | "set_vs_count" | "abscissa_vs_count" | "margins_vs_count"
    );
    if pointwise {
        for d in 1..=4 {
            let k = sig(best.k, d);
            if k != best.k && fails(best.tau, k) {
                best.k = k;
                break;
            }
        }
    }
    if let Outcome::Fail { expected, got } =
        recheck(f.check, &best.num, &best.den, best.tau, best.k)
    {
        best.expected = expected;
        best.got = got;
    }
    // The expression carries the delay it was generated with; restate it.
    if let Some(pos) = best.expr.rfind("*exp(") {
        best.expr = format!("{}*exp(-{}*s)", &best.expr[..pos], best.tau);
    }
    best
}

/// A plant of order 1–`max_order` without a pole at 0 (the PID sets refuse an integrator in
/// the plant): redrawn from the same stream until one comes, at most 20 times.
fn pid_plant(r: &mut SplitMix64, max_order: usize, tau_rel: f64) -> Case {
    let mut c = generate::plant(r, max_order, tau_rel);
    for _ in 0..20 {
        if c.den[0] != 0.0 {
            break;
        }
        c = generate::plant(r, max_order, tau_rel);
    }
    c
}

/// `1/|G(0)|`, the PID's gain scale (1 when G(0) is 0 or infinite).
fn pid_scale(c: &Case) -> f64 {
    let g = (c.num[0] / c.den[0]).abs();
    if g.is_finite() && g > 0.0 {
        1.0 / g
    } else {
        1.0
    }
}

fn pid_describe(v: Verdict) -> String {
    describe(v)
}

/// The oracle's count of the PID loop at (kp, ki, kd) with filter divisor `n` (argument
/// principle on its characteristic quasi-polynomial; Routh at τ = 0).
pub fn pid_oracle(c: &Case, kp: f64, ki: f64, kd: f64, n: Option<f64>) -> Verdict {
    let tf = match n {
        Some(n) if kd != 0.0 && kp != 0.0 => kd / (n * kp),
        _ => 0.0,
    };
    let (p, q) = oracle::pid_quasi_poly(&c.den, &c.num, kp, ki, kd, tf);
    if q.len() >= p.len() {
        return Verdict::Undecided; // neutral: not a retarded quasi-polynomial
    }
    if c.tau == 0.0 {
        let mut s = p.clone();
        for (i, x) in q.iter().enumerate() {
            s[i] += x;
        }
        oracle::routh(&s)
    } else {
        oracle::rhp_count_qp(&p, &q, c.tau)
    }
}

/// The PID loop's spectral count at one point against the oracle's.
fn pid_point(lp: &PidLoop, c: &Case, kp: f64, ki: f64, kd: f64, n: Option<f64>) -> Outcome {
    let lib = timed(
        || {
            format!(
                "spectral_count({}, kp = {kp:e}, ki = {ki:e}, kd = {kd:e}, N = {n:?})",
                p_desc(&c.num, &c.den, c.tau)
            )
        },
        || lp.spectral_count(kp, ki, kd),
    );
    let (count, sa) = match lib {
        Ok(x) => x,
        Err(e) => return lib_error(&e),
    };
    let v = pid_oracle(c, kp, ki, kd, n);
    let want = match v {
        Verdict::Undecided => return Outcome::OracleUndecided,
        Verdict::Stable => 0,
        Verdict::Unstable(m) => m,
    };
    if want == count && (count == 0) == (sa < 0.0) {
        Outcome::Pass
    } else {
        Outcome::Fail {
            expected: pid_describe(v),
            got: format!("spectral_count: {count} roots in Re s > 0, abscissa {sa:e}"),
        }
    }
}

fn pid_loop_of(c: &Case, n: Option<f64>) -> delaystab::Result<PidLoop> {
    let p = plant(&c.num, &c.den, c.tau)?;
    let lp = PidLoop::alone(&p)?;
    match n {
        Some(n) => lp.with_filter(n),
        None => Ok(lp),
    }
}

/// P / PI / PID with and without the derivative filter on random plants (order 1–4,
/// τρ ∈ [10⁻², 3]): `PidLoop::spectral_count` against the argument-principle count of
/// `s(1 + T_f s)D + [kp s(1 + T_f s) + ki(1 + T_f s) + kd s²]N e^(−τs)` at six points.
fn pid(seed: u64, cases: u64) -> Tally {
    par_cases(seed, cases, 0x07, |i, r, t| {
        let tau_rel = log_uniform(r, -2.0, 0.5);
        let c = pid_plant(r, 4, tau_rel);
        let n = (r.next_f64() < 0.5).then(|| sig(log_uniform(r, 0.5, 2.0), 3));
        let rel = c.den.len() - c.num.len();
        let lp = match pid_loop_of(&c, n) {
            Ok(lp) => lp,
            Err(e) => return tally(t, "pid", "pid_count", seed, i, &c, f64::NAN, lib_error(&e)),
        };
        let g = pid_scale(&c);
        for _ in 0..6 {
            let kind = r.next_u64() % 3; // P, PI, PID
            let mut kp = sig(g * log_uniform(r, -1.0, 1.0), 4);
            if r.next_f64() < 0.2 {
                kp = -kp;
            }
            let ki = if kind >= 1 {
                let s = if r.next_f64() < 0.85 { 1.0 } else { -1.0 };
                sig(s * kp.abs() * c.rho.max(0.1) * log_uniform(r, -2.0, 0.5), 4)
            } else {
                0.0
            };
            let kd = if kind == 2 && !(rel == 1 && n.is_none()) {
                let s = if r.next_f64() < 0.85 { 1.0 } else { -1.0 };
                sig(s * kp.abs() / c.rho.max(0.1) * log_uniform(r, -2.0, 0.0), 4)
            } else {
                0.0
            };
            let kp = if n.is_some() && kd != 0.0 {
                kp.abs()
            } else {
                kp
            };
            let o = pid_point(&lp, &c, kp, ki, kd, n);
            let mut cc = c.clone();
            cc.expr = format!("{} with PID ({kp}, {ki}, {kd}), N = {n:?}", c.expr);
            tally(t, "pid", "pid_count", seed, i, &cc, kp, o);
        }
    })
}

/// Distance from `pt` to the nearest edge of any region, in units of the window's size.
fn edge_distance(set: &PidRegion, pt: [f64; 2]) -> f64 {
    let (wx, wy) = (
        set.window.x.1 - set.window.x.0,
        set.window.y.1 - set.window.y.0,
    );
    let mut best = f64::INFINITY;
    for reg in &set.regions {
        let b = &reg.boundary;
        for j in 0..b.len() {
            let (a, c) = (b[j], b[(j + 1) % b.len()]);
            let (ax, ay, cx, cy) = (a[0] / wx, a[1] / wy, c[0] / wx, c[1] / wy);
            let (px, py) = (pt[0] / wx, pt[1] / wy);
            let (dx, dy) = (cx - ax, cy - ay);
            let l2 = dx * dx + dy * dy;
            let u = if l2 > 0.0 {
                (((px - ax) * dx + (py - ay) * dy) / l2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let (qx, qy) = (ax + u * dx - px, ay + u * dy - py);
            best = best.min((qx * qx + qy * qy).sqrt());
        }
    }
    best
}

/// A plane's count at one of its points against the oracle; `None` when the point is within
/// 1 % of the window of a region edge (the polygon there approximates a curve) or in no region.
fn plane_point(
    lp: &PidLoop,
    set: &PidRegion,
    c: &Case,
    n: Option<f64>,
    x: f64,
    y: f64,
) -> Option<(usize, Outcome)> {
    if edge_distance(set, [x, y]) < 1e-2 {
        return None;
    }
    let reg = set.region_at(x, y)?;
    let (kp, ki, kd) = set.plane.gains(x, y);
    if n.is_some() && kd != 0.0 && kp <= 0.0 {
        return None;
    }
    let v = pid_oracle(c, kp, ki, kd, n);
    let want = match v {
        Verdict::Undecided => return Some((reg.rhp_roots, Outcome::OracleUndecided)),
        Verdict::Stable => 0,
        Verdict::Unstable(m) => m,
    };
    let o = if want == reg.rhp_roots && reg.stable == (want == 0) {
        Outcome::Pass
    } else {
        // The spectral count at the point, as a third opinion in the report.
        let third = match lp.spectral_count(kp, ki, kd) {
            Ok((m, sa)) => format!("{m} roots, abscissa {sa:e}"),
            Err(e) => format!("error {e}"),
        };
        Outcome::Fail {
            expected: pid_describe(v),
            got: format!(
                "{:?} at ({x:e}, {y:e}) = (kp, ki, kd) ({kp:e}, {ki:e}, {kd:e}): region with {} roots in Re s > 0, stable = {} (spectral_count: {third})",
                set.plane, reg.rhp_roots, reg.stable
            ),
        }
    };
    Some((reg.rhp_roots, o))
}

/// A committed plane case (`regressions.toml`, check `plane_count`): the region of
/// A regression case's plant as a [`Case`] (no expression; the scale is not used).
fn bare_case(num: &[f64], den: &[f64], tau: f64) -> Case {
    Case {
        num: num.to_vec(),
        den: den.to_vec(),
        tau,
        expr: String::new(),
        rho: 1.0,
    }
}

/// One PID point of a regression case: [`pid_point`] at `g = [kp, ki, kd]`.
pub fn pid_recheck(num: &[f64], den: &[f64], tau: f64, n: Option<f64>, g: [f64; 3]) -> Outcome {
    let c = bare_case(num, den, tau);
    match pid_loop_of(&c, n) {
        Ok(lp) => pid_point(&lp, &c, g[0], g[1], g[2], n),
        Err(e) => lib_error(&e),
    }
}

/// `pid_region(plane)` (default options) at `point` against the oracle, or with no point
/// every region at its sample. `fixed` is kp in the (ki, kd) plane, kd in the (kp, ki) plane.
#[allow(clippy::too_many_arguments)]
pub fn plane_recheck(
    num: &[f64],
    den: &[f64],
    tau: f64,
    n: Option<f64>,
    plane: &str,
    fixed: f64,
    point: Option<[f64; 2]>,
) -> Outcome {
    let c = bare_case(num, den, tau);
    let lp = match pid_loop_of(&c, n) {
        Ok(lp) => lp,
        Err(e) => return lib_error(&e),
    };
    let plane = match plane {
        "ki_kd" => Plane::KiKd { kp: fixed },
        "kp_ki" => Plane::KpKi { kd: fixed },
        other => panic!("unknown plane {other:?}"),
    };
    let set = match pid_region(&lp, plane, &RegionOptions::default()) {
        Ok(s) => s,
        Err(e) => return lib_error(&e),
    };
    if set.undecided > 0 {
        return Outcome::Fail {
            expected: "every spectral check decided".into(),
            got: format!("{} undecided", set.undecided),
        };
    }
    let points = match point {
        Some(p) => vec![p],
        None => set.regions.iter().map(|r| r.sample).collect(),
    };
    for [x, y] in points {
        match plane_point(&lp, &set, &c, n, x, y) {
            Some((_, Outcome::Pass)) => {}
            Some((_, o)) => return o,
            None if point.is_none() => {} // a sample within 1 % of an edge
            None => {
                return Outcome::Fail {
                    expected: "a region away from the edges at the point".into(),
                    got: format!("no region, or within 1 % of an edge, at ({x:e}, {y:e})"),
                };
            }
        }
    }
    Outcome::Pass
}

/// The (ki, kd) plane at kp₀ and the (kp, ki) plane at kd₀ on random plants (order 1–3):
/// every region's count at points inside it (random, away from edges, each region's sample)
/// against the oracle, and the two planes' counts against each other on their common line
/// kp = kp₀, kd = kd₀.
fn pid_planes(seed: u64, cases: u64) -> Tally {
    par_cases(seed, cases, 0x08, |i, r, t| {
        let tau_rel = log_uniform(r, -1.5, 0.3);
        let c = pid_plant(r, 3, tau_rel);
        let rel = c.den.len() - c.num.len();
        let n = (rel == 1 || r.next_f64() < 0.3).then(|| sig(log_uniform(r, 0.7, 1.5), 3));
        let lp = match pid_loop_of(&c, n) {
            Ok(lp) => lp,
            Err(e) => {
                return tally(
                    t,
                    "pid_planes",
                    "plane_count",
                    seed,
                    i,
                    &c,
                    f64::NAN,
                    lib_error(&e),
                );
            }
        };
        let c0 = c.clone();
        let mut c = c;
        c.expr = format!("{} with N = {n:?}", c0.expr);
        let opts = RegionOptions::default();
        let region = |plane: Plane| {
            timed(
                || {
                    format!(
                        "pid_region({}, {plane:?}, N = {n:?})",
                        p_desc(&c.num, &c.den, c.tau)
                    )
                },
                || pid_region(&lp, plane, &opts),
            )
        };
        // kp₀ from the PI plane's stable region when there is one.
        let pi = match region(Plane::KpKi { kd: 0.0 }) {
            Ok(s) => s,
            Err(e) => {
                return tally(
                    t,
                    "pid_planes",
                    "plane_count",
                    seed,
                    i,
                    &c,
                    f64::NAN,
                    lib_error(&e),
                );
            }
        };
        let kp0 = pi
            .regions
            .iter()
            .find(|g| g.stable)
            .map_or(pid_scale(&c) * uniform(r, 0.3, 2.0), |g| {
                sig(g.sample[0], 4)
            });
        if n.is_some() && kp0 <= 0.0 {
            t.bounded += 1;
            return;
        }
        let a = match region(Plane::KiKd { kp: kp0 }) {
            Ok(s) => s,
            Err(e) => {
                return tally(
                    t,
                    "pid_planes",
                    "plane_count",
                    seed,
                    i,
                    &c,
                    kp0,
                    lib_error(&e),
                );
            }
        };
        let kd0 = a
            .regions
            .iter()
            .find(|g| g.stable)
            .map_or(0.5 * (a.window.y.0 + a.window.y.1), |g| sig(g.sample[1], 4));
        let b = match region(Plane::KpKi { kd: kd0 }) {
            Ok(s) => s,
            Err(e) => {
                return tally(
                    t,
                    "pid_planes",
                    "plane_count",
                    seed,
                    i,
                    &c,
                    kd0,
                    lib_error(&e),
                );
            }
        };
        let mut cc = c.clone();
        cc.expr = format!("{}, kp0 = {kp0}, kd0 = {kd0}", c.expr);
        // Points of each plane: random and each region's sample.
        for set in [&pi, &a, &b] {
            let mut pts: Vec<[f64; 2]> = set.regions.iter().map(|g| g.sample).collect();
            for _ in 0..6 {
                pts.push([
                    uniform(r, set.window.x.0, set.window.x.1),
                    uniform(r, set.window.y.0, set.window.y.1),
                ]);
            }
            for [x, y] in pts {
                match plane_point(&lp, set, &c, n, x, y) {
                    Some((_, o)) => tally(t, "pid_planes", "plane_count", seed, i, &cc, x, o),
                    None => t.bounded += 1,
                }
            }
        }
        // The common line kp = kp₀, kd = kd₀: ki in both windows.
        let (lo, hi) = (
            a.window.x.0.max(b.window.y.0),
            a.window.x.1.min(b.window.y.1),
        );
        let on_b = (b.window.x.0..=b.window.x.1).contains(&kp0);
        let on_a = (a.window.y.0..=a.window.y.1).contains(&kd0);
        if lo < hi && on_a && on_b {
            for j in 0..5 {
                let ki = lo + (hi - lo) * (j as f64 + 0.5) / 5.0;
                let (pa, pb) = (
                    plane_point(&lp, &a, &c, n, ki, kd0),
                    plane_point(&lp, &b, &c, n, kp0, ki),
                );
                match (pa, pb) {
                    (Some((na, _)), Some((nb, _))) => {
                        let o = if na == nb {
                            Outcome::Pass
                        } else {
                            Outcome::Fail {
                                expected: format!("the (ki, kd) plane's count {na} at ki = {ki:e}"),
                                got: format!("the (kp, ki) plane's count {nb}"),
                            }
                        };
                        tally(t, "pid_planes", "planes_agree", seed, i, &cc, ki, o);
                    }
                    _ => t.bounded += 1,
                }
            }
        } else {
            t.bounded += 1;
        }
    })
}

/// The CLI binary (`DELAYSTAB_BIN`, else target/release/delaystab of this workspace).
fn cli_bin() -> Option<std::path::PathBuf> {
    let p = std::env::var("DELAYSTAB_BIN")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|_| {
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("target/release/delaystab")
        });
    p.exists().then_some(p)
}

fn run_cli(bin: &std::path::Path, args: &[&str]) -> (i32, String, String) {
    let o = std::process::Command::new(bin)
        .args(args)
        .output()
        .expect("run the CLI");
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// The numbers printed in `line`, each with half a unit of its last printed digit.
fn printed_numbers(line: &str) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let b: Vec<char> = line.chars().collect();
    let mut i = 0;
    while i < b.len() {
        let start = i;
        if (b[i] == '-' && i + 1 < b.len() && b[i + 1].is_ascii_digit()) || b[i].is_ascii_digit() {
            if start > 0 && (b[start - 1].is_alphanumeric() || b[start - 1] == '^') {
                // part of a word (`e^(-0.3…`, `x2`): skipped
                while i < b.len() && (b[i].is_ascii_digit() || b[i] == '.') {
                    i += 1;
                }
                i += 1;
                continue;
            }
            i += 1;
            while i < b.len() && (b[i].is_ascii_digit() || b[i] == '.') {
                i += 1;
            }
            let mant: String = b[start..i].iter().collect();
            let mut exp = 0i32;
            if i + 1 < b.len() && b[i] == 'e' && (b[i + 1].is_ascii_digit() || b[i + 1] == '-') {
                let es = i + 1;
                i += 2;
                while i < b.len() && b[i].is_ascii_digit() {
                    i += 1;
                }
                exp = b[es..i].iter().collect::<String>().parse().unwrap_or(0);
            }
            if let Ok(m) = mant.parse::<f64>() {
                let d = mant.split('.').nth(1).map_or(0, |f| f.len()) as i32;
                let v = m * 10f64.powi(exp);
                // Half a unit of the last digit, and a few ulps for the decimal→binary rounding.
                let half = 0.5 * 10f64.powi(exp - d) * (1.0 + 1e-9);
                out.push((v, half.max(4.0 * f64::EPSILON * v.abs()) + 1e-300));
            }
        } else {
            i += 1;
        }
    }
    out
}

/// Does the JSON number `x` print as one of `nums` (to its printed digits)?
fn printed_as(x: f64, nums: &[(f64, f64)]) -> bool {
    nums.iter().any(|(v, tol)| (x - v).abs() <= *tol)
}

fn line_with<'a>(text: &'a str, pat: &str) -> Option<&'a str> {
    text.lines().find(|l| l.contains(pat))
}

/// One text-vs-JSON comparison: every JSON number listed must be printed in `line`.
fn cli_agree(what: &str, line: Option<&str>, xs: &[f64]) -> Outcome {
    let Some(line) = line else {
        return Outcome::Fail {
            expected: format!("{what}: a text line"),
            got: "none".into(),
        };
    };
    let nums = printed_numbers(line);
    for &x in xs.iter().filter(|x| x.is_finite()) {
        if !printed_as(x, &nums) {
            return Outcome::Fail {
                expected: format!("{what}: JSON {x:e} printed in {line:?}"),
                got: format!(
                    "printed numbers {:?}",
                    nums.iter().map(|n| n.0).collect::<Vec<_>>()
                ),
            };
        }
    }
    Outcome::Pass
}

fn jf(v: &serde_json::Value) -> f64 {
    v.as_f64().unwrap_or(f64::NAN)
}

/// The CLI: `analyze`, `margins` and `roots` as text and as JSON on random plants (order 1–4,
/// τρ ∈ [10⁻², 3]) print the same numbers (the JSON to the text's printed digits); bad
/// inputs exit with status 2 and print nothing on stdout.
fn cli(seed: u64, cases: u64) -> Tally {
    let Some(bin) = cli_bin() else {
        eprintln!("cli family: no CLI binary (cargo build --release -p delaystab-cli); bounded");
        return Tally {
            bounded: cases as usize,
            ..Tally::default()
        };
    };
    par_cases(seed, cases, 0x09, |i, r, t| {
        let tau_rel = log_uniform(r, -2.0, 0.5);
        let c = generate::plant(r, 4, tau_rel);
        let fam = "cli";
        let (code, text, _) = run_cli(&bin, &["analyze", &c.expr]);
        let (code_j, json, _) = run_cli(&bin, &["analyze", &c.expr, "--json"]);
        if code != code_j {
            let o = Outcome::Fail {
                expected: format!("the same exit status (text {code})"),
                got: format!("JSON {code_j}"),
            };
            return tally(t, fam, "cli_analyze", seed, i, &c, f64::NAN, o);
        }
        if code != 0 {
            t.refused += 1;
            return;
        }
        let Ok(j) = serde_json::from_str::<serde_json::Value>(&json) else {
            let o = Outcome::Fail {
                expected: "JSON".into(),
                got: json.chars().take(200).collect(),
            };
            return tally(t, fam, "cli_analyze", seed, i, &c, f64::NAN, o);
        };
        // The exact set: each interval's ends on one line below the section header.
        let section: String = text
            .lines()
            .skip_while(|l| !l.starts_with("Exact stabilising gain set"))
            .collect::<Vec<_>>()
            .join("\n");
        let ivs = j["stabilizing_gains"]
            .as_array()
            .cloned()
            .unwrap_or_default();
        for iv in &ivs {
            let (lo, hi) = (jf(&iv["lo"]), jf(&iv["hi"]));
            let line = section.lines().skip(1).find(|l| {
                l.contains(" k ")
                    && printed_as(if lo.is_finite() { lo } else { hi }, &printed_numbers(l))
            });
            let o = cli_agree("analyze interval", line, &[lo, hi]);
            tally(t, fam, "cli_analyze", seed, i, &c, lo, o);
        }
        let mut k = pid_scale(&c);
        if let Some(bg) = j.get("best_gain").filter(|b| !b.is_null()) {
            k = jf(&bg["k"]);
            let o = cli_agree(
                "analyze best gain",
                line_with(&section, "best gain"),
                &[k, jf(&bg["spectral_abscissa"])],
            );
            tally(t, fam, "cli_analyze", seed, i, &c, k, o);
        }
        let ks = format!("{k:e}");
        // margins at the best gain (or the gain scale)
        let (code, text, _) = run_cli(&bin, &["margins", &c.expr, "--gain", &ks]);
        let (code_j, json, _) = run_cli(&bin, &["margins", &c.expr, "--gain", &ks, "--json"]);
        if code == 0 && code_j == 0 {
            if let Ok(m) = serde_json::from_str::<serde_json::Value>(&json) {
                let stable = m["stable"].as_bool() == Some(true);
                let said = text.contains("closed loop stable");
                let o = if stable == said {
                    Outcome::Pass
                } else {
                    Outcome::Fail {
                        expected: format!("text says stable = {said}"),
                        got: format!("JSON stable = {stable}"),
                    }
                };
                tally(t, fam, "cli_margins", seed, i, &c, k, o);
                if stable {
                    let gi = &m["gain_margin"]["interval"];
                    let o = cli_agree(
                        "margins gain interval",
                        line_with(&text, "gain margin"),
                        &[jf(&gi["lo"]), jf(&gi["hi"])],
                    );
                    tally(t, fam, "cli_margins", seed, i, &c, k, o);
                    if let Some(pm) = m["phase_margins"].as_array().and_then(|a| a.first()) {
                        let o = cli_agree(
                            "margins phase margin",
                            line_with(&text, "phase margin"),
                            &[jf(&pm["phase_margin_deg"]), jf(&pm["omega"])],
                        );
                        tally(t, fam, "cli_margins", seed, i, &c, k, o);
                    }
                }
            }
        } else if code != code_j {
            let o = Outcome::Fail {
                expected: format!("the same exit status (text {code})"),
                got: format!("JSON {code_j}"),
            };
            tally(t, fam, "cli_margins", seed, i, &c, k, o);
        } else {
            t.refused += 1;
        }
        // roots at the same gain: every root row and the abscissa
        let (code, text, _) = run_cli(&bin, &["roots", &c.expr, "--gain", &ks]);
        let (code_j, json, _) = run_cli(&bin, &["roots", &c.expr, "--gain", &ks, "--json"]);
        if code == 0 && code_j == 0 {
            if let Ok(rt) = serde_json::from_str::<serde_json::Value>(&json) {
                let rows: Vec<&str> = text
                    .lines()
                    .filter(|l| printed_numbers(l).len() == 3 && !l.contains('k'))
                    .collect();
                let roots = rt["roots"].as_array().cloned().unwrap_or_default();
                let o = if rows.len() != roots.len() {
                    Outcome::Fail {
                        expected: format!("{} root rows", roots.len()),
                        got: format!("{} rows", rows.len()),
                    }
                } else {
                    roots
                        .iter()
                        .zip(&rows)
                        .map(|(x, l)| {
                            cli_agree(
                                "roots row",
                                Some(l),
                                &[jf(&x["value"]["re"]), jf(&x["value"]["im"])],
                            )
                        })
                        .find(|o| !matches!(o, Outcome::Pass))
                        .unwrap_or(Outcome::Pass)
                };
                tally(t, fam, "cli_roots", seed, i, &c, k, o);
                let o = cli_agree(
                    "roots abscissa",
                    line_with(&text, "spectral abscissa"),
                    &[jf(&rt["spectral_abscissa"])],
                );
                tally(t, fam, "cli_roots", seed, i, &c, k, o);
            }
        } else if code != code_j {
            let o = Outcome::Fail {
                expected: format!("the same exit status (text {code})"),
                got: format!("JSON {code_j}"),
            };
            tally(t, fam, "cli_roots", seed, i, &c, k, o);
        } else {
            t.refused += 1;
        }
        // Bad inputs: exit 2, nothing on stdout.
        let cut = &format!("{}*(", c.expr);
        let bad: [Vec<&str>; 4] = [
            vec!["analyze", cut],
            vec!["margins", &c.expr, "--gain", "nan"],
            vec!["roots", &c.expr, "--gain", "inf"],
            vec!["analyze", &c.expr, "--json", "--no-such-flag"],
        ];
        for args in &bad {
            let (code, out, _) = run_cli(&bin, args);
            let o = if code == 2 && out.is_empty() {
                Outcome::Pass
            } else {
                Outcome::Fail {
                    expected: format!("exit 2, empty stdout for {args:?}"),
                    got: format!(
                        "exit {code}, stdout {:?}",
                        out.chars().take(120).collect::<String>()
                    ),
                }
            };
            tally(t, fam, "cli_bad_input", seed, i, &c, f64::NAN, o);
        }
    })
}

/// A stabilisable plant of order 1–4 with τρ = 10^U(lo, hi) (redrawn up to 20 times from the
/// same stream), its plant value and its first stabilising interval (`None` when 21 draws
/// found none).
pub(crate) fn stabilisable_case(
    r: &mut SplitMix64,
    tau_lo: f64,
    tau_hi: f64,
) -> Option<(
    Case,
    Plant,
    Option<delaystab::stability::gains::GainInterval>,
)> {
    let mut draw = || {
        let tau_rel = log_uniform(r, tau_lo, tau_hi);
        let c = generate::plant(r, 4, tau_rel);
        let p = plant(&c.num, &c.den, c.tau).ok()?;
        let iv = gains_of(&p).ok()?.intervals.first().copied();
        Some((c, p, iv))
    };
    let mut picked = draw();
    for _ in 0..20 {
        if matches!(picked, Some((_, _, Some(_)))) {
            break;
        }
        picked = draw();
    }
    picked
}

/// A static gain `k` (60 %) or the predictor with gain `k` and real poles on the plant's scale
/// (40 %), drawn in that order from `r`: `(controller, Some(poles) for the predictor)`.
pub(crate) fn static_or_predictor(
    r: &mut SplitMix64,
    c: &Case,
    k: f64,
) -> (delaystab::sim::model::Controller, Option<Vec<f64>>) {
    use delaystab::sim::model::{Controller, Predictor};
    let n = c.den.len() - 1;
    let predictor = r.next_f64() < 0.4;
    let poles: Vec<f64> = (0..n)
        .map(|_| -sig(c.rho.max(0.1) * log_uniform(r, -0.5, 0.5), 3))
        .collect();
    if predictor {
        (Predictor::new(k, &poles, c.tau).into(), Some(poles))
    } else {
        (Controller::Static { k }, None)
    }
}
