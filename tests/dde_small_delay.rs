//! The DDE integrator at delays far below its step ("overlapping" steps, Bellen & Zennaro
//! 2003, §4.3): the solution tends to the delay-free one, and the step count stays bounded.
//!
//! Oracles: the delay-free closed form (scalar exponential; matrix exponential by Taylor
//! series with scaling and squaring, written here) with a derived `O(τ)` bound; a
//! method-of-steps classical RK4 whose step divides τ; the `differential-equations` crate.

use delaystab::sim::dde::{DdeSystem, History, SolverOptions, StepTimes, solve_observed};

const RTOL: f64 = 1e-8;
const ATOL: f64 = 1e-10;

fn opts() -> SolverOptions {
    SolverOptions {
        rtol: RTOL,
        atol: ATOL,
        ..Default::default()
    }
}

/// `x' = a x − b x(t − τ)` (no delay: `x' = (a − b) x`), `x = 1` for `t ≤ 0`.
struct Scalar {
    a: f64,
    b: f64,
    delays: Vec<f64>,
}

impl DdeSystem for Scalar {
    fn dim(&self) -> usize {
        1
    }
    fn delays(&self) -> &[f64] {
        &self.delays
    }
    fn rhs(&self, _t: f64, x: &[f64], d: &[&[f64]], dx: &mut [f64]) {
        let xd = if d.is_empty() { x[0] } else { d[0][0] };
        dx[0] = self.a * x[0] - self.b * xd;
    }
}

/// The paper's plant `G = 0.0646/((s − 1.1772)(s² + 10.51 s + 29.26))` in controllable
/// canonical form, `y = c0 x_0`, static loop `u = k (r − y(t − τ))`, `x = 0` for `t ≤ 0`,
/// reference `r = 1` from 0 and `r = 0.5` from `T_JUMP`.
struct Loop {
    a: [f64; 3],
    delays: Vec<f64>,
}

const C0: f64 = 0.0646;
const K: f64 = 700.0;
const T_JUMP: f64 = 2.0;
const T_END: f64 = 5.0;

fn reference(t: f64) -> f64 {
    if t >= T_JUMP { 0.5 } else { 1.0 }
}

impl Loop {
    fn new(delays: Vec<f64>) -> Self {
        let (p, q1, q0) = (1.1772, 10.51, 29.26);
        Loop {
            a: [-p * q0, q0 - p * q1, q1 - p],
            delays,
        }
    }
    fn f(&self, t: f64, x: &[f64], xd0: f64, dx: &mut [f64]) {
        let u = K * (reference(t) - C0 * xd0);
        let a = &self.a;
        dx[0] = x[1];
        dx[1] = x[2];
        dx[2] = -a[0] * x[0] - a[1] * x[1] - a[2] * x[2] + u;
    }
}

impl DdeSystem for Loop {
    fn dim(&self) -> usize {
        3
    }
    fn delays(&self) -> &[f64] {
        &self.delays
    }
    fn rhs(&self, t: f64, x: &[f64], d: &[&[f64]], dx: &mut [f64]) {
        let xd0 = if d.is_empty() { x[0] } else { d[0][0] };
        self.f(t, x, xd0, dx);
    }
    fn discontinuities(&self) -> Vec<f64> {
        vec![T_JUMP]
    }
}

/// Solution on the grid `0, 0.01, …, T_END` and the accepted step count (and endpoints).
fn run(sys: &dyn DdeSystem, x0: Vec<f64>) -> (Vec<(f64, Vec<f64>)>, usize, Vec<f64>) {
    let h = History::Constant(x0);
    let mut grid = Vec::new();
    let mut times = StepTimes::default();
    let mut next = 0usize;
    let mut obs = |s: &delaystab::sim::dde::DdeSolver<'_>| {
        times.0.push(s.t());
        let mut v = vec![0.0; s.state().len()];
        while (next as f64) * 0.01 <= s.t() + 1e-12 && next <= 500 {
            let tg = next as f64 * 0.01;
            s.eval(tg, &mut v).unwrap();
            grid.push((tg, v.clone()));
            next += 1;
        }
    };
    let solver = solve_observed(sys, &h, 0.0, T_END, &opts(), &mut obs).unwrap();
    assert_eq!(grid.len(), 501);
    (grid, solver.stats().steps, times.0)
}

// ---- 4×4 matrix exponential (Taylor, scaling and squaring) ----

