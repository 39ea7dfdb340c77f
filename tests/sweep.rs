//! Monte Carlo sweeps: determinism for a fixed seed (twice, and with 1 and 2
//! threads), shards merged in any order equal the single run bit for bit,
//! the zero-spread sweep against the nominal spectrum computed independently, the
//! parametrisation of a general plant, and the CLI.

use delaystab::analysis::sweep::*;
use delaystab::lti::parse_plant;
use delaystab::sim::model::Loop;
use delaystab::stability::roots::{RootsOptions, closed_loop_roots};

fn paper() -> Loop {
    Loop::from_toml_str(include_str!("../examples/fig6_nominal.toml")).unwrap()
}

fn opts(samples: usize, spread: f64, threads: Option<usize>, simulate: bool) -> SweepOptions {
    SweepOptions {
        samples,
        spread,
        seed: 42,
        simulate,
        threads,
        ..Default::default()
    }
}

#[test]
fn deterministic_for_a_seed_whatever_the_threads() {
    let sc = paper();
    let a = sweep(&sc, &opts(24, 0.16, Some(1), true), None).unwrap();
    let b = sweep(&sc, &opts(24, 0.16, Some(2), true), None).unwrap();
    let c = sweep(&sc, &opts(24, 0.16, Some(2), true), None).unwrap();
    assert_eq!(a, b);
    assert_eq!(b, c);
    let all = |o: &SweepOptions| sweep_samples(&sc, o, 0..24).unwrap();
    let (ra, rb) = (
        all(&opts(24, 0.16, Some(1), true)),
        all(&opts(24, 0.16, Some(2), true)),
    );
    assert_eq!(ra, rb);
    // Another seed draws other samples.
    let d = sweep(
        &sc,
        &SweepOptions {
            seed: 43,
            ..opts(24, 0.16, Some(2), false)
        },
        None,
    )
    .unwrap();
    assert_ne!(a, d);
    let rd = sweep_samples(
        &sc,
        &SweepOptions {
            seed: 43,
            ..opts(24, 0.16, Some(2), false)
        },
        0..1,
    )
    .unwrap();
    assert_ne!(ra[0].values, rd[0].values);
    // Every factor lies in [1 − s, 1 + s].
    for r in &ra {
        for (v, p) in r.values.iter().zip(&a.parameters) {
            let f = v / p.nominal;
            assert!((0.84..=1.16).contains(&f), "{} factor {f}", p.name);
        }
    }
    let names: Vec<&str> = a.parameters.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["alpha", "a", "2zeta_wn", "wn2", "tau"]);
}

/// Source: paper eq. (15) / Theorem 1: with τ̂ = τ and the exact model, the spectrum is
/// eig(A − BF) ∪ roots of D(s) + k N(s) e^(−τs), so σ = max(−1, σ of the static loop at
/// k = 600), computed here by the scalar quasi-polynomial path (an independent algorithm).
#[test]
fn zero_spread_is_the_nominal_design() {
    let sc = paper();
    let r = sweep(&sc, &opts(6, 0.0, None, true), None).unwrap();
    let records = sweep_samples(&sc, &opts(6, 0.0, None, true), 0..6).unwrap();
    let plant = parse_plant("0.0646/((s-1.1772)*(s^2+10.51*s+29.26))")
        .unwrap()
        .with_delay(0.25)
        .unwrap();
    let stat = closed_loop_roots(&plant, 600.0, &RootsOptions::default()).unwrap();
    let expect = stat.spectral_abscissa.max(-1.0);
    assert_eq!(r.fraction_stable, 1.0);
    for s in &records {
        assert!(
            (s.spectral_abscissa - expect).abs() < 1e-10,
            "{} vs {expect}",
            s.spectral_abscissa
        );
        assert!(s.settling_time.is_some());
    }
    assert_eq!(r.settling_time.unwrap().min, r.settling_time.unwrap().max);
}

