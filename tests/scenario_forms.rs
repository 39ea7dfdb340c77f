//! TOML plant forms and the predictor's reference-gain default.
//!
//! Each form — coefficients, zeros–poles–gain with `{re, im}` complex numbers, state space —
//! gives the same plant as the expression form, checked against the coefficients expanded by
//! hand, and the same loop (spectral abscissa of the delayed loop). The default N̄ of a
//! predictor without an outer PID is the closed form N̄ = Π(−p_i)/N(0) (state feedback keeps
//! the zeros: C(sI − A + BF)⁻¹B = N(s)/Π(s − p_i)), and the simulated y settles at the step.

use delaystab::Error;
use delaystab::sim::model::Loop;

fn scenario(plant: &str, controller: &str) -> String {
    scenario_at(plant, controller, 0.3)
}

fn scenario_at(plant: &str, controller: &str, delay: f64) -> String {
    format!(
        "[plant]\n{plant}\ndelay = {delay}\n[controller]\n{controller}\n[[input]]\nkind = \
         \"reference\"\nat = 0.0\nvalue = 1.0\n[simulation]\nt_end = 20.0\noutput_step = 0.05\n"
    )
}

fn abscissa(text: &str) -> f64 {
    Loop::from_toml_str(text)
        .unwrap_or_else(|e| panic!("{e}\n{text}"))
        .spectrum()
        .unwrap()
        .spectral_abscissa
}

/// Ascending coefficients of the plant's numerator and denominator, normalised so that the
/// denominator is monic.
fn coeffs(text: &str) -> (Vec<f64>, Vec<f64>) {
    let lp = Loop::from_toml_str(text).unwrap();
    let g = lp.linear_plant().unwrap();
    let lead = *g.den().coeffs().last().unwrap();
    (
        g.num().coeffs().iter().map(|c| c / lead).collect(),
        g.den().coeffs().iter().map(|c| c / lead).collect(),
    )
}

fn close(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len()
        && a.iter()
            .zip(b)
            .all(|(x, y)| (x - y).abs() <= 1e-12 * (1.0 + y.abs()))
}

/// 2/((s − 1)(s + 4)) = 2/(s² + 3s − 4) and (s + 1)/((s − 1)(s² + 4s + 5)) =
/// (s + 1)/(s³ + 3s² + s − 5), four ways each, under a static gain and a predictor.
#[test]
fn every_form_gives_the_expression_forms_loop() {
    let second = [
        "transfer = \"2/((s-1)*(s+4))\"",
        "num = [2]\nden = [1, 3, -4]",
        "zeros = []\npoles = [1, -4.0]\ngain = 2.0",
        "poles = [{re = 1.0, im = 0.0}, -4.0]\ngain = 2.0",
        "a = [[0.0, 1.0], [4.0, -3.0]]\nb = [0.0, 1.0]\nc = [2.0, 0.0]\nd = 0",
    ];
    let third = [
        "transfer = \"(s+1)/((s-1)*(s^2+4*s+5))\"",
        "num = [1.0, 1.0]\nden = [1.0, 3.0, 1.0, -5.0]",
        "zeros = [-1.0]\npoles = [1.0, {re = -2.0, im = 1.0}, {re = -2.0, im = -1.0}]\ngain = 1.0",
        "a = [[0, 1, 0], [0, 0, 1], [5, -1, -3]]\nb = [0, 0, 1]\nc = [1, 1, 0]",
    ];
    let cases: [(&[&str], (Vec<f64>, Vec<f64>), &[&str]); 2] = [
        (
            &second,
            (vec![2.0], vec![-4.0, 3.0, 1.0]),
            &[
                "type = \"static\"\ngain = 3.0",
                "type = \"predictor\"\ngain = 3.0\npoles = [-1.0, -2.0]",
            ],
        ),
        (
            &third,
            (vec![1.0, 1.0], vec![-5.0, 1.0, 3.0, 1.0]),
            &[
                "type = \"static\"\ngain = 6.0",
                "type = \"predictor\"\ngain = 6.0\npoles = [-1.0, {re = -2.0, im = 0.5}, \
                 {re = -2.0, im = -0.5}]",
            ],
        ),
    ];
    for (forms, (num, den), controllers) in cases {
        for form in forms {
            let (n, d) = coeffs(&scenario(form, controllers[0]));
            assert!(close(&n, &num) && close(&d, &den), "{form}: {n:?} / {d:?}");
        }
        for ctl in controllers {
            let reference = abscissa(&scenario(forms[0], ctl));
            assert!(reference.is_finite());
            for form in &forms[1..] {
                let a = abscissa(&scenario(form, ctl));
                assert!(
                    (a - reference).abs() <= 1e-9 * (1.0 + reference.abs()),
                    "{form} / {ctl}: {a} vs {reference}"
                );
            }
        }
    }
}

fn err_key(text: &str) -> (String, String) {
    match Loop::from_toml_str(text) {
        Err(Error::Scenario { key, message }) => (key, message),
        other => panic!("expected a scenario error, got {other:?}\n{text}"),
    }
}

