//! Design: realisations, pole placement, the predictor–controller's spectrum, PID.
//!
//! Every check compares with an independent source: a closed form, a second algorithm or a
//! published value (cited).

use delaystab::design::pid::{Pid, PidInputs, PidState, ZnKind, ultimate_gain};
use delaystab::design::place::{
    PlacementMethod, check_poles, closed_loop_matrix, place, reference_gain,
};
use delaystab::design::predictor::{
    PredictorController, ReferenceScaling, pid_closed_loop, pid_spectrum,
};
use delaystab::error::DesignError;
use delaystab::lti::Plant;
use delaystab::lti::ss::{Realization, StateSpace, eigenvalues};
use delaystab::poly::Poly;
use delaystab::stability::roots::{RootsOptions, closed_loop_roots, rightmost_roots};
use delaystab::{Error, Result};
use faer::Mat;
use num_complex::Complex64;

fn c(re: f64, im: f64) -> Complex64 {
    Complex64::new(re, im)
}

fn real_poles(p: &[f64]) -> Vec<Complex64> {
    p.iter().map(|&x| c(x, 0.0)).collect()
}

/// The paper's CSTR model, Section 4: 0.0646/((s − 1.1772)(s² + 10.51 s + 29.26))·e^(−0.25 s).
fn cstr() -> Plant {
    let d = &Poly::new(vec![-1.1772, 1.0]) * &Poly::new(vec![29.26, 10.51, 1.0]);
    Plant::new(Poly::constant(0.0646), d, 0.25).unwrap()
}

/// A plant with zeros and a complex pair: (s² + 0.5 s + 3)/((s − 0.7)(s + 2)(s² + 2 s + 10)).
fn zeroed() -> Plant {
    let d = &(&Poly::new(vec![-0.7, 1.0]) * &Poly::new(vec![2.0, 1.0]))
        * &Poly::new(vec![10.0, 2.0, 1.0]);
    Plant::new(Poly::new(vec![3.0, 0.5, 1.0]), d, 0.1).unwrap()
}

/// Deterministic pseudo-random numbers in (−1, 1).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
}

fn random_ss(n: usize, rng: &mut Lcg) -> StateSpace {
    let a = Mat::<f64>::from_fn(n, n, |_, _| rng.next());
    let b = (0..n).map(|_| rng.next()).collect();
    let cc = (0..n).map(|_| rng.next()).collect();
    StateSpace::new(a, b, cc, 0.0).unwrap()
}

fn max_match_error(want: &[Complex64], got: &[Complex64]) -> f64 {
    let mut used = vec![false; got.len()];
    let mut worst: f64 = 0.0;
    for w in want {
        let (j, d) = got
            .iter()
            .enumerate()
            .filter(|(j, _)| !used[*j])
            .map(|(j, g)| (j, (g - w).norm()))
            .fold(
                (usize::MAX, f64::INFINITY),
                |a, b| if b.1 < a.1 { b } else { a },
            );
        if j != usize::MAX {
            used[j] = true;
        }
        worst = worst.max(d);
    }
    worst
}

/// Source: closed form — C(sI − A)⁻¹B must equal N(s)/D(s) at any s (Kailath 1980, §2.1).
#[test]
fn realizations_reproduce_g() {
    let pts = [c(0.3, 0.0), c(0.0, 1.7), c(-0.4, 2.5), c(2.0, -3.0)];
    for plant in [cstr(), zeroed()] {
        for r in Realization::ALL {
            let ss = StateSpace::from_plant(&plant, r).unwrap();
            for &s in &pts {
                let want = plant.g(s);
                let got = ss.transfer_at(s).unwrap();
                assert!(
                    (got - want).norm() <= 1e-12 * want.norm(),
                    "{r} at {s}: {got} vs {want}"
                );
            }
            // Round trip to a transfer function: same coefficients.
            let tf = ss.to_transfer().unwrap();
            for i in 0..=plant.order() {
                let scale = plant.den().norm1();
                assert!(
                    (tf.den.coeff(i) - plant.den().coeff(i)).abs() < 1e-11 * scale,
                    "{r} den"
                );
                let ns = plant.num().norm1();
                assert!(
                    (tf.num.coeff(i) - plant.num().coeff(i)).abs() < 1e-10 * ns,
                    "{r} num {i}"
                );
            }
        }
    }
}

