//! Regressions of the rightmost-root certification: the static loop k = 700 on the paper's
//! plant across delays from 1e-9 to 1e2, by the general delay-equation path (the simulated
//! loop's assembly) against independent values; long delays with tiny gains (a chain of
//! hundreds of roots near the axis) against Lambert W and a fixed-point form of the
//! characteristic equation; a predictor loop with state-feedback gains ≈ 10⁶ against the
//! factorisation of its characteristic function.

use delaystab::design::predictor::{PredictorController, ReferenceScaling};
use delaystab::lti::DelayEquation;
use delaystab::lti::Plant;
use delaystab::lti::ss::Realization;
use delaystab::poly::Poly;
use delaystab::sim::model::Loop;
use delaystab::sim::run::spectrum_of;
use delaystab::stability::roots::{
    RootsOptions, closed_loop_roots, rightmost_roots, rightmost_roots_available, roots_right_of,
    spectral_abscissa,
};
use num_complex::Complex64;

fn scenario(tau: f64) -> String {
    format!(
        "[plant]\ntransfer = \"0.0646/((s-1.1772)*(s^2+10.51*s+29.26))\"\ndelay = {tau:e}\n\
         [controller]\ntype = \"static\"\ngain = 700.0\n\
         [[input]]\nkind = \"reference\"\nat = 0.0\nvalue = 1.0\n\
         [simulation]\nt_end = 5.0\noutput_step = 0.01\n"
    )
}

fn den() -> Poly {
    &Poly::new(vec![-1.1772, 1.0]) * &Poly::new(vec![29.26, 10.51, 1.0])
}

/// τ → 0: the spectral abscissa of the simulated loop tends to that of the delay-free closed
/// loop, max Re of the roots of D(s) + k N(s) (polynomial roots), at rate O(τ)
/// (|dσ/dτ| ≈ 4.3 at τ = 0).
#[test]
fn static_loop_small_delay_tends_to_delay_free_roots() {
    let cl = &den() + &Poly::constant(0.0646 * 700.0);
    let a0 = cl
        .roots()
        .unwrap()
        .iter()
        .map(|z| z.re)
        .fold(f64::MIN, f64::max);
    for tau in [1e-9, 1e-8, 1e-7, 1e-6, 1e-5, 1e-4, 1e-3] {
        let lp = Loop::from_toml_str(&scenario(tau))
            .unwrap()
            .assemble()
            .unwrap();
        let r = spectrum_of(&lp, 1).unwrap();
        assert!(
            (r.spectral_abscissa - a0).abs() <= 10.0 * tau + 1e-10,
            "τ = {tau:e}: σ = {} vs delay-free {a0}",
            r.spectral_abscissa
        );
    }
}

/// The simulated loop's six rightmost roots (the general `det Δ(s)` path, as `simulate`
/// certifies them) against the scalar quasi-polynomial path of `roots` (a different
/// assembly and characteristic function), τ from 1e-3 to 1e2; and the count-1 abscissa over
/// τ from 1e-9 to 1e2.
#[test]
fn static_loop_general_path_matches_scalar_path() {
    let mut taus = vec![1e-9, 1e-7, 1e-5, 1e-4];
    taus.extend([
        1e-3, 2e-3, 5e-3, 1e-2, 2e-2, 0.1, 0.3, 1.0, 3.0, 10.0, 30.0, 100.0,
    ]);
    for &tau in &taus {
        let lp = Loop::from_toml_str(&scenario(tau)).unwrap();
        let plant = Plant::new(Poly::constant(0.0646), den(), tau).unwrap();
        let count = if tau >= 1e-3 { 6 } else { 1 };
        let opts = RootsOptions { count, nodes: None };
        let general = if count == 6 {
            lp.spectrum().unwrap()
        } else {
            spectrum_of(&lp.assemble().unwrap(), 1).unwrap()
        };
        let scalar = closed_loop_roots(&plant, 700.0, &opts).unwrap();
        assert_eq!(general.roots.len(), scalar.roots.len(), "τ = {tau:e}");
        for (g, s) in general.roots.iter().zip(&scalar.roots) {
            assert!(
                (g.s - s.s).norm() <= 1e-8 * (1.0 + s.s.norm()),
                "τ = {tau:e}: {} vs {}",
                g.s,
                s.s
            );
        }
    }
}

