//! Robustness intervals of the predictor–controller: boundaries checked by
//! simulation on both sides, against closed forms, and against an independent construction of
//! the two-delay loop (`PredictorController::closed_loop`).

use delaystab::analysis::robust::*;
use delaystab::design::predictor::{PredictorController, ReferenceScaling};
use delaystab::lti::parse_plant;
use delaystab::lti::ss::Realization;
use delaystab::sim::model::{Loop, PlantModel};
use delaystab::stability::roots::{RootsOptions, rightmost_roots};
use num_complex::Complex64;

const PLANT: &str = "0.0646/((s-1.1772)*(s^2+10.51*s+29.26))";

/// The paper's design (Section 4): k = 600, poles {−1, −3, −5}, τ̂ = 0.25.
fn paper() -> Loop {
    Loop::from_toml_str(include_str!("../examples/fig6_nominal.toml")).unwrap()
}

/// The paper's loop with the predictor's model pinned to the nominal plant and the true plant
/// `transfer` with delay `tau`.
fn mismatched(transfer: &str, tau: f64) -> Loop {
    let mut lp = paper();
    lp.pin_model().unwrap();
    lp.set_transfer(parse_plant(transfer).unwrap()).unwrap();
    lp.set_delay(tau).unwrap();
    lp
}

fn opts(points: usize) -> RobustOptions {
    RobustOptions {
        points,
        ..Default::default()
    }
}

/// Growth rate of |y| from a simulation started off equilibrium (y₀ = 1, no inputs): the
/// log-ratio of the envelopes max|y| on two windows of one slow period, over their distance.
fn measured_rate(transfer: &str, tau: f64) -> f64 {
    let mut lp = mismatched(transfer, tau);
    if let PlantModel::Linear(p) = &mut lp.plant {
        p.initial_output = 1.0;
    }
    lp.inputs.clear();
    lp.options.t_end = 60.0;
    lp.options.output_step = 0.05;
    lp.options.rtol = 1e-8;
    lp.options.atol = 1e-12;
    let res = lp.simulate().unwrap();
    let env = |a: f64, b: f64| {
        res.samples
            .iter()
            .filter(|x| x.t >= a && x.t <= b)
            .map(|x| x.y.abs())
            .fold(0.0, f64::max)
    };
    (env(44.0, 60.0) / env(20.0, 36.0)).ln() / 24.0
}

/// Exact σ of the simulated loop at (transfer, τ).
fn sigma(transfer: &str, tau: f64) -> f64 {
    let eq = mismatched(transfer, tau)
        .assemble()
        .unwrap()
        .delay_equation()
        .unwrap();
    rightmost_roots(
        &eq,
        &RootsOptions {
            count: 1,
            nodes: None,
        },
    )
    .unwrap()
    .spectral_abscissa
}

/// Checks one boundary by simulation: just inside the trajectory decays, just outside it
/// grows, at about the rate σ of the exact spectrum. The margin is chosen so that |σ| ≈ 0.1
/// (measurable in 60 time units).
fn check_by_simulation(b: &Boundary, transfer_at: impl Fn(f64) -> (String, f64)) {
    let margin = 0.1 / b.crossing_speed.abs();
    for side in [-1.0, 1.0] {
        let p = b.value + side * margin;
        let (tf, tau) = transfer_at(p);
        let rate = measured_rate(&tf, tau);
        let s = sigma(&tf, tau);
        let expect_stable = match b.direction {
            Direction::Destabilizing => side < 0.0,
            Direction::Stabilizing => side > 0.0,
        };
        assert_eq!(s < 0.0, expect_stable, "σ at {p}: {s}");
        assert_eq!(
            rate < 0.0,
            expect_stable,
            "measured rate at {p}: {rate} (σ = {s})"
        );
        assert!(
            (rate - s).abs() < 0.35 * s.abs(),
            "rate {rate} vs σ {s} at {p}"
        );
    }
}

#[test]
fn delay_interval_checked_by_simulation() {
    let r = delay_robustness(&paper(), &opts(121)).unwrap();
    assert_eq!(r.nominal, 0.25);
    let iv = r.nominal_interval.expect("τ = τ̂ is stable");
    // Stable down to τ = 0 (no boundary below): check inside at the range start.
    assert_eq!(iv.lo, 0.0);
    assert!(iv.lo_omega.is_none());
    assert!(sigma(PLANT, 0.0) < 0.0);
    assert!(measured_rate(PLANT, 0.0) < 0.0);
    // Paper Fig. 6 (dashed): 12 % more delay is tolerated.
    assert!(iv.contains(0.28));
    for b in &r.boundaries {
        assert!(b.refined && b.residual < 1e-13, "{b:?}");
        check_by_simulation(b, |tau| (PLANT.to_string(), tau));
    }
    // The tail is provably unstable and the search reached it.
    let tail = r.unstable_beyond.expect("unstable plant: τ* exists");
    assert!(r.range.1 >= tail);
    assert!(iv.hi.is_some_and(|h| h < tail));
}

