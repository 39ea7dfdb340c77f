//! The differential harness's slow library calls (docs/verification.md, P1): plants with a
//! multiple pole at the origin (counted by the Puiseux directions of the cluster at k = 0),
//! integrators at tiny loop gains (the disk margin's certified search) and large delays.
//! Each answer is checked against an oracle written here or in the harness
//! (`differential/oracle.rs`: Routh–Hurwitz and an argument-principle root count), never
//! against the library itself. Timings: `cargo run --release --example slow_cases`
//! (BENCHMARKS.md).

#[allow(dead_code)]
#[path = "differential/oracle.rs"]
mod oracle;

use delaystab::freq::margins::margins;
use delaystab::lti::Plant;
use delaystab::poly::Poly;
use delaystab::stability::gains::{GainSet, stabilizing_gains};
use num_complex::Complex64;
use oracle::{Verdict, closed_poly, rhp_count, routh};
use std::f64::consts::PI;

/// Ascending coefficients, as the harness writes them.
fn plant(num: &[f64], den: &[f64], tau: f64) -> Plant {
    Plant::new(Poly::new(num.to_vec()), Poly::new(den.to_vec()), tau).unwrap()
}

/// Every segment whose sample `|k| ≤ kmax` (and every `step`-th one beyond the `near` closest
/// to k = 0) has the argument principle's RHP count.
fn counts_match_argument_principle(
    set: &GainSet,
    num: &[f64],
    den: &[f64],
    tau: f64,
    kmax: f64,
    near: usize,
    step: usize,
) {
    let mut segs: Vec<_> = set
        .segments
        .iter()
        .filter(|s| !s.lower_bound && s.sample.abs() <= kmax)
        .collect();
    segs.sort_by(|a, b| a.sample.abs().total_cmp(&b.sample.abs()));
    let mut checked = 0;
    for (i, s) in segs.iter().enumerate() {
        if i >= near && !(i - near).is_multiple_of(step) {
            continue;
        }
        let want = match rhp_count(den, num, s.sample, tau) {
            Verdict::Stable => 0,
            Verdict::Unstable(n) => n,
            Verdict::Undecided => continue,
        };
        assert_eq!(s.rhp_roots, want, "segment {:?}", s.interval);
        checked += 1;
    }
    assert!(
        checked >= near.min(segs.len()) / 2,
        "only {checked} segments decided"
    );
}

/// `sup_ω |1 − L|/|1 + L|` of `L = c e^(−jωτ)/(jω)` by a dense log grid refined by golden
/// section around its best point (independent of the library's branch and bound).
fn disk_sup_integrator(c: f64, tau: f64) -> f64 {
    let f = |w: f64| {
        let l = Complex64::new(0.0, -c / w) * Complex64::from_polar(1.0, -w * tau);
        let one = Complex64::new(1.0, 0.0);
        (one - l).norm() / (one + l).norm()
    };
    let (lo, hi) = ((1e-6 * c).min(1e-6 / tau), (1e4 * c).max(1e4 / tau));
    let n = 400_000;
    let mut best = (0.0, lo);
    for i in 0..=n {
        let w = lo * (hi / lo).powf(i as f64 / n as f64);
        let v = f(w);
        if v > best.0 {
            best = (v, w);
        }
    }
    let r = (hi / lo).powf(1.0 / n as f64);
    let (mut a, mut b) = (best.1 / r, best.1 * r);
    let g = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..100 {
        let (x1, x2) = (b - g * (b - a), a + g * (b - a));
        if f(x1) > f(x2) { b = x2 } else { a = x1 }
    }
    best.0.max(f(0.5 * (a + b)))
}

