//! Exact stabilisability region: the fast specialised D-subdivision of
//! `delaystab::stability::region` against the general one (`stabilizing_gains`), the spectral
//! method, closed forms (Lemma 1, Routh–Hurwitz at θ = 0, del Muro's bound) and the paper's
//! Lemma 2.

use delaystab::Error;
use delaystab::lti::Plant;
use delaystab::stability::gains::{best_gain, stabilizing_gains};
use delaystab::stability::region::{
    LimitMechanism, RegionGrid, class_limit, first_order_limit, real_poles_limit, region_rows,
    region_sweep, scaled_gain_set, stabilizability_limit,
};
use delaystab::stability::roots::spectral_abscissa;

/// The normalised plant `1/((s − 1)(s² + 2ζws + w²))·e^(−θs)` (a = α = 1, so κ = k).
fn plant(zeta: f64, w: f64, theta: f64) -> Plant {
    Plant::third_order(1.0, 1.0, zeta, w, theta).unwrap()
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * a.abs().max(b.abs()).max(1e-300)
}

/// Source: second algorithm — the general D-subdivision with spectral confirmation
/// (`stabilizing_gains`) on the same plants, damped, resonant, undamped and overdamped. The
/// general module refines crossings to ~1e-9 relative (the specialised one to a few ulps, e.g.
/// φ(ω_c) = −6e-17 at (1, 4, 0.2)), hence the 1e-7 tolerance.
#[test]
fn scaled_gain_sets_match_general_d_subdivision() {
    let cases = [
        (1.0, 4.0, 0.2),
        (0.97, 4.594, 0.3),
        (0.1, 2.0, 0.7),
        (0.02, 15.0, 0.2),
        (0.02, 15.0, 0.6),
        (0.0, 3.0, 0.8),
        (1.8, 9.0, 0.1),
        (0.5, 1.5, 0.0),
        (0.3, 1.0, 0.2),
    ];
    for (z, w, th) in cases {
        let mine = scaled_gain_set(z, w, th).unwrap();
        let g = stabilizing_gains(&plant(z, w, th)).unwrap();
        assert!(g.confirmed, "general set not confirmed at {z} {w} {th}");
        assert_eq!(mine.intervals.len(), g.intervals.len(), "at {z} {w} {th}");
        for (a, b) in mine.intervals.iter().zip(&g.intervals) {
            assert!(close(a.lo, b.lo.unwrap(), 1e-7), "{a:?} vs {b:?}");
            match (a.hi, b.hi) {
                (Some(x), Some(y)) => assert!(close(x, y, 1e-7), "{a:?} vs {b:?}"),
                (x, y) => assert_eq!(x.is_none(), y.is_none()),
            }
        }
        // W = 1 − (RHP roots) ≤ 1 on every segment.
        assert!(mine.windings.iter().all(|&w| w <= 1 && w % 2 != 0));
    }
}

/// Source: closed form — Routh–Hurwitz on σ³ + (2ζw − 1)σ² + (w² − 2ζw)σ + (κ − w²) at θ = 0:
/// stable iff 2ζw > 1, w > 2ζ and w² < κ < w² + (2ζw − 1)(w² − 2ζw).
#[test]
fn theta_zero_is_routh_hurwitz() {
    for iz in 0..12 {
        for iw in 0..12 {
            let z = 0.05 + 0.17 * iz as f64;
            let w = 0.3 + 0.61 * iw as f64;
            let g = scaled_gain_set(z, w, 0.0).unwrap();
            let (c2, c1) = (2.0 * z * w - 1.0, w * w - 2.0 * z * w);
            if c2 > 1e-9 && c1 > 1e-9 {
                assert_eq!(g.intervals.len(), 1, "ζ={z} w={w}");
                let i = g.intervals[0];
                assert!(close(i.lo, w * w, 1e-14));
                assert!(close(i.hi.unwrap(), w * w + c2 * c1, 1e-10), "{i:?}");
            } else if c2 < -1e-9 || c1 < -1e-9 {
                assert!(g.intervals.is_empty(), "ζ={z} w={w}: {:?}", g.intervals);
            }
        }
    }
}

