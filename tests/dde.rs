//! Integration tests of the DDE integrator `delaystab::sim::dde`.
//!
//! Every check compares against an independent source: closed forms obtained by the method
//! of steps (Bellen & Zennaro 2003, §2.1), exact solutions, characteristic roots from an
//! independent Lambert W, or the `differential-equations` crate's DDE solver.

use delaystab::Error;
use delaystab::sim::dde::{
    DdeSolver, DdeSystem, History, SolverOptions, StepTimes, solve, solve_observed,
};

fn opts(rtol: f64, atol: f64) -> SolverOptions {
    SolverOptions {
        rtol,
        atol,
        ..Default::default()
    }
}

/// `x' = a x + b x(t − τ) + u(t)`, `u` a unit step at `step_at` (if any).
struct Linear {
    a: f64,
    b: f64,
    tau: [f64; 1],
    step_at: Option<f64>,
}

impl DdeSystem for Linear {
    fn dim(&self) -> usize {
        1
    }
    fn delays(&self) -> &[f64] {
        &self.tau
    }
    fn rhs(&self, t: f64, x: &[f64], d: &[&[f64]], dx: &mut [f64]) {
        let u = match self.step_at {
            Some(ts) if t >= ts => 1.0,
            _ => 0.0,
        };
        dx[0] = self.a * x[0] + self.b * d[0][0] + u;
    }
    fn discontinuities(&self) -> Vec<f64> {
        self.step_at.into_iter().collect()
    }
}

fn lag() -> Linear {
    Linear {
        a: 0.0,
        b: -1.0,
        tau: [1.0],
        step_at: None,
    }
}

// ---- polynomials for the method of steps (ascending coefficients in t) ----

fn peval(p: &[f64], t: f64) -> f64 {
    p.iter().rev().fold(0.0, |acc, c| acc * t + c)
}

/// `p(t − 1)` by Horner's scheme on polynomials.
fn shift_by_one(p: &[f64]) -> Vec<f64> {
    let mut r = vec![0.0; p.len()];
    for &c in p.iter().rev() {
        // r ← r·(t − 1) + c
        let mut nr = vec![0.0; r.len() + 1];
        for (i, &ri) in r.iter().enumerate() {
            nr[i + 1] += ri;
            nr[i] -= ri;
        }
        nr[0] += c;
        r = nr;
    }
    r.truncate(p.len());
    r
}

/// Antiderivative vanishing at 0.
fn integrate(p: &[f64]) -> Vec<f64> {
    let mut r = vec![0.0; p.len() + 1];
    for (i, &c) in p.iter().enumerate() {
        r[i + 1] = c / (i + 1) as f64;
    }
    r
}

/// Method of steps for `x' = −x(t − 1)` with history `x = h0` on `[−1, 0]` (constant) and
/// forcing `+1` from `t ≥ ts` handled by the caller: returns the polynomial on each
/// `[k, k+1]`, `k = 0..intervals`.
fn method_of_steps(intervals: usize) -> Vec<Vec<f64>> {
    let mut prev = vec![1.0]; // on [−1, 0]
    let mut out = Vec::new();
    for k in 0..intervals {
        // x(t) = x(k) − ∫_k^t prev(s − 1) ds
        let x_k = peval(&prev, k as f64);
        let anti = integrate(&shift_by_one(&prev));
        let mut p: Vec<f64> = anti.iter().map(|c| -c).collect();
        p[0] += x_k + peval(&anti, k as f64);
        out.push(p.clone());
        prev = p;
    }
    out
}

/// Source: method of steps (Bellen & Zennaro 2003, §2.1): `x' = −x(t−1)`, `x = 1` for
/// `t ≤ 0` gives `1 − t` on `[0,1]`, `1 − t + (t−1)²/2` on `[1,2]`, …, derived here by
/// exact polynomial integration.
#[test]
fn closed_form_lag_equation_and_breaking_points() {
    let pieces = method_of_steps(5);
    // sanity: the known first two pieces
    assert!((peval(&pieces[0], 0.3) - 0.7).abs() < 1e-15);
    assert!((peval(&pieces[1], 1.5) - (1.0 - 1.5 + 0.125)).abs() < 1e-15);
    let mut steps = StepTimes::default();
    let h = History::Constant(vec![1.0]);
    let sys = lag();
    let solver = solve_observed(&sys, &h, 0.0, 5.0, &opts(1e-10, 1e-12), &mut steps).unwrap();
    for &b in &[1.0, 2.0, 3.0, 4.0, 5.0] {
        assert!(
            steps.0.contains(&b),
            "breaking point {b} is not a step endpoint"
        );
    }
    let r = solve(&lag(), &h, 0.0, 5.0, 0.05, &opts(1e-10, 1e-12)).unwrap();
    assert_eq!(r.t.len(), 101);
    let mut worst: f64 = 0.0;
    for (t, x) in r.t.iter().zip(&r.x) {
        let k = (t.floor() as usize).min(4);
        worst = worst.max((x[0] - peval(&pieces[k], *t)).abs());
    }
    assert!(worst < 1e-9, "max error {worst:e}");
    assert!(solver.stats().breaking_points_hit >= 5);
}