/// Shards `[0, a) + [a, b) + [b, N)` merged in every order (and through JSON, as a remote
/// worker returns them) equal the single-process sweep bit for bit; the statistics equal an
/// independent computation from the per-sample records (exact type-7 quantiles, counts, the
/// worst sample by a linear scan).
#[test]
fn shards_merged_in_any_order_equal_the_single_run() {
    let sc = paper();
    let o = opts(30, 0.16, Some(2), true);
    let whole = sweep(&sc, &o, None).unwrap();
    let cuts = [(0, 7), (7, 19), (19, 30)];
    let parts: Vec<SweepPartial> = cuts
        .iter()
        .map(|&(lo, hi)| {
            let p = sweep_shard(&sc, &o, lo..hi).unwrap();
            let json = serde_json::to_string(&p).unwrap();
            serde_json::from_str::<SweepPartial>(&json).unwrap()
        })
        .collect();
    for order in [
        [0, 1, 2],
        [2, 1, 0],
        [1, 0, 2],
        [1, 2, 0],
        [2, 0, 1],
        [0, 2, 1],
    ] {
        let mut it = order.iter().map(|&i| parts[i].clone());
        let mut m = it.next().unwrap();
        for p in it {
            m = m.merge(p).unwrap();
        }
        let r = m.finish().unwrap();
        assert_eq!(r, whole, "order {order:?}");
        assert_eq!(
            serde_json::to_string(&r).unwrap(),
            serde_json::to_string(&whole).unwrap()
        );
    }
    // ((a + b) + c) = (a + (b + c)).
    let left = parts[0]
        .clone()
        .merge(parts[1].clone())
        .unwrap()
        .merge(parts[2].clone())
        .unwrap();
    let right = parts[0]
        .clone()
        .merge(parts[1].clone().merge(parts[2].clone()).unwrap())
        .unwrap();
    assert_eq!(left.finish().unwrap(), right.finish().unwrap());
    // Against the records.
    let rec = sweep_samples(&sc, &o, 0..30).unwrap();
    let sig: Vec<f64> = rec.iter().map(|s| s.spectral_abscissa).collect();
    let q = Quantiles::of(&sig).unwrap();
    assert_eq!(whole.spectral_abscissa.p50, q.p50);
    assert_eq!(whole.stable, rec.iter().filter(|s| s.stable).count());
    let worst = rec
        .iter()
        .max_by(|a, b| {
            a.spectral_abscissa
                .total_cmp(&b.spectral_abscissa)
                .then(b.index.cmp(&a.index))
        })
        .unwrap();
    assert_eq!(whole.worst_case.index, worst.index);
    assert_eq!(whole.worst_cases.len(), WORST_KEPT);
    assert!(
        whole
            .worst_cases
            .windows(2)
            .all(|w| w[0].spectral_abscissa >= w[1].spectral_abscissa)
    );
}

/// Incomplete, overlapping or foreign shards are refused with a typed error.
#[test]
fn shard_misuse_is_refused() {
    let sc = paper();
    let o = opts(10, 0.1, None, false);
    let a = sweep_shard(&sc, &o, 0..6).unwrap();
    let b = sweep_shard(&sc, &o, 4..10).unwrap();
    let inv = |r: delaystab::Result<SweepReport>| {
        assert!(
            matches!(r, Err(delaystab::Error::InvalidParameter { .. })),
            "{r:?}"
        )
    };
    inv(a.clone().finish());
    assert!(a.clone().merge(b).is_err());
    let other = sweep_shard(
        &sc,
        &SweepOptions {
            seed: 9,
            ..o.clone()
        },
        6..10,
    )
    .unwrap();
    assert!(a.clone().merge(other).is_err());
    assert!(sweep_shard(&sc, &o, 5..11).is_err());
    assert!(
        sweep(
            &sc,
            &SweepOptions {
                samples: usize::MAX,
                ..o.clone()
            },
            None
        )
        .is_err()
    );
}

#[test]
fn general_plant_perturbs_every_coefficient() {
    let sc = Loop::from_toml_str(
        "[plant]\ntransfer = \"(s+2)/((s-1)*(s+3))\"\ndelay = 0.05\n[controller]\n\
         type = \"static\"\ngain = 3.0\n[simulation]\nt_end = 5.0\n",
    )
    .unwrap();
    let r = sweep(&sc, &opts(16, 0.1, None, false), None).unwrap();
    let names: Vec<&str> = r.parameters.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["n0", "n1", "d0", "d1", "tau"]);
    assert_eq!(r.parameters[2].nominal, -3.0);
}