/// `simulate` of the static loop at τ ∈ [0.001, 0.02] runs (its spectrum is certified) and
/// reports the scalar path's abscissa.
#[test]
fn static_loop_simulates_at_small_delays() {
    for tau in [1e-3, 4e-3, 1e-2, 2e-2] {
        let run = Loop::from_toml_str(&scenario(tau)).unwrap().run().unwrap();
        let plant = Plant::new(Poly::constant(0.0646), den(), tau).unwrap();
        let s = closed_loop_roots(
            &plant,
            700.0,
            &RootsOptions {
                count: 1,
                nodes: None,
            },
        )
        .unwrap();
        assert!((run.spectrum.spectral_abscissa - s.spectral_abscissa).abs() < 1e-9);
        assert!(run.stable());
    }
}

/// Source: closed form — the PI loop kp = ki = 1 on 1/(s + 1) without delay has the
/// characteristic polynomial s(s + 1) + (s + 1) = (s + 1)²: a double root at −1, which the
/// delay-free path must return (counted twice), not refuse as "1 of 6 converged".
#[test]
fn delay_free_double_root_is_counted_twice() {
    let lp = delaystab::sim::model::Loop::from_toml_str(
        "[plant]\ntransfer = \"1/(s+1)\"\ndelay = 0.0\n[controller]\ntype = \"pid\"\n\
         [controller.pid]\nkp = 1.0\nki = 1.0\n[[input]]\nkind = \"reference\"\nat = 0.0\n\
         value = 1.0\n[simulation]\nt_end = 10.0\n",
    )
    .unwrap();
    let r = lp.spectrum().unwrap();
    let total: usize = r.roots.iter().map(|c| c.multiplicity).sum();
    assert_eq!(total, 2);
    assert!(
        (r.spectral_abscissa + 1.0).abs() < 1e-6,
        "{}",
        r.spectral_abscissa
    );
}

/// The real parts of the roots of `s + a + c e^(−τs)` (c > 0) on the Lambert W branches
/// `|m| ≤ branches`, largest first: `τ(s + a) = W_m(−cτ e^(aτ))`, with `W_m` solved in log
/// form, `w + log w = log(cτ) + aτ + jπ(2m + 1)` (Corless et al., "On the Lambert W function",
/// Adv. Comput. Math. 5 (1996), eq. 4.7), by Newton from `L − log L` (no overflow at
/// `aτ ≈ 380`); each root is checked in the original equation.
fn first_order_lambert(a: f64, c: f64, tau: f64, branches: i64) -> Vec<f64> {
    let mut re: Vec<f64> = (-branches..=branches)
        .map(|m| {
            let l = Complex64::new(
                (c * tau).ln() + a * tau,
                std::f64::consts::PI * (2 * m + 1) as f64,
            );
            let mut w = l - l.ln();
            for _ in 0..50 {
                w -= (w + w.ln() - l) / (1.0 + 1.0 / w);
            }
            let s = w / tau - a;
            let r = s + a + c * (a * tau - w).exp();
            assert!(
                r.norm() <= 1e-9 * (s + a).norm(),
                "branch {m}: residual {r}"
            );
            s.re
        })
        .collect();
    re.sort_by(|x, y| y.total_cmp(x));
    re
}

/// The real parts of the roots of `D(s) + kα e^(−τs)` near the chain `|D(s)| = kα e^(−τ Re s)`,
/// by the fixed point `s = −(log(−D(s)/(kα)) + 2πjm)/τ` for `|m| ≤ branches` (a contraction
/// when `τ |D′/D| < 1`, as for τ ≈ 320 away from the poles of the plant); each checked in the
/// original equation. Largest first.
fn chain_fixed_points(den: &[f64], ka: f64, tau: f64, branches: i64) -> Vec<f64> {
    let d = |s: Complex64| {
        den.iter()
            .rev()
            .fold(Complex64::new(0.0, 0.0), |acc, c| acc * s + c)
    };
    let mut re: Vec<f64> = (-branches..=branches)
        .map(|m| {
            let twopi = Complex64::new(0.0, 2.0 * std::f64::consts::PI * m as f64);
            let mut s = -twopi / tau;
            for _ in 0..200 {
                s = -((-d(s) / ka).ln() + twopi) / tau;
            }
            let r = d(s) + ka * (-s * tau).exp();
            assert!(r.norm() <= 1e-9 * d(s).norm(), "branch {m}: residual {r}");
            s.re
        })
        .collect();
    re.sort_by(|x, y| y.total_cmp(x));
    re
}

