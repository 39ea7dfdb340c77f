//! The differential harness's slow library calls (docs/verification.md, P1): exact gain sets of
//! plants with a double pole at the origin, and margins at tiny gains and large delays.
//! `cargo bench --bench slow_calls`; single-call timings with the answers:
//! `cargo run --release --example slow_cases`.

use criterion::{Criterion, criterion_group, criterion_main};
use delaystab::freq::margins::margins;
use delaystab::lti::Plant;
use delaystab::poly::Poly;
use delaystab::stability::gains::stabilizing_gains;
use std::hint::black_box;

/// Ascending coefficients, as the harness writes them.
fn plant(num: &[f64], den: &[f64], tau: f64) -> Plant {
    Plant::new(Poly::new(num.to_vec()), Poly::new(den.to_vec()), tau).unwrap()
}

fn bench(c: &mut Criterion) {
    let origin2_small = plant(
        &[-0.05551],
        &[0.0, 0.0, 0.366589103, 0.7011398647, -0.32987736, 1.0],
        3.943e-5,
    );
    let origin2_large = plant(
        &[-23.633, -31.741, -7.6913, 4.7615, 2.4295, 0.2925],
        &[0.0, 0.0, 0.178349, -0.293102, 1.860556, -2.990932, 1.0],
        110.0,
    );
    c.bench_function("gains/double_origin_tau_3.9e-5", |b| {
        b.iter(|| stabilizing_gains(black_box(&origin2_small)).unwrap())
    });
    c.bench_function("gains/double_origin_tau_110", |b| {
        b.iter(|| stabilizing_gains(black_box(&origin2_large)).unwrap())
    });
    let cases = [
        (
            "margins/double_origin_tau_110_k_0.1232",
            origin2_large.clone(),
            0.1232,
        ),
        (
            "margins/0.6_s_tau_7721_k_1.7e-10",
            plant(&[0.6], &[0.0, 1.0], 7721.0),
            1.667e-10,
        ),
        (
            "margins/26.66_s_tau_0.0818_k_3.8e-6",
            plant(&[26.66], &[0.0, 1.0], 0.08181),
            3.751e-6,
        ),
        (
            "margins/second_order_tau_1706_k_-2.6e-5",
            plant(&[5.423], &[0.05408, -0.5199, 1.0], 1706.0),
            -2.608e-5,
        ),
    ];
    for (name, p, k) in &cases {
        c.bench_function(name, |b| b.iter(|| margins(black_box(p), *k).unwrap()));
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().without_plots().sample_size(10).measurement_time(std::time::Duration::from_secs(3)).warm_up_time(std::time::Duration::from_millis(500));
    targets = bench
}
criterion_main!(benches);
