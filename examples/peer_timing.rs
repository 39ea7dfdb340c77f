//! Our side of the peer benchmarks (`bench/run_peers.sh`, issues 3 and 5): prints JSON timings.
//!
//! ```text
//! cargo run --release --example peer_timing -- [--reference bench/results/fig7_reference.csv]
//!     [--tol RTOL:ATOL]... [--min-time SECONDS] [--skip-fig7]
//! ```
//!
//! 1. **Rightmost roots** of the paper's static loop `D(s) + k N(s) e^(−τs)`
//!    (G(s) = 0.0646/((s − 1.1772)(s² + 10.51 s + 29.26)), k = 600, τ = 0.25) with
//!    [`closed_loop_roots`]: fastest call over at least `--min-time` seconds, the roots
//!    and their residuals (the peers' script compares them with its reference set).
//! 2. **Fig. 7 scenario with the 12 % delay mismatch** (`bench/fig7_mismatch.toml`:
//!    predictor–controller k = 600, poles {−1, −3, −5}, τ = 0.28, τ̂ = 0.25, outer PID
//!    kp = 108, ki = 0.3, kd = 0.8 on the measurement; r = 1 from t = 0, d = −2 from t = 50 and
//!    −4 from t = 100; t ∈ [0, 150], output grid 0.01), integration alone, at each tolerance:
//!    its wall time, steps, and the max error of y and u against the method-of-steps reference
//!    CSV written by `bench/fig7_reference.py` (skipped with a note if the file is missing).
//!
//! The Fig. 7 run goes through the scenario runner ([`Loop::simulate`] on the TOML of
//! [`fig7_toml`]: assembly + integration + the sampled signals, no spectrum, no output
//! formatting) — `wall_s`. It is cross-checked against a direct [`DdeSystem`] (`Fig7` below:
//! controllable canonical form, the equations of `bench/jitcdde_fig7.py`, reading only the
//! delayed components it needs) integrated with [`dde::solve`] — `direct_wall_s`, what the
//! integrator costs with a lean right-hand side (the runner's rhs is the general loop model).

use std::time::Instant;

use delaystab::lti::Plant;
use delaystab::poly::Poly;
use delaystab::sim::dde::{self, DdeSystem, History, SolverOptions};
use delaystab::sim::model::Loop;
use delaystab::stability::roots::{RootsOptions, closed_loop_roots};

const NUM: f64 = 0.0646;
/// Delay of the static loop whose rightmost roots are timed.
const ROOTS_TAU: f64 = 0.25;
const K_INJ: f64 = 600.0;
const TAU: f64 = 0.28;
const TAU_HAT: f64 = 0.25;
const KP: f64 = 108.0;
const KI: f64 = 0.3;
const KD: f64 = 0.8;
/// Disturbance steps (cumulative): −2 from t = 50, −4 from t = 100.
const T_DIST: [f64; 2] = [50.0, 100.0];
const D_STEP: f64 = -2.0;
const R_STEP: f64 = 1.0;
const T_END: f64 = 150.0;
const DT_OUT: f64 = 0.01;

/// The Fig. 7 scenario in the scenario-file format of issue 3, at the given tolerances.
fn fig7_toml(rtol: f64, atol: f64) -> String {
    let [t1, t2] = T_DIST;
    format!(
        r#"[plant]
transfer = "0.0646/((s-1.1772)*(s^2+10.51*s+29.26))"
delay = {TAU}

[controller]
type = "predictor"
gain = {K_INJ}
poles = [-1.0, -3.0, -5.0]
model_delay = {TAU_HAT}
reference_gain = "none"
[controller.pid]
kp = {KP}
ki = {KI}
kd = {KD}

[[input]]
kind = "reference"
at = 0.0
value = {R_STEP}
[[input]]
kind = "disturbance"
at = {t1}
value = {D_STEP}
[[input]]
kind = "disturbance"
at = {t2}
value = {D_STEP}

[simulation]
t_end = {T_END}
output_step = {DT_OUT}
rtol = {rtol:e}
atol = {atol:e}
"#
    )
}

/// Monic denominator (s − 1.1772)(s² + 10.51 s + 29.26), ascending `[d0, d1, d2, 1]`.
fn denominator() -> [f64; 4] {
    let (a, b1, b0) = (-1.1772, 10.51, 29.26);
    [a * b0, b0 + a * b1, b1 + a, 1.0]
}

/// The Fig. 7 closed loop, state `[x (3), x̂ (3), ∫e]`, controllable canonical form.
struct Fig7 {
    d: [f64; 4],
    f: [f64; 3],
    delays: Vec<f64>,
}