type M4 = [[f64; 4]; 4];

fn mul(a: &M4, b: &M4) -> M4 {
    let mut c = [[0.0; 4]; 4];
    for i in 0..4 {
        for j in 0..4 {
            c[i][j] = (0..4).map(|l| a[i][l] * b[l][j]).sum();
        }
    }
    c
}

fn expm(a: &M4, t: f64) -> M4 {
    let norm: f64 = a
        .iter()
        .map(|r| r.iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max)
        * t.abs();
    let sq = (norm.max(1e-300).log2().ceil().max(0.0) as i32) + 4;
    let s = t / 2f64.powi(sq);
    let mut e = [[0.0; 4]; 4];
    let mut term = [[0.0; 4]; 4];
    for i in 0..4 {
        e[i][i] = 1.0;
        term[i][i] = 1.0;
    }
    for k in 1..30 {
        term = mul(&term, a);
        for row in term.iter_mut() {
            for v in row.iter_mut() {
                *v *= s / k as f64;
            }
        }
        for i in 0..4 {
            for j in 0..4 {
                e[i][j] += term[i][j];
            }
        }
    }
    for _ in 0..sq {
        e = mul(&e, &e);
    }
    e
}

/// Delay-free closed loop `x' = (A − B k C) x + B k r` with `r` carried as a 4th state.
fn closed_loop_generator(lp: &Loop) -> M4 {
    let a = &lp.a;
    [
        [0.0, 1.0, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0],
        [-a[0] - K * C0, -a[1], -a[2], K],
        [0.0; 4],
    ]
}

/// Delay-free output `y = c0 x_0` on the grid `0, 0.01, …, T_END` (exact, piecewise in r).
fn delay_free_output(lp: &Loop) -> Vec<f64> {
    let g = closed_loop_generator(lp);
    let e = expm(&g, 0.01);
    let mut z = [0.0, 0.0, 0.0, 1.0];
    let mut y = vec![0.0];
    for i in 1..=500 {
        let mut zn = [0.0; 4];
        for r in 0..4 {
            zn[r] = (0..4).map(|c| e[r][c] * z[c]).sum();
        }
        z = zn;
        if i == 200 {
            z[3] = 0.5; // the reference step at T_JUMP = 2 (a grid point)
        }
        y.push(C0 * z[0]);
    }
    y
}

/// Source: first-order perturbation bound. With `e = x_τ − x_0`,
/// `e' = (a − b) e + b (x_τ(t) − x_τ(t − τ))`, so for `a − b < 0`
/// `|e| ≤ b τ sup|x_τ'| / (b − a)`; `sup|x_τ'| ≤ 2 sup|x_0'| = 2 (b − a)` for small τ, hence
/// `|e| ≤ 2 b τ`, plus a global integration error of at most `100 (atol + rtol)`.
#[test]
fn scalar_tends_to_delay_free_exponential() {
    let (a, b) = (1.0, 3.0);
    let (_, ode_steps, _) = run(
        &Scalar {
            a,
            b,
            delays: vec![],
        },
        vec![1.0],
    );
    for tau in [1e-9, 1e-6, 1e-4] {
        let sys = Scalar {
            a,
            b,
            delays: vec![tau],
        };
        let (grid, steps, _) = run(&sys, vec![1.0]);
        let bound = 2.0 * b * tau + 100.0 * (ATOL + RTOL);
        for (t, x) in &grid {
            let exact = ((a - b) * t).exp();
            assert!(
                (x[0] - exact).abs() <= bound,
                "τ = {tau:e}, t = {t}: {} vs {exact}",
                x[0]
            );
        }
        // Method of steps (h ≤ τ) would need T_END/τ ≥ 5·10⁴ steps.
        assert!(
            steps <= 10 * ode_steps,
            "τ = {tau:e}: {steps} steps, delay-free {ode_steps}"
        );
    }
}