#[test]
fn gain_and_pole_intervals_checked_by_simulation() {
    let sc = paper();
    let g = gain_robustness(&sc, &opts(61)).unwrap();
    let p = pole_robustness(&sc, &opts(61)).unwrap().unwrap();
    assert!(g.nominal_interval.is_some() && p.nominal_interval.is_some());
    for b in &g.boundaries {
        assert!(b.refined && b.residual < 1e-13, "{b:?}");
        check_by_simulation(b, |f| {
            (format!("{f}*0.0646/((s-1.1772)*(s^2+10.51*s+29.26))"), 0.25)
        });
    }
    for b in &p.boundaries {
        assert!(b.refined && b.residual < 1e-13, "{b:?}");
        check_by_simulation(b, |f| {
            (format!("0.0646/((s-{f}*1.1772)*(s^2+10.51*s+29.26))"), 0.25)
        });
    }
}

/// Source: closed form. The loop's characteristic function in transfer-function form is
/// `χ(s) = D_p (D_c + k N e^(−sτ̂)) + k N_F N_p e^(−sτ)` with `D_c = (s+1)(s+3)(s+5)` and
/// `N_F = D_c − D` (the model's); at s = 0 it does not depend on the delays, so the real-root
/// boundaries solve `χ(0) = 0` in closed form: `g = −D(0)(D_c(0) + kN(0)) / (k N_F(0) N(0))`
/// for a gain factor and `f = k N_F(0) N(0) / (−D(0)(D_c(0) + kN(0)))` for a pole factor.
#[test]
fn real_root_boundaries_match_closed_form() {
    let sc = paper();
    let (k, n0, d0, dc0) = (600.0, 0.0646, -1.1772 * 29.26, 15.0);
    let nf0 = dc0 - d0;
    let g_star = -d0 * (dc0 + k * n0) / (k * nf0 * n0);
    let f_star = k * nf0 * n0 / (-d0 * (dc0 + k * n0));
    let g = gain_robustness(&sc, &opts(61)).unwrap();
    let p = pole_robustness(&sc, &opts(61)).unwrap().unwrap();
    let bg = g.boundaries.iter().find(|b| b.omega == 0.0).unwrap();
    let bp = p.boundaries.iter().find(|b| b.omega == 0.0).unwrap();
    assert!(
        (bg.value - g_star).abs() < 1e-13,
        "{} vs {g_star}",
        bg.value
    );
    assert!(
        (bp.value - f_star).abs() < 1e-13,
        "{} vs {f_star}",
        bp.value
    );
    assert_eq!(bg.direction, Direction::Stabilizing);
    assert_eq!(bp.direction, Direction::Destabilizing);
    // The crossing speed's sign agrees with the grid's direction everywhere.
    for b in g.boundaries.iter().chain(&p.boundaries) {
        assert_eq!(
            b.crossing_speed > 0.0,
            b.direction == Direction::Destabilizing
        );
    }
}

/// Source: closed form for `1/(s − 1)`, `u = −2y`: the root `jω` with `ω = √3` crosses at
/// `τ = arccos(1/2)/√3`.
#[test]
fn static_first_order_boundary_closed_form() {
    let sc = Loop::from_toml_str(
        "[plant]\ntransfer = \"1/(s-1)\"\ndelay = 0.1\n[controller]\ntype = \"static\"\n\
         gain = 2.0\n[simulation]\nt_end = 1.0\n",
    )
    .unwrap();
    let r = delay_robustness(&sc, &opts(41)).unwrap();
    assert_eq!(r.intervals.len(), 1);
    let b = r.boundaries[0];
    let tau = std::f64::consts::FRAC_PI_3 / 3f64.sqrt();
    assert!((b.value - tau).abs() < 1e-14 && (b.omega - 3f64.sqrt()).abs() < 1e-13);
    assert_eq!(b.direction, Direction::Destabilizing);
}

