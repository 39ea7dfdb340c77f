//! Scaling of the Monte Carlo sweep with cores (issue 5, item 3): the same sweep (paper's
//! design, Fig. 6 scenario, spread 0.16, with simulations) on 1 and on 2 rayon threads, best
//! of 3 wall-clock runs each; prints the speed-up and checks the two results are identical.
//!
//! Run: `cargo bench --bench sweep` (`SWEEP_SAMPLES=N` to change the 400 samples).

use delaystab::analysis::sweep::{SweepOptions, sweep};
use delaystab::sim::model::Loop;
use std::time::Instant;

fn main() {
    let sc = Loop::from_toml_str(include_str!("../examples/fig6_nominal.toml"))
        .expect("example scenario");
    let samples = std::env::var("SWEEP_SAMPLES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(400);
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut reports = Vec::new();
    let mut best = Vec::new();
    for threads in [1usize, 2] {
        let opts = SweepOptions {
            samples,
            spread: 0.16,
            seed: 1,
            simulate: true,
            threads: Some(threads),
            ..Default::default()
        };
        let mut t_best = f64::INFINITY;
        for _ in 0..3 {
            let t = Instant::now();
            let r = sweep(&sc, &opts, None).expect("sweep");
            t_best = t_best.min(t.elapsed().as_secs_f64());
            reports.push(r);
        }
        println!(
            "sweep/{samples} samples, {threads} thread(s): {:.3} s ({:.1} samples/s)",
            t_best,
            samples as f64 / t_best
        );
        best.push(t_best);
    }
    assert!(
        reports.windows(2).all(|w| w[0] == w[1]),
        "results differ between runs or thread counts"
    );
    println!(
        "speed-up 1 → 2 threads: {:.2}× (ideal 2×; {cores} cores available); results identical",
        best[0] / best[1]
    );
}