/// Source: exact solution `cos t`, `−sin t` of the harmonic oscillator (no delays). The
/// global error of an error-per-step controlled 5(4) pair with local extrapolation scales
/// about linearly with the tolerance (Hairer, Nørsett & Wanner, §II.4).
#[test]
fn convergence_with_tolerance_ode() {
    struct Osc;
    impl DdeSystem for Osc {
        fn dim(&self) -> usize {
            2
        }
        fn delays(&self) -> &[f64] {
            &[]
        }
        fn rhs(&self, _t: f64, x: &[f64], _d: &[&[f64]], dx: &mut [f64]) {
            dx[0] = x[1];
            dx[1] = -x[0];
        }
    }
    let h = History::Constant(vec![1.0, 0.0]);
    let tols = [1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10];
    let errs: Vec<f64> = tols
        .iter()
        .map(|&tol| {
            let r = solve(&Osc, &h, 0.0, 10.0, 10.0, &opts(tol, tol)).unwrap();
            let x = r.x.last().unwrap();
            (x[0] - 10f64.cos()).abs().max((x[1] + 10f64.sin()).abs())
        })
        .collect();
    check_slope(&tols, &errs);
}

/// Source: exact solution `sin t` of `x' = ½ x(t − 3π/2) − ½ x(t − π/2)` with history
/// `sin t` (not a polynomial, so the method is not exact on it).
#[test]
fn convergence_with_tolerance_dde() {
    let sys = Sine([
        3.0 * std::f64::consts::FRAC_PI_2,
        std::f64::consts::FRAC_PI_2,
    ]);
    let h = sine_history();
    let tols = [1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10];
    let errs: Vec<f64> = tols
        .iter()
        .map(|&tol| {
            let r = solve(&sys, &h, 0.0, 10.0, 0.1, &opts(tol, tol)).unwrap();
            r.t.iter()
                .zip(&r.x)
                .map(|(t, x)| (x[0] - t.sin()).abs())
                .fold(0.0, f64::max)
        })
        .collect();
    check_slope(&tols, &errs);
}

/// `x' = ½ x(t − τ_1) − ½ x(t − τ_2)`, `y' = −y(t − τ_2)` (see the sine tests).
struct Sine([f64; 2]);
impl DdeSystem for Sine {
    fn dim(&self) -> usize {
        2
    }
    fn delays(&self) -> &[f64] {
        &self.0
    }
    fn rhs(&self, _t: f64, _x: &[f64], d: &[&[f64]], dx: &mut [f64]) {
        dx[0] = 0.5 * d[0][0] - 0.5 * d[1][0];
        dx[1] = -d[1][1];
    }
}

fn sine_history() -> History {
    History::Function(Box::new(|t, out| {
        out[0] = t.sin();
        out[1] = t.cos();
    }))
}

/// Least-squares slope of log(err) against log(tol) near 1, errors within 100× of tol.
fn check_slope(tols: &[f64], errs: &[f64]) {
    let n = tols.len() as f64;
    let lx: Vec<f64> = tols.iter().map(|t| t.ln()).collect();
    let ly: Vec<f64> = errs.iter().map(|e| e.max(1e-300).ln()).collect();
    let (mx, my) = (lx.iter().sum::<f64>() / n, ly.iter().sum::<f64>() / n);
    let sxy: f64 = lx.iter().zip(&ly).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = lx.iter().map(|x| (x - mx).powi(2)).sum();
    let slope = sxy / sxx;
    assert!(
        (0.7..=1.3).contains(&slope),
        "slope {slope}, errors {errs:?}"
    );
    for (t, e) in tols.iter().zip(errs) {
        assert!(*e < 100.0 * t, "error {e:e} at tol {t:e}");
    }
}

