//! Any controller in the frequency toolkit: the loop transfer `C·G·e^(−τs)` of a PID or a
//! rational `C` (`design::feedback`) through the static loop's certified kernels, against
//! closed forms and the harness's argument-principle count of the PID quasi-polynomial
//! (`differential/oracle.rs`), which is built there from the gains, not from the library.

#[allow(dead_code)]
#[path = "differential/oracle.rs"]
mod oracle;

use delaystab::design::feedback::Feedback;
use delaystab::design::pid::Pid;
use delaystab::freq::margins::margins;
use delaystab::lti::Plant;
use delaystab::lti::parse::parse_controller;
use delaystab::num::rng::SplitMix64;
use delaystab::poly::Poly;
use delaystab::stability::roots::{RootsOptions, closed_loop_roots};
use oracle::{Verdict, pid_quasi_poly, rhp_count_qp};
use std::f64::consts::PI;

/// Source: closed form. PI with `ki = kp` on `1/(s + 1)e^(−τs)`: `C·G = kp/s` (the zero at −1
/// sits on the plant's pole, which stays a closed-loop root), so the loop is the integrator
/// `kp/s·e^(−τs)`: crossover ω = kp, phase margin 90° − kpτ (rad → deg), delay margin
/// π/(2kp) − τ, gain factors (0, π/(2kpτ)).
#[test]
fn pi_cancelling_the_pole_is_the_integrator_loop() {
    let (kp, tau) = (0.8, 0.5);
    let g = Plant::new(Poly::constant(1.0), Poly::new(vec![1.0, 1.0]), tau).unwrap();
    let lt = Feedback::Pid(Pid::new(kp, kp, 0.0).unwrap())
        .loop_transfer(&g)
        .unwrap();
    let m = margins(&lt.plant, lt.gain).unwrap();
    assert!(m.stable);
    let pm = &m.phase_margins[0];
    assert!((pm.omega - kp).abs() < 1e-9, "{}", pm.omega);
    assert!((pm.degrees - (90.0 - (kp * tau).to_degrees())).abs() < 1e-7);
    let dm = m.delay_margin.unwrap().delay.unwrap();
    assert!((dm - (PI / (2.0 * kp) - tau)).abs() < 1e-9, "{dm}");
    let gm = m.gain_margin.unwrap();
    assert!(gm.lower_factor.is_none_or(|l| l <= 1e-12));
    let hi = gm.upper_factor.unwrap();
    assert!((hi - PI / (2.0 * kp * tau)).abs() < 1e-8 * hi, "{hi}");
    // The cancelled mode s = −1 is a closed-loop root.
    let r = closed_loop_roots(&lt.plant, 1.0, &RootsOptions::default()).unwrap();
    assert!(
        r.roots.iter().any(|z| (z.s + 1.0).norm() < 1e-8),
        "{:?}",
        r.roots
    );
}

/// Source: the argument-principle count of `s(1 + T_f s)D + [kp s(1 + T_f s) + ki(1 + T_f s) +
/// kd s²]N e^(−τs)` (harness oracle) against `margins().stable` and the RHP roots of the loop,
/// for 60 seeded PID / PI / filtered PID loops on random second- and third-order plants.
#[test]
fn pid_loops_agree_with_the_quasi_polynomial_count() {
    let mut r = SplitMix64::new(2026);
    let mut decided = 0;
    let mut stable = 0;
    for _ in 0..60 {
        let u = |r: &mut SplitMix64, lo: f64, hi: f64| lo + (hi - lo) * r.next_f64();
        let den = if r.next_f64() < 0.5 {
            vec![u(&mut r, -1.0, 2.0), u(&mut r, -0.5, 2.0), 1.0]
        } else {
            vec![
                u(&mut r, -1.0, 2.0),
                u(&mut r, 0.0, 3.0),
                u(&mut r, 0.5, 3.0),
                1.0,
            ]
        };
        let num = vec![u(&mut r, 0.5, 3.0)];
        let tau = u(&mut r, 0.01, 0.5);
        let kp = u(&mut r, 0.2, 4.0);
        let ki = if r.next_f64() < 0.8 {
            u(&mut r, -0.2, 2.0)
        } else {
            0.0
        };
        let kd = if r.next_f64() < 0.6 {
            u(&mut r, 0.0, 1.0)
        } else {
            0.0
        };
        let n = (r.next_f64() < 0.5).then(|| u(&mut r, 3.0, 20.0));
        let mut pid = Pid::new(kp, ki, kd).unwrap();
        if let Some(n) = n {
            pid = pid.with_filter(n).unwrap();
        }
        let g = Plant::new(Poly::new(num.clone()), Poly::new(den.clone()), tau).unwrap();
        let Ok(lt) = Feedback::Pid(pid.clone()).loop_transfer(&g) else {
            // An ideal derivative on relative degree 1 is refused (neutral): not generated here.
            panic!("refused {pid:?} on {den:?}");
        };
        let tf = pid.filter_time().unwrap_or(0.0);
        let (p, q) = pid_quasi_poly(&den, &num, kp, ki, kd, tf);
        let want = match rhp_count_qp(&p, &q, tau) {
            Verdict::Undecided => continue,
            Verdict::Stable => 0,
            Verdict::Unstable(m) => m,
        };
        decided += 1;
        let m = margins(&lt.plant, lt.gain).unwrap();
        assert_eq!(m.stable, want == 0, "{pid:?} on {num:?}/{den:?}, τ = {tau}");
        stable += usize::from(m.stable);
        let roots = closed_loop_roots(
            &lt.plant,
            1.0,
            &RootsOptions {
                count: 8,
                nodes: None,
            },
        );
        if let Ok(roots) = roots {
            let rhp: usize = roots
                .roots
                .iter()
                .filter(|z| z.s.re > 0.0)
                .map(|z| z.multiplicity)
                .sum();
            let all = roots.roots.iter().all(|z| z.s.re > 0.0);
            assert!(
                rhp == want || (all && want > rhp),
                "{pid:?}: {rhp} vs {want}"
            );
        }
    }
    assert!(
        decided >= 50 && stable >= 5 && stable + 5 <= decided,
        "{decided} {stable}"
    );
}

