//! Regressions of the exact gain set and the paper's conditions at small delays, each against
//! an independent value: Routh–Hurwitz on `D + kN` (τ → 0), the crossing equation solved by
//! plain bisection in the test, the spectral abscissa at sampled gains, Lemma 1's closed form.

use delaystab::lti::Plant;
use delaystab::poly::Poly;
use delaystab::stability::gains::{GainSet, stabilizing_gains};
use delaystab::stability::paper::{PaperCondition, first_order_interval};
use delaystab::stability::roots::spectral_abscissa;
use num_complex::Complex64;

/// Plain bisection, independent of the library's root finder.
fn bisect(f: impl Fn(f64) -> f64, lo: f64, hi: f64) -> f64 {
    let (mut a, mut b) = (lo, hi);
    let fa = f(a);
    assert!(fa * f(b) <= 0.0, "no sign change on [{lo}, {hi}]");
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if m <= a || m >= b {
            break;
        }
        if (f(m) > 0.0) == (fa > 0.0) {
            a = m;
        } else {
            b = m;
        }
    }
    0.5 * (a + b)
}

/// Horner evaluation of a descending coefficient list at complex `s`.
fn eval(c: &[f64], s: Complex64) -> Complex64 {
    c.iter()
        .fold(Complex64::new(0.0, 0.0), |acc, &x| acc * s + x)
}

/// Routh–Hurwitz: all roots of the descending polynomial `c` (leading > 0) in Re s < 0, by
/// the first column of the Routh array (a zero entry counts as not Hurwitz: a boundary).
fn hurwitz(c: &[f64]) -> bool {
    let n = c.len() - 1;
    if c[0] <= 0.0 {
        return false;
    }
    let mut r0: Vec<f64> = c.iter().step_by(2).copied().collect();
    let mut r1: Vec<f64> = c.iter().skip(1).step_by(2).copied().collect();
    for _ in 0..n {
        if r1.is_empty() || r1[0] <= 0.0 {
            return r1.is_empty() && r0.len() == 1 && r0[0] > 0.0;
        }
        let mut next = Vec::new();
        for j in 0..r0.len().saturating_sub(1) {
            let b = r1.get(j + 1).copied().unwrap_or(0.0);
            next.push((r1[0] * r0[j + 1] - r0[0] * b) / r1[0]);
        }
        while next.last() == Some(&0.0) && next.len() > 1 {
            next.pop();
        }
        r0 = std::mem::replace(&mut r1, next);
        if r1.is_empty() {
            return r0.len() == 1 && r0[0] > 0.0;
        }
    }
    true
}

/// `D + kN` (descending coefficients).
fn closed_loop(num: &[f64], den: &[f64], k: f64) -> Vec<f64> {
    let mut c = den.to_vec();
    let off = den.len() - num.len();
    for (i, &x) in num.iter().enumerate() {
        c[off + i] += k * x;
    }
    c
}

/// The delay-free stabilising intervals of `D + kN` from Routh–Hurwitz on a gain grid
/// (±`kref`·10^(−4..8), 40 000 points a side, and 0), each sign change refined by bisection.
/// Ends at the grid limit are reported as `None` (unbounded).
fn routh_set(num: &[f64], den: &[f64], kref: f64) -> Vec<(Option<f64>, Option<f64>)> {
    let m = 40_000;
    let mut ks: Vec<f64> = (0..=m)
        .map(|i| kref * 10f64.powf(-4.0 + 12.0 * i as f64 / m as f64))
        .collect();
    let neg: Vec<f64> = ks.iter().rev().map(|k| -k).collect();
    ks = neg.into_iter().chain([0.0]).chain(ks).collect();
    let st = |k: f64| hurwitz(&closed_loop(num, den, k));
    let mut out = Vec::new();
    let mut lo: Option<Option<f64>> = if st(ks[0]) { Some(None) } else { None };
    for w in ks.windows(2) {
        let (a, b) = (w[0], w[1]);
        let (sa, sb) = (st(a), st(b));
        if sa == sb {
            continue;
        }
        let e = bisect(|k| if st(k) { 1.0 } else { -1.0 }, a, b);
        if sb {
            lo = Some(Some(e));
        } else {
            out.push((lo.take().unwrap(), Some(e)));
        }
    }
    if let Some(l) = lo {
        out.push((l, None));
    }
    out
}