/// Source: closed form — the documented state orders (module docs of `lti::ss`).
#[test]
fn documented_state_orders() {
    let p = cstr();
    let d = p.den().coeffs().to_vec();
    let cc = StateSpace::from_plant(&p, Realization::Controllable).unwrap();
    assert_eq!(cc.b, vec![0.0, 0.0, 1.0]);
    assert_eq!((cc.a[(0, 1)], cc.a[(1, 2)]), (1.0, 1.0));
    assert_eq!(
        (cc.a[(2, 0)], cc.a[(2, 1)], cc.a[(2, 2)]),
        (-d[0], -d[1], -d[2])
    );
    assert_eq!(cc.c, vec![0.0646, 0.0, 0.0]);
    let t = StateSpace::from_plant(&p, Realization::MatlabTf2ss).unwrap();
    assert_eq!(t.b, vec![1.0, 0.0, 0.0]);
    assert_eq!(
        (t.a[(0, 0)], t.a[(0, 1)], t.a[(0, 2)]),
        (-d[2], -d[1], -d[0])
    );
    assert_eq!(t.c, vec![0.0, 0.0, 0.0646]);
    let o = StateSpace::from_plant(&p, Realization::Observable).unwrap();
    assert_eq!(o.c, vec![0.0, 0.0, 1.0]);
    assert_eq!(o.b, vec![0.0646, 0.0, 0.0]);
    assert!("modal".parse::<Realization>().is_ok() && "bogus".parse::<Realization>().is_err());
}

/// Source: closed form — repeated poles have no diagonal modal form.
#[test]
fn modal_rejects_repeated_poles() {
    let p = Plant::new(Poly::constant(1.0), Poly::new(vec![1.0, 2.0, 1.0]), 0.0).unwrap();
    assert!(matches!(
        StateSpace::from_plant(&p, Realization::Modal),
        Err(Error::Design(_))
    ));
}

/// Source: closed form — a similarity transform leaves the transfer function unchanged.
#[test]
fn similarity_preserves_transfer() {
    let ss = StateSpace::from_plant(&zeroed(), Realization::Controllable).unwrap();
    let mut rng = Lcg(7);
    let t = Mat::<f64>::from_fn(4, 4, |i, j| rng.next() + if i == j { 3.0 } else { 0.0 });
    let z = ss.similarity(&t).unwrap();
    let s = c(0.2, 1.1);
    assert!((z.transfer_at(s).unwrap() - ss.transfer_at(s).unwrap()).norm() < 1e-12);
    let singular = Mat::<f64>::zeros(4, 4);
    assert!(ss.similarity(&singular).is_err());
}

/// Source: closed form — (s + 1)/((s + 1)(s + 2)) in controllable form is controllable but
/// not observable (pole-zero cancellation); diag(−1, −2) with B = e₁ is not controllable.
#[test]
fn controllability_and_observability() {
    let p = Plant::new(
        Poly::new(vec![1.0, 1.0]),
        Poly::new(vec![2.0, 3.0, 1.0]),
        0.0,
    )
    .unwrap();
    let ss = StateSpace::from_plant(&p, Realization::Controllable).unwrap();
    assert!(ss.controllability().unwrap().full_rank);
    let o = ss.observability().unwrap();
    assert!(!o.full_rank && o.rank == 1, "{o:?}");
    let a = Mat::<f64>::from_fn(2, 2, |i, j| if i == j { -(i as f64) - 1.0 } else { 0.0 });
    let un = StateSpace::new(a, vec![1.0, 0.0], vec![1.0, 1.0], 0.0).unwrap();
    let t = un.controllability().unwrap();
    assert!(!t.full_rank && t.relative_sigma_min == 0.0);
    let cstr_ss = StateSpace::from_plant(&cstr(), Realization::Modal).unwrap();
    assert!(cstr_ss.controllability().unwrap().full_rank);
    assert!(cstr_ss.observability().unwrap().full_rank);
}

