//! Exact stabilising gain sets: closed forms, Routh–Hurwitz, and spectral cross-validation.

use delaystab::freq::margins::margins;
use delaystab::lti::Plant;
use delaystab::poly::Poly;
use delaystab::stability::gains::{GainInterval, analyze, best_gain, stabilizing_gains};
use delaystab::stability::paper::PaperCondition;
use delaystab::stability::roots::spectral_abscissa;
use num_complex::Complex64;

/// Plain bisection for the closed-form references, independent of the library's root finder:
/// the root of `f` in a sign-changing bracket `[lo, hi]` to width `tol` (or to floating-point
/// resolution).
fn bisect(f: impl Fn(f64) -> f64, lo: f64, hi: f64, tol: f64) -> Result<f64, String> {
    let (mut a, mut b) = (lo, hi);
    let fa = f(a);
    if fa * f(b) > 0.0 {
        return Err(format!("no sign change on [{lo}, {hi}]"));
    }
    for _ in 0..2000 {
        let m = 0.5 * (a + b);
        if b - a <= tol || m <= a || m >= b {
            break;
        }
        if (f(m) > 0.0) == (fa > 0.0) {
            a = m;
        } else {
            b = m;
        }
    }
    Ok(0.5 * (a + b))
}

fn plant(num: &[f64], den: &[f64], tau: f64) -> Plant {
    Plant::new(Poly::from_descending(num), Poly::from_descending(den), tau).unwrap()
}

fn close(a: Option<f64>, b: Option<f64>, tol: f64) -> bool {
    match (a, b) {
        (None, None) => true,
        (Some(x), Some(y)) => (x - y).abs() <= tol * (1.0 + y.abs()),
        _ => false,
    }
}

fn assert_set(p: &Plant, want: &[(Option<f64>, Option<f64>)], tol: f64) {
    let g = stabilizing_gains(p).unwrap();
    assert!(g.confirmed, "not confirmed: {g:#?}");
    assert_eq!(
        g.intervals.len(),
        want.len(),
        "{p}: got {:?}, want {want:?}",
        g.intervals
    );
    for (i, w) in g.intervals.iter().zip(want) {
        assert!(
            close(i.lo, w.0, tol) && close(i.hi, w.1, tol),
            "{p}: got {i:?}, want {w:?}"
        );
    }
}

/// Source: closed form (Lemma 1; Silva & Bhattacharyya 2005, Ch. 5) — α/(s − a)e^(−τs) is
/// stabilised exactly by a/α < k < √(a² + ω²)/α, ωτ = arctan(ω/a), which exists iff τ < 1/a.
#[test]
fn first_order_exact_interval() {
    for &(alpha, a, tau) in &[
        (1.0, 1.0, 0.5),
        (2.0, 0.5, 1.2),
        (0.3, 3.0, 0.1),
        (5.0, 1.0, 0.99),
        (-1.5, 1.0, 0.7),
    ] {
        let w = bisect(
            |w: f64| (w / a).atan() - w * tau,
            1e-9,
            std::f64::consts::PI / (2.0 * tau),
            1e-15,
        )
        .unwrap();
        let (k1, k2) = (a / alpha, (a * a + w * w).sqrt() / alpha);
        let (lo, hi) = if k1 < k2 { (k1, k2) } else { (k2, k1) };
        assert_set(
            &Plant::first_order(alpha, a, tau).unwrap(),
            &[(Some(lo), Some(hi))],
            1e-9,
        );
    }
    // τ ≥ 1/a: empty (Lemma 1).
    for &(alpha, a, tau) in &[(1.0, 1.0, 1.0), (1.0, 2.0, 0.6), (-3.0, 0.5, 4.0)] {
        assert_set(&Plant::first_order(alpha, a, tau).unwrap(), &[], 0.0);
    }
    // τ = 0: a/α < k, unbounded.
    assert_set(
        &Plant::first_order(2.0, 1.0, 0.0).unwrap(),
        &[(Some(0.5), None)],
        1e-12,
    );
}

/// Source: closed form — x' = −k x(t − τ) (G = 1/s) is stable iff 0 < kτ < π/2; here the
/// integrator makes k = 0 itself a boundary.
#[test]
fn integrator_with_delay() {
    let tau = 0.4;
    assert_set(
        &plant(&[1.0], &[1.0, 0.0], tau),
        &[(Some(0.0), Some(std::f64::consts::FRAC_PI_2 / tau))],
        1e-10,
    );
}