/// Source: brute force — the general exact gain set just inside and just outside every
/// boundary the region finder reports, and the spectral abscissa at the best gain inside.
#[test]
fn boundaries_agree_with_brute_force() {
    // Interlacing (Lemma 2 exact), the CSTR's (ζ, ω_n/a), a set not starting at 0, an
    // undamped pair, a resonant pair with three intervals.
    let cases = [
        (1.0, 4.0),
        (0.9689, 4.5950),
        (0.1, 2.0),
        (0.0, 3.0),
        (0.02, 15.0),
    ];
    for (z, w) in cases {
        let p = stabilizability_limit(z, w).unwrap();
        assert!(!p.boundaries.is_empty(), "ζ={z} w={w}");
        for b in &p.boundaries {
            let h = 1e-6;
            let (inside, outside) = if b.rising {
                (b.theta + h, b.theta - h)
            } else {
                (b.theta - h, b.theta + h)
            };
            let gi = stabilizing_gains(&plant(z, w, inside)).unwrap();
            assert!(
                gi.stabilizable() && gi.confirmed,
                "ζ={z} w={w} inside {b:?}"
            );
            if outside >= 0.0 {
                let go = stabilizing_gains(&plant(z, w, outside)).unwrap();
                assert!(!go.stabilizable(), "ζ={z} w={w} outside {b:?}");
            }
            let pl = plant(z, w, inside);
            let best = best_gain(&pl, &gi).unwrap().unwrap();
            assert!(spectral_abscissa(&pl, best.k).unwrap() < 0.0);
            // Closed-form equations and bisection agree.
            if let Some(gap) = b.equation_gap {
                assert!(gap < 1e-12, "{b:?}");
            }
        }
    }
}

/// Source: paper, Lemma 2 and ERRATA 2 — for the CSTR (a = 1.1772, ω_n² = 29.26,
/// 2ζω_n = 10.51) the bound τ* = 1/a − 2ζ/ω_n = 0.4903 h, and the exact limit equals it.
#[test]
fn cstr_limit_is_lemma2() {
    let (a, wn) = (1.1772, 29.26f64.sqrt());
    let zeta = 10.51 / (2.0 * wn);
    let p = stabilizability_limit(zeta, wn / a).unwrap();
    assert_eq!(p.mechanism, LimitMechanism::InterlacingAtZero);
    assert!(p.is_interval_from_zero);
    let tau = p.theta_exact.unwrap() / a;
    assert!((tau - (1.0 / a - 2.0 * zeta / wn)).abs() < 1e-14);
    assert!((tau - 0.4903).abs() < 5e-5);
}

/// Source: paper, Lemma 1 (closed form θ* = a·τ* = 1, with k₁ = a/α, k₂ = √(a² + ω²)/α).
#[test]
fn first_order_class_is_lemma1() {
    let l = first_order_limit().unwrap();
    assert!((l.theta_exact.unwrap() - 1.0).abs() < 1e-14);
    assert_eq!(l.set.len(), 1);
    assert_eq!(l.set[0].lo, 0.0);
    assert_eq!(
        l.limit_boundary().unwrap().mechanism,
        LimitMechanism::InterlacingAtZero
    );
}

/// Source: del Muro Cuéllar et al. (2009): one unstable pole a and stable real poles −p_i are
/// P-stabilisable iff τ < 1/a − Σ 1/p_i. Checked numerically: the exact limit equals the bound
/// (the literature claim is exact: |D(jω)| increases in ω, so no finite-frequency loss), and
/// the general gain set confirms it on both sides.
#[test]
fn real_pole_class_matches_del_muro() {
    for ps in [
        vec![4.0],
        vec![3.0, 6.0],
        vec![5.0, 10.0, 20.0],
        vec![1.5, 8.0],
        vec![2.0, 2.0],
    ] {
        let bound = 1.0 - ps.iter().map(|p| 1.0 / p).sum::<f64>();
        let l = real_poles_limit(&ps).unwrap();
        if bound <= 0.0 {
            assert!(l.theta_exact.is_none(), "{ps:?}");
            continue;
        }
        assert!((l.theta_exact.unwrap() - bound).abs() < 1e-14, "{ps:?}");
        assert_eq!(l.set.len(), 1);
        // Brute force on both sides with the general D-subdivision.
        let den = ps
            .iter()
            .fold(delaystab::poly::Poly::new(vec![-1.0, 1.0]), |acc, &p| {
                &acc * &delaystab::poly::Poly::new(vec![p, 1.0])
            });
        for (th, want) in [(bound * (1.0 - 1e-6), true), (bound * (1.0 + 1e-6), false)] {
            let pl = Plant::new(delaystab::poly::Poly::constant(1.0), den.clone(), th).unwrap();
            assert_eq!(
                stabilizing_gains(&pl).unwrap().stabilizable(),
                want,
                "{ps:?} θ={th}"
            );
        }
    }
    assert!(real_poles_limit(&[2.0, 2.0]).unwrap().theta_exact.is_none());
    assert!(class_limit(&[]).unwrap().theta_exact.is_some());
}