/// Source: closed form of `a/s·e^(−τs)` under `u = −k y`: the root locus crosses the axis
/// first at `ω = π/(2τ)`, so the loop is stable iff `0 < k a τ < π/2`; the gain crossover is
/// `ω_c = k a`, the phase margin `90° − ω_c τ` and the delay margin `π/(2ω_c) − τ`.
#[test]
fn integrators_at_tiny_gains_closed_form() {
    for (a, tau, k) in [(0.6, 7721.0, 1.667e-10), (26.66, 0.08181, 3.751e-6)] {
        let p = plant(&[a], &[0.0, 1.0], tau);
        let set = stabilizing_gains(&p).unwrap();
        let hi = PI / (2.0 * a * tau);
        assert_eq!(set.intervals.len(), 1, "{a}/s τ = {tau}");
        let iv = set.intervals[0];
        assert_eq!(iv.lo, Some(0.0));
        assert!((iv.hi.unwrap() - hi).abs() <= 1e-9 * hi);
        assert!(set.confirmed);

        let m = margins(&p, k).unwrap();
        assert!(m.stable);
        let gm = m.gain_margin.unwrap();
        assert!((gm.upper_factor.unwrap() - hi / k).abs() <= 1e-9 * hi / k);
        let wc = k * a;
        let dm = m.delay_margin.unwrap().delay.unwrap();
        assert!((dm - (PI / (2.0 * wc) - tau)).abs() <= 1e-9 * dm);
        assert_eq!(m.phase_margins.len(), 1);
        let pm = 90.0 - (wc * tau).to_degrees();
        assert!((m.phase_margins[0].degrees - pm).abs() <= 1e-7);

        // Disk margin: α = 2/sup|1 − L|/|1 + L|, certified below by α_lower_bound.
        let sup = disk_sup_integrator(wc, tau);
        let d = m.disk_margin.unwrap();
        assert!(
            (d.alpha - 2.0 / sup).abs() <= 1e-6 * d.alpha,
            "α {} vs {}",
            d.alpha,
            2.0 / sup
        );
        assert!(d.alpha_lower_bound <= 2.0 / sup * (1.0 + 1e-12));
        // The certificate is resolved (not cut by the evaluation budget).
        assert!(d.alpha_lower_bound >= d.alpha * (1.0 - 1e-5));
        // Ms, Mt certificates contain the grid values at the crossover (|S|, |T| there).
        let ms = m.ms.unwrap();
        assert!(ms.value <= ms.upper_bound && ms.value >= 1.0);
    }
}

/// Source: argument-principle count (harness oracle) at the gain: unstable.
#[test]
fn unstable_plant_large_delay_has_no_margins() {
    let (num, den, tau, k) = ([5.423], [0.05408, -0.5199, 1.0], 1706.0, -2.608e-5);
    let m = margins(&plant(&num, &den, tau), k).unwrap();
    assert!(!m.stable && m.delay_margin.is_none() && m.disk_margin.is_none());
    assert!(matches!(
        rhp_count(&den, &num, k, tau),
        Verdict::Unstable(_)
    ));
}

/// Source: the argument principle (harness oracle) on the segments near k = 0, and
/// Routh–Hurwitz on `D + kN` (τ → 0): with `D = s²(s³ − 0.33s² + 0.70s + 0.37)` and N
/// constant the s¹ coefficient of `D + kN` is 0 for every k, so no gain stabilises the
/// delay-free loop either.
#[test]
fn double_pole_at_origin_small_delay() {
    let num = [-0.05551];
    let den = [0.0, 0.0, 0.366589103, 0.7011398647, -0.32987736, 1.0];
    let tau = 3.943e-5;
    let set = stabilizing_gains(&plant(&num, &den, tau)).unwrap();
    assert!(set.intervals.is_empty() && set.confirmed && set.counted_by_directions);
    counts_match_argument_principle(&set, &num, &den, tau, 1e3, 8, 1);
    for s in set.segments.iter().filter(|s| s.sample.abs() <= 1e3) {
        assert_ne!(routh(&closed_poly(&den, &num, s.sample)), Verdict::Stable);
    }
}