/// Principal branch of the Lambert W function for real `z ≥ −1/e` (Halley's iteration;
/// Corless et al., Adv. Comput. Math. 5 (1996), eq. 5.9). Independent of the solver.
fn lambert_w0(z: f64) -> f64 {
    let e = std::f64::consts::E;
    let mut w = if z < -0.25 {
        -1.0 + (2.0 * (e * z + 1.0)).sqrt()
    } else {
        (1.0 + z).ln()
    };
    for _ in 0..100 {
        let ew = w.exp();
        let f = w * ew - z;
        let dw = f / (ew * (w + 1.0) - (w + 2.0) * f / (2.0 * w + 2.0));
        w -= dw;
        if dw.abs() < 1e-15 * (1.0 + w.abs()) {
            break;
        }
    }
    w
}

/// Source: the rightmost characteristic root of `x' = a x + b x(t−τ)`,
/// `λ = a + W₀(bτ e^(−aτ))/τ` (Lambert W; Asl & Ulsoy, J. Dyn. Sys. Meas. Control 125
/// (2003)), is the asymptotic growth rate of the solution.
#[test]
fn growth_rate_matches_lambert_w_root() {
    for &(a, b, tau, t1) in &[
        (0.2f64, 0.3f64, 1.0f64, 30.0),
        (0.0, -0.3, 1.0, 30.0),
        (-0.5, 0.8, 0.7, 25.0),
    ] {
        let lambda = a + lambert_w0(b * tau * (-a * tau).exp()) / tau;
        // the root really solves the characteristic equation
        assert!((lambda - a - b * (-lambda * tau).exp()).abs() < 1e-13);
        let sys = Linear {
            a,
            b,
            tau: [tau],
            step_at: None,
        };
        let r = solve(
            &sys,
            &History::Constant(vec![1.0]),
            0.0,
            t1,
            1.0,
            &opts(1e-11, 1e-30),
        )
        .unwrap();
        let n = r.x.len();
        let rate = (r.x[n - 1][0] / r.x[n - 2][0]).ln() / (r.t[n - 1] - r.t[n - 2]);
        assert!(
            (rate - lambda).abs() < 1e-7,
            "a={a} b={b}: rate {rate} vs root {lambda}"
        );
    }
}

/// Source: method of steps for `x' = −x(t−1) + H(t − 0.37)`, `x = 0` for `t ≤ 0`:
/// `x = 0` before 0.37, `t − 0.37` on `[0.37, 1.37]`, `(t − 0.37) − (t − 1.37)²/2` on
/// `[1.37, 2.37]`, `… + (t − 2.37)³/6` on `[2.37, 3.37]`.
#[test]
fn input_step_and_its_propagation_are_hit_exactly() {
    let ts = 0.37;
    let sys = Linear {
        a: 0.0,
        b: -1.0,
        tau: [1.0],
        step_at: Some(ts),
    };
    let h = History::Constant(vec![0.0]);
    let o = opts(1e-10, 1e-12);
    let mut steps = StepTimes::default();
    solve_observed(&sys, &h, 0.0, 3.3, &o, &mut steps).unwrap();
    for b in [ts, ts + 1.0, ts + 1.0 + 1.0] {
        assert!(
            steps.0.iter().any(|&t| (t - b).abs() <= 1e-14),
            "{b} not a step endpoint"
        );
    }
    let exact = |t: f64| {
        let p = |s: f64| s.max(0.0);
        p(t - ts) - p(t - ts - 1.0).powi(2) / 2.0 + p(t - ts - 2.0).powi(3) / 6.0
    };
    let r = solve(&sys, &h, 0.0, 3.3, 0.1, &o).unwrap();
    assert_eq!(r.t.len(), 34);
    for (t, x) in r.t.iter().zip(&r.x) {
        assert!(
            (x[0] - exact(*t)).abs() < 1e-10,
            "t={t}: {} vs {}",
            x[0],
            exact(*t)
        );
    }
}

/// Source: exact solutions. With history `sin t`, `x' = ½ x(t − 3π/2) − ½ x(t − π/2)` is
/// solved by `sin t` (both terms equal `½ cos t`); with history `cos t`, `y' = −y(t − π/2)`
/// is solved by `cos t` (`−cos(t − π/2) = −sin t`). Tests two delays, a function history
/// and the full delayed state vector per delay.
#[test]
fn two_delays_function_history_exact_sine() {
    use std::f64::consts::FRAC_PI_2;
    let sys = Sine([3.0 * FRAC_PI_2, FRAC_PI_2]);
    let h = sine_history();
    let r = solve(&sys, &h, 0.0, 20.0, 0.25, &opts(1e-11, 1e-13)).unwrap();
    for (t, x) in r.t.iter().zip(&r.x) {
        assert!((x[0] - t.sin()).abs() < 1e-8, "t={t}");
        assert!((x[1] - t.cos()).abs() < 1e-8, "t={t}");
    }
}