fn plant(num: &[f64], den: &[f64], tau: f64) -> Plant {
    Plant::new(Poly::from_descending(num), Poly::from_descending(den), tau).unwrap()
}

/// The CSTR's denominator (s − 1.1772)(s² + 10.51s + 29.26), descending.
fn cstr_den() -> Vec<f64> {
    let (a, b, c) = (1.1772, 10.51, 29.26);
    vec![1.0, b - a, c - a * b, -a * c]
}

/// The upper end of the CSTR's set at delay τ, from the crossing equation solved in the test:
/// `Im(D(jω)e^(jωτ)) = 0` for ω near 4.1, then `k = −Re(D(jω)e^(jωτ))/α`.
fn cstr_upper(tau: f64) -> f64 {
    let den = cstr_den();
    let g = |w: f64| eval(&den, Complex64::new(0.0, w)) * Complex64::new(0.0, w * tau).exp();
    let w = bisect(|w| g(w).im, 3.5, 4.5);
    -g(w).re / 0.0646
}

/// Source: Routh–Hurwitz on `s³ + (b − a)s² + (c − ab)s − ac + αk` (Hurwitz iff
/// `αk > ac` and `(b − a)(c − ab) > αk − ac`): 533.2024 < k < 2972.9679 at τ = 0; the
/// upper end at τ > 0 from the crossing equation ([`cstr_upper`]; 2945.50 at τ = 10⁻³).
/// The set was reported empty (and confirmed) at τ ≤ 10⁻⁴: far crossings with |k| ~ 1/τ³
/// made the gain grouping merge 533 and 2970.
#[test]
fn cstr_set_at_small_delays() {
    let den = cstr_den();
    let lo0 = -den[3] / 0.0646;
    let hi0 = (den[1] * den[2] - den[3]) / 0.0646;
    assert!((lo0 - 533.2024).abs() < 1e-4 && (hi0 - 2972.9679).abs() < 1e-4);
    assert!((cstr_upper(1e-3) - 2945.50).abs() < 0.01);
    for tau in [1e-3, 1e-4, 1e-6, 1e-9] {
        let s = stabilizing_gains(&plant(&[0.0646], &den, tau)).unwrap();
        assert_eq!(s.intervals.len(), 1, "τ = {tau}: {:?}", s.intervals);
        let iv = s.intervals[0];
        let hi = cstr_upper(tau);
        assert!((iv.lo.unwrap() - lo0).abs() < 1e-9 * lo0, "τ = {tau}");
        assert!(
            (iv.hi.unwrap() - hi).abs() < 1e-9 * hi,
            "τ = {tau}: {:?} vs {hi}",
            iv.hi
        );
        assert!(s.confirmed && s.contains(700.0), "τ = {tau}");
        // The confirmation rests on checks in the range that matters.
        assert!(
            s.confirmations
                .iter()
                .any(|c| c.predicted_stable && c.k > lo0 && c.k < hi)
        );
        assert!(
            s.confirmations
                .iter()
                .any(|c| !c.predicted_stable && c.k.abs() < 1e4)
        );
    }
}

/// Source: Routh–Hurwitz on `(s − 0.2)(s² + 0.6s + 4) + 4k = s³ + 0.4s² + 3.88s − 0.8 + 4k`:
/// 0.2 < k < (0.4·3.88 + 0.8)/4 = 0.588 at τ = 0; at τ = 10⁻⁴ the spectral abscissa decides
/// just inside and outside the reported ends.
#[test]
fn second_third_order_plant_at_small_delay() {
    let p = plant(&[4.0], &[1.0, 0.4, 3.88, -0.8], 1e-4);
    let s = stabilizing_gains(&p).unwrap();
    assert_eq!(s.intervals.len(), 1);
    let (lo, hi) = (s.intervals[0].lo.unwrap(), s.intervals[0].hi.unwrap());
    assert!((lo - 0.2).abs() < 1e-9 && hi < 0.588 && hi > 0.588 * (1.0 - 1e-3));
    assert!(spectral_abscissa(&p, lo + 1e-3).unwrap() < 0.0);
    assert!(spectral_abscissa(&p, hi - 1e-3).unwrap() < 0.0);
    assert!(spectral_abscissa(&p, lo - 1e-3).unwrap() > 0.0);
    assert!(spectral_abscissa(&p, hi + 1e-3).unwrap() > 0.0);
}