/// Source: closed form (matrix exponential) of the delay-free loop and a first-order
/// perturbation bound. With `e = x_τ − x_0`, `e' = M e + B k c0 (x_τ,0(t) − x_τ,0(t − τ))`, so
/// `|y_τ − y_0| ≤ k ‖g‖₁ τ sup|y_τ'|` with `g(t) = c0 C e^{Mt} B` (impulse response from the
/// plant input to `y` in the delay-free loop, `‖g‖₁` its L¹ norm, computed here); the
/// bound uses `2 sup|y_0'|` for `sup|y_τ'|`, plus `100 (atol + rtol · max|x|)` for the
/// integration. The reference step at 2 must be a step endpoint.
#[test]
fn paper_loop_tends_to_delay_free_matrix_exponential() {
    let ode = Loop::new(vec![]);
    let (_, ode_steps, _) = run(&ode, vec![0.0; 3]);
    let y0 = delay_free_output(&ode);
    // ‖g‖₁ over [0, 40] (the loop's slowest pole is about −1: the tail is negligible).
    let g = closed_loop_generator(&ode);
    let dt = 1e-3;
    let e = expm(&g, dt);
    let mut z = [0.0, 0.0, 1.0, 0.0]; // e^{Mt} B
    let mut l1 = 0.0;
    for _ in 0..40_000 {
        let mut zn = [0.0; 4];
        for r in 0..4 {
            zn[r] = (0..4).map(|c| e[r][c] * z[c]).sum();
        }
        l1 += 0.5 * dt * C0 * (z[0].abs() + zn[0].abs());
        z = zn;
    }
    let dy_max = y0
        .windows(2)
        .map(|w| ((w[1] - w[0]) / 0.01).abs())
        .fold(0.0, f64::max);
    let x_max = y0.iter().map(|v| v.abs() / C0).fold(0.0, f64::max);
    for tau in [1e-9, 1e-6, 1e-4] {
        let sys = Loop::new(vec![tau]);
        let (grid, steps, times) = run(&sys, vec![0.0; 3]);
        let bound = K * l1 * tau * 2.0 * dy_max + 100.0 * C0 * (ATOL + RTOL * x_max);
        for ((t, x), y) in grid.iter().zip(&y0) {
            let yt = C0 * x[0];
            assert!(
                (yt - y).abs() <= bound,
                "τ = {tau:e}, t = {t}: {yt} vs {y} (bound {bound:e})"
            );
        }
        assert!(
            times.contains(&T_JUMP),
            "τ = {tau:e}: no step ends at the input step"
        );
        assert!(
            steps <= 10 * ode_steps,
            "τ = {tau:e}: {steps} steps, delay-free {ode_steps}"
        );
    }
}

/// Method of steps with classical RK4 of step `H = τ / m`: the delayed arguments `t − τ`,
/// `t + H/2 − τ`, `t + H − τ` are grid points or midpoints of past steps, the midpoints from
/// the cubic Hermite interpolant (error `O(H⁴)`, the order of RK4). Returns `x` on the grid
/// `0, 0.01, …` (`0.01` a multiple of `H`).
fn rk4_method_of_steps(
    f: &dyn Fn(f64, &[f64], &[f64], &mut [f64]),
    x0: &[f64],
    tau: f64,
    m: usize,
    t_end: f64,
) -> Vec<Vec<f64>> {
    let n = x0.len();
    let h = tau / m as f64;
    let steps = (t_end / h).round() as usize;
    let per_out = (0.01 / h).round() as usize;
    // xs[i]: state at i·H; mids[i]: state at (i + 1/2)·H.
    let mut xs: Vec<Vec<f64>> = vec![x0.to_vec()];
    let mut mids: Vec<Vec<f64>> = Vec::new();
    let delayed = |xs: &Vec<Vec<f64>>, mids: &Vec<Vec<f64>>, i: isize, half: bool| -> Vec<f64> {
        // state at (i + half/2)·H − τ = (i − m + half/2)·H
        let j = i - m as isize;
        if j < 0 {
            x0.to_vec()
        } else if half {
            mids[j as usize].clone()
        } else {
            xs[j as usize].clone()
        }
    };
    let mut out = vec![x0.to_vec()];
    let mut k = vec![vec![0.0; n]; 4];
    let mut tmp = vec![0.0; n];
    for i in 0..steps {
        let t = i as f64 * h;
        let x = xs[i].clone();
        let d0 = delayed(&xs, &mids, i as isize, false);
        let dm = delayed(&xs, &mids, i as isize, true);
        let d1 = delayed(&xs, &mids, i as isize + 1, false);
        // Inputs are right-continuous: evaluate just inside the step.
        let (tl, tr) = (t + 1e-9 * h, t + h - 1e-9 * h);
        f(tl, &x, &d0, &mut k[0]);
        for c in 0..n {
            tmp[c] = x[c] + 0.5 * h * k[0][c];
        }
        f(t + 0.5 * h, &tmp, &dm, &mut k[1]);
        for c in 0..n {
            tmp[c] = x[c] + 0.5 * h * k[1][c];
        }
        f(t + 0.5 * h, &tmp, &dm, &mut k[2]);
        for c in 0..n {
            tmp[c] = x[c] + h * k[2][c];
        }
        f(tr, &tmp, &d1, &mut k[3]);
        let xn: Vec<f64> = (0..n)
            .map(|c| x[c] + h / 6.0 * (k[0][c] + 2.0 * k[1][c] + 2.0 * k[2][c] + k[3][c]))
            .collect();
        // Hermite midpoint: (x0 + x1)/2 + H (f0 − f1)/8, with one-sided derivatives.
        let mut f0 = vec![0.0; n];
        f(tl, &x, &d0, &mut f0);
        let mut f1 = vec![0.0; n];
        f(tr, &xn, &d1, &mut f1);
        mids.push(
            (0..n)
                .map(|c| 0.5 * (x[c] + xn[c]) + h * (f0[c] - f1[c]) / 8.0)
                .collect(),
        );
        xs.push(xn);
        if (i + 1) % per_out == 0 {
            out.push(xs[i + 1].clone());
        }
    }
    out
}