/// Source: second algorithm — the `differential-equations` crate (0.7, DOPRI5 for DDEs with
/// Hermite history) on the Mackey–Glass equation `x' = β x_τ/(1 + x_τ^n) − γ x`
/// (Mackey & Glass, Science 197 (1977)) with β = 0.2, γ = 0.1, n = 10, τ = 17.
#[test]
fn mackey_glass_matches_differential_equations_crate() {
    use differential_equations::prelude::*;
    struct Mg;
    const BETA: f64 = 0.2;
    const GAMMA: f64 = 0.1;
    const N: f64 = 10.0;
    const TAU: f64 = 17.0;
    impl DdeSystem for Mg {
        fn dim(&self) -> usize {
            1
        }
        fn delays(&self) -> &[f64] {
            &[TAU]
        }
        fn rhs(&self, _t: f64, x: &[f64], d: &[&[f64]], dx: &mut [f64]) {
            let xd = d[0][0];
            dx[0] = BETA * xd / (1.0 + xd.powf(N)) - GAMMA * x[0];
        }
    }
    impl DDE<1, f64, Vec<f64>> for Mg {
        fn diff(&self, _t: f64, y: &Vec<f64>, yd: &[Vec<f64>; 1], dydt: &mut Vec<f64>) {
            let xd = yd[0][0];
            dydt[0] = BETA * xd / (1.0 + xd.powf(N)) - GAMMA * y[0];
        }
        fn lags(&self, _t: f64, _y: &Vec<f64>, lags: &mut [f64; 1]) {
            lags[0] = TAU;
        }
    }
    let t_end = 150.0;
    let r = solve(
        &Mg,
        &History::Constant(vec![0.5]),
        0.0,
        t_end,
        1.0,
        &opts(1e-10, 1e-12),
    )
    .unwrap();
    let phi = |_t: f64| vec![0.5];
    let other = IVP::dde(&Mg, 0.0, t_end, vec![0.5], phi)
        .t_eval(r.t.clone())
        .method(
            ExplicitRungeKutta::dopri5()
                .rtol(1e-12)
                .atol(1e-14)
                .max_delay(TAU),
        )
        .solve()
        .unwrap();
    assert!(other.t.len() >= r.t.len() - 1);
    let mut compared = 0;
    for (t, y) in other.t.iter().zip(&other.y) {
        if let Some(i) = r.t.iter().position(|s| (s - t).abs() < 1e-12) {
            assert!(
                (r.x[i][0] - y[0]).abs() < 1e-6,
                "t={t}: {} vs {}",
                r.x[i][0],
                y[0]
            );
            compared += 1;
        }
    }
    assert!(compared >= 140, "only {compared} common points");
}

/// Source: bound by construction — only segments ending after `t − τ_max` are kept, so the
/// stored count never exceeds the number of steps in any window of length τ_max, plus two
/// (the last step and the one reaching back past `t_prev − τ_max`).
/// `x' = −(π/2) x(t − 1)` has the undamped roots `±iπ/2`, so the solution keeps oscillating.
#[test]
fn memory_stays_bounded_on_long_horizon() {
    let sys = Linear {
        a: 0.0,
        b: -std::f64::consts::FRAC_PI_2,
        tau: [1.0],
        step_at: None,
    };
    let h = History::Constant(vec![1.0]);
    let mut steps = StepTimes::default();
    let solver = solve_observed(&sys, &h, 0.0, 1e4, &opts(1e-6, 1e-9), &mut steps).unwrap();
    let t = &steps.0;
    let mut window_max = 0;
    let mut lo = 0;
    for hi in 0..t.len() {
        while t[lo] < t[hi] - 1.0 {
            lo += 1;
        }
        window_max = window_max.max(hi - lo + 1);
    }
    let stats = solver.stats();
    assert!(stats.steps > 10_000);
    assert!(
        stats.max_history <= window_max + 2,
        "{} > {}",
        stats.max_history,
        window_max + 2
    );
    assert!(stats.max_history < 100);
    assert!(solver.history_len() <= stats.max_history);
}

