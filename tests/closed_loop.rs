//! Closed-loop scenarios against closed forms and the spectrum.

use delaystab::poly::Poly;
use delaystab::sim::model::Loop;
use delaystab::sim::scenario::Scenario;
use num_complex::Complex64;

fn predictor_scenario(extra_plant: &str, t_end: f64) -> String {
    format!(
        r#"
[plant]
transfer = "0.0646/((s-1.1772)*(s^2+10.51*s+29.26))"
delay = 0.25
{extra_plant}
[controller]
type = "predictor"
gain = 600.0
poles = [-1.0, -3.0, -5.0]
reference_gain = "none"
[[input]]
kind = "reference"
at = 0.0
value = 1.0
[simulation]
t_end = {t_end}
output_step = 0.01
rtol = 1e-11
atol = 1e-14
"#
    )
}

/// Source: closed form — with τ̂ = τ and zero initial state the predictor cancels exactly and
/// y(t) is the step response of C(sI − A + BF)⁻¹B = N(s)/P(s) delayed by τ, with
/// P(s) = (s+1)(s+3)(s+5); by partial fractions
/// y(t) = N(0)/P(0) + Σᵢ N(pᵢ)/(pᵢ P'(pᵢ)) e^{pᵢ(t−τ)} for t ≥ τ.
#[test]
fn predictor_output_is_the_delayed_state_feedback_step_response() {
    let sc = Scenario::from_toml_str(&predictor_scenario("", 10.0)).unwrap();
    let res = sc.into_loop().unwrap().simulate().unwrap();
    let poles = [-1.0, -3.0, -5.0];
    let p = Poly::from_roots(&poles.map(|x| Complex64::new(x, 0.0)));
    let dp = p.derivative();
    let n0 = 0.0646;
    let tau = 0.25;
    let mut worst: f64 = 0.0;
    for s in &res.samples {
        let exact = if s.t < tau {
            0.0
        } else {
            n0 / p.eval(0.0)
                + poles
                    .iter()
                    .map(|&pi| n0 / (pi * dp.eval(pi)) * (pi * (s.t - tau)).exp())
                    .sum::<f64>()
        };
        worst = worst.max((s.y - exact).abs());
    }
    assert!(worst < 1e-8, "max |y − y_exact| = {worst:e}");
    assert_eq!(res.samples.len(), 1001);
}

/// Source: paper eq. (15) — the prediction error obeys e' = A e − B k C e(t − τ), the static
/// loop's dynamics, so a nonzero initial predictor error decays like e^{σ t} with σ the spectral
/// abscissa of D(s) + k N(s) e^{−τs} (an independent computation by the spectral method).
#[test]
fn prediction_error_decays_at_the_static_loops_spectral_abscissa() {
    let sc = Scenario::from_toml_str(&predictor_scenario("initial_output = 0.5", 30.0)).unwrap();
    let lp = sc.into_loop().unwrap();
    let res = lp.simulate().unwrap();
    let sigma =
        delaystab::stability::roots::spectral_abscissa(lp.linear_plant().unwrap(), 600.0).unwrap();
    assert!(sigma < 0.0);
    // Envelope of |e_y| over windows one oscillation long, at two times far apart.
    let env = |t0: f64| {
        res.samples
            .iter()
            .filter(|s| s.t >= t0 && s.t < t0 + 3.0)
            .map(|s| s.e_y.abs())
            .fold(0.0, f64::max)
    };
    let (t1, t2) = (6.0, 18.0);
    let rate = (env(t2) / env(t1)).ln() / (t2 - t1);
    assert!(env(t1) > 1e-6, "error too small to measure: {}", env(t1));
    assert!(
        (rate - sigma).abs() < 0.05 * sigma.abs(),
        "decay rate {rate} vs spectral abscissa {sigma}"
    );
}