/// Two independent constructions of the two-delay loop (τ ≠ τ̂) agree: the scenario
/// assembly (`ClosedLoop::delay_equation`) and `PredictorController::closed_loop`, and the
/// crossing found on the first is a root of the second.
#[test]
fn two_delay_spectrum_matches_predictor_controller() {
    let model = parse_plant(PLANT).unwrap().with_delay(0.25).unwrap();
    let poles: Vec<Complex64> = [-1.0, -3.0, -5.0]
        .iter()
        .map(|&p| Complex64::new(p, 0.0))
        .collect();
    let pc = PredictorController::design(
        &model,
        Realization::Controllable,
        600.0,
        &poles,
        ReferenceScaling::UnityDc,
    )
    .unwrap();
    let ro = RootsOptions {
        count: 4,
        nodes: None,
    };
    for tau in [0.05, 0.28, 0.4] {
        let a = rightmost_roots(&pc.closed_loop(&pc.ss, tau).unwrap(), &ro).unwrap();
        let s = sigma(PLANT, tau);
        assert!(
            (a.spectral_abscissa - s).abs() < 1e-10,
            "τ = {tau}: {} vs {s}",
            a.spectral_abscissa
        );
    }
    let r = delay_robustness(&paper(), &opts(81)).unwrap();
    let b = r.boundaries[0];
    let eq = pc.closed_loop(&pc.ss, b.value).unwrap();
    let m = eq.char_matrix(Complex64::new(0.0, b.omega));
    // Smallest singular value of Δ(jω) relative to its norm: ≈ 0 at a root.
    let svd = m.singular_values().unwrap();
    let (smax, smin) = (svd[0], svd[svd.len() - 1]);
    assert!(smin / smax < 1e-12, "σ_min/σ_max = {}", smin / smax);
}

#[test]
fn bad_input_is_an_error_not_a_panic() {
    let sc = paper();
    let bad = RobustOptions {
        factor_range: (0.0, 2.0),
        ..opts(11)
    };
    assert!(matches!(
        gain_robustness(&sc, &bad),
        Err(delaystab::Error::InvalidParameter { .. })
    ));
    let bad = RobustOptions {
        tau_max: Some(-1.0),
        ..opts(11)
    };
    assert!(delay_robustness(&sc, &bad).is_err());
    assert!(delay_robustness(&sc, &opts(2)).is_err());
}

/// Source: closed forms of the first-order loop `s − a + kα e^(−τs)` (a = α = 1, τ = 0.5,
/// k = 1.5): in k the stable set is `(a/α, √(a² + ω₀²)/α)` with `tan(ω₀τ) = ω₀/a`; in τ it is
/// `[0, arccos(a/k)/√(k² − a²))`. `parameter_robustness` over `controller.gain` and
/// `plant.delay` finds both ends to 1e-9.
#[test]
fn named_parameters_match_the_first_order_closed_forms() {
    use delaystab::analysis::robust::{Mismatch, parameter_robustness};
    let lp = Loop::from_toml_str(include_str!("../bench/sweep_first_order.toml")).unwrap();
    let opts = RobustOptions {
        points: 61,
        ..Default::default()
    };
    let (a, tau, k) = (1.0f64, 0.5f64, 1.5f64);
    let f = |w: f64| (w * tau).tan() - w / a;
    let (mut lo, mut hi) = (1e-9, std::f64::consts::FRAC_PI_2 / tau - 1e-9);
    for _ in 0..200 {
        let m = 0.5 * (lo + hi);
        if f(m) > 0.0 { hi = m } else { lo = m }
    }
    let k_max = (a * a + lo * lo).sqrt();
    let g = parameter_robustness(&lp, "controller.gain", (0.5, 3.0), &opts).unwrap();
    assert_eq!(g.parameter, Mismatch::Parameter);
    assert_eq!(g.name.as_deref(), Some("controller.gain"));
    assert_eq!(g.nominal, 1.5);
    assert_eq!(g.intervals.len(), 1);
    let iv = g.intervals[0];
    assert!((iv.lo - a).abs() < 1e-9, "{}", iv.lo);
    assert!(
        (iv.hi.unwrap() - k_max).abs() < 1e-9,
        "{:?} vs {k_max}",
        iv.hi
    );
    let d = parameter_robustness(&lp, "plant.delay", (0.1, 1.0), &opts).unwrap();
    let tau_max = (a / k).acos() / (k * k - a * a).sqrt();
    assert!((d.intervals[0].hi.unwrap() - tau_max).abs() < 1e-9);
    assert!(matches!(
        parameter_robustness(&lp, "controller.pid.kp", (0.0, 1.0), &opts),
        Err(delaystab::Error::InvalidParameter { .. })
    ));
    assert!(parameter_robustness(&lp, "controller.gain", (3.0, 1.0), &opts).is_err());
}
