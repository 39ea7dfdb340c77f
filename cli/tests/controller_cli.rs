//! The frequency commands with any controller: `--kp/--ki/--kd [--filter]` and
//! `--controller "C(s)"` on `margins`, `roots`, `bode`, `locus` and `plot nyquist`, against
//! closed forms, and the refusals (exit 2, nothing on stdout).

mod common;
use common::run;
use std::f64::consts::PI;

const G: &str = "1/(s+1)*exp(-0.5*s)";

fn json(args: &[&str]) -> serde_json::Value {
    let (code, out, err) = run(args);
    assert_eq!(code, 0, "{args:?}: {err}");
    serde_json::from_str(&out).unwrap()
}

/// Source: closed form. PI (0.8, 0.8) on 1/(s + 1)e^(−0.5s) is the integrator loop
/// 0.8/s·e^(−0.5s) (the zero sits on the pole, which stays a root): crossover 0.8, phase margin
/// 90° − 0.4 rad, delay margin π/1.6 − 0.5, gain factors up to π/0.8. Written as a PI and as
/// C(s) = 0.8(s + 1)/s the answers must be the same numbers.
#[test]
fn pi_margins_match_the_integrator_closed_form() {
    for args in [
        vec!["margins", G, "--kp", "0.8", "--ki", "0.8", "--json"],
        vec!["margins", G, "--controller", "0.8*(s+1)/s", "--json"],
    ] {
        let m = json(&args);
        assert_eq!(m["stable"], true);
        let pm = &m["phase_margins"][0];
        assert!((pm["omega"].as_f64().unwrap() - 0.8).abs() < 1e-9);
        let deg = pm["phase_margin_deg"].as_f64().unwrap();
        assert!((deg - (90.0 - 0.4f64.to_degrees())).abs() < 1e-7, "{deg}");
        let dm = m["delay_margin"]["delay"].as_f64().unwrap();
        assert!((dm - (PI / 1.6 - 0.5)).abs() < 1e-9, "{dm}");
        let hi = m["gain_margin"]["factors"]["hi"].as_f64().unwrap();
        assert!((hi - PI / 0.8).abs() < 1e-8, "{hi}");
        assert!(m["controller"]["kind"].is_string());
    }
    // The cancelled mode s = −1 is listed among the roots.
    let r = json(&[
        "roots", G, "--kp", "0.8", "--ki", "0.8", "--count", "3", "--json",
    ]);
    let roots = r["roots"].as_array().unwrap();
    assert!(
        roots
            .iter()
            .any(|z| (z["value"]["re"].as_f64().unwrap() + 1.0).abs() < 1e-8
                && z["value"]["im"].as_f64().unwrap().abs() < 1e-8),
        "{roots:?}"
    );
}

/// Source: closed form. |L(jω)| of the PI loop above is 0.8/ω: Bode's magnitude at every
/// sample, and the locus's stabilising factors (0, π/0.8).
#[test]
fn bode_and_locus_take_the_controller() {
    let b = json(&[
        "bode", G, "--kp", "0.8", "--ki", "0.8", "--points", "20", "--json",
    ]);
    for p in b["points"].as_array().unwrap() {
        let (w, m) = (
            p["omega"].as_f64().unwrap(),
            p["magnitude"].as_f64().unwrap(),
        );
        assert!((m - 0.8 / w).abs() < 1e-12 * (1.0 + m), "ω = {w}: {m}");
    }
    let l = json(&[
        "locus", G, "--kp", "0.8", "--ki", "0.8", "--points", "30", "--json",
    ]);
    let hi = l["stabilizing_gains"][0]["hi"].as_f64().unwrap();
    assert!((hi - PI / 0.8).abs() < 1e-6, "{hi}");
    let dir = tempfile::TempDir::new().unwrap();
    let svg = dir.path().join("n.svg");
    let (code, _, err) = run(&[
        "plot",
        "nyquist",
        G,
        "--kp",
        "0.8",
        "--ki",
        "0.8",
        "--out",
        svg.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(std::fs::metadata(&svg).unwrap().len() > 1000);
}

/// A static loop's output is what it always was: `--gain` JSON has no `controller` key.
#[test]
fn static_gain_output_is_unchanged() {
    let m = json(&["margins", G, "--gain", "0.5", "--json"]);
    assert!(m.get("controller").is_none());
    assert_eq!(m["k"], 0.5);
}

#[test]
fn bad_controllers_exit_2_with_nothing_on_stdout() {
    for (args, want) in [
        (
            vec!["margins", "1/(s-1)*exp(-0.1*s)", "--kp", "2", "--kd", "0.1"],
            "derivative filter",
        ),
        (vec!["margins", G, "--controller", "exp(-s)*(s+1)"], "delay"),
        (vec!["margins", G], "--gain"),
        (vec!["margins", G, "--kp", "nan"], "kp"),
        (
            vec!["margins", G, "--kp", "1", "--gain", "2"],
            "cannot be used",
        ),
        (vec!["roots", G, "--controller", "s^3/(s+1)"], "degree"),
        (vec!["locus", G, "--gain", "2"], "varies the gain"),
    ] {
        let (code, out, err) = run(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(out.is_empty(), "{args:?}: {out}");
        assert!(err.contains(want), "{args:?}: {err}");
    }
}
