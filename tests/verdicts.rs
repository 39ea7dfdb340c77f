//! Verdicts that never claim more than the run shows:
//! the saturating loop whose linear spectrum is stable while it diverges, step-response
//! figures against closed forms, settling only when earned, the CSV's input columns, and
//! root multiplicities.

use delaystab::sim::model::Loop;
use delaystab::sim::verdict::SpectrumBasis;
use delaystab::stability::roots::{RootsOptions, closed_loop_roots};

/// Reported by a user: `2/((s−1)(s+4))`, τ = 0.3, PID (3, 0.5, 0.2).
fn pid_loop(limits: Option<(f64, f64)>) -> Loop {
    let lim = limits.map_or(String::new(), |(lo, hi)| {
        format!("u_min = {lo}\nu_max = {hi}\n")
    });
    Loop::from_toml_str(&format!(
        "[plant]\ntransfer = \"2/((s-1)*(s+4))\"\ndelay = 0.3\n[controller]\ntype = \"pid\"\n\
         [controller.pid]\nkp = 3.0\nki = 0.5\nkd = 0.2\n{lim}[[input]]\nkind = \"reference\"\n\
         at = 0.0\nvalue = 1.0\n[simulation]\nt_end = 30.0\n"
    ))
    .unwrap()
}

#[test]
fn saturating_loop_disagrees_with_its_linear_spectrum() {
    let run = pid_loop(Some((-2.0, 2.0))).run().unwrap();
    let r = run.report();
    let v = &r.verdict;
    assert!(v.spectrum.stable, "the linear loop is stable");
    assert_eq!(v.spectrum.basis, SpectrumBasis::WithoutSaturation);
    assert!(v.trajectory.diverging && !v.trajectory.converged);
    assert!(v.trajectory.saturated_fraction.unwrap() > 0.9);
    assert!(!v.agree && !r.stable);
    assert!(r.summary.settling_time.is_none() && !r.summary.settled);
    assert!(r.summary.steady_state_error.is_none());
    let json = serde_json::to_value(&r).unwrap();
    assert_eq!(json["verdict"]["agree"], false);
    assert_eq!(json["verdict"]["spectrum"]["basis"], "without_saturation");
    assert!(json["settling_time"].is_null());
}

#[test]
fn without_or_with_wide_limits_the_verdicts_agree() {
    for (lp, basis) in [
        (pid_loop(None), SpectrumBasis::Exact),
        (
            pid_loop(Some((-200.0, 200.0))),
            SpectrumBasis::WithoutSaturation,
        ),
    ] {
        let r = lp.run().unwrap().report();
        assert_eq!(r.verdict.spectrum.basis, basis);
        assert!(r.verdict.agree && r.stable && r.verdict.trajectory.converged);
        // The PID's integral action: the equilibrium is y = r = 1.
        let e = &r.summary.events[0];
        assert!((e.final_value - 1.0).abs() < 1e-12);
        assert!(r.summary.steady_state_error.unwrap().abs() < 1e-12);
    }
}

/// `1/(s+1)` under `u = r − y`, no delay: `y = (1 − e^(−2t))/2`. Closed forms: final value
/// 1/2, settling (2 %) at `ln 50 / 2`, rise (10 → 90 %) `ln 9 / 2`, no overshoot.
#[test]
fn first_order_loop_against_its_closed_form() {
    let lp = Loop::from_toml_str(
        "[plant]\ntransfer = \"1/(s+1)\"\ndelay = 0.0\n[controller]\ntype = \"static\"\n\
         gain = 1.0\n[[input]]\nkind = \"reference\"\nat = 0.0\nvalue = 1.0\n\
         [simulation]\nt_end = 8.0\noutput_step = 0.001\n",
    )
    .unwrap();
    let r = lp.run().unwrap().report();
    let e = &r.summary.events[0];
    assert!((e.final_value - 0.5).abs() < 1e-12, "{}", e.final_value);
    assert!((e.settling_time.unwrap() - 50f64.ln() / 2.0).abs() < 1e-5);
    assert!((e.rise_time.unwrap() - 9f64.ln() / 2.0).abs() < 1e-5);
    assert!(e.overshoot_pct.unwrap() < 1e-6);
    assert!((r.summary.steady_state_error.unwrap() - 0.5).abs() < 1e-12);
}