/// Lemma 1's `ω`: `ωτ = atan(ω/a)` by the fixed point `ω ← atan(ω/a)/τ` from `π/(2τ)` (a
/// contraction there for `aτ < 1/2`: `|g′| = a/((a² + ω²)τ) < 1`).
fn lemma1_omega(a: f64, tau: f64) -> f64 {
    let mut w = std::f64::consts::FRAC_PI_2 / tau;
    for _ in 0..200 {
        w = (w / a).atan() / tau;
    }
    w
}

/// Source: Lemma 1 / Silva–Bhattacharyya closed form for `2/(3s − 1) = (2/3)/(s − 1/3)`:
/// `a/α = 0.5 < k < √(a² + ω²)/α`, `ωτ = atan(ω/a)` ([`lemma1_omega`]). The phase scan
/// failed ("no phase crossing below ω = …") for every τ ≤ 10⁻⁵.
#[test]
fn lemma1_at_small_delays() {
    let (alpha, a) = (2.0 / 3.0, 1.0 / 3.0);
    for tau in [1e-2, 1e-5, 1e-7, 1e-9, 1e-12] {
        let w = lemma1_omega(a, tau);
        let k2 = (a * a + w * w).sqrt() / alpha;
        let i = first_order_interval(alpha, a, tau).unwrap().unwrap();
        assert!(
            (i.k1 - 0.5).abs() < 1e-15 && (i.k2 - k2).abs() < 1e-12 * k2,
            "τ = {tau}"
        );
        let p = plant(&[2.0], &[3.0, -1.0], tau);
        let c = PaperCondition::of(&p).unwrap();
        let [lo, hi] = c.gain_interval.unwrap();
        assert!((lo - 0.5).abs() < 1e-12 && (hi - k2).abs() < 1e-12 * k2);
        if tau >= 1e-9 {
            let s = stabilizing_gains(&p).unwrap();
            assert_eq!(s.intervals.len(), 1);
            let e = s.intervals[0];
            assert!((e.lo.unwrap() - 0.5).abs() < 1e-9 && (e.hi.unwrap() - k2).abs() < 1e-8 * k2);
        }
    }
}

/// Corollary 1's phase `atan(ω/a) − ωτ − β(ω)` written in the test (β = arg(ω_n² − ω² +
/// 2jζω_nω)) and its first positive root by a fine scan and bisection.
fn corollary1_k2(alpha: f64, a: f64, zeta: f64, wn: f64, tau: f64) -> f64 {
    let phi = |w: f64| (w / a).atan() - w * tau - (2.0 * zeta * wn * w).atan2(wn * wn - w * w);
    let n = 200_000;
    let h = wn / n as f64;
    let i = (1..=n).find(|&i| phi(i as f64 * h) < 0.0).unwrap();
    let w = bisect(phi, (i - 1) as f64 * h + 1e-300, i as f64 * h);
    let s = Complex64::new(0.0, w);
    ((s - a) * (s * s + 2.0 * zeta * wn * s + wn * wn)).norm() / alpha
}

/// Source: Corollary 1 with the α scaling for `4/((s − 0.5)(s² + 0.4s + 4))`, τ = 0.2:
/// `k₁ = |D(0)|/α = 0.5`, `k₂ = |D(jω_c2)|/α ≈ 0.444` ([`corollary1_k2`]) ≤ k₁: the interval is
/// empty, and must not be reported (nor serialised) as `0.444 < k < 0.5`. The exact set is
/// empty too (`s²` coefficient of `D + 4k` is −0.1 < 0, τ = 0 already unstabilisable).
#[test]
fn empty_corollary1_interval_is_empty() {
    let p = plant(&[4.0], &[1.0, -0.1, 3.8, -2.0], 0.2);
    let c = PaperCondition::of(&p).unwrap();
    let k2 = corollary1_k2(4.0, 0.5, 0.1, 2.0, 0.2);
    assert!(k2 < 0.5 && (k2 - 0.444).abs() < 1e-3);
    assert!(c.interval_empty && c.gain_interval.is_none());
    assert!((c.k1.unwrap() - 0.5).abs() < 1e-12 && (c.k2.unwrap() - k2).abs() < 1e-9);
    let j = serde_json::to_value(&c).unwrap();
    assert!(j["gain_interval"].is_null() && j["interval_empty"] == true);
    assert!((j["k2"].as_f64().unwrap() - k2).abs() < 1e-9);
    let s = stabilizing_gains(&p).unwrap();
    assert!(!s.stabilizable());
    let ag = delaystab::stability::gains::compare(&c, &s);
    assert_eq!(ag.interval_agrees, Some(true));
}

