//! `pid-region` and `tune` from the command line: the JSON contract, the
//! files of `--out`, bad input refused with exit status 2 and nothing on stdout, an empty set
//! reported as an answer.

mod common;
use common::run;

const PAPER: &str = "0.0646/((s-1.1772)*(s^2+10.51*s+29.26))*exp(-0.25*s)";

fn assert_input_error(args: &[&str]) {
    let (code, out, err) = run(args);
    assert_eq!(code, 2, "{args:?}: stderr {err}");
    assert!(out.is_empty(), "{args:?}: stdout {out}");
    assert!(
        err.ends_with('\n') && !err.trim().is_empty(),
        "{args:?}: {err:?}"
    );
}

/// Source: `stability::gains` — at kp = 700 (inside the P interval 533.20 < k < 926.70) the
/// point ki = 0⁺, kd = 0 lies in the stable region; the kp range starts at −1/G(0) = 533.20.
#[test]
fn pid_region_json_contract() {
    let (code, out, err) = run(&[
        "pid-region",
        PAPER,
        "--kp",
        "700",
        "--range",
        "-300:900,-20:40",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["plane"], serde_json::json!(["ki", "kd"]));
    assert_eq!(v["fixed"]["kp"], 700.0);
    let kr = &v["kp_range"];
    assert!((kr["lo"].as_f64().unwrap() - 533.2024).abs() < 1e-2);
    let regions = v["regions"].as_array().unwrap();
    assert!(regions.len() >= 2);
    let stable: Vec<_> = regions.iter().filter(|r| r["stable"] == true).collect();
    assert_eq!(stable.len(), 1);
    for r in regions {
        assert!(r["rhp_roots"].as_u64().is_some());
        let b = r["boundary"].as_array().unwrap();
        assert!(b.len() >= 3);
        for p in b {
            let (x, y) = (p[0].as_f64().unwrap(), p[1].as_f64().unwrap());
            assert!((-300.0..=900.0).contains(&x) && (-20.0..=40.0).contains(&y));
        }
    }
    // The (kp, ki) plane at kd = 0 names its axes.
    let (code, out, _) = run(&[
        "pid-region",
        "--first-order",
        "1,1,0.2",
        "--kd",
        "0",
        "--json",
    ]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["plane"], serde_json::json!(["kp", "ki"]));
    assert_eq!(v["fixed"]["kd"], 0.0);
}

#[test]
fn pid_region_out_writes_csv_and_svg() {
    let scratch = tempfile::TempDir::new().unwrap();
    let dir = scratch.path().join("out");
    let (code, out, err) = run(&[
        "pid-region",
        PAPER,
        "--kp",
        "108",
        "--structure",
        "around-predictor",
        "--gain",
        "600",
        "--poles",
        "-1,-3,-5",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("stable"), "{out}");
    let csv = std::fs::read_to_string(dir.join("pid_region.csv")).unwrap();
    assert!(csv.starts_with("region,rhp_roots,stable,ki,kd\n"));
    let svg = std::fs::read_to_string(dir.join("pid_region.svg")).unwrap();
    roxmltree::Document::parse(&svg).unwrap();
    assert!(svg.contains("stable"));
}

/// An empty set is an answer: 1/(s − 1)e^(−1.5s) has aτ = 1.5 > 1 — no P, PI or PD
/// stabilises (Silva, Datta & Bhattacharyya 2005: a PI needs aτ < 1 for this plant) —
/// exit 0 with no stable region.
#[test]
fn empty_set_is_an_answer() {
    let (code, out, err) = run(&[
        "pid-region",
        "--first-order",
        "1,1,1.5",
        "--kd",
        "0",
        "--range",
        "0:5,-2:2",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(
        v["regions"]
            .as_array()
            .unwrap()
            .iter()
            .all(|r| r["stable"] == false)
    );
}

#[test]
fn bad_input_exits_2() {
    assert_input_error(&["pid-region", PAPER]);
    assert_input_error(&["pid-region", PAPER, "--kp", "1", "--kd", "1"]);
    assert_input_error(&["pid-region", PAPER, "--kp", "700", "--range", "1:0,0:1"]);
    assert_input_error(&[
        "pid-region",
        PAPER,
        "--kp",
        "700",
        "--structure",
        "sideways",
    ]);
    assert_input_error(&[
        "pid-region",
        PAPER,
        "--kp",
        "700",
        "--structure",
        "around-predictor",
    ]);
    // Neutral loop: relative degree 1, kd ≠ 0 unfiltered.
    assert_input_error(&["pid-region", "--first-order", "1,1,0.2", "--kp", "2"]);
    assert_input_error(&[
        "tune",
        PAPER,
        "--controller",
        "pd",
        "--objective",
        "abscissa",
    ]);
    assert_input_error(&["tune", PAPER, "--controller", "p", "--objective", "ki-ms"]);
    assert_input_error(&["tune", PAPER, "--controller", "pi", "--objective", "fast"]);
    assert_input_error(&[
        "tune",
        PAPER,
        "--controller",
        "pi",
        "--objective",
        "ki-ms",
        "--ms",
        "0.5",
    ]);
}

/// Source: `stability::gains::best_gain` for the P optimum (second implementation); the JSON
/// keys of the contract for each controller family.
#[test]
fn tune_json_contract() {
    let (code, out, err) = run(&[
        "tune",
        PAPER,
        "--controller",
        "p",
        "--objective",
        "abscissa",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let plant = delaystab::lti::parse_plant(PAPER).unwrap();
    let b = delaystab::stability::gains::best_gain(
        &plant,
        &delaystab::stability::gains::stabilizing_gains(&plant).unwrap(),
    )
    .unwrap()
    .unwrap();
    assert!(v["spectral_abscissa"].as_f64().unwrap() <= b.spectral_abscissa + 1e-6);
    assert!(v["controller"]["k"].as_f64().is_some());
    assert_eq!(v["objective"], "abscissa");
    assert!(v["margins"]["ms"]["value"].as_f64().unwrap() > 1.0);
    assert!(v["margins"].is_object());
    let (code, out, err) = run(&[
        "tune",
        "--first-order",
        "1,1,0.2",
        "--controller",
        "pi",
        "--objective",
        "ki-ms",
        "--ms",
        "1.8",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for k in ["kp", "ki", "kd"] {
        assert!(v["controller"][k].as_f64().is_some(), "{k}");
    }
    assert!(v["margins"]["ms"]["value"].as_f64().unwrap() <= 1.8 + 1e-9);
    let (code, out, err) = run(&[
        "tune",
        PAPER,
        "--controller",
        "predictor",
        "--objective",
        "abscissa",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(v["controller"]["k"].as_f64().is_some());
    assert_eq!(v["controller"]["poles"].as_array().unwrap().len(), 3);
}
