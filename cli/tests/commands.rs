//! `region`, `robust` and `sweep` from the command line: the files of the contract, the printed
//! summaries, and bad arguments refused with exit status 2 and nothing on stdout.

use std::path::PathBuf;
use std::process::Command;

fn run(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_delaystab"))
        .args(args)
        .output()
        .expect("binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn example(name: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../examples")
        .join(name)
        .to_string_lossy()
        .into_owned()
}

fn temp_dir(tag: &str) -> PathBuf {
    std::env::temp_dir().join(format!("delaystab_{tag}_{}", std::process::id()))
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
    let dir = temp_dir("region");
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
    let _ = std::fs::remove_dir_all(&dir);
}

/// The robust command: charts and CSV written, JSON intervals, a reversed range refused.
#[test]
fn robust_writes_charts_and_rejects_bad_arguments() {
    let dir = temp_dir("robust");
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
    let _ = std::fs::remove_dir_all(&dir);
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