/// Source: Corollary 1's first root by a scan and bisection in the test ([`corollary1_k2`])
/// at small delays, where the root approaches the delay-free crossing.
#[test]
fn corollary1_at_small_delays() {
    let wn = 29.26f64.sqrt();
    let zeta = 10.51 / (2.0 * wn);
    for tau in [0.25, 1e-4, 1e-9] {
        let c = PaperCondition::of(&Plant::third_order(0.0646, 1.1772, zeta, wn, tau).unwrap())
            .unwrap();
        let k2 = corollary1_k2(0.0646, 1.1772, zeta, wn, tau);
        let [lo, hi] = c.gain_interval.unwrap();
        assert!(
            (lo - 533.2024).abs() < 1e-4 && (hi - k2).abs() < 1e-8 * k2,
            "τ = {tau}"
        );
    }
}

/// Small deterministic generator (SplitMix64).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

/// Descending coefficients of `Π(s − r)` over real roots and conjugate pairs `σ ± jb`.
fn from_roots(real: &[f64], pairs: &[(f64, f64)]) -> Vec<f64> {
    let mut c = vec![1.0];
    let mul = |c: &[f64], f: &[f64]| {
        let mut out = vec![0.0; c.len() + f.len() - 1];
        for (i, x) in c.iter().enumerate() {
            for (j, y) in f.iter().enumerate() {
                out[i + j] += x * y;
            }
        }
        out
    };
    for &r in real {
        c = mul(&c, &[1.0, -r]);
    }
    for &(s, b) in pairs {
        c = mul(&c, &[1.0, -2.0 * s, s * s + b * b]);
    }
    c
}

/// Source: Routh–Hurwitz on `D + kN` ([`routh_set`]) and the spectral abscissa. Seeded sweep
/// over plants of orders 1–5 (one unstable pole, stable real poles and pairs, constant or
/// first-degree numerator; every other case also unstable pairs, right-half-plane zeros and
/// pole magnitudes over two decades) and delays 10⁻⁹…10⁻²: at τ = 0 the exact set's ends equal the
/// Routh–Hurwitz ends; at τ > 0 each finite end moves by at most `O(τ)` and an unbounded
/// delay-free end becomes a large finite one; the spectral abscissa is negative at the
/// midpoint of every reported interval; every set is confirmed.
#[test]
fn small_delay_sweep_against_routh_hurwitz() {
    let mut rng = Rng(0x5eed_0017);
    let mut compared = 0;
    for case in 0..60 {
        let order = 1 + case % 5;
        // Every other case: wider pole magnitudes, an unstable pair, a right-half-plane zero.
        let wide = case % 2 == 1;
        let a = rng.range(0.1, 2.0);
        let mut pairs = Vec::new();
        let mut real = vec![a * if wide { 20f64.powf(rng.next()) } else { 1.0 }];
        if wide && order >= 3 && rng.next() < 0.3 {
            pairs.push((rng.range(0.05, 0.5), rng.range(0.5, 3.0)));
        }
        while real.len() + 2 * pairs.len() < order {
            if order - real.len() - 2 * pairs.len() >= 2 && rng.next() < 0.5 {
                pairs.push((-rng.range(0.3, 5.0), rng.range(0.2, 6.0)));
            } else {
                real.push(-rng.range(0.5, 10.0) * if wide { 10f64.powf(rng.next()) } else { 1.0 });
            }
        }
        let den = from_roots(&real, &pairs);
        let gain = rng.range(0.2, 5.0);
        let num: Vec<f64> = if order >= 2 && rng.next() < 0.4 {
            vec![
                gain,
                gain * rng.range(0.3, 4.0) * if wide && rng.next() < 0.3 { -0.2 } else { 1.0 },
            ] // a real zero (left half-plane, or right when wide)
        } else {
            vec![gain]
        };
        let kref =
            den.iter().map(|c| c.abs()).sum::<f64>() / num.iter().map(|c| c.abs()).sum::<f64>();
        let rs = routh_set(&num, &den, kref);
        let ex0 = stabilizing_gains(&plant(&num, &den, 0.0)).unwrap();
        let tag = format!("case {case}: num {num:?}, den {den:?}");
        assert_eq!(
            ex0.intervals.len(),
            rs.len(),
            "{tag} τ = 0: {:?} vs {rs:?}",
            ex0.intervals
        );
        for (e, r) in ex0.intervals.iter().zip(&rs) {
            for (x, y) in [(e.lo, r.0), (e.hi, r.1)] {
                match (x, y) {
                    (Some(x), Some(y)) => {
                        assert!((x - y).abs() <= 1e-8 * kref.max(y.abs()), "{tag}")
                    }
                    (None, None) => {}
                    // The grid stops at kref·10⁸: a finite exact end beyond it is fine.
                    (Some(x), None) => assert!(x.abs() > 1e7 * kref, "{tag}"),
                    _ => panic!("{tag}: {x:?} vs {y:?}"),
                }
            }
        }
        for tau in [1e-9, 1e-6, 1e-4, 1e-2] {
            let p = plant(&num, &den, tau);
            let s: GainSet = stabilizing_gains(&p).unwrap();
            assert!(s.confirmed, "{tag} τ = {tau}");
            for iv in &s.intervals {
                let (Some(l), Some(h)) = (iv.lo, iv.hi) else {
                    panic!("{tag} τ = {tau}: unbounded interval {iv:?}");
                };
                assert!(
                    spectral_abscissa(&p, 0.5 * (l + h)).unwrap() < 0.0,
                    "{tag} τ = {tau}"
                );
            }
            if tau > 1e-6 {
                continue;
            }
            // Small τ: same number of intervals, ends close to the delay-free ones.
            assert_eq!(
                s.intervals.len(),
                rs.len(),
                "{tag} τ = {tau}: {:?} vs {rs:?}",
                s.intervals
            );
            let big = rs
                .iter()
                .flat_map(|r| [r.0, r.1])
                .flatten()
                .fold(kref, |m, x| m.max(x.abs()));
            for (e, r) in s.intervals.iter().zip(&rs) {
                for (x, y) in [(e.lo, r.0), (e.hi, r.1)] {
                    let x = x.unwrap();
                    match y {
                        Some(y) => assert!(
                            (x - y).abs() <= 1e-3 * y.abs().max(kref),
                            "{tag} τ = {tau}: {x} vs {y}"
                        ),
                        None => assert!(x.abs() > 10.0 * big, "{tag} τ = {tau}: {x}"),
                    }
                }
                compared += 1;
            }
        }
    }
    assert!(compared >= 20, "only {compared} intervals compared");
}