/// Source: the same function written two ways — `--controller "(2s+1)/s"` parsed by the
/// expression parser and the PI (2, 1) — must give identical margins; a lead–lag's loop is
/// `N_c N/(D_c D)` exactly.
#[test]
fn rational_controller_equals_the_pid_it_spells() {
    let g = Plant::first_order(1.0, 1.0, 0.1).unwrap();
    let (num, den) = parse_controller("(2*s+1)/s").unwrap();
    let a = Feedback::Rational { num, den }.loop_transfer(&g).unwrap();
    let b = Feedback::Pid(Pid::new(2.0, 1.0, 0.0).unwrap())
        .loop_transfer(&g)
        .unwrap();
    assert_eq!(
        margins(&a.plant, a.gain).unwrap(),
        margins(&b.plant, b.gain).unwrap()
    );
    let (num, den) = parse_controller("3*(s+2)/(s+10)").unwrap();
    let l = Feedback::Rational { num, den }.loop_transfer(&g).unwrap();
    // 3(s+2)/((s+10)(s−1)) = (3s + 6)/(s² + 9s − 10).
    assert_eq!(l.plant.num().coeffs(), &[6.0, 3.0]);
    assert_eq!(l.plant.den().coeffs(), &[-10.0, 9.0, 1.0]);
}

/// An ideal derivative on a plant of relative degree 1 is a neutral loop: refused, never a
/// panic; a delay in C(s) is a parse error.
#[test]
fn improper_loops_are_refused() {
    let g = Plant::first_order(1.0, 1.0, 0.1).unwrap();
    let e = Feedback::Pid(Pid::new(1.0, 0.5, 0.2).unwrap())
        .loop_transfer(&g)
        .unwrap_err();
    assert!(e.to_string().contains("derivative filter"), "{e}");
    assert!(parse_controller("exp(-0.1*s)*(s+1)").is_err());
    assert!(parse_controller("s^3/(s+1)").is_err());
}

/// Source: closed form. P control on e^(−0.4s)/(s − 1): s − 1 + k e^(−0.4s) has its real
/// root at s ≈ −(k − 1)/(1 − 0.4k) near k = 1, and the delay margin arccos(1/k)/√(k² − 1) − 0.4
/// grows to its supremum 0.6 as k → 1⁺, where the loop is barely stable: `tune` must report
/// the abscissa of that root (not drop it with the decoupled integral state's root at 0) and
/// say the supremum is not attained.
#[test]
fn delay_margin_supremum_on_the_boundary_is_not_attained() {
    use delaystab::analysis::tune::{ControllerKind, Objective, TuneOptions, tune};
    use delaystab::design::pid_region::PidLoop;
    let g = Plant::new(Poly::constant(1.0), Poly::new(vec![-1.0, 1.0]), 0.4).unwrap();
    let k = 1.0 + 3.5e-11;
    let (n, sa) = PidLoop::alone(&g)
        .unwrap()
        .spectral_count(k, 0.0, 0.0)
        .unwrap();
    let want = -(k - 1.0) / (1.0 - 0.4 * k);
    assert_eq!(n, 0);
    assert!((sa - want).abs() < 1e-3 * want.abs(), "{sa} vs {want}");
    let opts = TuneOptions {
        step: false,
        ..Default::default()
    };
    let t = tune(&g, ControllerKind::P, Objective::DelayMargin, &opts).unwrap();
    assert!(!t.attained, "{t:?}");
    assert!((t.value - 0.6).abs() < 1e-3, "{}", t.value);
    assert!(t.warnings.iter().any(|w| w.contains("not an optimum")));
}