/// Source: closed form — 1/(s(s + 1))e^(−τs): 0 < k < ω√(1 + ω²) with atan ω + ωτ = π/2.
#[test]
fn integrator_lag_with_delay() {
    let tau = 0.3;
    let w = bisect(
        |w: f64| w.atan() + w * tau - std::f64::consts::FRAC_PI_2,
        0.0,
        10.0,
        1e-15,
    )
    .unwrap();
    assert_set(
        &plant(&[1.0], &[1.0, 1.0, 0.0], tau),
        &[(Some(0.0), Some(w * (1.0 + w * w).sqrt()))],
        1e-10,
    );
}

/// Source: closed form — 1/(s + 1)e^(−τs) is stable for −1 < k < √(1 + ω²), ωτ + atan ω = π
/// (negative gains are part of the set).
#[test]
fn stable_lag_negative_gains() {
    let tau = 0.8;
    let w = bisect(
        |w: f64| w * tau + w.atan() - std::f64::consts::PI,
        0.0,
        10.0,
        1e-15,
    )
    .unwrap();
    assert_set(
        &plant(&[1.0], &[1.0, 1.0], tau),
        &[(Some(-1.0), Some((1.0 + w * w).sqrt()))],
        1e-10,
    );
}

/// Source: Routh–Hurwitz — τ = 0 cubics.
/// (s+1)(s+2)(s+3) + k: stable iff −6 < k < 60.
/// (s−1)(s+2)(s+3) + k(s² + 5s + 4): stable iff k > 3/2 (unbounded).
/// s(s+1)(s+2) + k: 0 < k < 6 (integrator: k = 0 is a boundary).
/// (s − 1)(s² + 0.5 s + 10) + k: never (the s² coefficient is −0.5).
#[test]
fn delay_free_routh() {
    assert_set(
        &plant(&[1.0], &[1.0, 6.0, 11.0, 6.0], 0.0),
        &[(Some(-6.0), Some(60.0))],
        1e-10,
    );
    assert_set(
        &plant(&[1.0, 5.0, 4.0], &[1.0, 4.0, 1.0, -6.0], 0.0),
        &[(Some(1.5), None)],
        1e-10,
    );
    assert_set(
        &plant(&[1.0], &[1.0, 3.0, 2.0, 0.0], 0.0),
        &[(Some(0.0), Some(6.0))],
        1e-10,
    );
    let d = &Poly::new(vec![-1.0, 1.0]) * &Poly::new(vec![10.0, 0.5, 1.0]);
    assert_set(&Plant::new(Poly::constant(1.0), d, 0.0).unwrap(), &[], 0.0);
    // −(s+1)(s+2)(s+3)... with α < 0: 1/(−1)·: −60 < k < 6.
    assert_set(
        &plant(&[-1.0], &[1.0, 6.0, 11.0, 6.0], 0.0),
        &[(Some(-60.0), Some(6.0))],
        1e-10,
    );
}

/// Source: closed form — G = 1/(s² + 1): G(jω) is real for every ω and the closed-loop roots
/// are symmetric about the axis, so nothing stabilises.
#[test]
fn even_plant_unstabilizable() {
    let g = stabilizing_gains(&plant(&[1.0], &[1.0, 0.0, 1.0], 0.0)).unwrap();
    assert!(g.intervals.is_empty());
}

/// Source: Routh–Hurwitz versus Lemma 2 — a plant of the paper's class where Lemma 2's bound
/// holds (τ = 0 < τ* = 0.95) but no gain stabilises: (s − 1)(s² + 0.5 s + 10) + kα has a
/// negative s² coefficient for every k. The analysis must report the disagreement.
#[test]
fn lemma2_counterexample() {
    for tau in [0.0, 0.05] {
        let d = &Poly::new(vec![-1.0, 1.0]) * &Poly::new(vec![10.0, 0.5, 1.0]);
        let p = Plant::new(Poly::constant(2.0), d, tau).unwrap();
        let a = analyze(&p).unwrap();
        assert!(a.paper_condition.applies && a.paper_condition.satisfied == Some(true));
        assert!(!a.stabilizable);
        assert_eq!(a.agreement.existence_agrees, Some(false));
        assert!(a.best_gain.is_none());
    }
}