/// Source: closed form — in controllable canonical form F = [δ₀ − d₀, …, δ_{n−1} − d_{n−1}]
/// (Δ the desired polynomial); second algorithm — Ackermann and the Hessenberg method agree,
/// and eig(A − BF) (faer's eigenvalue solver) returns the requested poles.
#[test]
fn ackermann_hessenberg_and_eigenvalues_agree() {
    let p = cstr();
    let poles = real_poles(&[-1.0, -3.0, -5.0]);
    let ss = StateSpace::from_plant(&p, Realization::Controllable).unwrap();
    let want = Poly::from_roots(&poles);
    for m in [PlacementMethod::Ackermann, PlacementMethod::Hessenberg] {
        let f = place(&ss, &poles, m).unwrap().f;
        for i in 0..3 {
            assert!(
                (f[i] - (want.coeff(i) - p.den().coeff(i))).abs() < 1e-10,
                "{m:?} {f:?}"
            );
        }
    }
    let mut rng = Lcg(42);
    for n in [2usize, 3, 4, 5, 6] {
        for trial in 0..4 {
            let ss = random_ss(n, &mut rng);
            // Conjugate-closed targets: a pair plus reals.
            let mut poles = vec![c(-1.0, 1.5), c(-1.0, -1.5)];
            for i in 2..n {
                poles.push(c(-0.5 - i as f64 * 0.7, 0.0));
            }
            let fa = place(&ss, &poles, PlacementMethod::Ackermann).unwrap().f;
            let fh = place(&ss, &poles, PlacementMethod::Hessenberg).unwrap().f;
            let fnorm = fa.iter().map(|x| x.abs()).fold(0.0, f64::max);
            let diff = fa
                .iter()
                .zip(&fh)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(
                diff <= 1e-7 * fnorm,
                "n={n} trial={trial}: {fa:?} vs {fh:?}"
            );
            let got = eigenvalues(&closed_loop_matrix(&ss, &fh)).unwrap();
            let err = max_match_error(&poles, &got);
            assert!(err < 1e-6, "n={n} trial={trial}: eig error {err}");
        }
    }
}

/// Source: closed form — rejections with clear messages.
#[test]
fn placement_rejections() {
    let a = Mat::<f64>::from_fn(2, 2, |i, j| if i == j { -(i as f64) - 1.0 } else { 0.0 });
    let un = StateSpace::new(a, vec![1.0, 0.0], vec![1.0, 1.0], 0.0).unwrap();
    let e = place(&un, &real_poles(&[-1.0, -2.0]), PlacementMethod::Auto).unwrap_err();
    assert!(
        matches!(&e, Error::Design(DesignError::Uncontrollable { .. })),
        "{e}"
    );
    let ss = StateSpace::from_plant(&cstr(), Realization::Controllable).unwrap();
    let e = place(
        &ss,
        &[c(-1.0, 1.0), c(-1.0, 2.0), c(-3.0, 0.0)],
        PlacementMethod::Auto,
    )
    .unwrap_err();
    assert!(
        matches!(&e, Error::Design(DesignError::UnpairedPole { .. })),
        "{e}"
    );
    assert!(place(&ss, &real_poles(&[-1.0, -2.0]), PlacementMethod::Auto).is_err());
    assert!(check_poles(&[c(f64::NAN, 0.0)]).is_err());
}

