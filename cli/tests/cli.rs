//! The command line as a contract: JSON keys, exit statuses, no partial output on errors.

mod common;
use common::run;

const PAPER: &str = "0.0646/((s-1.1772)*(s^2+10.51*s+29.26))*exp(-0.25*s)";

fn json(args: &[&str]) -> serde_json::Value {
    let (code, out, err) = run(args);
    assert_eq!(code, 0, "stderr: {err}");
    serde_json::from_str(&out).expect("stdout is one JSON object")
}

/// Source: ERRATA 2 / paper Corollary 1 with the α scaling — 533.20 < k < 926.70, τ* = 0.4903.
#[test]
fn analyze_json_contract_on_the_paper_plant() {
    let v = json(&["analyze", PAPER, "--json"]);
    assert_eq!(v["stabilizable"], true);
    let g = v["stabilizing_gains"].as_array().unwrap();
    assert_eq!(g.len(), 1);
    assert!((g[0]["lo"].as_f64().unwrap() - 533.20).abs() < 0.01);
    assert!((g[0]["hi"].as_f64().unwrap() - 926.70).abs() < 0.01);
    let pc = &v["paper_condition"];
    assert_eq!(pc["applies"], true);
    assert_eq!(pc["satisfied"], true);
    assert!((pc["tau_bound"].as_f64().unwrap() - 0.4903).abs() < 1e-4);
    let gi = &pc["gain_interval"];
    assert!((gi["lo"].as_f64().unwrap() - 533.20).abs() < 0.01);
    let best = &v["best_gain"];
    let k = best["k"].as_f64().unwrap();
    assert!(k > 533.2 && k < 926.7);
    assert!(best["spectral_abscissa"].as_f64().unwrap() < 0.0);
    // Complex numbers are {"re", "im"} objects; the poles are those of the written factors
    // (s − 1.1772)(s² + 10.51 s + 29.26), by decreasing real part.
    let poles = v["plant"]["poles"].as_array().unwrap();
    assert_eq!(poles.len(), 3);
    assert!((poles[0]["re"].as_f64().unwrap() - 1.1772).abs() < 1e-9);
    assert_eq!(poles[0]["im"].as_f64(), Some(0.0));
    let wd = (29.26f64 - 10.51f64.powi(2) / 4.0).sqrt();
    assert!((poles[1]["re"].as_f64().unwrap() + 5.255).abs() < 1e-9);
    assert!((poles[1]["im"].as_f64().unwrap().abs() - wd).abs() < 1e-9);
}

/// Source: closed form — at τ = 0, 1/(s − 1) with u = −k y is stable iff k > 1: one interval
/// unbounded above (the end is the string "inf", docs/json.md).
#[test]
fn analyze_unbounded_interval_is_inf() {
    let v = json(&["analyze", "--first-order", "1,1,0", "--json"]);
    let g = v["stabilizing_gains"].as_array().unwrap();
    assert_eq!(g.len(), 1);
    assert!((g[0]["lo"].as_f64().unwrap() - 1.0).abs() < 1e-9);
    assert_eq!(g[0]["hi"], "inf");
    // τ ≥ 1/a: Lemma 1 says not stabilisable.
    let v = json(&["analyze", "--first-order", "1,1,1.5", "--json"]);
    assert_eq!(v["stabilizable"], false);
    assert!(v["best_gain"].is_null());
}

/// Source: closed form — x' = −k x(t − τ) with k τ = π/2 has its rightmost pair at ±jπ/(2τ).
#[test]
fn roots_json_contract() {
    let v = json(&[
        "roots",
        "1/s*exp(-1*s)",
        "--gain",
        "1.5707963267948966",
        "--count",
        "4",
        "--json",
    ]);
    let r = v["roots"].as_array().unwrap();
    assert_eq!(r.len(), 4);
    assert!(r[0]["value"]["re"].as_f64().unwrap().abs() < 1e-10);
    assert!(
        (r[0]["value"]["im"].as_f64().unwrap().abs() - std::f64::consts::FRAC_PI_2).abs() < 1e-10
    );
    assert!(r[0]["residual"].as_f64().unwrap() < 1e-10);
    let re: Vec<f64> = r
        .iter()
        .map(|x| x["value"]["re"].as_f64().unwrap())
        .collect();
    assert!(
        re.windows(2).all(|w| w[0] >= w[1]),
        "decreasing real parts: {re:?}"
    );
}

#[test]
fn margins_json_has_the_three_margins() {
    let v = json(&["margins", PAPER, "--gain", "600", "--json"]);
    assert_eq!(v["stable"], true);
    assert!(v["gain_margin"].is_object());
    assert!(!v["phase_margins"].as_array().unwrap().is_empty());
    assert!(v["delay_margin"]["delay"].as_f64().unwrap() > 0.0);
}