/// Reported by a user: `fig6_delay12.toml` reached 2 % at 20.98 (t_end = 60, y inside the band
/// from there on), so with t_end = 15 it has not settled — a settling time at the horizon is
/// not earned.
#[test]
fn fig6_delay12_settles_only_with_a_long_enough_run() {
    let text = include_str!("../examples/fig6_delay12.toml");
    let short = Loop::from_toml_str(text).unwrap().run().unwrap().report();
    assert!(!short.summary.settled && short.summary.settling_time.is_none());
    let long = Loop::from_toml_str(&text.replace("t_end = 15.0", "t_end = 60.0"))
        .unwrap()
        .run()
        .unwrap()
        .report();
    let ts = long.summary.settling_time.unwrap();
    assert!(ts > 15.0 && ts < 40.0, "{ts}");
}

/// The Fig. 7 runs: integral mode of ≈ 1000 h (spectral abscissa ≈ −0.00088) on a 100 h
/// horizon; the peak of the step is not mixed with the disturbance's.
#[test]
fn fig7_runs_are_not_settled_and_peaks_are_per_event() {
    for text in [
        include_str!("../examples/fig7_pid_predictor.toml"),
        include_str!("../examples/fig7_see_predictor.toml"),
    ] {
        let r = Loop::from_toml_str(text).unwrap().run().unwrap().report();
        assert!(!r.summary.settled && r.summary.settling_time.is_none());
        assert_eq!(r.summary.events.len(), 2);
        assert!(r.summary.peak_time <= 50.0);
        assert_eq!(r.summary.events[1].at, 50.0);
    }
}

/// Reported by a user: a feed-temperature step shows in its own column.
#[test]
fn csv_has_a_column_per_reactor_input() {
    let run = Loop::from_toml_str(include_str!("../examples/cstr_predictor.toml"))
        .unwrap()
        .run()
        .unwrap();
    let csv = delaystab::report::csv::simulation(&run);
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = header.iter().position(|h| *h == "d_Tf").unwrap();
    for line in csv.lines().skip(1) {
        let f: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        let expect = if f[0] >= 20.0 { 0.01 } else { 0.0 };
        assert_eq!(f[col], expect, "t = {}", f[0]);
    }
    // The nonlinear reactor's verdict names the linearization and reads the trajectory.
    let v = run.verdict();
    assert_eq!(v.spectrum.basis, SpectrumBasis::Linearization);
}

/// `s − 1 + e^(−s)` (k = 1 on `1/(s−1)e^(−s)`) vanishes at 0 with its first derivative
/// `1 − e^(−s)`, not its second `e^(−s)`: a double root at the origin.
#[test]
fn double_root_at_the_origin_has_multiplicity_two() {
    let p = delaystab::lti::parse_plant("1/(s-1)*exp(-1*s)").unwrap();
    let r = closed_loop_roots(&p, 1.0, &RootsOptions::default()).unwrap();
    let zero = r
        .roots
        .iter()
        .filter(|c| c.s.norm() < 1e-6)
        .collect::<Vec<_>>();
    assert_eq!(zero.len(), 1);
    assert_eq!(zero[0].multiplicity, 2);
    assert!(
        r.roots
            .iter()
            .filter(|c| c.s.norm() > 1e-3)
            .all(|c| c.multiplicity == 1)
    );
}

#[test]
fn too_few_nodes_is_an_error_not_a_short_list() {
    let p = delaystab::lti::parse_plant("1/(s-1)*exp(-1*s)").unwrap();
    let opts = RootsOptions {
        count: 6,
        nodes: Some(4),
    };
    let e = closed_loop_roots(&p, 1.0, &opts).unwrap_err();
    // Not certified (as every too-small fixed N, tests/roots.rs), naming the cause.
    assert!(
        !e.is_input_error() && e.to_string().contains("of the 6 roots asked"),
        "{e}"
    );
    // Automatic N finds all six.
    let r = closed_loop_roots(
        &p,
        1.0,
        &RootsOptions {
            count: 6,
            nodes: None,
        },
    )
    .unwrap();
    assert!(r.roots.len() >= 6);
}
