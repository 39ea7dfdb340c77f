//! Monte Carlo sweeps (issue 5, item 3): determinism for a fixed seed (twice, and with 1 and 2
//! threads), the zero-spread sweep against the nominal spectrum computed independently, the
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
    assert_eq!(a.records, b.records);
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
    assert_ne!(a.records[0].values, d.records[0].values);
    // Every factor lies in [1 − s, 1 + s].
    for r in &a.records {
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
    let plant = parse_plant("0.0646/((s-1.1772)*(s^2+10.51*s+29.26))")
        .unwrap()
        .with_delay(0.25)
        .unwrap();
    let stat = closed_loop_roots(&plant, 600.0, &RootsOptions::default()).unwrap();
    let expect = stat.spectral_abscissa.max(-1.0);
    assert_eq!(r.fraction_stable, 1.0);
    for s in &r.records {
        assert!(
            (s.spectral_abscissa - expect).abs() < 1e-10,
            "{} vs {expect}",
            s.spectral_abscissa
        );
        assert!(s.settling_time.is_some());
    }
    assert_eq!(r.settling_time.unwrap().min, r.settling_time.unwrap().max);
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
