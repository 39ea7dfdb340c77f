//! `region`, `robust` and `sweep` from the command line: the files of the contract, the printed
//! summaries, and bad arguments refused with exit status 2 and nothing on stdout.

mod common;
use common::run;

use std::path::PathBuf;

fn example(name: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../examples")
        .join(name)
        .to_string_lossy()
        .into_owned()
}

fn assert_input_error(args: &[&str]) {
    let (code, out, err) = run(args);
    assert_eq!(code, 2, "{args:?}: stderr {err}");
    assert!(out.is_empty(), "{args:?}: stdout {out}");
    assert!(!err.trim().is_empty(), "{args:?}: no message");
}

/// The region command: files with the contract columns, the printed comparison, input errors.
#[test]
fn region_command_writes_csv_and_svg() {
    let tmp = tempfile::TempDir::new().unwrap();
    let dir = tmp.path().join("region");
    let d = dir.to_string_lossy().into_owned();
    let (code, text, err) = run(&[
        "region",
        "--zeta",
        "0:1.2:5",
        "--wn-over-a",
        "2:8:3",
        "--out",
        &d,
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        text.contains("paper optimistic") && text.contains("15 plants"),
        "{text}"
    );
    let csv = std::fs::read_to_string(dir.join("region.csv")).unwrap();
    let mut lines = csv.lines();
    assert!(
        lines
            .next()
            .unwrap()
            .starts_with("zeta,wn_over_a,theta_exact,theta_paper,difference,mechanism")
    );
    assert_eq!(lines.count(), 15);
    let svg = std::fs::read_to_string(dir.join("region.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("Lemma 2"));
    assert!(dir.join("region_map.svg").exists());
    for (z, w) in [
        ("1:0:3", "2"),
        ("0:1:0", "2"),
        ("-1:1:3", "2"),
        ("0:1:3", "0"),
        ("a", "2"),
    ] {
        assert_input_error(&[
            "region",
            &format!("--zeta={z}"),
            &format!("--wn-over-a={w}"),
        ]);
    }
}

/// The robust command: charts and CSV written, JSON intervals, a reversed range refused.
#[test]
fn robust_writes_charts_and_rejects_bad_arguments() {
    let tmp = tempfile::TempDir::new().unwrap();
    let dir = tmp.path().join("robust");
    let d = dir.to_string_lossy().into_owned();
    let sc = example("fig6_nominal.toml");
    let base = [
        "robust",
        sc.as_str(),
        "--tau-max",
        "0.6",
        "--points",
        "31",
        "--out",
        d.as_str(),
    ];
    let (code, text, err) = run(&base);
    assert_eq!(code, 0, "{err}");
    assert!(text.contains("stable for τ in [0 (range start)"), "{text}");
    for f in [
        "robust_delay.svg",
        "robust_pole.svg",
        "robust_gain.svg",
        "robust.csv",
    ] {
        assert!(std::fs::metadata(dir.join(f)).unwrap().len() > 0, "{f}");
    }
    let mut json_args = base.to_vec();
    json_args.push("--json");
    let (code, json, err) = run(&json_args);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert!(v["stable_sets"]["delay"]["intervals"][0]["hi"].is_number());
    assert_eq!(v["delay"], 0.25);
    assert_eq!(v["model_delay"], 0.25);
    let mut bad = base.to_vec();
    bad.extend(["--factor-range", "2:1"]);
    assert_input_error(&bad);
}

/// The sweep command: the printed report, JSON keys, a negative spread refused.
#[test]
fn sweep_prints_report_and_rejects_bad_spread() {
    let sc = example("fig6_nominal.toml");
    let base = [
        "sweep",
        sc.as_str(),
        "--samples",
        "8",
        "--spread",
        "0.16",
        "--seed",
        "1",
        "--no-sim",
    ];
    let (code, text, err) = run(&base);
    assert_eq!(code, 0, "{err}");
    assert!(
        text.contains("stable:") && text.contains("worst case"),
        "{text}"
    );
    let mut json_args = base.to_vec();
    json_args.push("--json");
    let (code, json, err) = run(&json_args);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert!(v["fraction_stable"].is_number() && v["worst_case"]["parameters"].is_array());
    assert_input_error(&[
        "sweep",
        sc.as_str(),
        "--samples",
        "8",
        "--spread=-0.1",
        "--no-sim",
    ]);
}

/// `sweep --param`: only the named parameters vary, each drawn from its law (checked against
/// the law's support), the JSON names them with their laws; bad names, laws and an absurd
/// `--samples` exit 2 with the flag named.
#[test]
fn sweep_param_varies_named_parameters_only() {
    let sc = example("fig6_nominal.toml");
    let (code, json, err) = run(&[
        "sweep",
        sc.as_str(),
        "--samples",
        "12",
        "--no-sim",
        "--json",
        "--param",
        "plant.delay=uniform:0.2:0.3",
        "--param",
        "controller.gain=uniform±5%",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    let names: Vec<&str> = v["parameters"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["plant.delay", "controller.gain"]);
    assert_eq!(v["parameters"][1]["nominal"], 600.0);
    for w in v["worst_cases"].as_array().unwrap() {
        let tau = w["parameters"][0]["value"].as_f64().unwrap();
        let k = w["parameters"][1]["value"].as_f64().unwrap();
        assert!(
            (0.2..=0.3).contains(&tau) && (570.0..=630.0).contains(&k),
            "{w}"
        );
    }
    for bad in [
        "plant.zeta=uniform:0:1",
        "controller.pid.kp=uniform:0:1",
        "plant.delay=uniform:0.3:0.2",
        "plant.delay=beta:1:2",
    ] {
        let (code, out, err) = run(&["sweep", sc.as_str(), "--no-sim", "--param", bad]);
        assert_eq!(code, 2, "{bad}: {err}");
        assert!(
            out.is_empty() && err.contains("--param") && err.ends_with('\n'),
            "{err}"
        );
    }
    let (code, _, err) = run(&["sweep", sc.as_str(), "--samples", "10000000000"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("--samples") && err.contains("1000000000"),
        "{err}"
    );
}