#[test]
fn bad_options_and_progress() {
    let sc = paper();
    assert!(matches!(
        sweep(&sc, &opts(0, 0.1, None, false), None),
        Err(delaystab::Error::InvalidParameter { .. })
    ));
    assert!(sweep(&sc, &opts(4, 1.5, None, false), None).is_err());
    assert!(sweep(&sc, &opts(4, 0.1, Some(0), false), None).is_err());
    let n = std::sync::atomic::AtomicUsize::new(0);
    let cb = |_: usize| {
        n.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    };
    sweep(&sc, &opts(5, 0.1, None, false), Some(&cb)).unwrap();
    assert_eq!(n.into_inner(), 5);
}

/// The first-order loop `1/(s − 1)·e^(−0.5 s)`, `u = r − k y` (k = 1.5).
fn first_order() -> Loop {
    Loop::from_toml_str(include_str!("../bench/sweep_first_order.toml")).unwrap()
}

fn with_params(samples: usize, specs: &[&str]) -> SweepOptions {
    SweepOptions {
        samples,
        seed: 5,
        simulate: false,
        params: specs
            .iter()
            .map(|s| ParamSpread::parse(s).unwrap())
            .collect(),
        ..Default::default()
    }
}

/// Source: closed form for the first-order class. With `s − a + kα e^(−τs) = 0` (a = α = 1,
/// τ = 0.5) a root crosses the imaginary axis at s = 0 for kα = a and at s = jω₀ for
/// `kα = √(a² + ω₀²)` with `tan(ω₀τ) = ω₀/a`, `ω₀τ ∈ (0, π/2)` (Lemma 1's interval, aτ < 1):
/// stable ⇔ `a < kα < √(a² + ω₀²)`. The fraction of stable samples of k uniform on
/// [0.5, 3] equals the interval's measure in [0.5, 3] / 2.5 within 4 binomial SDs.
#[test]
fn gain_sweep_matches_the_exact_first_order_interval() {
    let (a, tau) = (1.0f64, 0.5f64);
    // ω₀ by bisection on tan(ωτ) − ω/a over (0, π/(2τ)).
    let f = |w: f64| (w * tau).tan() - w / a;
    let (mut lo, mut hi) = (1e-9, std::f64::consts::FRAC_PI_2 / tau - 1e-9);
    for _ in 0..200 {
        let m = 0.5 * (lo + hi);
        if f(m) > 0.0 { hi = m } else { lo = m }
    }
    let k_max = (a * a + lo * lo).sqrt();
    let p = (k_max.min(3.0) - a.max(0.5)) / 2.5;
    let n = 1500;
    let r = sweep(
        &first_order(),
        &with_params(n, &["controller.gain=uniform:0.5:3"]),
        None,
    )
    .unwrap();
    let sd = (p * (1.0 - p) / n as f64).sqrt();
    assert!(
        (r.fraction_stable - p).abs() < 4.0 * sd,
        "{} vs {p} ± {sd}",
        r.fraction_stable
    );
    assert_eq!(r.parameters.len(), 1);
    assert_eq!(r.parameters[0].nominal, 1.5);
    // Only the gain varied: every worst case lies outside (1, k_max).
    for w in &r.worst_cases {
        let k = w.parameters[0].value;
        assert!((0.5..=3.0).contains(&k) && !(a < k && k < k_max), "{k}");
    }
}

/// Source: closed form — at fixed k > a the delay margin of `s − a + k e^(−τs)` is
/// `τ_max = arccos(a/k)/√(k² − a²)` (the crossing at ω = √(k² − a²)); τ uniform on [0.3, 1]
/// gives the fraction (τ_max − 0.3)/0.7 within 4 binomial SDs.
#[test]
fn delay_sweep_matches_the_exact_delay_margin() {
    let (a, k) = (1.0f64, 1.5f64);
    let tau_max = (a / k).acos() / (k * k - a * a).sqrt();
    let p = (tau_max - 0.3) / 0.7;
    let n = 1500;
    let r = sweep(
        &first_order(),
        &with_params(n, &["plant.delay=uniform:0.3:1"]),
        None,
    )
    .unwrap();
    let sd = (p * (1.0 - p) / n as f64).sqrt();
    assert!(
        (r.fraction_stable - p).abs() < 4.0 * sd,
        "{} vs {p} ± {sd}",
        r.fraction_stable
    );
}