impl Fig7 {
    fn new() -> Self {
        let d = denominator();
        // eig(A − BF) = {−1, −3, −5}: desired s³ + 9s² + 23s + 15.
        let f = [15.0 - d[0], 23.0 - d[1], 9.0 - d[2]];
        let delays = if TAU == TAU_HAT {
            vec![TAU]
        } else {
            vec![TAU, TAU_HAT]
        };
        Fig7 { d, f, delays }
    }

    /// `A z` for the companion matrix, component i.
    fn a_row(&self, z: &[f64], i: usize) -> f64 {
        match i {
            0 => z[1],
            1 => z[2],
            _ => -self.d[0] * z[0] - self.d[1] * z[1] - self.d[2] * z[2],
        }
    }

    /// `u = v − F x̂` from the current state and the delayed plant state.
    fn control(&self, x: &[f64], x_del: &[f64]) -> f64 {
        let y = NUM * x_del[0];
        let dy = NUM * x_del[1]; // y' = C A x(t − τ), since CB = 0
        let v = KP * (R_STEP - y) + KI * x[6] - KD * dy;
        v - (self.f[0] * x[3] + self.f[1] * x[4] + self.f[2] * x[5])
    }
}

impl DdeSystem for Fig7 {
    fn dim(&self) -> usize {
        7
    }
    fn delays(&self) -> &[f64] {
        &self.delays
    }
    fn rhs(&self, t: f64, x: &[f64], delayed: &[&[f64]], dx: &mut [f64]) {
        let x_del = delayed[0];
        let xh_del = delayed[delayed.len() - 1];
        let dist = D_STEP * T_DIST.iter().filter(|&&at| t >= at).count() as f64;
        let u = self.control(x, x_del);
        let y = NUM * x_del[0];
        let innov = K_INJ * (y - NUM * xh_del[3]);
        for i in 0..3 {
            let b = if i == 2 { 1.0 } else { 0.0 };
            dx[i] = self.a_row(&x[0..3], i) + b * (u + dist);
            dx[3 + i] = self.a_row(&x[3..6], i) + b * (u + innov);
        }
        dx[6] = R_STEP - y;
    }
    fn discontinuities(&self) -> Vec<f64> {
        T_DIST.to_vec()
    }
    /// The rhs reads x(t − τ)[0..3] (y, y') and x̂(t − τ̂)[3] (ŷ).
    fn delayed_components(&self, j: usize) -> std::ops::Range<usize> {
        match (self.delays.len(), j) {
            (1, _) => 0..6,
            (_, 0) => 0..3,
            _ => 3..6,
        }
    }
}

/// y(t) = C x(t − τ) and u(t) on the output grid (τ is a whole number of grid steps).
fn outputs(sys: &Fig7, x: &[Vec<f64>]) -> (Vec<f64>, Vec<f64>) {
    let lag = (TAU / DT_OUT).round() as usize;
    let zero = [0.0; 7];
    let mut y = Vec::with_capacity(x.len());
    let mut u = Vec::with_capacity(x.len());
    for i in 0..x.len() {
        let xd: &[f64] = if i >= lag { &x[i - lag] } else { &zero };
        y.push(NUM * xd[0]);
        u.push(sys.control(&x[i], xd));
    }
    (y, u)
}

/// `(t, y, u)` columns of the reference CSV (`#` comment lines and a header are skipped).
fn read_reference(path: &str) -> Option<(Vec<f64>, Vec<f64>)> {
    let text = std::fs::read_to_string(path).ok()?;
    let (mut y, mut u) = (Vec::new(), Vec::new());
    for line in text.lines() {
        if line.starts_with('#') || line.starts_with('t') || line.trim().is_empty() {
            continue;
        }
        let cols: Vec<f64> = line
            .split(',')
            .filter_map(|c| c.trim().parse().ok())
            .collect();
        if cols.len() != 3 {
            return None;
        }
        y.push(cols[1]);
        u.push(cols[2]);
    }
    Some((y, u))
}

fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(p, q)| (p - q).abs())
        .fold(0.0, f64::max)
}

