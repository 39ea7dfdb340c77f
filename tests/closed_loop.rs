//! Closed-loop scenarios against closed forms and the spectrum.

use delaystab::poly::Poly;
use delaystab::sim::closed_loop::simulate;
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
    let (_lp, res) = simulate(&sc).unwrap();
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
    let (lp, res) = simulate(&sc).unwrap();
    let sigma = delaystab::stability::roots::spectral_abscissa(&lp.plant_tf, 600.0).unwrap();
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