/// Source: the laws' moments — normal draws (Box–Muller) have the given mean and SD within
/// 4 standard errors; relative uniform draws lie in nominal·[1 − P, 1 + P]; fixed parameters
/// stay nominal (the spectrum of the nominal loop where nothing varies).
#[test]
fn laws_and_fixed_parameters() {
    let lp = first_order();
    let n = 4000u64;
    let o = with_params(
        n as usize,
        &["controller.gain=normal:1.5:0.1", "plant.a=uniform±10%"],
    );
    let s = sweep_samples(&lp, &o, 0..n).unwrap();
    let g: Vec<f64> = s.iter().map(|x| x.values[0]).collect();
    let mean = g.iter().sum::<f64>() / n as f64;
    let var = g.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    assert!((mean - 1.5).abs() < 4.0 * 0.1 / (n as f64).sqrt(), "{mean}");
    assert!(
        (var.sqrt() - 0.1).abs() < 4.0 * 0.1 / (2.0 * n as f64).sqrt(),
        "{}",
        var.sqrt()
    );
    assert!(s.iter().all(|x| (0.9..=1.1).contains(&x.values[1])));
    let none = sweep(
        &lp,
        &with_params(3, &["controller.gain=uniform:1.5:1.5"]),
        None,
    )
    .unwrap();
    assert_eq!(none.spectral_abscissa.min, none.nominal_spectral_abscissa);
    assert_eq!(none.spectral_abscissa.max, none.nominal_spectral_abscissa);
}

/// Bad specifications and names are typed input errors.
#[test]
fn bad_param_specs_are_refused() {
    for spec in [
        "gain",
        "plant.delay",
        "foo.bar=uniform:0:1",
        "plant.delay=uniform:1:0",
        "plant.delay=normal:1:-1",
        "plant.delay=uniform±5",
        "plant.delay=triangle:0:1",
        "plant.delay=uniform:0:inf",
    ] {
        assert!(
            matches!(
                ParamSpread::parse(spec),
                Err(delaystab::Error::InvalidParameter { .. })
            ),
            "{spec}"
        );
    }
    let lp = first_order();
    for specs in [
        &["plant.wn2=uniform:1:2"][..],
        &["controller.pid.kp=uniform:1:2"],
        &["plant.tau=uniform:0:1", "plant.delay=uniform:0:1"],
    ] {
        assert!(
            matches!(
                sweep(&lp, &with_params(4, specs), None),
                Err(delaystab::Error::InvalidParameter { .. })
            ),
            "{specs:?}"
        );
    }
}

/// Above the exact limit the quantiles come from the bins and stay within the stated
/// relative error of the exact type-7 quantiles of the same samples (a second computation
/// from the records); min, max and mean stay exact; shards still equal the single run.
#[test]
fn large_sweep_quantiles_within_the_stated_accuracy() {
    let lp = first_order();
    let n = EXACT_LIMIT + 1500;
    let o = SweepOptions {
        samples: n,
        spread: 0.16,
        seed: 3,
        simulate: false,
        ..Default::default()
    };
    let r = sweep(&lp, &o, None).unwrap();
    let rec = sweep_samples(&lp, &o, 0..n as u64).unwrap();
    let sig: Vec<f64> = rec.iter().map(|s| s.spectral_abscissa).collect();
    let q = Quantiles::of(&sig).unwrap();
    let b = r.spectral_abscissa;
    assert_eq!(b.relative_error, BIN_RELATIVE_ERROR);
    assert_eq!((b.min, b.max, b.count), (q.min, q.max, n as u64));
    assert!((b.mean - q.mean).abs() <= 1e-15 * q.mean.abs());
    for (x, e) in [(b.p5, q.p5), (b.p50, q.p50), (b.p95, q.p95)] {
        assert!(
            (x - e).abs() <= b.relative_error * e.abs() * 1.01,
            "{x} vs {e}"
        );
    }
    let cut = 4321u64;
    let m = sweep_shard(&lp, &o, cut..n as u64)
        .unwrap()
        .merge(sweep_shard(&lp, &o, 0..cut).unwrap())
        .unwrap();
    assert_eq!(m.finish().unwrap(), r);
}
