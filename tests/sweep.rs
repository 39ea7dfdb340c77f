//! Monte Carlo sweeps (issue 5, item 3): determinism for a fixed seed (twice, and with 1 and 2
//! threads), shards merged in any order equal the single run bit for bit (issue 11 item 3),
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
    let other = sweep_shard(&sc, &SweepOptions { seed: 9, ..o }, 6..10).unwrap();
    assert!(a.clone().merge(other).is_err());
    assert!(sweep_shard(&sc, &o, 5..11).is_err());
    assert!(
        sweep(
            &sc,
            &SweepOptions {
                samples: usize::MAX,
                ..o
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
