//! Criterion benchmarks of `stability::roots`: the paper's loop (third order, τ = 0.25,
//! k = 600) by the scalar and the matrix path, and the cost of `rightmost_roots` against the
//! Chebyshev discretisation size N.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use delaystab::lti::{DelayEquation, Plant};
use delaystab::poly::Poly;
use delaystab::stability::roots::{
    RootsOptions, closed_loop_roots, rightmost_roots, spectral_abscissa,
};
use faer::Mat;
use std::hint::black_box;

fn paper_plant() -> Plant {
    let den = &Poly::new(vec![-1.1772, 1.0]) * &Poly::new(vec![29.26, 10.51, 1.0]);
    Plant::new(Poly::constant(0.0646), den, 0.25).expect("paper plant")
}

fn bench_paper(c: &mut Criterion) {
    let plant = paper_plant();
    let opts = RootsOptions::default();
    c.bench_function("closed_loop_roots/paper k=600 count=6", |b| {
        b.iter(|| closed_loop_roots(black_box(&plant), black_box(600.0), &opts).unwrap())
    });
    c.bench_function("spectral_abscissa/paper k=600", |b| {
        b.iter(|| spectral_abscissa(black_box(&plant), black_box(600.0)).unwrap())
    });
    let eq = DelayEquation::static_feedback(&plant, 600.0).unwrap();
    c.bench_function("rightmost_roots/paper k=600 count=6 (det Δ path)", |b| {
        b.iter(|| rightmost_roots(black_box(&eq), &opts).unwrap())
    });
}

fn bench_nodes(c: &mut Criterion) {
    let plant = paper_plant();
    let eq = DelayEquation::static_feedback(&plant, 600.0).unwrap();
    // A full-rank 3×3 system with two delays (history of size 3N).
    let a0 = Mat::from_fn(3, 3, |i, j| {
        if i == j {
            -1.0
        } else {
            0.3 * (i as f64 - j as f64)
        }
    });
    let a1 = Mat::from_fn(3, 3, |i, j| if i == j { -0.8 } else { 0.2 });
    let a2 = Mat::from_fn(3, 3, |i, j| 0.1 * (i + 2 * j) as f64 - 0.3);
    let full = DelayEquation::new(a0, vec![(1.0, a1), (0.6, a2)]).unwrap();
    let mut g = c.benchmark_group("rightmost_roots vs N");
    // count 2: the cost is then mostly the eigenproblem of size d + rN.
    for n in [16usize, 24, 32, 48, 64, 96, 128] {
        let opts = RootsOptions {
            count: 2,
            nodes: Some(n),
        };
        g.bench_with_input(BenchmarkId::new("paper loop (size 3+N)", n), &n, |b, _| {
            b.iter(|| rightmost_roots(black_box(&eq), &opts).ok())
        });
        g.bench_with_input(
            BenchmarkId::new("3x3 two delays (size 3+3N)", n),
            &n,
            |b, _| b.iter(|| rightmost_roots(black_box(&full), &opts).ok()),
        );
    }
    g.finish();
}

criterion_group!(benches, bench_paper, bench_nodes);
criterion_main!(benches);