/// The JSON contract of `analyze --json` (docs/json.md): keys and the `{lo, hi}`
/// interval encoding, an unbounded end as the string `"inf"`/`"-inf"`.
#[test]
fn analysis_json_contract() {
    let a = analyze(&Plant::first_order(2.0, 1.0, 0.0).unwrap()).unwrap();
    let v = serde_json::to_value(&a).unwrap();
    assert_eq!(v["stabilizable"], true);
    assert_eq!(v["stabilizing_gains"][0]["lo"], 0.5);
    assert_eq!(v["stabilizing_gains"][0]["hi"], "inf");
    for key in ["applies", "tau_bound", "satisfied", "gain_interval"] {
        assert!(v["paper_condition"].get(key).is_some(), "{key}");
    }
    assert!(v["best_gain"]["k"].is_number() && v["best_gain"]["spectral_abscissa"].is_number());
    let s = serde_json::to_string(&GainInterval {
        lo: None,
        hi: Some(1.0),
    })
    .unwrap();
    assert_eq!(s, r#"{"lo":"-inf","hi":1.0}"#);
}

/// Source: second algorithm — the best gain's abscissa is not beaten by a fine scan.
#[test]
fn best_gain_beats_scan() {
    let p = Plant::first_order(1.0, 1.0, 0.5).unwrap();
    let g = stabilizing_gains(&p).unwrap();
    let b = best_gain(&p, &g).unwrap().unwrap();
    let i = g.intervals[0];
    let (lo, hi) = (i.lo.unwrap(), i.hi.unwrap());
    for j in 1..60 {
        let k = lo + (hi - lo) * j as f64 / 60.0;
        assert!(spectral_abscissa(&p, k).unwrap() >= b.spectral_abscissa - 1e-6);
    }
}

/// Seeded SplitMix64 (Steele, Lea & Flood 2014).
struct SplitMix64(u64);
impl SplitMix64 {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * ((self.next() >> 11) as f64 / (1u64 << 53) as f64)
    }
}

/// Checks every segment's verdict against the spectral abscissa sign at its sample point.
/// Returns the number of spectral checks.
fn cross_validate(p: &Plant) -> usize {
    let g = stabilizing_gains(p).unwrap();
    assert!(g.counted_by_directions, "{p}: degenerate crossing");
    let mut n = 0;
    for s in &g.segments {
        let a = spectral_abscissa(p, s.sample).unwrap();
        // Skip samples numerically on a boundary (abscissa at rounding level).
        if a.abs() < 1e-9 {
            continue;
        }
        assert_eq!(
            a < 0.0,
            s.rhp_roots == 0,
            "{p}: segment {s:?} has spectral abscissa {a}\n{g:#?}"
        );
        n += 1;
    }
    n
}

/// Source: second algorithm (spectral discretisation) — random plants of the paper's class.
#[test]
fn cross_validation_paper_class() {
    let mut rng = SplitMix64(0x5EED_0001);
    let (mut checks, mut disagreements) = (0, Vec::new());
    for _ in 0..150 {
        let a = rng.uniform(0.1, 3.0);
        let zeta = rng.uniform(0.05, 2.0);
        let wn = rng.uniform(0.3, 6.0);
        let alpha = rng.uniform(0.1, 10.0) * if rng.next() % 4 == 0 { -1.0 } else { 1.0 };
        let tau = rng.uniform(0.0, 1.2 / a);
        let p = Plant::third_order(alpha, a, zeta, wn, tau).unwrap();
        checks += cross_validate(&p);
        let c = PaperCondition::of(&p).unwrap();
        let exact = stabilizing_gains(&p).unwrap().stabilizable();
        if c.satisfied != Some(exact) {
            disagreements.push((a, zeta, wn, tau, c.satisfied, exact));
        }
    }
    eprintln!(
        "paper class: {checks} spectral checks; Lemma 2 disagrees on {} plants:",
        disagreements.len()
    );
    for d in &disagreements {
        eprintln!(
            "  a={:.4} ζ={:.4} ω_n={:.4} τ={:.4}: Lemma 2 {:?}, exact {}",
            d.0, d.1, d.2, d.3, d.4, d.5
        );
    }
    assert!(checks > 300);
}

