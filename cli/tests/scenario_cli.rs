//! `--set KEY=VALUE` on simulate, robust, sweep and plot response, and the scenario errors
//! a user sees. An override must give exactly what the edited file
//! gives (a second path to the same document); an unknown key exits 2 naming it.

mod common;
use common::run;

use std::path::{Path, PathBuf};

fn ok(args: &[&str]) -> String {
    let (code, out, err) = run(args);
    assert_eq!(code, 0, "{args:?}: {err}");
    out
}

fn example(name: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../examples")
        .join(name)
        .to_string_lossy()
        .into_owned()
}

/// The example with `edits` applied to its text, written to a temporary file.
fn edited(dir: &Path, example_name: &str, file: &str, edits: &[(&str, &str)]) -> String {
    let mut text = std::fs::read_to_string(example(example_name)).unwrap();
    for (from, to) in edits {
        assert!(text.contains(from), "{from}");
        text = text.replacen(from, to, 1);
    }
    let p = dir.join(file);
    std::fs::write(&p, text).unwrap();
    p.to_string_lossy().into_owned()
}

#[test]
fn simulate_set_equals_the_edited_file() {
    let scratch = tempfile::TempDir::new().unwrap();
    let f6 = example("fig6_delay12.toml");
    let via_set = ok(&[
        "simulate",
        &f6,
        "--json",
        "--set",
        "simulation.t_end=20",
        "--set",
        "controller.gain=700",
        "--set",
        "controller.poles=[-1,-2,-3]",
        "--set",
        "simulation.output_step=0.05",
    ]);
    let file = edited(
        scratch.path(),
        "fig6_delay12.toml",
        "f6.toml",
        &[
            ("t_end = 15.0", "t_end = 20.0"),
            ("gain = 600.0", "gain = 700.0"),
            ("poles = [-1.0, -3.0, -5.0]", "poles = [-1.0, -2.0, -3.0]"),
            ("output_step = 0.01", "output_step = 0.05"),
        ],
    );
    assert_eq!(via_set, ok(&["simulate", &file, "--json"]));
    let v: serde_json::Value = serde_json::from_str(&via_set).unwrap();
    // 20 / 0.05 + 1 rows on the output grid.
    assert_eq!(v["rows"], 401);
    // And the override changed something: the unedited file differs.
    assert_ne!(via_set, ok(&["simulate", &f6, "--json"]));
}

#[test]
fn robust_sweep_and_plot_take_set() {
    let scratch = tempfile::TempDir::new().unwrap();
    let f6 = example("fig6_nominal.toml");
    let file = edited(
        scratch.path(),
        "fig6_nominal.toml",
        "f6n.toml",
        &[("delay = 0.25", "delay = 0.26")],
    );
    let out = scratch
        .path()
        .join("robust-out")
        .to_string_lossy()
        .into_owned();
    let robust = |path: &str, set: &[&str]| {
        let mut a = vec!["robust", path, "--points", "21", "--json", "--out", &out];
        a.extend_from_slice(set);
        ok(&a)
    };
    assert_eq!(
        robust(&f6, &["--set", "plant.delay=0.26"]),
        robust(&file, &[])
    );
    let sweep = |path: &str, set: &[&str]| {
        let mut a = vec![
            "sweep",
            path,
            "--samples",
            "6",
            "--no-sim",
            "--json",
            "--threads",
            "1",
        ];
        a.extend_from_slice(set);
        ok(&a)
    };
    assert_eq!(
        sweep(&f6, &["--set", "plant.delay=0.26"]),
        sweep(&file, &[])
    );
    let svg = scratch
        .path()
        .join("resp.svg")
        .to_string_lossy()
        .into_owned();
    ok(&[
        "plot",
        "response",
        &f6,
        "--set",
        "simulation.t_end=2",
        "--out",
        &svg,
    ]);
    assert!(std::fs::read_to_string(&svg).unwrap().contains("<svg"));
}

#[test]
fn unknown_set_keys_exit_2_naming_the_key() {
    let scratch = tempfile::TempDir::new().unwrap();
    let f6 = example("fig6_nominal.toml");
    let svg = scratch
        .path()
        .join("bad.svg")
        .to_string_lossy()
        .into_owned();
    let out = scratch
        .path()
        .join("robust-bad")
        .to_string_lossy()
        .into_owned();
    let cases: Vec<Vec<&str>> = vec![
        vec!["simulate", &f6, "--set", "controller.gian=700"],
        vec!["robust", &f6, "--out", &out, "--set", "controller.gian=700"],
        vec![
            "sweep",
            &f6,
            "--samples",
            "2",
            "--set",
            "controller.gian=700",
        ],
        vec![
            "plot",
            "response",
            &f6,
            "--out",
            &svg,
            "--set",
            "controller.gian=700",
        ],
    ];
    for args in cases {
        let (code, stdout, stderr) = run(&args);
        assert_eq!(code, 2, "{args:?}: {stderr}");
        assert!(stdout.is_empty(), "{args:?}: {stdout}");
        assert!(stderr.contains("`controller.gian`"), "{stderr}");
        assert!(stderr.contains("gain"), "lists the known keys: {stderr}");
        assert!(stderr.ends_with('\n'));
    }
    for (set, want) in [
        ("input[4].value=1", "past the end"),
        ("simulation.t_end=abc", "`simulation.t_end`"),
        ("no-equals-sign", "KEY=VALUE"),
        ("controller.poles=[[-1,2],[-1,-2],-3]", "{re = …, im = …}"),
    ] {
        let (code, stdout, stderr) = run(&["simulate", &f6, "--set", set]);
        assert_eq!(code, 2, "{set}: {stderr}");
        assert!(stdout.is_empty());
        assert!(stderr.contains(want), "{set}: {stderr}");
    }
}

#[test]
fn scenario_without_simulation_says_so() {
    let scratch = tempfile::TempDir::new().unwrap();
    let p = scratch.path().join("nosim.toml");
    std::fs::write(
        &p,
        "[plant]\ntransfer = \"1/(s-1)\"\ndelay = 0.1\n[controller]\ntype = \"static\"\ngain = 2.0\n",
    )
    .unwrap();
    let (code, stdout, stderr) = run(&["simulate", p.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(stdout.is_empty());
    assert!(
        stderr.contains("scenario has no [simulation] table (needs `t_end`"),
        "{stderr}"
    );
    assert!(!stderr.contains("`plant`"), "{stderr}");
    // The missing table can be supplied with --set.
    ok(&[
        "simulate",
        p.to_str().unwrap(),
        "--set",
        "simulation.t_end=1",
    ]);
}

#[test]
fn simulate_help_points_at_the_reference() {
    let help = ok(&["simulate", "--help"]);
    assert!(help.contains("docs/scenario.md"), "{help}");
    assert!(help.contains("--set"), "{help}");
}
