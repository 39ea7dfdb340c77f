//! Tests of the CSTR model (`delaystab::models::cstr`): steady states, Jacobians,
//! multiplicity, linearisation round trip, parameter handling; and the paper comparison
//! (`delaystab::report::cstr`).

use delaystab::models::cstr::*;
use delaystab::report::cstr::*;
use num_complex::Complex64;

/// The balances written out again here, independently of the library (Section 4 with
/// ERRATA 5), for the finite-difference and simulation checks.
fn f_indep(p: &CstrParams, x: &[f64; 3], tjf: f64) -> [f64; 3] {
    let k = p.k0 * (-p.E / (p.R * (x[1] + 459.67))).exp();
    let ua = p.U * p.A;
    [
        p.F / p.V * (p.CAf - x[0]) - k * x[0],
        p.F / p.V * (p.Tf - x[1]) + p.dH / p.rho_cp * k * x[0]
            - ua / (p.V * p.rho_cp) * (x[1] - x[2]),
        p.Fjf / p.Vj * (tjf - x[2]) + ua / (p.Vj * p.rhoj_cpj) * (x[1] - x[2]),
    ]
}

fn rk4_step(p: &CstrParams, x: &[f64; 3], tjf: f64, h: f64) -> [f64; 3] {
    let add =
        |a: &[f64; 3], b: &[f64; 3], s: f64| [a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]];
    let k1 = f_indep(p, x, tjf);
    let k2 = f_indep(p, &add(x, &k1, h / 2.0), tjf);
    let k3 = f_indep(p, &add(x, &k2, h / 2.0), tjf);
    let k4 = f_indep(p, &add(x, &k3, h), tjf);
    std::array::from_fn(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
}

/// Several input sets: Table 2's, the fitted cold coolant, one in the multiplicity window
/// (found below), a hot feed.
fn sample_params() -> Vec<CstrParams> {
    let mut v = vec![CstrParams::default()];
    for (name, val) in [
        ("Tjf", 0.8),
        ("Tjf", 30.0),
        ("Tf", 90.0),
        ("F", 200.0),
        ("CAf", 0.2),
    ] {
        let mut p = CstrParams::default();
        p.set(name, val).unwrap();
        v.push(p);
    }
    v
}

#[test]
fn steady_state_residuals_below_1e9() {
    for p in sample_params() {
        let ss = steady_states(&p).unwrap();
        assert!(!ss.steady_states.is_empty());
        for s in &ss.steady_states {
            assert!(s.residual < 1e-9, "{p:?}: residual {}", s.residual);
            // Independent check: the independently written balances, scaled by their own
            // term magnitudes (C_A equation by F/V·C_Af, temperature equations by
            // F/V·|T − T_f| + UA/(Vρc_p)·|T − T_j| + 1).
            let f = f_indep(&p, &s.x(), p.Tjf);
            let s0 = p.F / p.V * p.CAf;
            let s1 = p.F / p.V * (s.t - p.Tf).abs()
                + p.U * p.A / (p.V * p.rho_cp) * (s.t - s.tj).abs()
                + 1.0;
            let s2 = p.Fjf / p.Vj * (p.Tjf - s.tj).abs() + 1.0;
            assert!(
                f[0].abs() / s0 < 1e-9 && f[1].abs() / s1 < 1e-9 && f[2].abs() / s2 < 1e-9,
                "{f:?}"
            );
        }
        // Increasing T.
        assert!(ss.steady_states.windows(2).all(|w| w[0].t < w[1].t));
    }
}

/// Central differences of the independent balances against the analytic Jacobians.
#[test]
fn jacobians_match_central_differences() {
    for p in sample_params() {
        for s in steady_states(&p).unwrap().steady_states {
            let x = s.x();
            let j = jacobian(&p, &x);
            let b = input_jacobian(&p, &x);
            let scale: f64 = j.iter().flatten().map(|v| v.abs()).fold(0.0, f64::max);
            for c in 0..3 {
                let h = 1e-5 * (1.0 + x[c].abs());
                let (mut xp, mut xm) = (x, x);
                xp[c] += h;
                xm[c] -= h;
                let (fp, fm) = (f_indep(&p, &xp, p.Tjf), f_indep(&p, &xm, p.Tjf));
                for r in 0..3 {
                    let fd = (fp[r] - fm[r]) / (2.0 * h);
                    let err = (fd - j[r][c]).abs();
                    assert!(
                        err <= 1e-6 * (j[r][c].abs() + 1e-6 * scale),
                        "J[{r}][{c}] {} vs fd {fd}",
                        j[r][c]
                    );
                }
            }
            for (col, u) in CstrInput::ALL.into_iter().enumerate() {
                let v = p.input(u);
                let h = 1e-5 * (1.0 + v.abs());
                let (mut pp, mut pm) = (p, p);
                pp.set(u.name(), v + h).unwrap();
                pm.set(u.name(), v - h).unwrap();
                let (fp, fm) = (f_indep(&pp, &x, pp.Tjf), f_indep(&pm, &x, pm.Tjf));
                for r in 0..3 {
                    let fd = (fp[r] - fm[r]) / (2.0 * h);
                    let err = (fd - b[r][col]).abs();
                    assert!(
                        err <= 1e-6 * (b[r][col].abs() + 1e-9),
                        "B[{r}][{}] {} vs {fd}",
                        u.name(),
                        b[r][col]
                    );
                }
            }
        }
    }
}