/// Source: closed forms for 1/(s + 1)ⁿ entered as coefficients (the computed poles of a
/// repeated root are ~ε^(1/n) off): n = 3, τ = 0: (−1, 8), the pair at ω = √3; n = 4,
/// τ = 0.3: the upper end (1 + ω²)² with 4·atan ω + 0.3ω = π (bisection), lower end −1.
#[test]
fn repeated_poles_as_coefficients_give_exact_ends() {
    let cubed = Plant::new(
        Poly::constant(1.0),
        Poly::new(vec![1.0, 3.0, 3.0, 1.0]),
        0.0,
    )
    .unwrap();
    let s = stabilizing_gains(&cubed).unwrap();
    assert_eq!(s.intervals.len(), 1);
    let hi = s.intervals[0].hi.unwrap();
    assert!((hi - 8.0).abs() <= 1e-12 * 8.0, "{hi}");
    let w = s.crossings.iter().find(|c| c.omega > 0.0).unwrap().omega;
    assert!((w - 3f64.sqrt()).abs() <= 1e-12, "{w}");

    let tau = 0.3;
    let (mut a, mut b) = (0.0f64, 2.0f64);
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if 4.0 * m.atan() + tau * m < std::f64::consts::PI {
            a = m
        } else {
            b = m
        }
    }
    let want = (1.0 + a * a).powi(2);
    let fourth = Plant::new(
        Poly::constant(1.0),
        Poly::new(vec![1.0, 4.0, 6.0, 4.0, 1.0]),
        tau,
    )
    .unwrap();
    let s = stabilizing_gains(&fourth).unwrap();
    let i = s.intervals[0];
    assert!((i.lo.unwrap() + 1.0).abs() <= 1e-12, "{i:?}");
    assert!(
        (i.hi.unwrap() - want).abs() <= 1e-11 * want,
        "{i:?} vs {want}"
    );
}