/// Source: second algorithms — a method-of-steps RK4 (step τ/20) written here, and the
/// `differential-equations` crate's DOPRI5 for DDEs — at τ = 10⁻², where steps straddle
/// the delay after the first few breaking points.
#[test]
fn delay_of_a_hundredth_matches_method_of_steps_rk4_and_crate() {
    use differential_equations::prelude::*;
    let tau = 1e-2;
    // scalar
    let (a, b) = (1.0, 3.0);
    let sys = Scalar {
        a,
        b,
        delays: vec![tau],
    };
    let (grid, _, _) = run(&sys, vec![1.0]);
    let f = |_t: f64, x: &[f64], d: &[f64], dx: &mut [f64]| dx[0] = a * x[0] - b * d[0];
    let reference = rk4_method_of_steps(&f, &[1.0], tau, 20, T_END);
    for ((t, x), r) in grid.iter().zip(&reference) {
        assert!((x[0] - r[0]).abs() < 1e-7, "t = {t}: {} vs {}", x[0], r[0]);
    }
    // the loop
    let lp = Loop::new(vec![tau]);
    let (grid, _, _) = run(&lp, vec![0.0; 3]);
    let f = |t: f64, x: &[f64], d: &[f64], dx: &mut [f64]| lp.f(t, x, d[0], dx);
    let reference = rk4_method_of_steps(&f, &[0.0; 3], tau, 20, T_END);
    let scale = reference.iter().map(|r| r[0].abs()).fold(0.0, f64::max);
    for ((t, x), r) in grid.iter().zip(&reference) {
        assert!(
            (x[0] - r[0]).abs() < 1e-6 * scale,
            "t = {t}: {} vs {}",
            x[0],
            r[0]
        );
    }
    // the crate, on the loop
    struct Crate<'a>(&'a Loop, f64);
    impl DDE<1, f64, Vec<f64>> for Crate<'_> {
        fn diff(&self, t: f64, y: &Vec<f64>, yd: &[Vec<f64>; 1], dydt: &mut Vec<f64>) {
            self.0.f(t, y, yd[0][0], dydt);
        }
        fn lags(&self, _t: f64, _y: &Vec<f64>, lags: &mut [f64; 1]) {
            lags[0] = self.1;
        }
    }
    let t_eval: Vec<f64> = grid.iter().map(|g| g.0).collect();
    let phi = |_t: f64| vec![0.0; 3];
    let cr = Crate(&lp, tau);
    let other = IVP::dde(&cr, 0.0, T_END, vec![0.0; 3], phi)
        .t_eval(t_eval)
        .method(
            ExplicitRungeKutta::dopri5()
                .rtol(1e-11)
                .atol(1e-13)
                .max_delay(tau),
        )
        .solve()
        .unwrap();
    let mut compared = 0;
    for (t, y) in other.t.iter().zip(&other.y) {
        if let Some((_, x)) = grid.iter().find(|g| (g.0 - t).abs() < 1e-12) {
            assert!(
                (x[0] - y[0]).abs() < 1e-6 * scale,
                "t = {t}: {} vs {}",
                x[0],
                y[0]
            );
            compared += 1;
        }
    }
    assert!(compared >= 400, "only {compared} common points");
}
