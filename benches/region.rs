//! Cost of the exact stabilisability region (issue 5, item 1): one point (interlacing, and a
//! resonant pair with three θ intervals) and a 20 × 20 grid; the per-point cost should not
//! depend on the grid size (linear sweep cost).

use criterion::{Criterion, criterion_group, criterion_main};
use delaystab::stability::region::{region_sweep, stabilizability_limit};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    c.bench_function("region/limit_cstr", |b| {
        b.iter(|| stabilizability_limit(black_box(0.9714), black_box(4.595)).unwrap())
    });
    c.bench_function("region/limit_resonant", |b| {
        b.iter(|| stabilizability_limit(black_box(0.02), black_box(15.0)).unwrap())
    });
    let mut g = c.benchmark_group("region/sweep");
    g.sample_size(10);
    for n in [10usize, 20] {
        g.bench_function(format!("{n}x{n}"), |b| {
            b.iter(|| region_sweep(0.0..=2.0, 0.2..=20.0, n, n, &|_, _| {}).unwrap())
        });
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = bench
}
criterion_main!(benches);