fn pid_scenario(kind: &str, kp: f64, ki: f64, kd: f64) -> String {
    let pred = if kind == "predictor" {
        "gain = 600.0\npoles = [-1.0, -3.0, -5.0]\n"
    } else {
        ""
    };
    format!(
        r#"
[plant]
transfer = "0.0646/((s-1.1772)*(s^2+10.51*s+29.26))"
delay = 0.25
[controller]
type = "{kind}"
{pred}[controller.pid]
kp = {kp}
ki = {ki}
kd = {kd}
[[input]]
kind = "reference"
at = 0.0
value = 1.0
[simulation]
t_end = 1.0
"#
    )
}

/// Spectral abscissa of s·P(s) + (kd s² + kp s + ki)·N(s)·e^{−τs}, the characteristic function
/// of a PID around the loop P(s)/N(s) (the derivative's position, error or measurement, does
/// not change it), computed as the static loop k = 1 of an equivalent strictly proper plant.
fn pid_loop_abscissa(n: &Poly, p: &Poly, kp: f64, ki: f64, kd: f64, tau: f64) -> f64 {
    let c = Poly::new(vec![ki, kp, kd]);
    let plant = delaystab::lti::Plant::new(&c * n, &Poly::s() * p, tau).unwrap();
    delaystab::stability::roots::spectral_abscissa(&plant, 1.0).unwrap()
}

/// Source: closed form of the characteristic equation — for the PID alone,
/// s·D(s) + (kd s² + kp s + ki) N(s) e^{−τs}; the scenario's spectrum is read off the assembled
/// state equations, the reference from the scalar quasi-polynomial (a second algorithm).
#[test]
fn pid_alone_spectrum_matches_the_characteristic_quasi_polynomial() {
    for (kp, ki, kd) in [(69.0, 0.3973, 0.4), (600.0, 50.0, 10.0), (700.0, 5.0, 0.0)] {
        let sc = Scenario::from_toml_str(&pid_scenario("pid", kp, ki, kd)).unwrap();
        let run = sc.into_loop().unwrap().run().unwrap();
        let p = run.closed_loop.plant_tf();
        let want = pid_loop_abscissa(p.num(), p.den(), kp, ki, kd, 0.25);
        let got = run.spectrum.spectral_abscissa;
        assert!(
            (got - want).abs() < 1e-8 * (1.0 + want.abs()),
            "kp={kp}: {got} vs {want}"
        );
    }
}

/// Source: separation with τ̂ = τ — the predictor + outer PID has the roots of the error
/// dynamics (the static loop D + k N e^{−τs}, eq. 15) together with those of the PID around
/// the delay-free design N(s)/P_F(s), P_F = (s+1)(s+3)(s+5).
#[test]
fn predictor_with_outer_pid_spectrum_separates() {
    for (kp, ki, kd) in [
        (108.0, 0.3, 0.8),
        (69.0, 0.3973, 0.4),
        (2000.0, 300.0, 50.0),
    ] {
        let sc = Scenario::from_toml_str(&pid_scenario("predictor", kp, ki, kd)).unwrap();
        let run = sc.into_loop().unwrap().run().unwrap();
        let p = run.closed_loop.plant_tf();
        let pf = Poly::from_roots(&[-1.0, -3.0, -5.0].map(|x| Complex64::new(x, 0.0)));
        let outer = pid_loop_abscissa(p.num(), &pf, kp, ki, kd, 0.25);
        let inner = delaystab::stability::roots::spectral_abscissa(p, 600.0).unwrap();
        let want = outer.max(inner);
        let got = run.spectrum.spectral_abscissa;
        assert!(
            (got - want).abs() < 1e-8 * (1.0 + want.abs()),
            "kp={kp}: {got} vs {want}"
        );
    }
}