/// Source: the paper's Lemma 2 against the spectral method and D-subdivision. The plant
/// 1/((s − 1)(s² + 0.4s + 4))·e^(−0.3s) (a = 1, ζ = 0.1, ω_n = 2) satisfies the paper's
/// condition τ = 0.3 < 1/a − 2ζ/ω_n = 0.9, yet no static gain stabilises it:
/// (1) D-subdivision: every stabilising k exceeds κ₁ = |D(0)| = 4 (F(0) = k − 4 < 0 gives a
///     positive real root below), and every gain segment above has RHP roots;
/// (2) a fine grid of k over a range containing every crossing gain: the spectral abscissa is
///     positive at each. The same plant is stabilisable at the larger delay 0.7 (the exact set
///     is (0.5589, 0.9), not an interval from 0).
#[test]
fn lemma2_counterexample_both_ways() {
    let (z, w, th) = (0.1, 2.0, 0.3);
    assert!(th < 1.0 - 2.0 * z / w, "the paper's condition holds");
    let pl = plant(z, w, th);
    let g = stabilizing_gains(&pl).unwrap();
    assert!(!g.stabilizable() && g.confirmed);
    assert!(g.segments.iter().all(|s| s.rhp_roots > 0));
    let kmax = g.crossings.iter().map(|c| c.gain.abs()).fold(0.0, f64::max);
    assert!(kmax > 4.0);
    let n = 300;
    for i in 0..=n {
        // k from 0 to 2·max crossing gain, refined near κ₁ = 4.
        let t = i as f64 / n as f64;
        let k = 2.0 * kmax * t * t;
        let a = spectral_abscissa(&pl, k).unwrap();
        assert!(a > 0.0, "k = {k}: abscissa {a}");
    }
    // The region finder says the same, and the set is not [0, θ*).
    let p = stabilizability_limit(z, w).unwrap();
    assert!(!p.is_interval_from_zero && p.disagreement > 0.5);
    assert!(p.set.iter().all(|i| !(i.lo < th && th < i.hi)));
    assert!(p.set.iter().any(|i| i.lo < 0.7 && 0.7 < i.hi));
    let pl7 = plant(z, w, 0.7);
    let g7 = stabilizing_gains(&pl7).unwrap();
    let b7 = best_gain(&pl7, &g7).unwrap().unwrap();
    assert!(spectral_abscissa(&pl7, b7.k).unwrap() < 0.0);
}

/// Row shards of a grid joined in order equal the whole grid, point for point (the whole grid
/// is itself checked against single-point evaluations in the next test).
#[test]
fn row_shards_concatenate_to_the_whole_grid() {
    let whole = region_sweep(0.0..=1.5, 0.5..=12.0, 5, 6, &|_, _| {}).unwrap();
    let parts: Vec<RegionGrid> = [0..2, 2..3, 3..6]
        .into_iter()
        .map(|r| {
            let g = region_rows(0.0..=1.5, 0.5..=12.0, 5, 6, r, &|_, _| {}).unwrap();
            serde_json::from_str(&serde_json::to_string(&g).unwrap()).unwrap()
        })
        .collect();
    let joined = RegionGrid::concat(parts).unwrap();
    assert_eq!(joined.zeta, whole.zeta);
    assert_eq!(joined.w, whole.w);
    assert_eq!(joined.points, whole.points);
    assert!(matches!(
        region_rows(0.0..=1.5, 0.5..=12.0, 5, 6, 4..7, &|_, _| {}),
        Err(Error::InvalidParameter { .. })
    ));
    assert!(RegionGrid::concat(vec![]).is_err());
}

