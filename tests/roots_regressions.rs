//! Regressions of the rightmost-root certification: the static loop k = 700 on the paper's
//! plant across delays from 1e-9 to 1e2, by the general delay-equation path (the simulated
//! loop's assembly) against independent values.

use delaystab::lti::Plant;
use delaystab::poly::Poly;
use delaystab::sim::model::Loop;
use delaystab::sim::run::spectrum_of;
use delaystab::stability::roots::{RootsOptions, closed_loop_roots};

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