#[test]
fn bad_input_is_an_error() {
    let h = History::Constant(vec![1.0]);
    let o = SolverOptions::default();
    let is_invalid = |r: Result<_, Error>| matches!(r, Err(Error::InvalidParameter { .. }));
    assert!(is_invalid(solve(&lag(), &h, 0.0, 0.0, 0.1, &o)));
    assert!(is_invalid(solve(&lag(), &h, 1.0, 0.5, 0.1, &o)));
    assert!(is_invalid(solve(&lag(), &h, 0.0, f64::NAN, 0.1, &o)));
    assert!(is_invalid(solve(&lag(), &h, 0.0, 1.0, 0.0, &o)));
    assert!(is_invalid(solve(&lag(), &h, 0.0, 1.0, f64::NAN, &o)));
    for tau in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let sys = Linear {
            a: 0.0,
            b: 1.0,
            tau: [tau],
            step_at: None,
        };
        assert!(
            is_invalid(solve(&sys, &h, 0.0, 1.0, 0.1, &o)),
            "tau = {tau}"
        );
    }
    for bad in [
        SolverOptions {
            rtol: f64::NAN,
            ..o.clone()
        },
        SolverOptions {
            rtol: 0.0,
            ..o.clone()
        },
        SolverOptions {
            atol: f64::NAN,
            ..o.clone()
        },
        SolverOptions {
            atol: -1.0,
            ..o.clone()
        },
        SolverOptions {
            h_max: Some(0.0),
            ..o.clone()
        },
        SolverOptions {
            h_init: Some(f64::NAN),
            ..o.clone()
        },
        SolverOptions {
            max_steps: 0,
            ..o.clone()
        },
    ] {
        assert!(
            is_invalid(solve(&lag(), &h, 0.0, 1.0, 0.1, &bad)),
            "{bad:?}"
        );
    }
    // wrong history dimension
    assert!(is_invalid(solve(
        &lag(),
        &History::Constant(vec![1.0, 2.0]),
        0.0,
        1.0,
        0.1,
        &o
    )));
    // non-finite history at t0
    assert!(is_invalid(solve(
        &lag(),
        &History::Constant(vec![f64::NAN]),
        0.0,
        1.0,
        0.1,
        &o
    )));
    // max_steps exceeded
    let few = SolverOptions {
        max_steps: 5,
        ..o.clone()
    };
    assert!(matches!(
        solve(&lag(), &h, 0.0, 100.0, 1.0, &few),
        Err(Error::Numerical(_))
    ));
}

/// Source: `x' = x²`, `x(0) = 1` has the solution `1/(1 − t)`, which blows up at `t = 1`;
/// the solver must stop with an error naming a time close to 1.
#[test]
fn blow_up_reports_time() {
    struct Blow;
    impl DdeSystem for Blow {
        fn dim(&self) -> usize {
            1
        }
        fn delays(&self) -> &[f64] {
            &[]
        }
        fn rhs(&self, _t: f64, x: &[f64], _d: &[&[f64]], dx: &mut [f64]) {
            dx[0] = x[0] * x[0];
        }
    }
    let r = solve(
        &Blow,
        &History::Constant(vec![1.0]),
        0.0,
        2.0,
        0.1,
        &opts(1e-8, 1e-8),
    );
    match r {
        Err(Error::Numerical(msg)) => {
            let t: f64 = msg
                .split("t = ")
                .nth(1)
                .and_then(|s| s.split([' ', ')']).next())
                .and_then(|s| s.parse().ok())
                .unwrap_or_else(|| panic!("no time in `{msg}`"));
            assert!((t - 1.0).abs() < 1e-3, "{msg}");
        }
        other => panic!("expected a numerical error, got {other:?}"),
    }
}

/// A right-hand side that is NaN at the start is reported, not integrated.
#[test]
fn non_finite_rhs_is_an_error() {
    let sys = Linear {
        a: f64::NAN,
        b: 0.0,
        tau: [1.0],
        step_at: None,
    };
    let h = History::Constant(vec![1.0]);
    let r = DdeSolver::new(&sys, &h, 0.0, 1.0, &Default::default());
    assert!(matches!(r, Err(Error::Numerical(_))));
}