#[test]
fn bad_input_exits_2_with_a_message_and_no_stdout() {
    for args in [
        vec!["analyze", "1/(s-1"],
        vec!["analyze", "(s+1)/(s-1)*exp(-0.1*s)"],
        vec!["analyze", "1/(s-1)*exp(0.1*s)"],
        vec!["analyze", "--first-order", "1,1,-0.5"],
        vec!["analyze", "--third-order", "1,1,NaN,2,0.1"],
        vec!["roots", PAPER, "--gain", "nan"],
        vec!["roots", PAPER, "--gain", "1", "--count", "0"],
        vec!["analyze"],
        vec!["simulate", "/nonexistent/scenario.toml"],
    ] {
        let (code, out, err) = run(&args);
        assert_eq!(code, 2, "{args:?}: stderr {err}");
        assert!(out.is_empty(), "{args:?}: partial stdout {out}");
        assert!(err.contains("error"), "{args:?}: {err}");
    }
    let (_, _, err) = run(&["analyze", "1/(s-1"]);
    assert!(err.contains("position 6"), "{err}");
}

#[test]
fn bad_scenarios_name_the_key_and_exit_2() {
    let scratch = tempfile::TempDir::new().unwrap();
    let dir = scratch.path();
    let base = "[plant]\ntransfer = \"1/(s-1)\"\ndelay = 0.1\n[controller]\ntype = \"static\"\ngain = 2.0\n[simulation]\nt_end = 5.0\n";
    for (text, key) in [
        (base.replace("delay = 0.1", "delay = -0.1"), "plant.delay"),
        (
            base.replace("t_end = 5.0", "t_end = 0.0"),
            "simulation.t_end",
        ),
        (
            base.replace("gain = 2.0", "gain = 2.0\ngian = 3.0"),
            "controller.gian",
        ),
        (
            base.replace("[plant]\ntransfer = \"1/(s-1)\"\ndelay = 0.1\n", ""),
            "plant",
        ),
    ] {
        let path = dir.join("bad.toml");
        std::fs::write(&path, &text).unwrap();
        let (code, out, err) = run(&["simulate", path.to_str().unwrap()]);
        assert_eq!(code, 2, "{key}: {err}");
        assert!(out.is_empty());
        assert!(err.contains(key), "expected key {key} in: {err}");
    }
}

/// Source: closed form — the static loop 1/(s − 1), k = 2, τ = 0.1 is stable (k τ small), and the
/// CSV has the contract header.
#[test]
fn simulate_writes_csv_and_summary() {
    let scratch = tempfile::TempDir::new().unwrap();
    let dir = scratch.path();
    let sc = dir.join("s.toml");
    std::fs::write(
        &sc,
        "[plant]\ntransfer = \"1/(s-1)\"\ndelay = 0.1\n[controller]\ntype = \"static\"\ngain = 2.0\n[[input]]\nkind = \"reference\"\nat = 0.0\nvalue = 1.0\n[simulation]\nt_end = 10.0\noutput_step = 0.1\n",
    )
    .unwrap();
    let csv = dir.join("out.csv");
    let v = json(&[
        "simulate",
        sc.to_str().unwrap(),
        "--csv",
        csv.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(v["stable"], true);
    assert_eq!(v["rows"], 101);
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(text.starts_with("t,r,y,u"));
    assert_eq!(text.lines().count(), 102);
    // u = r − k y gives y_ss = G(0)/(1 + k G(0)) r = −1/(1 − 2) = 1.
    let last: Vec<f64> = text
        .lines()
        .last()
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    assert!((last[2] - 1.0).abs() < 1e-3, "y(10) = {}", last[2]);
}

/// Bad input found in review: a delay factor inside a scenario's delay-free `transfer`, a delay
/// far beyond every time constant, and a modal design of a repeated pole must be clear errors
/// (exit 2), not silently wrong answers or hangs.
#[test]
fn review_findings_are_clear_errors() {
    let scratch = tempfile::TempDir::new().unwrap();
    let dir = scratch.path();
    let sc = dir.join("d.toml");
    std::fs::write(
        &sc,
        "[plant]\ntransfer = \"1/(s-1)*exp(-0.3*s)\"\ndelay = 0.1\n[controller]\ntype = \"static\"\ngain = 2.0\n[simulation]\nt_end = 5.0\n",
    )
    .unwrap();
    let (code, out, err) = run(&["simulate", sc.to_str().unwrap()]);
    assert!(
        code == 2 && out.is_empty() && err.contains("plant.transfer"),
        "{err}"
    );
    let (code, out, err) = run(&["analyze", "1/(s-1)*exp(-1e10*s)"]);
    assert!(
        code == 2 && out.is_empty() && err.contains("delay"),
        "{err}"
    );
    let (code, _, err) = run(&[
        "design",
        "1/((s-1)*(s+1)*(s-1))",
        "--gain",
        "1",
        "--poles=-1,-2,-3",
        "--realization",
        "modal",
    ]);
    assert!(code == 2 && err.contains("distinct poles"), "{err}");
}