/// Source: Lambert W — 10.41/(s + 0.2009)e^(−1884s), k = 3.3·10⁻⁷ (any_delay seed 112):
/// the loop's roots are `s = −a + W_m(−kατ e^(aτ))/τ`, hundreds of them near Re s ≈ −0.0058
/// (the unresolved end of the discretised chain lies right of its resolved start, and used to
/// crowd the rightmost roots out: "330 roots right of Re s = −0.0064, 2 found"). The
/// abscissa is W's on the branches m = 0, −1; the general path's argument principle counts
/// the pair right of a line just left of it, none right of a line just right of it.
#[test]
fn long_delay_tiny_gain_first_order_abscissa_is_lambert_w() {
    let (alpha, a, tau, k) = (10.41, 0.2009, 1884.0, 3.3063443554380567e-7);
    let plant = Plant::new(Poly::constant(alpha), Poly::new(vec![a, 1.0]), tau).unwrap();
    let re = first_order_lambert(a, k * alpha, tau, 400);
    let t = std::time::Instant::now();
    let sa = spectral_abscissa(&plant, k).unwrap();
    assert!(t.elapsed().as_secs_f64() < 10.0, "{:?}", t.elapsed());
    assert!(
        (sa - re[0]).abs() <= 1e-12,
        "abscissa {sa}, Lambert W {}",
        re[0]
    );
    // The pair (m = 0, −1), then the next pair 1.5e-7 further left.
    assert_eq!(re[0], re[1]);
    let gap = re[0] - re[2];
    assert!(gap > 1e-8, "{gap}");
    let eq = DelayEquation::static_feedback(&plant, k).unwrap();
    assert_eq!(roots_right_of(&eq, re[0] + 0.3 * gap), Some(0));
    assert_eq!(roots_right_of(&eq, re[0] - 0.3 * gap), Some(2));
}

/// Source: the fixed-point form of the characteristic equation (above) — 0.6701/(s² + 1.947s
/// + 2.531)e^(−320.9s), k = 8.95·10⁻⁶ (any_delay seed 112): "300 roots right of
/// Re s = −0.044, 2 found" before; the abscissa is the chain's largest real part.
#[test]
fn long_delay_tiny_gain_second_order_abscissa_is_chain_maximum() {
    let (alpha, tau, k) = (0.6701, 320.9, 8.948669360187012e-6);
    let den = [2.531281, 1.947384, 1.0];
    let plant = Plant::new(Poly::constant(alpha), Poly::new(den.to_vec()), tau).unwrap();
    let re = chain_fixed_points(&den, k * alpha, tau, 600);
    let sa = spectral_abscissa(&plant, k).unwrap();
    assert!(
        (sa - re[0]).abs() <= 1e-12,
        "abscissa {sa}, chain {}",
        re[0]
    );
}

/// Source: factorisation — with the model equal to the plant (τ̂ = τ), the predictor loop's
/// characteristic function is `χ(s) = p_c(s) (D(s) + k N(s) e^(−τs))` (the error dynamics
/// (15) cancel), so its roots are the placed poles and the static loop's roots, computed here
/// by the scalar quasi-polynomial path (its own characteristic function and Cauchy bound).
/// Model 5.233(s+0.1755)(s+0.6908)(s+0.7114)/((s+0.7067)(s+0.2243)(s−0.2901)(s+2.576))
/// e^(−0.4708s), observable realisation, poles −5.73 ± 5.05j, −6.24, −1.15, k = 0.584807
/// (predictor seed 104): the state feedback's gains ≈ 7·10⁵ made the modulus bound 7·10⁶ and
/// the contour unresolvable ("argument-principle contour at Re s = −2.374 did not resolve").
#[test]
fn predictor_loop_with_large_gains_is_certified() {
    let num = vec![0.45132983700948, 3.8594485442599997, 8.2561041, 5.233];
    let den = vec![
        -0.11845624248225602,
        -0.33338963322100007,
        1.5393881100000002,
        3.2169,
        1.0,
    ];
    let (tau, k) = (0.4708, 0.584807);
    let model = Plant::new(Poly::new(num), Poly::new(den), tau).unwrap();
    let poles = [
        Complex64::new(-5.73, 5.053385004133368),
        Complex64::new(-5.73, -5.053385004133368),
        Complex64::new(-6.24, 0.0),
        Complex64::new(-1.15, 0.0),
    ];
    let pc = PredictorController::design(
        &model,
        Realization::Observable,
        k,
        &poles,
        ReferenceScaling::None,
    )
    .unwrap();
    let eq = pc.closed_loop(&pc.ss, tau).unwrap();
    let opts = RootsOptions {
        count: 6,
        nodes: None,
    };
    let scalar = closed_loop_roots(&model, k, &opts).unwrap();
    let mut want: Vec<Complex64> = scalar.roots.iter().map(|r| r.s).collect();
    want.extend(poles);
    want.sort_by(|a, b| b.re.total_cmp(&a.re).then(b.im.total_cmp(&a.im)));
    let t = std::time::Instant::now();
    for r in [
        rightmost_roots(&eq, &opts).unwrap(),
        rightmost_roots_available(&eq, &opts).unwrap(),
    ] {
        assert_eq!(r.roots.len(), 6);
        for (g, w) in r.roots.iter().zip(&want) {
            // The placed pole −1.15 is realised to ≈ 5·10⁻⁶ by gains of 7·10⁵.
            assert!(
                (g.s - w).norm() <= 1e-5 * (1.0 + w.norm()),
                "{} vs {w}",
                g.s
            );
        }
    }
    assert!(t.elapsed().as_secs_f64() < 10.0, "{:?}", t.elapsed());
    let rhp = want.iter().filter(|z| z.re > 0.0).count();
    assert_eq!(roots_right_of(&eq, 0.0), Some(rhp));
}