/// Independent fold points: along the steady-state curve, T_jf(T) = T − (Q_g − Fρc_p(T − T_f))/UA_eff
/// (written out here from the balances), whose local extrema in T are the folds. Between the
/// two fold values of T_jf there must be 3 steady states, outside 1; the middle one violates
/// the slope condition dQ_g/dT > dQ_r/dT (van Heerden), hence is unstable.
#[test]
fn multiplicity_between_folds_with_unstable_middle() {
    let p0 = CstrParams::default();
    let ua = p0.U * p0.A;
    let wj = p0.Fjf * p0.rhoj_cpj;
    let ua_eff = ua * wj / (ua + wj);
    let k = |t: f64| p0.k0 * (-p0.E / (p0.R * (t + 459.67))).exp();
    let qg = |t: f64| p0.dH * p0.F * p0.CAf * p0.V * k(t) / (p0.F + p0.V * k(t));
    let tjf_of_t = |t: f64| t - (qg(t) - p0.F * p0.rho_cp * (t - p0.Tf)) / ua_eff;
    // Local max then min of T_jf(T) on a fine grid.
    let ts: Vec<f64> = (0..=40000)
        .map(|i| 0.0 + 300.0 * i as f64 / 40000.0)
        .collect();
    let v: Vec<f64> = ts.iter().map(|&t| tjf_of_t(t)).collect();
    let ext: Vec<(f64, f64)> = (1..v.len() - 1)
        .filter(|&i| (v[i] - v[i - 1]) * (v[i + 1] - v[i]) < 0.0)
        .map(|i| (ts[i], v[i]))
        .collect();
    assert_eq!(ext.len(), 2, "expected two folds, got {ext:?}");
    let (tjf_hi, tjf_lo) = (ext[0].1, ext[1].1); // ignition (max) then extinction (min)
    assert!(tjf_hi > tjf_lo, "{ext:?}");
    let window = tjf_hi - tjf_lo;
    for frac in [0.02, 0.25, 0.5, 0.75, 0.98] {
        let mut p = p0;
        p.set("Tjf", tjf_lo + frac * window).unwrap();
        let ss = steady_states(&p).unwrap().steady_states;
        assert_eq!(ss.len(), 3, "T_jf = {}: {ss:?}", p.Tjf);
        let mid = &ss[1];
        // Slope condition, independently (central difference of Q_g − Q_r in T).
        let h = 1e-4;
        let qr = |t: f64| p.F * p.rho_cp * (t - p.Tf) + ua_eff * (t - p.Tjf);
        let dg = ((qg(mid.t + h) - qr(mid.t + h)) - (qg(mid.t - h) - qr(mid.t - h))) / (2.0 * h);
        assert!(dg > 0.0, "middle state satisfies the slope condition?");
        assert!(!mid.stable);
        assert!(mid.eigenvalues[0].re > 0.0 && mid.eigenvalues[0].im == 0.0);
        for s in [&ss[0], &ss[2]] {
            let dg = ((qg(s.t + h) - qr(s.t + h)) - (qg(s.t - h) - qr(s.t - h))) / (2.0 * h);
            assert!(dg < 0.0);
        }
        // Each T is a steady state for the independent T_jf(T).
        for s in &ss {
            assert!((tjf_of_t(s.t) - p.Tjf).abs() < 1e-7 * (1.0 + p.Tjf.abs()));
        }
    }
    for tjf in [
        tjf_lo - 0.05 * window - 1.0,
        tjf_hi + 0.05 * window + 1.0,
        tjf_lo - 30.0,
        tjf_hi + 30.0,
    ] {
        let mut p = p0;
        p.set("Tjf", tjf).unwrap();
        assert_eq!(
            steady_states(&p).unwrap().steady_states.len(),
            1,
            "T_jf = {tjf}"
        );
    }
}