/// Source: second algorithm (spectral discretisation) — random plants of order ≤ 5 with
/// zeros, unstable poles, and delays (including τ = 0).
#[test]
fn cross_validation_general() {
    let mut rng = SplitMix64(0x5EED_0002);
    let mut checks = 0;
    for it in 0..200 {
        let n = 1 + (rng.next() % 5) as usize;
        let mut poles: Vec<Complex64> = Vec::new();
        while poles.len() < n {
            let re = rng.uniform(-3.0, 1.5);
            if n - poles.len() >= 2 && rng.next() % 2 == 0 {
                let im = rng.uniform(0.2, 4.0);
                poles.push(Complex64::new(re, im));
                poles.push(Complex64::new(re, -im));
            } else {
                poles.push(Complex64::new(re, 0.0));
            }
        }
        let m = (rng.next() % n as u64) as usize;
        let zeros: Vec<Complex64> = (0..m)
            .map(|_| Complex64::new(rng.uniform(-4.0, 2.0), 0.0))
            .collect();
        let gain = rng.uniform(0.2, 5.0) * if rng.next() % 3 == 0 { -1.0 } else { 1.0 };
        let tau = if it % 5 == 0 {
            0.0
        } else {
            rng.uniform(0.01, 1.5)
        };
        let p = Plant::new(
            Poly::from_roots(&zeros).scale(gain),
            Poly::from_roots(&poles),
            tau,
        )
        .unwrap();
        if std::env::var("GAINS_TRACE").is_ok() {
            eprintln!("{it}: {p}");
        }
        checks += cross_validate(&p);
    }
    eprintln!("general: {checks} spectral checks");
    assert!(checks > 400);
}

/// Source: closed form — for α/(s − a)e^(−τs) at gain k: ω_c = √(k²α² − a²),
/// PM = arctan(ω_c/a) − ω_cτ, DM = PM/ω_c, and the gain factors are the Lemma 1 interval / k.
#[test]
fn margins_first_order_closed_form() {
    let (alpha, a, tau, k) = (1.0f64, 1.0f64, 0.2f64, 2.0f64);
    let m = margins(&Plant::first_order(alpha, a, tau).unwrap(), k).unwrap();
    assert!(m.stable);
    let wc = (k * k * alpha * alpha - a * a).sqrt();
    assert_eq!(m.phase_margins.len(), 1);
    let pm = (wc / a).atan() - wc * tau;
    assert!((m.phase_margins[0].omega - wc).abs() < 1e-10);
    assert!((m.phase_margins[0].degrees - pm.to_degrees()).abs() < 1e-8);
    let dm = m.delay_margin.unwrap();
    assert!((dm.delay.unwrap() - pm / wc).abs() < 1e-10 && (dm.omega.unwrap() - wc).abs() < 1e-10);
    let w = bisect(
        |w: f64| (w / a).atan() - w * tau,
        1e-9,
        std::f64::consts::PI / (2.0 * tau),
        1e-15,
    )
    .unwrap();
    let gm = m.gain_margin.unwrap();
    assert!((gm.lower_factor.unwrap() - a / alpha / k).abs() < 1e-9);
    assert!((gm.upper_factor.unwrap() - (a * a + w * w).sqrt() / alpha / k).abs() < 1e-9);
    // Unstable gain: no gain or delay margin.
    let u = margins(&Plant::first_order(alpha, a, tau).unwrap(), 0.5).unwrap();
    assert!(!u.stable && u.gain_margin.is_none() && u.delay_margin.is_none());
    assert!(margins(&Plant::first_order(alpha, a, tau).unwrap(), f64::NAN).is_err());
}

