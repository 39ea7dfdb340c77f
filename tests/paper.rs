//! The paper's closed forms on its own example and on closed-form cases.

use delaystab::lti::Plant;
use delaystab::poly::Poly;
use delaystab::stability::gains::stabilizing_gains;
use delaystab::stability::paper::*;

/// The paper's CSTR transfer function `0.0646/((s − 1.1772)(s² + 10.51 s + 29.26))e^(−0.25 s)`.
fn cstr() -> Plant {
    let d = &Poly::new(vec![-1.1772, 1.0]) * &Poly::new(vec![29.26, 10.51, 1.0]);
    Plant::new(Poly::constant(0.0646), d, 0.25).unwrap()
}

/// Source: ERRATA 2 — τ* = 1/a − 2ζ/ω_n = 0.4903 for the printed transfer function
/// (the paper prints 0.49; 0.4902 from its rounded ζ = 0.97, ω_n = 5.4).
#[test]
fn cstr_tau_bound() {
    let c = PaperCondition::of(&cstr()).unwrap();
    assert!(c.applies);
    let t = c.tau_bound.unwrap();
    assert!((t - 0.4903).abs() < 5e-5, "τ* = {t}");
    assert_eq!(c.satisfied, Some(true));
    // The rounded parameters give 0.4902 (ERRATA 2).
    assert!((lemma2_tau_bound(1.1772, 0.97, 5.4) - 0.4902).abs() < 5e-5);
}

/// Source: ERRATA 2 — Corollary 1 with the α scaling: 533.20 < k < 926.70 at ω_c2 ≈ 1.5078.
/// The paper prints 531.915 and 925.926, which are exactly 1/0.00188 and 1/0.00108: the
/// reciprocals of G's two real-axis crossings (|G(0)| = 0.0018755, |G(jω_c2)| = 0.0010791)
/// rounded to three digits before inverting. Both are checked below.
#[test]
fn cstr_corollary1_interval() {
    let c = PaperCondition::of(&cstr()).unwrap();
    let [k1, k2] = c.gain_interval.unwrap();
    assert!((k1 - 533.20).abs() < 0.005, "k1 = {k1}");
    assert!((k2 - 926.70).abs() < 0.005, "k2 = {k2}");
    let w = c.omega_c2.unwrap();
    assert!((w - 1.5078).abs() < 5e-5, "ω_c2 = {w}");

    // The printed values: reciprocals of the crossings rounded to 3 significant digits.
    let p = cstr();
    let g0 = p.freq_response(0.0).norm();
    let gw = p.freq_response(w).norm();
    let round3 = |x: f64| {
        let e = 10f64.powf(x.log10().floor() - 2.0);
        (x / e).round() * e
    };
    assert!((round3(g0) - 0.00188).abs() < 1e-12);
    assert!((round3(gw) - 0.00108).abs() < 1e-12);
    assert!((1.0 / round3(g0) - 531.915).abs() < 5e-4);
    assert!((1.0 / round3(gw) - 925.926).abs() < 5e-4);
    // And G e^(−jωτ) is indeed on the negative real axis at ω_c2.
    let z = p.freq_response(w);
    assert!(z.re < 0.0 && z.im.abs() < 1e-12 * z.norm());
}

/// Source: second algorithm — for the CSTR plant the exact D-subdivision set is Corollary 1's
/// interval (the paper's condition is right here).
#[test]
fn cstr_exact_set_matches_corollary1() {
    let g = stabilizing_gains(&cstr()).unwrap();
    assert!(g.confirmed, "{g:?}");
    assert_eq!(g.intervals.len(), 1);
    let i = g.intervals[0];
    assert!((i.lo.unwrap() - 533.20).abs() < 0.005);
    assert!((i.hi.unwrap() - 926.70).abs() < 0.005);
}

