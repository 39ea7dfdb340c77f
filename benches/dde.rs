//! Benchmark of the DDE integrator (`delaystab::sim::dde`) on a 6-state linear delayed loop:
//! the paper's third-order plant `G = 0.0646/((s − 1.1772)(s² + 10.51 s + 29.26))` in
//! controllable canonical form with the predictor–controller of eq. (13) (`k = 600`, poles
//! −1, −3, −5), plant delay τ = 0.28, model delay τ̂ = 0.25 (two delays), a unit reference step
//! at 0 and a −2 input disturbance at 50, over 100 time units, output every 0.01.
//!
//! Criterion reports time per solve and, through the throughput, accepted steps per second.
//! Run with `cargo bench --bench dde`.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use delaystab::sim::dde::{DdeSystem, History, SolverOptions, solve};
use std::hint::black_box;

/// Plant + predictor, states `[x (3), x̂ (3)]`, delays `[τ, τ̂]`.
struct PredictorLoop {
    a: [f64; 3], // monic denominator s³ + a2 s² + a1 s + a0 as [a0, a1, a2]
    c0: f64,     // C = [c0, 0, 0]
    f: [f64; 3],
    k: f64,
    delays: [f64; 2],
    t_dist: f64,
}

impl PredictorLoop {
    fn paper() -> Self {
        let (p, q1, q0) = (1.1772, 10.51, 29.26);
        // (s − p)(s² + q1 s + q0)
        let a = [-p * q0, q0 - p * q1, q1 - p];
        // (s + 1)(s + 3)(s + 5) = s³ + 9 s² + 23 s + 15; F = desired − actual coefficients
        let f = [15.0 - a[0], 23.0 - a[1], 9.0 - a[2]];
        PredictorLoop {
            a,
            c0: 0.0646,
            f,
            k: 600.0,
            delays: [0.28, 0.25],
            t_dist: 50.0,
        }
    }
}

impl DdeSystem for PredictorLoop {
    fn dim(&self) -> usize {
        6
    }
    fn delays(&self) -> &[f64] {
        &self.delays
    }
    fn rhs(&self, t: f64, x: &[f64], d: &[&[f64]], dx: &mut [f64]) {
        let r = 1.0;
        let dist = if t >= self.t_dist { -2.0 } else { 0.0 };
        let y = self.c0 * d[0][0]; // C x(t − τ)
        let y_hat = self.c0 * d[1][3]; // C x̂(t − τ̂)
        let u = r - (self.f[0] * x[3] + self.f[1] * x[4] + self.f[2] * x[5]);
        let a = &self.a;
        // plant
        dx[0] = x[1];
        dx[1] = x[2];
        dx[2] = -a[0] * x[0] - a[1] * x[1] - a[2] * x[2] + u + dist;
        // predictor
        dx[3] = x[4];
        dx[4] = x[5];
        dx[5] = -a[0] * x[3] - a[1] * x[4] - a[2] * x[5] + u + self.k * (y - y_hat);
    }
    fn discontinuities(&self) -> Vec<f64> {
        vec![self.t_dist]
    }
}

fn bench(c: &mut Criterion) {
    let sys = PredictorLoop::paper();
    let hist = History::Constant(vec![0.0; 6]);
    let reference = solve(
        &sys,
        &hist,
        0.0,
        100.0,
        0.01,
        &SolverOptions {
            rtol: 1e-13,
            atol: 1e-15,
            ..Default::default()
        },
    )
    .expect("reference run");
    let mut group = c.benchmark_group("dde_predictor_loop_6_states_100_time_units");
    for rtol in [1e-6, 1e-9] {
        let opts = SolverOptions {
            rtol,
            atol: rtol * 1e-3,
            ..Default::default()
        };
        let r = solve(&sys, &hist, 0.0, 100.0, 0.01, &opts).expect("run");
        let err =
            r.x.iter()
                .zip(&reference.x)
                .map(|(a, b)| (a[0] - b[0]).abs() * sys.c0)
                .fold(0.0, f64::max);
        eprintln!(
            "rtol {rtol:e}: {} steps, {} rejected, {} rhs evals, max |y − y_ref| = {err:.2e}, \
             y(100) = {:.6}",
            r.stats.steps,
            r.stats.rejected,
            r.stats.rhs_evals,
            r.x.last().map(|x| x[0] * sys.c0).unwrap_or(f64::NAN)
        );
        group.throughput(Throughput::Elements(r.stats.steps as u64));
        group.bench_function(format!("rtol={rtol:e}"), |b| {
            b.iter(|| solve(black_box(&sys), &hist, 0.0, 100.0, 0.01, &opts).expect("run"))
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
