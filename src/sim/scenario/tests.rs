//! Unit tests of the scenario parser.

use super::*;

const OK: &str = r#"
[plant]
transfer = "0.0646/((s-1.1772)*(s^2+10.51*s+29.26))"
delay = 0.28
[controller]
type = "predictor"
gain = 600.0
poles = [-1.0, -3.0, -5.0]
model_delay = 0.25
reference_gain = "unity-dc"
[controller.pid]
kp = 108.0
ki = 0.3
kd = 0.8
[[input]]
kind = "reference"
at = 0.0
value = 1.0
[[input]]
kind = "disturbance"
at = 50.0
value = -2.0
[simulation]
t_end = 100.0
output_step = 0.01
rtol = 1e-9
atol = 1e-12
"#;

#[test]
fn contract_example_parses() {
    let s = Scenario::from_toml_str(OK).unwrap();
    assert_eq!(s.controller.kind, ControllerKind::Predictor);
    assert_eq!(s.controller.reference_gain, Some(ReferenceGain::UnityDc));
    assert_eq!(s.input.len(), 2);
    assert_eq!(s.input[1].kind, InputKind::Disturbance);
    assert_eq!(s.controller.pid.unwrap().kp, 108.0);
}

fn key_of(text: &str) -> String {
    match Scenario::from_toml_str(text) {
        Err(Error::Scenario { key, .. }) => key,
        other => panic!("expected a scenario error, got {other:?}"),
    }
}

#[test]
fn errors_name_the_key() {
    assert_eq!(
        key_of(&OK.replace("delay = 0.28", "delay = -0.28")),
        "plant.delay"
    );
    assert_eq!(
        key_of(&OK.replace("t_end = 100.0", "t_end = 0.0")),
        "simulation.t_end"
    );
    assert_eq!(
        key_of(&OK.replace("kp = 108.0", "kp = 108.0\nkq = 1.0")),
        "controller.pid.kq"
    );
    assert_eq!(
        key_of(&OK.replace(
            "poles = [-1.0, -3.0, -5.0]",
            "poles = [{re = -1.0, im = 2.0}, -3.0, -5.0]"
        )),
        "controller.poles"
    );
    assert_eq!(
        key_of(&OK.replace("model_delay = 0.25", "model_delay = -0.25")),
        "controller.model_delay"
    );
    let no_plant = OK.replace(
        "[plant]\ntransfer = \"0.0646/((s-1.1772)*(s^2+10.51*s+29.26))\"\ndelay = 0.28\n",
        "",
    );
    assert!(matches!(
        Scenario::from_toml_str(&no_plant),
        Err(Error::Scenario { .. })
    ));
    assert!(
        Scenario::from_toml_str(&no_plant)
            .unwrap_err()
            .to_string()
            .contains("plant")
    );
}

#[test]
fn conjugate_pairs() {
    use num_complex::Complex64 as C;
    assert!(conjugate_closed(&[
        C::new(-1.0, 2.0),
        C::new(-3.0, 0.0),
        C::new(-1.0, -2.0)
    ]));
    assert!(!conjugate_closed(&[C::new(-1.0, 2.0), C::new(-3.0, 0.0)]));
}