/// Step response of a delay-free rational G = N/D by partial fractions over its (simple)
/// poles: y(t) = G(0) + Σᵢ N(pᵢ)/(pᵢ D'(pᵢ)) e^(pᵢ t).
fn tf_step(num: &[f64], den: &[f64], poles: &[Complex64], t: f64) -> f64 {
    let ev = |c: &[f64], z: Complex64| {
        c.iter()
            .rev()
            .fold(Complex64::new(0.0, 0.0), |a, &ci| a * z + ci)
    };
    let dden: Vec<f64> = den
        .iter()
        .enumerate()
        .skip(1)
        .map(|(i, &c)| i as f64 * c)
        .collect();
    let mut y = Complex64::new(num[0] / den[0], 0.0);
    for &pk in poles {
        y += ev(num, pk) / (pk * ev(&dden, pk)) * (pk * t).exp();
    }
    y.re
}

/// Linearisation round trip: nonlinear response (RK4 written here) to a small T_jf step
/// against the transfer function's step response (partial fractions), for all outputs.
/// The relative difference is small and shrinks like the step size.
#[test]
fn linearisation_round_trip() {
    // A stable steady state at Table 2's inputs.
    let p = CstrParams::default();
    let ss = steady_states(&p).unwrap().steady_states;
    let s = ss
        .iter()
        .find(|s| s.stable)
        .expect("a stable steady state at Table 2's inputs")
        .clone();
    let horizon = 3.0;
    let h = 1e-3;
    let mut errs = Vec::new();
    for du in [1.0, 0.1] {
        let mut worst: f64 = 0.0;
        let mut x = s.x();
        let n = (horizon / h) as usize;
        let mut traj = vec![x];
        for _ in 0..n {
            x = rk4_step(&p, &x, p.Tjf + du, h);
            traj.push(x);
        }
        for out in CstrOutput::ALL {
            let g = transfer_function(&p, &s.x(), CstrInput::Tjf, out, MEASUREMENT_DELAY).unwrap();
            let poles = g.poles().unwrap();
            let tau = g.delay();
            let i = out.index();
            let mut max_lin: f64 = 0.0;
            let mut max_err: f64 = 0.0;
            for (k, xk) in traj.iter().enumerate().step_by(50) {
                let t = k as f64 * h;
                // Delayed measurement: y(t) = x(t − τ) − x_ss.
                let t_lin = t - tau;
                let y_lin = if t_lin <= 0.0 {
                    0.0
                } else {
                    du * tf_step(g.num().coeffs(), g.den().coeffs(), &poles, t_lin)
                };
                let y_nl = if t_lin <= 0.0 {
                    0.0
                } else {
                    traj[(t_lin / h).round() as usize][i] - s.x()[i]
                };
                let _ = xk;
                max_lin = max_lin.max(y_lin.abs());
                max_err = max_err.max((y_lin - y_nl).abs());
            }
            assert!(max_lin > 0.0);
            worst = worst.max(max_err / max_lin);
        }
        errs.push(worst);
    }
    assert!(errs[0] < 0.1, "{errs:?}");
    assert!(errs[1] < 0.01, "{errs:?}");
    // First-order convergence in the step size.
    assert!(errs[1] < 0.2 * errs[0], "{errs:?}");
}

/// The Jacobian's characteristic polynomial from the TF agrees with the eigenvalues (faer).
#[test]
fn tf_poles_are_jacobian_eigenvalues() {
    let mut p = CstrParams::default();
    p.set("Tjf", 0.8).unwrap();
    for s in steady_states(&p).unwrap().steady_states {
        let g = transfer_function(&p, &s.x(), CstrInput::F, CstrOutput::T, 0.0).unwrap();
        let poles = g.poles().unwrap();
        for (a, b) in poles.iter().zip(&s.eigenvalues) {
            assert!(
                (a - Complex64::new(b.re, b.im)).norm() < 1e-8 * (1.0 + a.norm()),
                "{a} vs {b:?}"
            );
        }
        assert_eq!(g.delay(), 0.0);
    }
}

#[test]
fn set_rejects_unknown_names_and_bad_values() {
    let mut p = CstrParams::default();
    let e = p.set("Tjff", 1.0).unwrap_err().to_string();
    assert!(e.contains("Tjff") && e.contains("Tjf"), "{e}");
    assert!(p.set("V", 0.0).is_err());
    assert!(p.set("F", f64::NAN).is_err());
    assert!(p.set("Tf", -500.0).is_err());
    assert_eq!(p, CstrParams::default());
    assert!(p.apply_assignment("Vj=abc").is_err());
    assert!(p.apply_assignment("Vj").is_err());
    p.apply_assignment("Vj = 30").unwrap();
    assert_eq!(p.Vj, 30.0);
    for name in [
        "V", "E", "U", "dH", "A", "k0", "R", "Vj", "rho_cp", "rhoj_cpj", "CAf", "F", "Fjf", "Tf",
        "Tjf",
    ] {
        let mut q = CstrParams::default();
        let v = q.get(name).unwrap();
        q.set(name, v * 1.01 + 0.01).unwrap();
    }
}

