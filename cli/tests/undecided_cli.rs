//! The accounting of `sweep`: every sample stable, unstable or undecided; the first line warns
//! and the exit status is 3 exactly when some sample is undecided (`--allow-undecided`: 0).

mod common;
use common::run;

const PID: &str = "[plant]\ntransfer = \"(s+0.5)/((s-1)*(s+2)*(s+3))\"\ndelay = 0.3\n\
[controller]\ntype = \"pid\"\n[controller.pid]\nkp = 12.0\nki = 7.0\nkd = 1.0\nfilter = 10.0\n\
[[input]]\nkind = \"reference\"\nat = 0.0\nvalue = 1.0\n[simulation]\nt_end = 40.0\n";

#[test]
fn sweep_accounts_for_every_sample_and_warns_iff_undecided() {
    let dir = tempfile::TempDir::new().unwrap();
    let f = dir.path().join("pid.toml");
    std::fs::write(&f, PID).unwrap();
    let f = f.to_str().unwrap();
    let args = ["sweep", f, "--samples", "30", "--no-sim", "--seed", "1"];
    let (code, out, err) = run(&[&args[..], &["--json"]].concat());
    let v: serde_json::Value = serde_json::from_str(&out).unwrap_or_else(|e| panic!("{e}: {err}"));
    let n = |k: &str| v[k].as_u64().unwrap();
    let und = n("undecided");
    assert_eq!(n("stable") + n("unstable") + und, n("samples"));
    let by_reason: u64 = v["undecided_reasons"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["count"].as_u64().unwrap())
        .sum();
    assert_eq!(by_reason, und);
    assert_eq!(code, if und > 0 { 3 } else { 0 });
    let (code, text, _) = run(&args);
    let first = text.lines().next().unwrap();
    assert_eq!(first.starts_with("warning:"), und > 0, "{first}");
    assert_eq!(code, if und > 0 { 3 } else { 0 });
    let (code, _, _) = run(&[&args[..], &["--allow-undecided"]].concat());
    assert_eq!(code, 0);
}