/// Source: a second, independent construction of the same loop — `PredictorController::
/// closed_loop` builds plant + predictor from block matrices, the scenario runner reads its
/// matrices off the simulated right-hand side; with a ±16 % parameter mismatch (model kept
/// nominal) and τ ≠ τ̂ both spectra must coincide.
#[test]
fn mismatched_plant_spectrum_agrees_with_the_block_construction() {
    use delaystab::design::predictor::{PredictorController, ReferenceScaling};
    use delaystab::lti::ss::{Realization, StateSpace};
    let model = delaystab::lti::parse_plant("0.0646/((s-1.1772)*(s^2+10.51*s+29.26))*exp(-0.25*s)")
        .unwrap();
    let poles = [-1.0, -3.0, -5.0].map(|x| Complex64::new(x, 0.0));
    let pc = PredictorController::design(
        &model,
        Realization::Controllable,
        600.0,
        &poles,
        ReferenceScaling::None,
    )
    .unwrap();
    for (truth, tau) in [
        ("0.0646/((s-1.365552)*(s^2+10.51*s+29.26))", 0.25),
        ("0.054264/((s-1.1772)*(s^2+10.51*s+29.26))", 0.25),
        ("0.0646/((s-1.1772)*(s^2+12.1916*s+29.26))", 0.27),
        ("0.0646/((s-1.1772)*(s^2+10.51*s+24.5784))", 0.22),
    ] {
        let sc = Scenario::from_toml_str(&predictor_scenario("", 1.0).replace(
            "transfer = \"0.0646/((s-1.1772)*(s^2+10.51*s+29.26))\"\ndelay = 0.25",
            &format!("transfer = \"{truth}\"\ndelay = {tau}"),
        )
        .replace("[[input]]", "model_delay = 0.25\nmodel_transfer = \"0.0646/((s-1.1772)*(s^2+10.51*s+29.26))\"\n[[input]]"))
        .unwrap();
        let run = sc.into_loop().unwrap().run().unwrap();
        let true_ss =
            StateSpace::from_plant(run.closed_loop.plant_tf(), Realization::Controllable).unwrap();
        let other = pc
            .spectrum(&true_ss, tau, 2)
            .unwrap()
            .rightmost
            .spectral_abscissa;
        let got = run.spectrum.spectral_abscissa;
        assert!(
            (got - other).abs() < 1e-8 * (1.0 + other.abs()),
            "{truth}, τ = {tau}: {got} vs {other}"
        );
    }
}

/// Source: linearisation round trip in closed loop — the nonlinear reactor (`model = "cstr"`)
/// under the predictor designed on its linearisation behaves, for small set-point steps, like
/// the linear loop built from that linearisation as a transfer function (an independent path:
/// parser + controllable realisation instead of the Jacobian); the difference relative to the
/// step shrinks linearly with the step size. The spectra of both loops coincide.
#[test]
fn nonlinear_cstr_loop_matches_its_linearization_for_small_steps() {
    let base = |step: f64| {
        format!(
            "[plant]\nmodel = \"cstr\"\ndelay = 0.25\nsteady_state = 1\n[plant.cstr]\nTjf = 0.037322\n\
             [controller]\ntype = \"predictor\"\ngain = -1560.0\npoles = [-1.0, -3.0, -5.0]\nreference_gain = \"unity-dc\"\n\
             [[input]]\nkind = \"reference\"\nat = 0.0\nvalue = {step}\n[simulation]\nt_end = 15.0\noutput_step = 0.05\n"
        )
    };
    let nl0 = Loop::from_toml_str(&base(1e-5)).unwrap().run().unwrap();
    let g = nl0.closed_loop.plant_tf().clone();
    let mut rel = Vec::new();
    for step in [1e-5, 1e-4] {
        let nl_loop = Loop::from_toml_str(&base(step)).unwrap();
        let nl = nl_loop.run().unwrap();
        // The same loop with the reactor replaced by its linearisation as a transfer function.
        let mut lin_loop = nl_loop.clone();
        lin_loop.plant = g.clone().into();
        let lin = lin_loop.run().unwrap();
        assert!((nl.spectrum.spectral_abscissa - lin.spectrum.spectral_abscissa).abs() < 1e-5);
        assert!(lin.stable());
        let worst = nl
            .result
            .samples
            .iter()
            .zip(&lin.result.samples)
            .map(|(a, b)| (a.y - b.y).abs())
            .fold(0.0, f64::max);
        rel.push(worst / step);
    }
    assert!(rel[0] < 0.01, "relative difference {} at step 1e-5", rel[0]);
    let ratio = rel[1] / rel[0];
    assert!(
        ratio > 5.0 && ratio < 20.0,
        "difference should scale ~linearly: {rel:?}"
    );
}