/// Calls `f` repeatedly for at least `min_time` seconds (and at least 3 times after a
/// warm-up); returns the fastest call in seconds (robust against load from other processes).
fn time_it<T>(min_time: f64, mut f: impl FnMut() -> T) -> (f64, T) {
    let mut last = f(); // warm-up
    let start = Instant::now();
    let mut n = 0u32;
    let mut best = f64::INFINITY;
    while n < 3 || start.elapsed().as_secs_f64() < min_time {
        let t0 = Instant::now();
        last = f();
        best = best.min(t0.elapsed().as_secs_f64());
        n += 1;
    }
    (best, last)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut reference = String::from("bench/results/fig7_reference.csv");
    let mut tols: Vec<(f64, f64)> = Vec::new();
    let mut min_time = 0.5;
    let mut skip_fig7 = false;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--reference" => reference = args.next().ok_or("--reference needs a path")?,
            "--tol" => {
                let v = args.next().ok_or("--tol needs RTOL:ATOL")?;
                let (r, t) = v.split_once(':').ok_or("--tol needs RTOL:ATOL")?;
                tols.push((r.parse()?, t.parse()?));
            }
            "--min-time" => min_time = args.next().ok_or("--min-time needs seconds")?.parse()?,
            "--skip-fig7" => skip_fig7 = true,
            other => return Err(format!("unknown argument {other}").into()),
        }
    }
    if tols.is_empty() {
        tols = vec![(1e-6, 1e-9), (1e-9, 1e-12)];
    }

    // 1. Rightmost roots of the static loop.
    let d = denominator();
    let plant = Plant::new(Poly::constant(NUM), Poly::new(d.to_vec()), ROOTS_TAU)?;
    let opts = RootsOptions {
        count: 6,
        ..RootsOptions::default()
    };
    let (t_roots, rr) = time_it(min_time, || closed_loop_roots(&plant, K_INJ, &opts));
    let rr = rr?;
    let max_res = rr.roots.iter().map(|c| c.residual).fold(0.0, f64::max);
    let roots_json = serde_json::json!({
        "time_s": t_roots,
        "nodes": rr.nodes,
        "count": rr.roots.len(),
        "max_residual": max_res,
        "roots": rr.roots.iter().map(|c| [c.s.re, c.s.im]).collect::<Vec<_>>(),
    });

    // 2. Fig. 7 scenario.
    let fig7_json = if skip_fig7 {
        serde_json::json!({"skipped": "--skip-fig7"})
    } else {
        let sys = Fig7::new();
        let history = History::Constant(vec![0.0; 7]);
        let refdata = read_reference(&reference);
        let mut runs = Vec::new();
        let mut runner_error = None;
        let mut cross_check = 0.0_f64;
        for &(rtol, atol) in &tols {
            let so = SolverOptions {
                rtol,
                atol,
                ..SolverOptions::default()
            };
            // Direct system (always run: fallback and cross-check).
            let (wall_d, res) = time_it(min_time, || {
                dde::solve(&sys, &history, 0.0, T_END, DT_OUT, &so)
            });
            let res = res?;
            let (y_d, u_d) = outputs(&sys, &res.x);
            let mut stats = (wall_d, res.stats.steps, res.stats.rejected, "direct");
            let direct = (wall_d, res.stats.steps);
            let (mut y, mut u) = (y_d.clone(), u_d);
            // Scenario runner, when it supports the scenario.
            let lp = Loop::from_toml_str(&fig7_toml(rtol, atol))?;
            match lp.simulate() {
                Err(e) => runner_error = Some(e.to_string()),
                Ok(_) => {
                    let (wall_r, rr) = time_it(min_time, || lp.simulate());
                    let rr = rr?;
                    y = rr.samples.iter().map(|s| s.y).collect();
                    u = rr.samples.iter().map(|s| s.u).collect();
                    if y.len() == y_d.len() {
                        cross_check = cross_check.max(max_abs_diff(&y, &y_d));
                    }
                    stats = (wall_r, rr.steps, rr.rejected_steps, "runner");
                }
            }
            let (wall, steps, rejected, via) = stats;
            let mut run = serde_json::json!({
                "rtol": rtol, "atol": atol, "wall_s": wall, "via": via,
                "steps": steps, "rejected": rejected,
                "direct_wall_s": direct.0, "direct_steps": direct.1,
                "steps_per_s": steps as f64 / wall,
                "y_final": y.last().copied().unwrap_or(f64::NAN),
            });
            if let Some((yr, ur)) = &refdata {
                if yr.len() == y.len() {
                    run["max_err_y"] = max_abs_diff(&y, yr).into();
                    run["max_err_u"] = max_abs_diff(&u, ur).into();
                } else {
                    run["max_err_y"] = serde_json::Value::Null;
                    run["note"] =
                        format!("reference has {} rows, run {}", yr.len(), y.len()).into();
                }
            }
            runs.push(run);
        }
        let mut j = serde_json::json!({
            "method": "Dormand-Prince 5(4), 4th-order continuous extension, breaking points",
            "reference": if refdata.is_some() { reference.clone() } else { format!("{reference} (missing: no errors)") },
            "runs": runs,
        });
        match runner_error {
            Some(e) => j["runner_error"] = e.into(),
            None => j["direct_vs_runner_max_diff_y"] = cross_check.into(),
        }
        j
    };

    let out = serde_json::json!({
        "crate": "delaystab",
        "version": env!("CARGO_PKG_VERSION"),
        "roots": roots_json,
        "fig7": fig7_json,
    });
    println!("{}", serde_json::to_string_pretty(&out)?);
    Ok(())
}