/// A nearly uncontrollable model (double pole at 0.111, a zero at 0.1212 beside the pole
/// at 0.1198) in the observable realisation: the state feedback's gains are ≈ 3·10⁷ and `A0`'s
/// entries ≈ 4·10⁸. Oracle: with model = plant, χ = p_c(s)·(D(s) + kN(s)e^(−τs)), so the
/// rightmost roots are the placed poles and the scalar path's roots of `D + kNe^(−τs)`
/// (Newton on the quasi-polynomial, a different function). The placed poles are eigenvalues
/// of `A − BF` with entries ≈ 4·10⁸, moved by their rounding (1e-16 relative, ~4e-8
/// absolute) through an eigenvalue condition of ≈ 10⁶: the tolerance is 0.05 on them.
#[test]
fn predictor_loop_of_nearly_uncontrollable_model_is_certified() {
    let num = vec![1.040626598448, -6.803867486, -13.958309000000002, -6.155];
    let den = vec![
        -0.0015454304226000001,
        0.0392696244,
        -0.318948,
        0.7051999999999999,
        1.0,
    ];
    let (tau, k) = (0.1737, 0.01599);
    let model = Plant::new(Poly::new(num), Poly::new(den), tau).unwrap();
    let poles = [
        Complex64::new(-0.6956, 1.746579697580388),
        Complex64::new(-0.6956, -1.746579697580388),
        Complex64::new(-2.272, 2.7277309251463935),
        Complex64::new(-2.272, -2.7277309251463935),
    ];
    let pc = PredictorController::design(
        &model,
        Realization::Observable,
        k,
        &poles,
        ReferenceScaling::None,
    )
    .unwrap();
    let eq = pc.closed_loop(&pc.ss, tau).unwrap();
    let opts = RootsOptions {
        count: 6,
        nodes: None,
    };
    let scalar = closed_loop_roots(&model, k, &opts).unwrap();
    let r = rightmost_roots(&eq, &opts).unwrap();
    // Right of Re s = −1.5: the scalar path's 0.5187, 0.1212, −0.2258, −1.0479 and the placed
    // pair −0.6956 ± 1.7466j.
    assert_eq!(r.roots.len(), 6);
    for w in scalar.roots.iter().map(|c| c.s).filter(|z| z.re > -1.5) {
        assert!(
            r.roots
                .iter()
                .any(|g| (g.s - w).norm() <= 1e-6 * (1.0 + w.norm())),
            "scalar root {w} missing from {:?}",
            r.roots
        );
    }
    for w in &poles[..2] {
        assert!(
            r.roots.iter().any(|g| (g.s - w).norm() <= 0.05),
            "placed pole {w} missing from {:?}",
            r.roots
        );
    }
    let rhp = scalar.roots.iter().filter(|z| z.s.re > 0.0).count();
    assert_eq!(rhp, 2);
    assert_eq!(roots_right_of(&eq, 0.0), Some(rhp));
    assert_eq!(roots_right_of(&eq, -1.5), Some(6));
}