const FIG7: &str = include_str!("../examples/fig7_pid_predictor.toml");

/// Source: the scenario file itself — the Fig. 7 loop (`examples/fig7_pid_predictor.toml`:
/// τ = τ̂ = 0.25, outer PID 108/0.3/0.8, steps at 0 and 50 h) written in code, without TOML,
/// is the same value as the parsed one and gives the same run bit for bit; a 12 % longer true
/// delay (one field) is a different loop.
#[test]
fn loop_built_in_code_equals_the_parsed_scenario_and_simulates_identically() {
    use delaystab::design::pid::Pid;
    use delaystab::lti::parse_plant;
    use delaystab::sim::model::{Input, Predictor, SimOptions};
    let parsed = Loop::from_toml_str(FIG7).unwrap();
    let g = parse_plant("0.0646/((s-1.1772)*(s^2+10.51*s+29.26))*exp(-0.25*s)").unwrap();
    let pred = Predictor::new(600.0, &[-1.0, -3.0, -5.0], 0.25)
        .with_outer(Pid::new(108.0, 0.3, 0.8).unwrap());
    let mut code = Loop::new(g, pred)
        .with_input(Input::reference(0.0, 1.0))
        .with_input(Input::disturbance(50.0, -2.0))
        .with_options(SimOptions::until(100.0));
    assert_eq!(code, parsed);
    let (a, b) = (code.run().unwrap(), parsed.run().unwrap());
    assert_eq!(a.result.samples, b.result.samples);
    assert_eq!(a.spectrum.spectral_abscissa, b.spectrum.spectral_abscissa);
    code.set_delay(0.28).unwrap();
    assert_ne!(code, parsed);
    assert_eq!(code.model_delay(), 0.25);
}

/// Source: closed form — u = r − k·y on 1/(s − a) with τ = 0 has the single root s = a − k;
/// changing the field `k` of the typed loop moves the spectrum exactly there, and changing the
/// plant's delay moves the rightmost root to the Lambert-W branch 0 root of
/// s − a + k e^{−sτ} = 0, checked by its residual and against the static-loop root finder
/// (a second method, on the transfer function instead of the assembled state equations).
#[test]
fn perturbing_a_field_moves_the_spectrum_as_predicted() {
    use delaystab::lti::Plant;
    use delaystab::sim::model::Controller;
    use delaystab::stability::roots::{RootsOptions, closed_loop_roots};
    let a = 1.0;
    let mut lp = Loop::new(
        Plant::first_order(1.0, a, 0.0).unwrap(),
        Controller::Static { k: 2.0 },
    );
    for k in [1.5, 2.0, 4.0, 10.0] {
        lp.controller = Controller::Static { k };
        let sigma = lp.spectrum().unwrap().spectral_abscissa;
        assert!(
            (sigma - (a - k)).abs() < 1e-12 * (1.0 + k),
            "k = {k}: σ = {sigma}"
        );
    }
    lp.controller = Controller::Static { k: 2.0 };
    for tau in [0.1, 0.3, 0.5] {
        lp.set_delay(tau).unwrap();
        let got = lp.spectrum().unwrap().roots[0].s;
        let chi = got - a + 2.0 * (-got * tau).exp();
        assert!(chi.norm() < 1e-10, "τ = {tau}: residual {}", chi.norm());
        let other = closed_loop_roots(lp.linear_plant().unwrap(), 2.0, &RootsOptions::default())
            .unwrap()
            .spectral_abscissa;
        assert!(
            (got.re - other).abs() < 1e-10,
            "τ = {tau}: {} vs {other}",
            got.re
        );
    }
    // Stable iff τ < arccos(1/2)/√3 (closed form): the sign of σ flips across it.
    let tau_star = (0.5f64).acos() / 3f64.sqrt();
    lp.set_delay(0.99 * tau_star).unwrap();
    assert!(lp.spectrum().unwrap().spectral_abscissa < 0.0);
    lp.set_delay(1.01 * tau_star).unwrap();
    assert!(lp.spectrum().unwrap().spectral_abscissa > 0.0);
}