/// Sweeps are deterministic (scheduling-independent) and reject bad ranges.
#[test]
fn sweep_is_deterministic_and_validated() {
    let a = region_sweep(0.0..=1.5, 0.5..=12.0, 7, 5, &|_, _| {}).unwrap();
    let b = region_sweep(0.0..=1.5, 0.5..=12.0, 7, 5, &|_, _| {}).unwrap();
    assert_eq!(a.points, b.points);
    assert_eq!(a.summary(), b.summary());
    for p in &a.points {
        assert_eq!(p, &stabilizability_limit(p.zeta, p.w).unwrap());
    }
    let bad = [
        region_sweep(1.0..=0.5, 1.0..=2.0, 3, 3, &|_, _| {}),
        region_sweep(0.0..=1.0, 1.0..=2.0, 0, 3, &|_, _| {}),
        region_sweep(-0.1..=1.0, 1.0..=2.0, 3, 3, &|_, _| {}),
        region_sweep(0.0..=1.0, 0.0..=2.0, 3, 3, &|_, _| {}),
        region_sweep(0.0..=f64::NAN, 1.0..=2.0, 3, 3, &|_, _| {}),
    ];
    for r in bad {
        assert!(matches!(r, Err(Error::InvalidParameter { .. })), "{r:?}");
    }
    assert!(matches!(
        stabilizability_limit(0.5, -1.0),
        Err(Error::InvalidParameter { .. })
    ));
}

// ---------------------------------------------------------------------------------------------
// Off the tabulated range (R1–R3 of docs/verification.md).

/// Roots ω of `|D(jω)| = |D(0)|` for eq. (9) normalised, from the quadratic in x = ω² of the
/// module docs solved here by the stable formula, and the phase ψ(ω) = arctan ω − arg F(jω)
/// (left limit), so `θ = (ψ − 2πm)/ω` are the closed-form finite-frequency boundaries
/// (checked at ζ = 10⁻⁶, w = 10⁴ against 50-digit mpmath: θ = 1.5507745172553511e-4).
fn equal_gain_branches(z: f64, w: f64) -> Vec<(f64, f64)> {
    let b = 1.0 + (4.0 * z * z - 2.0) * w * w;
    let c = w * w * (w * w + 4.0 * z * z - 2.0);
    // b² − 4c without its cancellation (b² ≈ 4c ≈ 4w⁴ for a fast pair).
    let disc = 1.0 + (4.0 - 8.0 * z * z) * w * w + 16.0 * z * z * (z * z - 1.0) * w.powi(4);
    if disc < 0.0 {
        return vec![];
    }
    let q = -0.5 * (b + b.signum() * disc.sqrt());
    [q, c / q]
        .into_iter()
        .filter(|&x| x > 0.0)
        .map(|x| {
            let om = x.sqrt();
            let beta = if z == 0.0 {
                if om > w { std::f64::consts::PI } else { 0.0 }
            } else {
                (2.0 * z * w * om).atan2(w * w - om * om)
            };
            (om, om.atan() - beta)
        })
        .collect()
}

/// R1. Source: closed form — with 2ζw = 20 > 1 θ = 0 is stabilisable (Routh) and the set is
/// Lemma 2's `[0, 1 − 2ζ/w)` (interlacing); on main this point failed ("did not reach the gain
/// bound": the falling phase crossed more than 10 000 levels before ω = w).
#[test]
fn fast_lightly_damped_pair_with_2zw_above_1_is_lemma2() {
    for (z, w) in [(1e-4, 1e5), (1e-3, 3e4), (0.5, 1e5)] {
        let p = stabilizability_limit(z, w).unwrap();
        assert_eq!(p.set.len(), 1, "ζ = {z}, w = {w}");
        assert_eq!(p.set[0].lo, 0.0);
        assert!(close(p.set[0].hi, 1.0 - 2.0 * z / w, 1e-13), "{:?}", p.set);
        assert_eq!(p.mechanism, LimitMechanism::InterlacingAtZero);
        assert!(p.evaluations < 200, "{} decisions", p.evaluations);
    }
}