/// Source: second algorithm — the delay margin is confirmed by the exact gain set and the
/// spectral abscissa at τ + DM ± ε (CSTR plant at k = 700, and a 5th-order plant).
#[test]
fn delay_margin_confirmed_exactly() {
    let d = &Poly::new(vec![-1.1772, 1.0]) * &Poly::new(vec![29.26, 10.51, 1.0]);
    let cstr = Plant::new(Poly::constant(0.0646), d, 0.25).unwrap();
    let fifth = plant(&[2.0, 3.0], &[1.0, 4.0, 8.0, 9.0, 5.0, -1.0], 0.1);
    for (p, k) in [(cstr, 700.0), (fifth, 0.8)] {
        let m = margins(&p, k).unwrap();
        assert!(m.stable, "{p} at {k}: {m:?}");
        let dm = m.delay_margin.unwrap().delay.unwrap();
        assert!(dm > 0.0);
        let eps = 1e-4 * (p.delay() + dm);
        for (extra, stable) in [(dm - eps, true), (dm + eps, false)] {
            let q = p.with_delay(p.delay() + extra).unwrap();
            assert_eq!(
                stabilizing_gains(&q).unwrap().contains(k),
                stable,
                "{q} at {k}"
            );
            assert_eq!(
                spectral_abscissa(&q, k).unwrap() < 0.0,
                stable,
                "{q} at {k}"
            );
        }
    }
}

/// Source: closed forms — s² + k e^(−τs) (double integrator) is stabilised by no static gain;
/// s² + k s − 1 (+ delay) has F(0) = −1 < 0 < F(+∞), a real RHP root for every k; a zero
/// numerator leaves the (unstable) poles in place.
#[test]
fn degenerate_plants_do_not_panic() {
    for tau in [0.0, 0.3] {
        let g = stabilizing_gains(&plant(&[1.0], &[1.0, 0.0, 0.0], tau)).unwrap();
        assert!(g.intervals.is_empty(), "1/s², τ = {tau}: {:?}", g.intervals);
        let g = stabilizing_gains(&plant(&[1.0, 0.0], &[1.0, 0.0, -1.0], tau)).unwrap();
        assert!(
            g.intervals.is_empty(),
            "s/(s² − 1), τ = {tau}: {:?}",
            g.intervals
        );
    }
    let z = Plant::new(Poly::zero(), Poly::from_descending(&[1.0, -1.0]), 0.1).unwrap();
    assert!(stabilizing_gains(&z).unwrap().intervals.is_empty());
    let z = Plant::new(Poly::zero(), Poly::from_descending(&[1.0, 1.0]), 0.1).unwrap();
    assert_eq!(
        stabilizing_gains(&z).unwrap().intervals,
        vec![GainInterval { lo: None, hi: None }]
    );
    // An axis zero pair and an axis pole pair: s²+1 over s(s² + 4)(s + 1).
    let p = plant(&[1.0, 0.0, 1.0], &[1.0, 1.0, 4.0, 4.0, 0.0], 0.2);
    let g = stabilizing_gains(&p).unwrap();
    for s in &g.segments {
        let a = spectral_abscissa(&p, s.sample).unwrap();
        assert!(
            a.abs() < 1e-9 || (a < 0.0) == (s.rhp_roots == 0),
            "{s:?}: {a}"
        );
    }
}

/// Source: Lemma 2 (τ* = 1/a − 2ζ/ω_n, a strict inequality), exact for this plant (the region
/// analysis and the stability chart close there) — at τ = τ* exactly the ω = 0 crossing and
/// the first positive-frequency crossing coincide (a double root at s = 0): the degenerate
/// count must still answer, with no stabilising gain, and just below τ* an interval exists.
#[test]
fn exactly_at_the_stabilizability_limit_the_set_is_empty() {
    use delaystab::poly::Poly;
    let den = &Poly::new(vec![-1.1772, 1.0]) * &Poly::new(vec![29.26, 10.51, 1.0]);
    let c1 = 10.51;
    let wn = 29.26f64.sqrt();
    let tau_star = 1.0 / 1.1772 - c1 / (wn * wn);
    let at = delaystab::lti::Plant::new(Poly::constant(0.0646), den.clone(), tau_star).unwrap();
    let set = delaystab::stability::gains::stabilizing_gains(&at).unwrap();
    assert!(set.intervals.is_empty(), "{:?}", set.intervals);
    let below = delaystab::lti::Plant::new(Poly::constant(0.0646), den, tau_star - 1e-3).unwrap();
    assert_eq!(
        delaystab::stability::gains::stabilizing_gains(&below)
            .unwrap()
            .intervals
            .len(),
        1
    );
}