/// Source: the validation contract — a loop built in code gets the same typed errors a
/// scenario file would (no panic), naming the field.
#[test]
fn loops_built_in_code_are_validated() {
    use delaystab::Error;
    use delaystab::lti::Plant;
    use delaystab::sim::model::{Controller, Predictor, SimOptions};
    let g = Plant::first_order(1.0, 1.0, 0.1).unwrap();
    let key = |lp: Loop| match lp.run() {
        Err(Error::Scenario { key, .. }) => key,
        other => panic!("expected a scenario error, got {other:?}"),
    };
    assert_eq!(
        key(Loop::new(g.clone(), Controller::Static { k: f64::NAN })),
        "controller.gain"
    );
    assert_eq!(
        key(Loop::new(g.clone(), Controller::Static { k: 2.0 })
            .with_options(SimOptions::until(-1.0))),
        "simulation.t_end"
    );
    let p =
        Predictor::new(2.0, &[-1.0], 0.1).with_poles(vec![num_complex::Complex64::new(-1.0, 1.0)]);
    assert_eq!(key(Loop::new(g.clone(), p)), "controller.poles");
    assert_eq!(
        key(Loop::new(g, Predictor::new(2.0, &[-1.0, -2.0], 0.1))),
        "controller.poles"
    );
}

/// Source: the scalar quasi-polynomial of the static loop (`closed_loop_roots`, a second
/// method on the transfer function) — a PID with ki = kd = 0 is the static gain kp, so the
/// spectrum of the assembled loop (whose integral state then feeds nothing) is the static
/// loop's, not 0 from that state; and a PID beyond the loop-gain limit of C·G is refused as
/// an input error naming the controller, as a static gain beyond it is.
#[test]
fn pid_without_integral_has_the_static_spectrum_and_gains_are_limited() {
    use delaystab::design::pid::Pid;
    use delaystab::lti::parse_plant;
    use delaystab::sim::model::{Controller, SimOptions};
    use delaystab::stability::roots::{RootsOptions, closed_loop_roots};
    let g = parse_plant("0.0646/((s-1.1772)*(s^2+10.51*s+29.26))*exp(-0.25*s)").unwrap();
    let want = closed_loop_roots(&g, 600.0, &RootsOptions::default()).unwrap();
    let lp = Loop::new(
        g.clone(),
        Controller::Pid(Pid::new(600.0, 0.0, 0.0).unwrap()),
    )
    .with_options(SimOptions::until(1.0));
    let got = lp.run().unwrap().spectrum;
    assert!(
        (got.spectral_abscissa - want.spectral_abscissa).abs() <= 1e-9,
        "{} vs {}",
        got.spectral_abscissa,
        want.spectral_abscissa
    );
    for (k, lp) in [
        (1e300, Loop::new(g.clone(), Controller::Static { k: 1e300 })),
        (
            1e300,
            Loop::new(
                g.clone(),
                Controller::Pid(Pid::new(1e300, 0.0, 0.0).unwrap()),
            ),
        ),
        (
            1e300,
            Loop::new(g, Controller::Pid(Pid::new(700.0, 1e300, 0.0).unwrap())),
        ),
    ] {
        let e = lp.run().unwrap_err();
        assert!(e.is_input_error(), "k = {k}: {e}");
    }
}