/// Source: closed form — with N̄ the state-feedback loop (A − BF, N̄B, C) has unit DC gain;
/// G = s/((s + 1)(s + 2)) has a zero at 0 and cannot be scaled.
#[test]
fn reference_gain_gives_unit_dc_gain() {
    for r in Realization::ALL {
        let ss = StateSpace::from_plant(&cstr(), r).unwrap();
        let f = place(&ss, &real_poles(&[-1.0, -3.0, -5.0]), PlacementMethod::Auto)
            .unwrap()
            .f;
        let nbar = reference_gain(&ss, &f).unwrap();
        let cl = StateSpace::new(
            closed_loop_matrix(&ss, &f),
            ss.b.iter().map(|b| b * nbar).collect(),
            ss.c.clone(),
            0.0,
        )
        .unwrap();
        assert!(
            (cl.transfer_at(c(0.0, 0.0)).unwrap() - 1.0).norm() < 1e-10,
            "{r}"
        );
        // Independent: Δ(0)/N(0) = 15/0.0646 (N unchanged by state feedback).
        assert!((nbar - 15.0 / 0.0646).abs() < 1e-8 * nbar, "{r}: {nbar}");
    }
    let p = Plant::new(
        Poly::new(vec![0.0, 1.0]),
        Poly::new(vec![2.0, 3.0, 1.0]),
        0.0,
    )
    .unwrap();
    let ss = StateSpace::from_plant(&p, Realization::Controllable).unwrap();
    let f = place(&ss, &real_poles(&[-1.0, -2.0]), PlacementMethod::Auto)
        .unwrap()
        .f;
    assert!(matches!(reference_gain(&ss, &f), Err(Error::Design(_))));
}