/// Source: paper, Tables 1 and 2 (defaults).
#[test]
fn defaults_are_the_tables_and_toml_is_checked() {
    let p = CstrParams::default();
    assert_eq!(
        (p.V, p.E, p.U, p.dH, p.A, p.k0, p.R),
        (85.0, 32400.0, 75.0, 39000.0, 88.0, 16.96e12, 1.987)
    );
    assert_eq!((p.Vj, p.rho_cp, p.rhoj_cpj), (21.25, 53.25, 55.6));
    assert_eq!(
        (p.CAf, p.F, p.Fjf, p.Tf, p.Tjf),
        (0.132, 340.0, 28.75, 60.0, 50.0)
    );
    let q: CstrParams = toml::from_str("Tjf = 0.8\nF = 300.0").unwrap();
    assert_eq!((q.Tjf, q.F, q.V), (0.8, 300.0, 85.0));
    assert!(toml::from_str::<CstrParams>("Tjff = 0.8").is_err());
    assert!(toml::from_str::<CstrParams>("V = -1.0").is_err());
}

#[test]
fn json_contract() {
    let ss = steady_states(&CstrParams::default()).unwrap();
    let v: serde_json::Value = serde_json::to_value(&ss).unwrap();
    let arr = v["steady_states"].as_array().unwrap();
    assert_eq!(arr.len(), ss.steady_states.len());
    for s in arr {
        for key in ["CA", "T", "Tj"] {
            assert!(s[key].is_f64());
        }
        assert!(s["stable"].is_boolean());
        let ev = s["eigenvalues"].as_array().unwrap();
        assert_eq!(ev.len(), 3);
        assert!(ev.iter().all(|e| e["re"].is_f64() && e["im"].is_f64()));
    }
}

/// ERRATA 6, each statement checked: Table 2 is off by ≈ 250 °F/h in the jacket balance;
/// (C_A, T) of Table 2 fit a steady state for a much colder coolant; the gain is negative.
#[test]
fn errata6_statements() {
    let p = CstrParams::default();
    let c = compare_with_paper(&p, MEASUREMENT_DELAY).unwrap();
    // Source: ERRATA 6 ("off by about 250 °F/h"); also by hand:
    // 28.75/21.25·(50−55) + 6600/(21.25·55.6)·(101.1−55) = 250.76.
    assert!(
        (c.table2.dtj_dt - 250.76).abs() < 0.01,
        "{}",
        c.table2.dtj_dt
    );
    let t2 = &c.table2_temperature;
    assert!((t2.state.t - 101.1).abs() < 1e-9);
    assert!((t2.state.ca - 0.066).abs() < 0.001 * 0.066 + 1e-4);
    assert!(t2.tjf < 10.0, "coolant inlet {}", t2.tjf);
    assert!((t2.state.tj - 55.0).abs() > 20.0);
    assert!(t2.alpha < 0.0);
    for s in &c.at_table2_inputs {
        assert!(s.alpha < 0.0);
    }
    // No single UA makes Table 2 consistent.
    assert!(c.table2.ua_for_reactor_balance > 5.0 * c.table2.ua_for_jacket_balance);
}

/// The numerator of C_A/T_jf is J₁₂J₂₃F_jf/V_j < 0 at every steady state over a sweep.
#[test]
fn gain_tjf_to_ca_is_negative_everywhere() {
    for tjf in [-40.0, 0.0, 20.0, 40.0, 50.0, 80.0, 120.0] {
        let mut p = CstrParams::default();
        p.set("Tjf", tjf).unwrap();
        for s in steady_states(&p).unwrap().steady_states {
            let g = transfer_function(&p, &s.x(), CstrInput::Tjf, CstrOutput::CA, 0.25).unwrap();
            assert_eq!(g.num().degree(), 0);
            let j = jacobian(&p, &s.x());
            let expect = j[0][1] * j[1][2] * p.Fjf / p.Vj;
            assert!((g.num().coeff(0) - expect).abs() <= 1e-12 * expect.abs());
            assert!(expect < 0.0);
            assert_eq!(g.delay(), 0.25);
        }
    }
}