/// R2–R3. Source: closed form — for 2ζw < 1 every boundary of the set is a finite-frequency
/// one `θ = (ψ(ω) − 2πm)/ω` at an equal-gain root (computed here independently, above), or
/// Lemma 2's interlacing bound at the sup; and the decision count is linear in the intervals.
/// On main ζ = 0, w = 10⁴ took 16 s and ζ = 10⁻⁶, w = 10⁵ did not finish in 60 s.
#[test]
fn undamped_and_nearly_undamped_fast_pairs_follow_the_closed_form_pattern() {
    for (z, w) in [(0.0, 1e4), (1e-6, 1e4), (0.0, 2e3 + 0.5)] {
        let br = equal_gain_branches(z, w);
        assert_eq!(br.len(), 2);
        let p = stabilizability_limit(z, w).unwrap();
        // About one interval per 2π/w of θ.
        let per = w / (2.0 * std::f64::consts::PI);
        assert!(
            (p.set.len() as f64 - per).abs() <= 2.0,
            "{} intervals",
            p.set.len()
        );
        assert!(
            p.evaluations <= 40 * p.set.len(),
            "{} decisions",
            p.evaluations
        );
        for b in &p.boundaries {
            let ff = br.iter().any(|&(om, psi)| {
                let m = ((psi - b.theta * om) / (2.0 * std::f64::consts::PI)).round();
                let t = (psi - 2.0 * std::f64::consts::PI * m) / om;
                close(t, b.theta, 1e-11)
            });
            let interlacing = close(b.theta, 1.0 - 2.0 * z / w, 1e-13);
            assert!(ff || interlacing, "ζ = {z}, w = {w}: boundary {b:?}");
        }
    }
}

/// R3. Source: second algorithm — the general D-subdivision (`stabilizing_gains`) on the
/// denormalised plant (a = 2, ω_n = 2w, τ = θ/a) at the middle of sampled intervals of an
/// undamped pair's set and of the gaps between them.
#[test]
fn undamped_pair_set_matches_the_general_gain_set() {
    let (z, w, a) = (0.0, 300.0, 2.0);
    let p = stabilizability_limit(z, w).unwrap();
    let n = p.set.len();
    assert!(n > 40);
    for k in [0, 1, n / 2, n - 2] {
        let (i, j) = (p.set[k], p.set[k + 1]);
        for (theta, want) in [(0.5 * (i.lo + i.hi), true), (0.5 * (i.hi + j.lo), false)] {
            let pl = Plant::third_order(1.0, a, z, w * a, theta / a).unwrap();
            let g = stabilizing_gains(&pl).unwrap();
            assert_eq!(g.stabilizable(), want, "θ = {theta} (interval {k} of {n})");
        }
    }
}

/// The documented limit: a set with more boundaries than `MAX_THETA_BOUNDARIES` is refused at
/// once as an input error naming it (never a hang), alone or in a sweep.
#[test]
fn beyond_the_boundary_limit_is_an_input_error() {
    use delaystab::stability::region::MAX_THETA_BOUNDARIES;
    let t0 = std::time::Instant::now();
    for r in [
        stabilizability_limit(0.0, 1e6).map(|_| ()),
        stabilizability_limit(1e-9, 1e8).map(|_| ()),
        region_sweep(0.0..=0.1, 1e3..=1e6, 2, 2, &|_, _| {}).map(|_| ()),
    ] {
        match r {
            Err(e @ Error::InvalidParameter { .. }) => {
                assert!(e.to_string().contains("MAX_THETA_BOUNDARIES"), "{e}")
            }
            other => panic!("{other:?}"),
        }
    }
    assert!(t0.elapsed().as_secs_f64() < 5.0);
    assert!((1e5 / std::f64::consts::PI) < MAX_THETA_BOUNDARIES as f64);
}