#[test]
fn one_form_per_plant_and_each_error_names_its_key() {
    let ctl = "type = \"static\"\ngain = 3.0";
    let cases = [
        (
            "transfer = \"2/(s-1)\"\nnum = [2]\nden = [1, -1]",
            "plant",
            "`transfer` and `num`/`den`",
        ),
        (
            "num = [2]\nden = [1, -1]\npoles = [1]\ngain = 2",
            "plant",
            "`num`/`den` and `zeros`/`poles`/`gain`",
        ),
        (
            "model = \"cstr\"\na = [[1]]\nb = [1]\nc = [1]",
            "plant",
            "`model` and `a`/`b`/`c`/`d`",
        ),
        ("initial_output = 0.0", "plant", "no plant form"),
        ("num = [2]", "plant.den", "needs `den`"),
        ("den = [1, -1]", "plant.num", "needs `num`"),
        ("poles = [1]", "plant.gain", "needs `gain`"),
        ("zeros = [-1]\ngain = 2", "plant.poles", "needs `poles`"),
        ("a = [[1]]\nc = [1]", "plant.b", "needs `a`, `b` and `c`"),
        ("a = [[1]]\nb = [1]\nc = [1]\nd = 1", "plant.d", "must be 0"),
        ("a = [[1, 0]]\nb = [1]\nc = [1]", "plant.a", "square"),
        ("a = [[1]]\nb = [1, 2]\nc = [1]", "plant.b", "entries"),
        (
            "num = [1, 0]\nden = [1, -1]",
            "plant.num",
            "not strictly proper",
        ),
        ("num = [1]\nden = [0, 0]", "plant.den", "zero"),
        (
            "poles = [{re = 1.0, im = 2.0}]\ngain = 1",
            "plant.poles",
            "conjugate",
        ),
        ("poles = [1]\ngain = 0", "plant.gain", "nonzero"),
        (
            "poles = [[1.0, 2.0], [1.0, -2.0]]\ngain = 1",
            "plant.poles",
            "{re = …, im = …}",
        ),
        (
            "poles = [{re = 1.0}]\ngain = 1",
            "plant.poles",
            "both `re` and `im`",
        ),
        (
            "poles = [{re = 1.0, im = 0, j = 1}]\ngain = 1",
            "plant.poles",
            "unknown field `j`",
        ),
        ("num = [\"1\"]\nden = [1, -1]", "plant.num", "invalid type"),
    ];
    for (plant, key, want) in cases {
        let (k, m) = err_key(&scenario(plant, ctl));
        assert_eq!(k, key, "{plant}: {m}");
        assert!(m.contains(want), "{plant}: {m}");
    }
    // The old [re, im] pair is rejected in the controller's poles too.
    let (k, m) = err_key(&scenario(
        "transfer = \"2/((s-1)*(s+4))\"",
        "type = \"predictor\"\ngain = 3.0\npoles = [[-1.0, 1.0], [-1.0, -1.0]]",
    ));
    assert_eq!(k, "controller.poles");
    assert!(m.contains("{re = …, im = …}"), "{m}");
}

/// Source: closed form. For G = N/D with a controllable realisation, the nominal predictor
/// loop (τ̂ = τ, exact model) has r → y equal to N̄·N(s)/Π(s − p_i)·e^(−τs), so the DC gain
/// is 1 for N̄ = Π(−p_i)/N(0). Paper's plant: N(0) = 0.0646, poles −1, −3, −5: N̄ = 15/0.0646.
#[test]
fn predictor_reference_gain_defaults_to_unity_dc_gain() {
    let plant = "transfer = \"0.0646/((s-1.1772)*(s^2+10.51*s+29.26))\"";
    let pred = "type = \"predictor\"\ngain = 600.0\npoles = [-1.0, -3.0, -5.0]";
    let lp = Loop::from_toml_str(&scenario_at(plant, pred, 0.25)).unwrap();
    let nbar = lp.assemble().unwrap().predictor().unwrap().nbar;
    let exact = 15.0 / 0.0646;
    assert!((nbar - exact).abs() <= 1e-9 * exact, "{nbar} vs {exact}");
    let run = lp.simulate().unwrap();
    let y_end = run.samples.last().unwrap().y;
    assert!((y_end - 1.0).abs() < 1e-4, "y(20) = {y_end}");

    // First order α/(s − a) = 2/(s − 1), pole −3: N̄ = 3/2.
    let lp = Loop::from_toml_str(&scenario(
        "num = [2.0]\nden = [1.0, -1.0]",
        "type = \"predictor\"\ngain = 1.0\npoles = [-3.0]",
    ))
    .unwrap();
    assert!((lp.assemble().unwrap().predictor().unwrap().nbar - 1.5).abs() < 1e-12);
    let y_end = lp.simulate().unwrap().samples.last().unwrap().y;
    assert!((y_end - 1.0).abs() < 1e-6, "y(20) = {y_end}");

    // Explicit "none": N̄ = 1 and y settles at N(0)/Π(−p_i) = 0.0646/15 of the step.
    let lp = Loop::from_toml_str(&scenario_at(
        plant,
        &format!("{pred}\nreference_gain = \"none\""),
        0.25,
    ))
    .unwrap();
    assert_eq!(lp.assemble().unwrap().predictor().unwrap().nbar, 1.0);
    let y_end = lp.simulate().unwrap().samples.last().unwrap().y;
    assert!((y_end - 0.0646 / 15.0).abs() < 1e-6, "y(20) = {y_end}");

    // With an outer PID the default stays N̄ = 1 (the paper's Fig. 7).
    let lp = Loop::from_toml_str(&scenario_at(
        plant,
        &format!("{pred}\n[controller.pid]\nkp = 108.0\nki = 0.3\nkd = 0.8"),
        0.25,
    ))
    .unwrap();
    assert_eq!(lp.assemble().unwrap().predictor().unwrap().nbar, 1.0);
}
