//! Cost of the exact PID sets and of tuning (issue 10, item 6), against what a user does
//! otherwise: a grid search of the spectral abscissa.
//! - `pid/region_kikd`: the (ki, kd) set of the paper's third-order plant at kp = 700 in the
//!   window ki ∈ [−300, 900], kd ∈ [−20, 40] (exact polygons);
//! - `pid/grid_kikd_40x40`: the spectral abscissa on a 40 × 40 grid of the same window
//!   (1600 points: a 30 × 60 raster resolves the region's edges no better than 1/40 of the
//!   window, whereas the polygons are exact);
//! - `pid/tune_pid_abscissa`: `tune --controller pid --objective abscissa` (no step response);
//! - `pid/grid_pid_abscissa_12^3`: a 12 × 12 × 12 spectral grid of the same objective.

use criterion::{Criterion, criterion_group, criterion_main};
use delaystab::analysis::tune::{ControllerKind, Objective, TuneOptions, tune};
use delaystab::design::pid_region::{PidLoop, Plane, RegionOptions, Window, pid_region};
use delaystab::lti::parse_plant;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let plant = parse_plant("0.0646/((s-1.1772)*(s^2+10.51*s+29.26))*exp(-0.25*s)").unwrap();
    let lp = PidLoop::alone(&plant).unwrap();
    let opts = RegionOptions {
        window: Some(Window::new((-300.0, 900.0), (-20.0, 40.0)).unwrap()),
        ..RegionOptions::default()
    };
    let mut g = c.benchmark_group("pid");
    g.sample_size(10);
    g.bench_function("region_kikd", |b| {
        b.iter(|| pid_region(black_box(&lp), Plane::KiKd { kp: 700.0 }, &opts).unwrap())
    });
    g.bench_function("region_kikd_auto_window", |b| {
        b.iter(|| {
            pid_region(
                black_box(&lp),
                Plane::KiKd { kp: 700.0 },
                &RegionOptions::default(),
            )
            .unwrap()
        })
    });
    g.bench_function("grid_kikd_40x40", |b| {
        b.iter(|| {
            let mut n = 0;
            for i in 0..40 {
                for j in 0..40 {
                    let ki = -300.0 + 1200.0 * (i as f64 + 0.5) / 40.0;
                    let kd = -20.0 + 60.0 * (j as f64 + 0.5) / 40.0;
                    if lp
                        .spectral_count(700.0, ki, kd)
                        .map_or(false, |c| c.1 < 0.0)
                    {
                        n += 1;
                    }
                }
            }
            n
        })
    });
    let p3 = parse_plant("1/((s-1)*(s+2)*(s+3))*exp(-0.1*s)").unwrap();
    let lp3 = PidLoop::alone(&p3).unwrap();
    let topts = TuneOptions {
        step: false,
        ..TuneOptions::default()
    };
    g.bench_function("tune_pid_abscissa", |b| {
        b.iter(|| {
            tune(
                black_box(&p3),
                ControllerKind::Pid,
                Objective::Abscissa,
                &topts,
            )
            .unwrap()
        })
    });
    g.bench_function("grid_pid_abscissa_12^3", |b| {
        b.iter(|| {
            let mut best = f64::INFINITY;
            for i in 0..12 {
                for j in 0..12 {
                    for l in 0..12 {
                        let kp = 6.0 + 60.0 * (i as f64 + 0.5) / 12.0;
                        let ki = 60.0 * (j as f64 + 0.5) / 12.0;
                        let kd = 20.0 * (l as f64 + 0.5) / 12.0;
                        best = best.min(
                            lp3.spectral_count(kp, ki, kd)
                                .map_or(f64::INFINITY, |c| c.1),
                        );
                    }
                }
            }
            best
        })
    });
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = bench
}
criterion_main!(benches);