/// Source: closed form (module docs of `design::predictor`) — with τ̂ = τ the scheme's
/// spectrum is eig(A − BF) ∪ roots of D + kN e^(−τs); the latter from `closed_loop_roots`
/// (the core's static-loop route), the former from the eigenvalue solver.
#[test]
fn predictor_spectrum_is_union_at_matched_delay() -> Result<()> {
    let plant = cstr();
    let poles = real_poles(&[-1.0, -3.0, -5.0]);
    for r in [Realization::Controllable, Realization::Modal] {
        let pc = PredictorController::design(&plant, r, 600.0, &poles, ReferenceScaling::UnityDc)?;
        let sp = pc.spectrum(&pc.ss, plant.delay(), 4)?;
        let stat = closed_loop_roots(
            &plant,
            600.0,
            &RootsOptions {
                count: 8,
                nodes: None,
            },
        )?;
        let mut union: Vec<Complex64> = stat.roots.iter().map(|r| r.s).collect();
        union.extend(poles.iter());
        for root in &sp.rightmost.roots {
            let d = union
                .iter()
                .map(|u| (u - root.s).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(
                d < 1e-6 * (1.0 + root.s.norm()),
                "{r}: {} not in the union",
                root.s
            );
        }
        let want = stat.spectral_abscissa.max(-1.0);
        assert!((sp.rightmost.spectral_abscissa - want).abs() < 1e-6);
        assert!(sp.stable);
        let ex = pc.existence()?;
        assert!(ex.gain_exists && ex.k_in_stabilizing_set && ex.nominal_stable);
        assert!((ex.error_spectral_abscissa - stat.spectral_abscissa).abs() < 1e-6);
    }
    Ok(())
}

/// `Q(s) = D_p (Δ_F + k N e^(−τ̂s)) + k (Δ_F − D) N_p e^(−τs)`: the scheme's characteristic
/// function derived by transfer functions (independent of the matrix assembly).
fn scheme_char(
    pc: &PredictorController,
    model: &Plant,
    truth: &Plant,
    s: Complex64,
) -> (Complex64, f64) {
    let df = Poly::from_roots(&eigenvalues(&closed_loop_matrix(&pc.ss, &pc.f)).unwrap());
    let (k, th, t) = (pc.k, pc.model_delay, truth.delay());
    let e1 = (-s * th).exp();
    let e2 = (-s * t).exp();
    let a = truth.den().eval_c(s) * (df.eval_c(s) + k * model.num().eval_c(s) * e1);
    let b = k * (df.eval_c(s) - model.den().eval_c(s)) * truth.num().eval_c(s) * e2;
    (a + b, a.norm() + b.norm())
}

/// Source: closed form (transfer-function derivation above) — under a delay mismatch and a
/// parameter mismatch the computed roots are zeros of Q; the true plant's realisation does
/// not matter.
#[test]
fn predictor_spectrum_under_mismatch() -> Result<()> {
    let model = cstr();
    let pc = PredictorController::design(
        &model,
        Realization::Controllable,
        600.0,
        &real_poles(&[-1.0, -3.0, -5.0]),
        ReferenceScaling::None,
    )?;
    let d = &Poly::new(vec![-1.1772 * 1.1, 1.0]) * &Poly::new(vec![29.26 * 0.9, 10.51, 1.0]);
    let other = Plant::new(Poly::constant(0.0646 * 1.05), d, 0.25)?;
    for truth in [model.with_delay(0.28)?, model.with_delay(0.22)?, other] {
        let mut abscissae = vec![];
        for r in [Realization::Controllable, Realization::Observable] {
            let ss = StateSpace::from_plant(&truth, r)?;
            let sp = pc.spectrum(&ss, truth.delay(), 4)?;
            for root in &sp.rightmost.roots {
                let (q, scale) = scheme_char(&pc, &model, &truth, root.s);
                assert!(
                    q.norm() < 1e-7 * scale,
                    "residual {} at {}",
                    q.norm() / scale,
                    root.s
                );
            }
            abscissae.push(sp.rightmost.spectral_abscissa);
        }
        assert!((abscissae[0] - abscissae[1]).abs() < 1e-7, "{abscissae:?}");
    }
    Ok(())
}

/// Source: closed form — at τ = 0 the PID loop's characteristic polynomial is
/// `s D + (kd s² + kp s + ki) N` (unfiltered) and
/// `s(1 + sT_f) D + (kp s(1 + sT_f) + ki(1 + sT_f) + kd s²) N` (filtered); with delay the
/// roots are zeros of `s D + (kd s² + kp s + ki) N e^(−τs)`.
#[test]
fn pid_loops_match_closed_forms() -> Result<()> {
    let plant = cstr();
    let ss = StateSpace::from_plant(&plant, Realization::Controllable)?;
    let (n, d) = (plant.num(), plant.den());
    let pid = Pid::new(108.0, 0.3, 0.8)?;
    let s = Poly::s();
    let pidp = Poly::new(vec![0.3, 108.0, 0.8]);
    let want = &(&s * d) + &(&pidp * n);
    let got = eigenvalues(pid_closed_loop(&pid, &ss, 0.0)?.a0())?;
    assert!(max_match_error(&want.roots()?, &got) < 1e-8);
    let pf = pid.with_filter(10.0)?;
    let tf = pf.filter_time().unwrap();
    let lag = Poly::new(vec![1.0, tf]);
    let num = &(&(&Poly::new(vec![0.0, 108.0]) * &lag) + &lag.scale(0.3))
        + &Poly::new(vec![0.0, 0.0, 0.8]);
    let want = &(&(&s * &lag) * d) + &(&num * n);
    let got = eigenvalues(pid_closed_loop(&pf, &ss, 0.0)?.a0())?;
    assert!(max_match_error(&want.roots()?, &got) < 1e-7);
    // With the delay: residual of the quasi-polynomial.
    let sp = pid_spectrum(&pid, &ss, 0.25, 4)?;
    for r in &sp.rightmost.roots {
        let z = r.s;
        let a = z * d.eval_c(z);
        let b = pidp.eval_c(z) * n.eval_c(z) * (-z * 0.25).exp();
        assert!((a + b).norm() < 1e-7 * (a.norm() + b.norm()), "{z}");
    }
    // Relative degree 1 with an unfiltered derivative: neutral, rejected.
    let p1 = StateSpace::from_plant(
        &Plant::first_order(1.0, 1.0, 0.1)?,
        Realization::Controllable,
    )?;
    assert!(matches!(
        pid_closed_loop(&pid, &p1, 0.1),
        Err(Error::Design(_))
    ));
    assert!(pid_closed_loop(&pf, &p1, 0.1).is_ok());
    Ok(())
}

/// Source: closed form — with τ̂ = τ and the true plant equal to the model, the outer-PID
/// loop's characteristic function factors as `(D + kN e^(−τs))·(s Δ_F + N̄ (kd s² + kp s + ki)
/// N e^(−τs))` (the error decouples; state feedback keeps the zeros).
#[test]
fn outer_pid_loop_matches_factorisation() -> Result<()> {
    let plant = cstr();
    let pc = PredictorController::design(
        &plant,
        Realization::MatlabTf2ss,
        600.0,
        &real_poles(&[-1.0, -3.0, -5.0]),
        ReferenceScaling::UnityDc,
    )?;
    let pid = Pid::new(108.0, 0.3, 0.8)?;
    let sp = pc.spectrum_with_pid(&pid, &pc.ss, 0.25, 4)?;
    let df = Poly::from_roots(&real_poles(&[-1.0, -3.0, -5.0]));
    let pidp = Poly::new(vec![0.3, 108.0, 0.8]);
    for r in &sp.rightmost.roots {
        let z = r.s;
        let e = (-z * 0.25).exp();
        let f1 = plant.den().eval_c(z) + 600.0 * plant.num().eval_c(z) * e;
        let s1 = plant.den().eval_c(z).norm() + 600.0 * plant.num().eval_c(z).norm() * e.norm();
        let a = z * df.eval_c(z);
        let b = pc.reference_gain * pidp.eval_c(z) * plant.num().eval_c(z) * e;
        let f2 = a + b;
        let s2 = a.norm() + b.norm();
        assert!(
            (f1.norm() / s1).min(f2.norm() / s2) < 1e-7,
            "{z}: {} {}",
            f1.norm() / s1,
            f2.norm() / s2
        );
    }
    Ok(())
}

/// Source: Ziegler & Nichols (1942), ultimate-sensitivity table: P 0.5Ku; PI 0.45Ku,
/// Ti = Pu/1.2; PID 0.6Ku, Ti = Pu/2, Td = Pu/8.
#[test]
fn ziegler_nichols_table() {
    let (ku, pu) = (10.0, 4.0);
    let p = Pid::ziegler_nichols(ZnKind::P, ku, pu).unwrap();
    assert_eq!((p.kp, p.ki, p.kd), (5.0, 0.0, 0.0));
    let pi = Pid::ziegler_nichols(ZnKind::Pi, ku, pu).unwrap();
    assert!((pi.kp - 4.5).abs() < 1e-15 && (pi.ki - 4.5 / (4.0 / 1.2)).abs() < 1e-15);
    let pid = Pid::ziegler_nichols(ZnKind::Pid, ku, pu).unwrap();
    assert!((pid.kp - 6.0).abs() < 1e-15 && (pid.ki - 3.0).abs() < 1e-15);
    assert!((pid.kd - 3.0).abs() < 1e-15);
    assert!(Pid::ziegler_nichols(ZnKind::Pid, -1.0, 1.0).is_err());
}

/// Source: closed forms — 1/(s + 1)³: ω_u = √3, K_u = 8; e^(−s)/(s + 1): ω_u + atan ω_u = π,
/// K_u = √(1 + ω_u²); the CSTR (open-loop unstable): the upper end of the stabilising
/// interval, 926.70 (ERRATA 2), crossing at ω_u where the phase is −π.
#[test]
fn ultimate_gain_closed_forms() -> Result<()> {
    let p3 = Plant::new(
        Poly::constant(1.0),
        Poly::new(vec![1.0, 3.0, 3.0, 1.0]),
        0.0,
    )?;
    let u = ultimate_gain(&p3)?;
    assert!(
        (u.wu - 3f64.sqrt()).abs() < 1e-9 && (u.ku - 8.0).abs() < 1e-8,
        "{u:?}"
    );
    let p1 = Plant::first_order(1.0, -1.0, 1.0)?;
    let (mut a, mut b) = (1.0f64, 3.0f64);
    for _ in 0..100 {
        let m = 0.5 * (a + b);
        if m + m.atan() < std::f64::consts::PI {
            a = m
        } else {
            b = m
        }
    }
    let u = ultimate_gain(&p1)?;
    assert!(
        (u.wu - a).abs() < 1e-9 && (u.ku - (1.0 + a * a).sqrt()).abs() < 1e-8,
        "{u:?}"
    );
    let uc = ultimate_gain(&cstr())?;
    assert!((uc.ku - 926.70).abs() < 0.01, "{uc:?}");
    Ok(())
}

/// Source: closed form — the PID law and conditional integration.
#[test]
fn pid_law_and_anti_windup() -> Result<()> {
    let pid = Pid::new(2.0, 0.5, 0.1)?;
    let st = PidState {
        integral: 4.0,
        filter: 0.0,
    };
    let inp = PidInputs {
        r: 1.0,
        y: 0.25,
        dy: 3.0,
    };
    let out = pid.output(&st, &inp);
    assert!((out.u - (2.0 * 0.75 + 0.5 * 4.0 - 0.1 * 3.0)).abs() < 1e-15);
    assert_eq!(pid.state_derivative(&st, &inp).integral, 0.75);
    let lim = pid.with_limits(-1.0, 1.0)?;
    let o = lim.output(&st, &inp);
    assert!(o.saturated && o.u == 1.0);
    assert_eq!(lim.state_derivative(&st, &inp).integral, 0.0); // would wind up further
    let back = PidInputs {
        r: 0.0,
        y: 0.25,
        dy: 0.0,
    };
    let big = PidState {
        integral: 10.0,
        filter: 0.0,
    };
    assert_eq!(lim.state_derivative(&big, &back).integral, -0.25); // unwinds
    let f = pid.with_filter(5.0)?;
    let tf = 0.1 / (2.0 * 5.0);
    let st = PidState {
        integral: 0.0,
        filter: 0.2,
    };
    let inp = PidInputs {
        r: 0.0,
        y: 0.25,
        dy: 99.0,
    };
    assert!((f.output(&st, &inp).u - (-0.5 - 0.1 / tf * 0.05)).abs() < 1e-12);
    assert!((f.state_derivative(&st, &inp).filter - 0.05 / tf).abs() < 1e-12);
    assert!(Pid::new(0.0, 1.0, 1.0)?.with_filter(5.0).is_err());
    Ok(())
}

/// Source: the DelayEquation route vs the static-loop route — eq. (15) is the static loop.
#[test]
fn error_dynamics_is_static_loop() -> Result<()> {
    let plant = zeroed();
    let pc = PredictorController::design(
        &plant,
        Realization::Observable,
        1.5,
        &[c(-1.0, 1.0), c(-1.0, -1.0), c(-2.0, 0.0), c(-3.0, 0.0)],
        ReferenceScaling::None,
    )?;
    let a = rightmost_roots(
        &pc.error_dynamics()?,
        &RootsOptions {
            count: 3,
            nodes: None,
        },
    )?;
    let b = closed_loop_roots(
        &plant,
        1.5,
        &RootsOptions {
            count: 3,
            nodes: None,
        },
    )?;
    assert!((a.spectral_abscissa - b.spectral_abscissa).abs() < 1e-7);
    Ok(())
}

/// Source: the definition — at the ultimate gain `1 + K_u G(jω_u)e^(−jω_uτ) = 0`, checked by
/// evaluating the transfer function directly, on plants with unstable complex poles (where
/// summing principal values of `arg(jω − p)` jumps by 2π), a stable third order and the CSTR.
#[test]
fn ultimate_gain_is_an_axis_crossing() {
    let den = &Poly::from_roots(&[Complex64::new(0.1, 2.0), Complex64::new(0.1, -2.0)])
        * &Poly::new(vec![5.0, 1.0]);
    let complex = Plant::new(Poly::new(vec![4.0, 10.0]), den, 0.05).unwrap();
    let stable = Plant::new(
        Poly::constant(1.0),
        Poly::new(vec![1.0, 3.0, 3.0, 1.0]),
        0.7,
    )
    .unwrap();
    for plant in [complex, stable, cstr()] {
        let u = ultimate_gain(&plant).unwrap();
        let l = plant.freq_response(u.wu) * u.ku;
        assert!((l + 1.0).norm() < 1e-8, "{u:?}: K_u·L = {l}");
        assert!((u.pu * u.wu - std::f64::consts::TAU).abs() < 1e-12);
    }
}