/// Source: closed form (Lemma 1; Silva & Bhattacharyya 2005) — for α/(s − a)e^(−τs) the
/// stabilising set is a/α < k < √(a² + ω²)/α with ωτ = arctan(ω/a), empty iff τ ≥ 1/a.
#[test]
fn first_order_closed_form() {
    for &(alpha, a, tau) in &[
        (1.0, 1.0, 0.5),
        (2.0, 0.5, 1.2),
        (0.3, 3.0, 0.1),
        (-1.5, 1.0, 0.7),
    ] {
        let i = first_order_interval(alpha, a, tau).unwrap().unwrap();
        let w = i.omega_c2;
        // ω solves ωτ = arctan(ω/a).
        assert!((w * tau - (w / a).atan()).abs() < 1e-12);
        assert!((i.k1 - a / alpha).abs() < 1e-12 * (a / alpha).abs());
        assert!((i.k2 - (a * a + w * w).sqrt() / alpha).abs() < 1e-12 * i.k2.abs());
    }
    // τ ≥ 1/a: Lemma 1 says no gain.
    assert!(first_order_interval(1.0, 2.0, 0.5).unwrap().is_none());
    assert!(first_order_interval(1.0, 2.0, 0.7).unwrap().is_none());
    assert!(first_order_interval(0.0, 2.0, 0.1).is_err());
    assert!(first_order_interval(1.0, -2.0, 0.1).is_err());
}

/// Source: ERRATA 3 — Note 2's printed bound uses b² − b_i² and its printed ω² coefficient
/// 2(2b² − b_i²); the corrected ones equal Lemma 2's and Corollary 1's.
#[test]
fn note2_typos() {
    let (a, b, bi): (f64, f64, f64) = (1.1772, 5.255, 1.6535);
    let wn = (b * b + bi * bi).sqrt();
    let zeta = b / wn;
    assert!((note2_tau_bound(a, b, bi) - lemma2_tau_bound(a, zeta, wn)).abs() < 1e-15);
    assert!((note2_tau_bound_as_printed(a, b, bi) - note2_tau_bound(a, b, bi)).abs() > 0.05);
    let w = 1.5;
    assert!((note2_k_magnitude(a, b, bi, w) - corollary1_magnitude(a, zeta, wn, w)).abs() < 1e-10);
    assert!(
        (note2_k_magnitude_as_printed(a, b, bi, w) - note2_k_magnitude(a, b, bi, w)).abs() > 1.0
    );
}

/// Source: closed form — β via atan2 is continuous through ω = ω_n (β(ω_n) = π/2).
#[test]
fn beta_continuous() {
    let (z, wn) = (0.3, 2.0);
    assert!((beta(z, wn, wn) - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
    let (l, r) = (beta(z, wn, wn - 1e-9), beta(z, wn, wn + 1e-9));
    assert!((l - r).abs() < 1e-6);
}

/// Plants outside the paper's class: `applies` is false and nothing is claimed.
#[test]
fn outside_the_class() {
    let p = Plant::new(
        Poly::new(vec![1.0, 1.0]),
        Poly::from_descending(&[1.0, 2.0, 3.0, 4.0]),
        0.1,
    )
    .unwrap();
    let c = PaperCondition::of(&p).unwrap();
    assert!(!c.applies && c.tau_bound.is_none() && c.gain_interval.is_none());
}

/// Source: second algorithm — the CSTR's best gain lies inside Corollary 1's interval and no
/// point of a fine scan has a smaller spectral abscissa.
#[test]
fn cstr_best_gain() {
    let a = delaystab::stability::gains::analyze(&cstr()).unwrap();
    let b = a.best_gain.unwrap();
    eprintln!(
        "CSTR best gain k = {:.4}, spectral abscissa = {:.6}",
        b.k, b.spectral_abscissa
    );
    assert!(b.k > 533.20 && b.k < 926.70 && b.spectral_abscissa < 0.0);
    for j in 1..40 {
        let k = 533.2 + (926.7 - 533.2) * j as f64 / 40.0;
        let s = delaystab::stability::roots::spectral_abscissa(&cstr(), k).unwrap();
        assert!(
            s >= b.spectral_abscissa - 1e-6,
            "k = {k}: {s} < {}",
            b.spectral_abscissa
        );
    }
    assert_eq!(a.agreement.existence_agrees, Some(true));
    assert_eq!(a.agreement.interval_agrees, Some(true));
    println!("{}", serde_json::to_string(&a.paper_condition).unwrap());
}
