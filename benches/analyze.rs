//! Cost of the exact analysis: D-subdivision alone, with the spectral confirmation, and the
//! whole `analyze` (paper conditions + exact set + best gain), for the paper's CSTR plant and
//! a 5th-order plant.

use criterion::{Criterion, criterion_group, criterion_main};
use delaystab::lti::Plant;
use delaystab::poly::Poly;
use delaystab::stability::gains::{
    GainOptions, analyze, stabilizing_gains, stabilizing_gains_with,
};
use delaystab::stability::paper::PaperCondition;
use std::hint::black_box;

fn plants() -> Vec<(&'static str, Plant)> {
    let d = &Poly::new(vec![-1.1772, 1.0]) * &Poly::new(vec![29.26, 10.51, 1.0]);
    let cstr = Plant::new(Poly::constant(0.0646), d, 0.25).unwrap();
    let fifth = Plant::new(
        Poly::from_descending(&[2.0, 3.0]),
        Poly::from_descending(&[1.0, 4.0, 8.0, 9.0, 5.0, -1.0]),
        0.1,
    )
    .unwrap();
    vec![("cstr", cstr), ("fifth_order", fifth)]
}

fn bench(c: &mut Criterion) {
    let no_confirm = GainOptions {
        confirm: false,
        unstable_checks: 0,
    };
    for (name, p) in plants() {
        c.bench_function(&format!("paper_condition/{name}"), |b| {
            b.iter(|| PaperCondition::of(black_box(&p)).unwrap())
        });
        c.bench_function(&format!("d_subdivision/{name}"), |b| {
            b.iter(|| stabilizing_gains_with(black_box(&p), &no_confirm).unwrap())
        });
        c.bench_function(&format!("stabilizing_gains/{name}"), |b| {
            b.iter(|| stabilizing_gains(black_box(&p)).unwrap())
        });
        c.bench_function(&format!("analyze/{name}"), |b| {
            b.iter(|| analyze(black_box(&p)).unwrap())
        });
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().without_plots().sample_size(20).measurement_time(std::time::Duration::from_secs(2)).warm_up_time(std::time::Duration::from_millis(500));
    targets = bench
}
criterion_main!(benches);