/// Source: the argument principle (harness oracle) at the segments nearest k = 0 and at the
/// margins' gains. The order-6 plant with a double pole at 0, τ = 110 (harness any_delay
/// seed 20240917 index 16).
#[test]
fn double_pole_at_origin_large_delay() {
    let num = [-23.633, -31.741, -7.6913, 4.7615, 2.4295, 0.2925];
    let den = [0.0, 0.0, 0.178349, -0.293102, 1.860556, -2.990932, 1.0];
    let tau = 110.0;
    let p = plant(&num, &den, tau);
    let set = stabilizing_gains(&p).unwrap();
    assert!(set.intervals.is_empty() && set.confirmed && set.counted_by_directions);
    counts_match_argument_principle(&set, &num, &den, tau, 10.0, 6, 25);
    for k in [0.1232, -0.1232, 1.232, -1.232] {
        let m = margins(&p, k).unwrap();
        assert!(!m.stable && m.gain_margin.is_none());
        assert!(matches!(
            rhp_count(&den, &num, k, tau),
            Verdict::Unstable(_)
        ));
    }
}

/// Source: `(s + 1)/s²·e^(−0.1s)`. Near k = 0⁺ the double root leaves the origin as
/// `s ≈ ±j√k − k(1 − τ)/2` (left: stable); the set ends at the first crossing, where
/// `arg G(jω) − ωτ = −π`, i.e. `tan(ωτ) = ω`, at `k = ω²/√(1 + ω²)` (solved here by
/// bisection on `(0, π/(2τ))`).
#[test]
fn double_integrator_with_lead_stable_interval() {
    let tau = 0.1;
    let (mut a, mut b) = (1e-9, PI / (2.0 * tau) - 1e-12);
    let g = |w: f64| (w * tau).tan() - w;
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if g(m) < 0.0 { a = m } else { b = m }
    }
    let w = 0.5 * (a + b);
    let k1 = w * w / (1.0 + w * w).sqrt();
    let (num, den) = ([1.0, 1.0], [0.0, 0.0, 1.0]);
    let set = stabilizing_gains(&plant(&num, &den, tau)).unwrap();
    assert!(set.counted_by_directions && set.confirmed);
    assert_eq!(set.intervals.len(), 1);
    assert_eq!(set.intervals[0].lo, Some(0.0));
    assert!((set.intervals[0].hi.unwrap() - k1).abs() <= 1e-9 * k1);
    counts_match_argument_principle(&set, &num, &den, tau, 1e3, 6, 1);
}

/// Source: the argument principle (harness oracle) on every segment with |k| ≤ 100, for a
/// triple pole at 0 (no root of the cluster leaves tangentially) and a quadruple one (at k < 0
/// two roots leave along ±j, decided by the second Puiseux term); the τ → 0 limit of the lower
/// end from Routh–Hurwitz on `s³ + k(s + 1)²` by hand (stable iff k > 1/2).
#[test]
fn triple_and_quadruple_poles_at_origin() {
    let tau = 0.01;
    let (num3, den3) = ([1.0, 2.0, 1.0], [0.0, 0.0, 0.0, 1.0]);
    let set = stabilizing_gains(&plant(&num3, &den3, tau)).unwrap();
    assert!(set.counted_by_directions && set.confirmed);
    counts_match_argument_principle(&set, &num3, &den3, tau, 100.0, 12, 1);
    assert_eq!(set.intervals.len(), 1);
    // τ → 0: s³ + k s² + 2k s + k is Hurwitz iff k·2k > k, i.e. k > 1/2.
    let lo = set.intervals[0].lo.unwrap();
    assert!((lo - 0.5).abs() < 0.05, "lower end {lo}");

    let (num4, den4) = ([1.0, 3.0, 3.0, 1.0], [0.0, 0.0, 0.0, 0.0, 1.0]);
    let set = stabilizing_gains(&plant(&num4, &den4, tau)).unwrap();
    assert!(set.counted_by_directions && set.confirmed);
    counts_match_argument_principle(&set, &num4, &den4, tau, 100.0, 12, 1);
}