/// Source: a second run of the same solver with full lookups: a system that declares it reads
/// only part of a delayed state (`delayed_components`) gets bit-identical results, and the
/// parts it does not declare are not needed by it.
#[test]
fn delayed_components_subset_matches_full_lookup() {
    /// `x1' = −x2(t − 1)`, `x2' = x1` (reads only component 1 of the delayed state).
    struct Pair {
        partial: bool,
    }
    impl DdeSystem for Pair {
        fn dim(&self) -> usize {
            2
        }
        fn delays(&self) -> &[f64] {
            &[1.0]
        }
        fn rhs(&self, _t: f64, x: &[f64], d: &[&[f64]], dx: &mut [f64]) {
            dx[0] = -d[0][1];
            dx[1] = x[0];
        }
        fn delayed_components(&self, _j: usize) -> std::ops::Range<usize> {
            if self.partial { 1..2 } else { 0..2 }
        }
    }
    let h = History::Constant(vec![1.0, 0.5]);
    let o = opts(1e-9, 1e-12);
    let full = solve(&Pair { partial: false }, &h, 0.0, 20.0, 0.1, &o).unwrap();
    let part = solve(&Pair { partial: true }, &h, 0.0, 20.0, 0.1, &o).unwrap();
    assert_eq!(full.x, part.x);
    assert_eq!(full.stats, part.stats);
    // a range outside the state is a typed error
    struct Bad;
    impl DdeSystem for Bad {
        fn dim(&self) -> usize {
            1
        }
        fn delays(&self) -> &[f64] {
            &[1.0]
        }
        fn rhs(&self, _t: f64, _x: &[f64], _d: &[&[f64]], dx: &mut [f64]) {
            dx[0] = 0.0;
        }
        fn delayed_components(&self, _j: usize) -> std::ops::Range<usize> {
            0..2
        }
    }
    let h1 = History::Constant(vec![0.0]);
    assert!(matches!(
        DdeSolver::new(&Bad, &h1, 0.0, 1.0, &o),
        Err(Error::InvalidParameter { .. })
    ));
}

/// Source: closed form by the method of steps (Bellen & Zennaro 2003, §2.1): `x' = −x(t − 1)`,
/// `x = 1` for `t ≤ 0` gives `x = 1 − t` on `[0, 1]` and `1 − t + (t − 1)²/2` on `[1, 2]`; the
/// second state is `z = t` (`z' = 1`, history `z = t`). Interleaved queries at `s`, `s − 1` and
/// `s − 0.5` from an observer, one component at a time, match the closed forms.
#[test]
fn eval_range_interleaved_queries_match_closed_form() {
    struct LagClock;
    impl DdeSystem for LagClock {
        fn dim(&self) -> usize {
            2
        }
        fn delays(&self) -> &[f64] {
            &[1.0]
        }
        fn rhs(&self, _t: f64, _x: &[f64], d: &[&[f64]], dx: &mut [f64]) {
            dx[0] = -d[0][0];
            dx[1] = 1.0;
        }
    }
    let exact = |t: f64| {
        if t <= 0.0 {
            1.0
        } else if t <= 1.0 {
            1.0 - t
        } else {
            1.0 - t + 0.5 * (t - 1.0) * (t - 1.0)
        }
    };
    let h = History::Function(Box::new(|t, out| {
        out[0] = 1.0;
        out[1] = t;
    }));
    let o = opts(1e-11, 1e-13);
    let mut checked = 0;
    let mut worst: f64 = 0.0;
    let mut obs = |s: &DdeSolver<'_>| {
        let (a, b) = (s.t_prev(), s.t());
        for th in [0.25, 0.5, 0.75, 1.0] {
            let t = a + th * (b - a);
            for q in [t, t - 1.0, t - 0.5] {
                let (mut x, mut z) = ([0.0], [0.0]);
                s.eval_range(q, 0..1, &mut x).unwrap();
                s.eval_range(q, 1..2, &mut z).unwrap();
                worst = worst.max((x[0] - exact(q)).abs()).max((z[0] - q).abs());
                checked += 1;
            }
        }
    };
    solve_observed(&LagClock, &h, 0.0, 2.0, &o, &mut obs).unwrap();
    assert!(checked > 30, "{checked}");
    assert!(worst < 1e-9, "worst {worst:e}");
    // bad ranges and lengths are typed errors
    let s = DdeSolver::new(&LagClock, &h, 0.0, 2.0, &o).unwrap();
    let mut one = [0.0];
    assert!(matches!(
        s.eval_range(0.0, 1..3, &mut one),
        Err(Error::InvalidParameter { .. })
    ));
    assert!(matches!(
        s.eval_range(0.0, 0..2, &mut one),
        Err(Error::InvalidParameter { .. })
    ));
}
