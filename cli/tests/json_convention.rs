//! The JSON convention of docs/json.md, checked on every subcommand's `--json` output.
//!
//! The subcommands are read from `delaystab --help`, so a new subcommand fails this test until
//! it is run here (or listed, with the reason, among the commands that print no JSON). Each
//! output is parsed and walked: keys snake_case; no Rust enum names as values; complex numbers
//! exactly `{re, im}`; intervals `{lo, hi}` (never a pair), their unbounded ends the strings
//! `"-inf"`/`"inf"` (never `null`); none of the retired names (`p50`, `f`, `nbar`, `tau_hat`,
//! …); one name and one shape for one quantity across subcommands.

use serde_json::Value;
use std::collections::{BTreeMap, BTreeSet};
use std::process::Command;

const PAPER: &str = "0.0646/((s-1.1772)*(s^2+10.51*s+29.26))*exp(-0.25*s)";

/// Subcommands that print no JSON, and why (they write files or serve a page).
const NO_JSON: &[(&str, &str)] = &[
    ("plot", "draws one figure into --out FILE"),
    ("reproduce", "writes DIR/index.html and DIR/summary.json"),
    ("designer", "serves the browser page"),
    ("help", "clap's help"),
];

/// Keys that are the CSTR's physical symbols from the paper's Tables 1–2 (the names `cstr
/// --set NAME=VALUE` takes), the one documented exception to snake_case keys.
const CSTR_SYMBOLS: &[&str] = &[
    "A",
    "CA",
    "CA_at_T",
    "CAf",
    "E",
    "F",
    "Fjf",
    "R",
    "T",
    "Tf",
    "Tj",
    "Tj_needed",
    "Tjf",
    "Tjf_needed",
    "U",
    "V",
    "Vj",
    "dCA_dt",
    "dH",
    "dT_dt",
    "dTj_dt",
];

/// Retired names and the name used instead (docs/json.md, "same quantity, same name").
const RETIRED: &[(&str, &str)] = &[
    ("p50", "median"),
    ("f", "feedback_gain"),
    ("nbar", "reference_gain"),
    ("tau_hat", "model_delay"),
    ("tau", "delay"),
    ("crossover", "omega"),
    ("degrees", "phase_margin_deg"),
];

/// Keys whose values are maps keyed by a name (a parameter, a mechanism, a mismatched
/// quantity), not fields: their children's keys are not checked as quantity names.
const MAPS: &[&str] = &["parameters", "fixed", "by_mechanism", "stable_sets"];

/// The gain intervals of the convention: exact sets with unbounded ends, never `null`.
const GAIN_INTERVALS: &[&str] = &[
    "stabilizing_gains",
    "intervals",
    "interval",
    "gain_interval",
    "kp_range",
    "factors",
    "db",
    "x",
    "y",
];

/// Runs the binary in an empty working folder of its own (to see which files a command writes).
fn run(args: &[&str]) -> (i32, String, String) {
    let cwd = tempfile::TempDir::new().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_delaystab"))
        .args(args)
        .current_dir(cwd.path())
        .output()
        .expect("binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn example(name: &str) -> String {
    format!("{}/../examples/{name}", env!("CARGO_MANIFEST_DIR"))
}

/// The subcommands `delaystab --help` lists.
fn subcommands() -> Vec<String> {
    let (code, out, _) = run(&["--help"]);
    assert_eq!(code, 0);
    out.lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| !l.trim().is_empty())
        .filter_map(|l| l.split_whitespace().next().map(str::to_string))
        .collect()
}

/// Every subcommand with `--json`, on inputs that reach the interesting shapes (unbounded
/// intervals, a predictor, a PID, a saturating loop).
fn invocations() -> Vec<(&'static str, Vec<String>)> {
    let s = |v: &[&str]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>();
    let fig6 = example("fig6_nominal.toml");
    let fig7 = example("fig7_pid_predictor.toml");
    vec![
        ("analyze", s(&["analyze", PAPER, "--json"])),
        (
            "analyze",
            s(&["analyze", "--first-order", "1,1,0", "--json"]),
        ),
        ("roots", s(&["roots", PAPER, "--gain", "600", "--json"])),
        ("margins", s(&["margins", PAPER, "--gain", "600", "--json"])),
        (
            "margins",
            s(&["margins", "1/(s+1)", "--gain", "2", "--json"]),
        ),
        ("margins", s(&["margins", PAPER, "--gain", "100", "--json"])),
        (
            "design",
            s(&[
                "design",
                PAPER,
                "--gain",
                "600",
                "--poles=-1,-3,-5",
                "--json",
            ]),
        ),
        (
            "design",
            s(&[
                "design",
                PAPER,
                "--gain",
                "600",
                "--poles=-1,-3,-5",
                "--realization",
                "modal",
                "--json",
            ]),
        ),
        ("cstr", s(&["cstr", "--json"])),
        (
            "bode",
            s(&["bode", PAPER, "--gain", "600", "--points", "7", "--json"]),
        ),
        (
            "locus",
            s(&["locus", PAPER, "--points", "6", "--count", "3", "--json"]),
        ),
        ("robust", s(&["robust", &fig6, "--points", "21", "--json"])),
        (
            "sweep",
            s(&["sweep", &fig6, "--samples", "8", "--seed", "3", "--json"]),
        ),
        (
            "region",
            s(&["region", "--zeta", "0:1:3", "--wn-over-a", "2", "--json"]),
        ),
        (
            "pid-region",
            s(&["pid-region", PAPER, "--kp", "700", "--json"]),
        ),
        (
            "pid-region",
            s(&["pid-region", PAPER, "--kd", "100", "--json"]),
        ),
        (
            "tune",
            s(&[
                "tune",
                PAPER,
                "--controller",
                "pid",
                "--objective",
                "abscissa",
                "--json",
            ]),
        ),
        (
            "tune",
            s(&[
                "tune",
                PAPER,
                "--controller",
                "p",
                "--objective",
                "abscissa",
                "--json",
            ]),
        ),
        (
            "tune",
            s(&[
                "tune",
                PAPER,
                "--controller",
                "pi",
                "--objective",
                "ki-ms",
                "--ms",
                "12",
                "--json",
            ]),
        ),
        ("simulate", s(&["simulate", &fig6, "--json"])),
        ("simulate", s(&["simulate", &fig7, "--json"])),
        (
            "simulate",
            s(&["simulate", &example("fig7_see_pid_alone.toml"), "--json"]),
        ),
    ]
}

/// One violation of the convention, with where it is.
fn fail(bad: &mut Vec<String>, cmd: &str, path: &str, why: impl std::fmt::Display) {
    bad.push(format!("{cmd}: {path}: {why}"));
}

fn snake(k: &str) -> bool {
    let mut prev_us = true;
    for c in k.chars() {
        match c {
            'a'..='z' | '0'..='9' => prev_us = false,
            '_' if !prev_us => prev_us = true,
            _ => return false,
        }
    }
    !k.is_empty() && !prev_us && k.chars().next().is_some_and(|c| c.is_ascii_lowercase())
}

/// `FirstOrder`, `Controllable`, `KiKd`: a Rust name (one word, capital first, some lower case,
/// letters and digits only).
fn rust_enum_name(s: &str) -> bool {
    s.len() > 1
        && s.chars().next().is_some_and(|c| c.is_ascii_uppercase())
        && s.chars().all(|c| c.is_ascii_alphanumeric())
        && s.chars().any(|c| c.is_ascii_lowercase())
}

fn interval_key(k: &str) -> bool {
    k == "x"
        || k == "y"
        || [
            "range",
            "interval",
            "intervals",
            "gains",
            "window",
            "margin",
            "factors",
            "_db",
        ]
        .iter()
        .any(|e| k.ends_with(e))
        || k == "db"
}

/// An end of an interval: a number, `"-inf"`/`"inf"`, or `null` (no value).
fn end_ok(v: &Value) -> bool {
    v.is_number() || v.is_null() || v == "inf" || v == "-inf"
}

struct Walk<'a> {
    cmd: &'a str,
    bad: Vec<String>,
    /// Quantity name → the JSON kinds it took, with where.
    kinds: BTreeMap<String, BTreeSet<(String, String)>>,
}

fn kind(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "bool",
        Value::Number(_) => "number",
        Value::String(s) if s == "inf" || s == "-inf" => "number",
        Value::String(_) => "string",
        Value::Array(_) => "array",
        Value::Object(_) => "object",
    }
}

impl Walk<'_> {
    fn value(&mut self, path: &str, key: &str, v: &Value, in_map: bool) {
        match v {
            Value::Object(m) => self.object(path, key, m, in_map),
            Value::Array(a) => {
                let nums = a.iter().filter(|x| x.is_number() || x.is_null()).count();
                if a.len() == 2 && nums == 2 && interval_key(key) {
                    fail(
                        &mut self.bad,
                        self.cmd,
                        path,
                        "an interval as a pair (use {lo, hi})",
                    );
                }
                for (i, x) in a.iter().enumerate() {
                    self.value(&format!("{path}[{i}]"), key, x, false);
                }
            }
            Value::String(s) => {
                if rust_enum_name(s) {
                    fail(
                        &mut self.bad,
                        self.cmd,
                        path,
                        format!("Rust enum name {s:?}"),
                    );
                }
                if [
                    "Infinity",
                    "-Infinity",
                    "+inf",
                    "NaN",
                    "nan",
                    "∞",
                    "+∞",
                    "−∞",
                ]
                .contains(&s.as_str())
                {
                    fail(
                        &mut self.bad,
                        self.cmd,
                        path,
                        format!("infinity spelled {s:?}"),
                    );
                }
            }
            _ => {}
        }
    }

    fn object(&mut self, path: &str, key: &str, m: &serde_json::Map<String, Value>, in_map: bool) {
        let keys: BTreeSet<&str> = m.keys().map(String::as_str).collect();
        if keys.contains("re") || keys.contains("im") {
            let exact = keys == BTreeSet::from(["re", "im"]);
            if !exact || !m["re"].is_number() || !m["im"].is_number() {
                fail(
                    &mut self.bad,
                    self.cmd,
                    path,
                    format!("complex not exactly {{re, im}}: {keys:?}"),
                );
            }
        }
        if keys.contains("lo") || keys.contains("hi") {
            for e in ["lo", "hi"] {
                match m.get(e) {
                    None => fail(
                        &mut self.bad,
                        self.cmd,
                        path,
                        format!("interval without {e}"),
                    ),
                    Some(x) if !end_ok(x) => fail(
                        &mut self.bad,
                        self.cmd,
                        path,
                        format!("interval end {e} = {x}"),
                    ),
                    Some(Value::Null) if GAIN_INTERVALS.contains(&key) && self.cmd != "robust" => {
                        fail(
                            &mut self.bad,
                            self.cmd,
                            path,
                            format!("unbounded {e} as null (use \"inf\"/\"-inf\")"),
                        )
                    }
                    _ => {}
                }
            }
        }
        let map = MAPS.contains(&key);
        for (k, v) in m {
            let p = format!("{path}.{k}");
            let symbol = self.cmd == "cstr" && CSTR_SYMBOLS.contains(&k.as_str());
            if !snake(k) && !symbol && !(map && key == "by_mechanism") {
                fail(&mut self.bad, self.cmd, &p, "key not snake_case");
            }
            if !map && !symbol {
                if let Some((_, new)) = RETIRED.iter().find(|(old, _)| old == k) {
                    fail(
                        &mut self.bad,
                        self.cmd,
                        &p,
                        format!("retired name (use `{new}`)"),
                    );
                }
                if !in_map {
                    self.kinds
                        .entry(k.clone())
                        .or_default()
                        .insert((kind(v).to_string(), format!("{}: {p}", self.cmd)));
                }
            }
            self.value(&p, k, v, map);
        }
    }
}

fn walk<'a>(cmd: &'a str, v: &Value) -> Walk<'a> {
    let mut w = Walk {
        cmd,
        bad: Vec::new(),
        kinds: BTreeMap::new(),
    };
    w.value("$", "", v, false);
    w
}

/// Source: the shapes a user reported (analyze's `[lo, null]` pairs and `{"ThirdOrder": …}`,
/// design's `F` and `"Controllable"`, sweep's `p50`, roots as `{re, im, residual}`): the walker
/// refuses each of them, so the convention test can fail.
#[test]
fn the_walker_refuses_the_old_shapes() {
    let old: Value = serde_json::json!({
        "stabilizing_gains": [[533.2, null]],
        "class": {"ThirdOrder": {"alpha": 0.0646}},
        "realization": "Controllable",
        "F": [1.0, 2.0],
        "spectral_abscissa": {"min": -1.0, "p50": 0.1},
        "roots": [{"re": -1.0, "im": 0.0, "residual": 0.0}],
        "kp_range": [1.0, 2.0],
        "gain_interval": {"lo": 1.0, "hi": null},
        "tau_hat": 0.25,
        "nbar": 3.0
    });
    let w = walk("analyze", &old);
    let all = w.bad.join("\n");
    for what in [
        "stabilizing_gains[0]: an interval as a pair",
        "$.class.ThirdOrder: key not snake_case",
        "Rust enum name \"Controllable\"",
        "$.F: key not snake_case",
        "$.spectral_abscissa.p50: retired name",
        "complex not exactly {re, im}",
        "$.kp_range: an interval as a pair",
        "$.gain_interval: unbounded hi as null",
        "$.tau_hat: retired name",
        "$.nbar: retired name",
    ] {
        assert!(all.contains(what), "not refused: {what}\n{all}");
    }
}

fn outputs() -> Vec<(&'static str, Value)> {
    invocations()
        .into_iter()
        .map(|(cmd, args)| {
            let a: Vec<&str> = args.iter().map(String::as_str).collect();
            let (code, out, err) = run(&a);
            assert_eq!(code, 0, "{a:?} failed: {err}");
            let v: Value = serde_json::from_str(&out)
                .unwrap_or_else(|e| panic!("{a:?}: stdout is not one JSON object ({e}): {out}"));
            assert!(v.is_object(), "{a:?}: not an object");
            (cmd, v)
        })
        .collect()
}

/// Source: docs/json.md (the convention) — every subcommand's JSON follows it.
#[test]
fn every_subcommand_follows_the_json_convention() {
    let listed = subcommands();
    assert!(listed.len() >= 15, "{listed:?}");
    let runs = outputs();
    let covered: BTreeSet<&str> = runs.iter().map(|(c, _)| *c).collect();
    for c in &listed {
        assert!(
            covered.contains(c.as_str()) || NO_JSON.iter().any(|(n, _)| n == c),
            "subcommand `{c}` has no --json coverage in json_convention.rs (add it, or list it in NO_JSON with the reason)"
        );
    }
    for (c, _) in NO_JSON {
        assert!(
            listed.iter().any(|l| l == c),
            "NO_JSON lists `{c}`, which --help does not"
        );
    }
    let mut kinds: BTreeMap<String, BTreeSet<(String, String)>> = BTreeMap::new();
    let mut bad = Vec::new();
    for (cmd, v) in &runs {
        let w = walk(cmd, v);
        bad.extend(w.bad);
        for (k, s) in w.kinds {
            kinds.entry(k).or_default().extend(s);
        }
    }
    // One quantity, one shape: these names keep one JSON kind everywhere (null = no value).
    for (name, allowed) in [
        ("spectral_abscissa", &["number", "null"][..]),
        ("reference_gain", &["number", "null"]),
        ("feedback_gain", &["array", "null"]),
        ("model_delay", &["number"]),
        ("delay", &["number"]),
        ("median", &["number"]),
        ("settling_time", &["number", "null"]),
        ("peak", &["number", "null"]),
        ("rhp_roots", &["number"]),
        ("omega", &["number", "null"]),
        ("gain_margin", &["object", "null"]),
        ("phase_margin_deg", &["number", "null"]),
        ("delay_margin", &["object", "number", "null"]),
    ] {
        for (k, at) in kinds.get(name).into_iter().flatten() {
            if !allowed.contains(&k.as_str()) {
                bad.push(format!("{at}: `{name}` is {k}, elsewhere {allowed:?}"));
            }
        }
    }
    assert!(
        bad.is_empty(),
        "{} violations:\n{}",
        bad.len(),
        bad.join("\n")
    );
    // The same names really are shared: spectral_abscissa and reference_gain across commands.
    let users = |name: &str| -> BTreeSet<String> {
        kinds
            .get(name)
            .into_iter()
            .flatten()
            .map(|(_, at)| at.split(':').next().unwrap_or_default().to_string())
            .collect()
    };
    for c in [
        "analyze", "roots", "design", "simulate", "sweep", "locus", "tune",
    ] {
        assert!(
            users("spectral_abscissa").contains(c),
            "{c} lacks spectral_abscissa"
        );
    }
    for c in ["design", "simulate"] {
        assert!(
            users("reference_gain").contains(c),
            "{c} lacks reference_gain"
        );
        assert!(
            users("feedback_gain").contains(c),
            "{c} lacks feedback_gain"
        );
    }
    assert!(users("model_delay").contains("robust") && users("median").contains("sweep"));
}

/// Source: closed form — 1/(s − 1) without delay is stabilised by every k > 1 (D(s) + k =
/// s − 1 + k), so the set is (1, +∞): its unbounded end is the string "inf", not null.
#[test]
fn an_unbounded_interval_end_is_the_string_inf() {
    let (code, out, err) = run(&["analyze", "--first-order", "1,1,0", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    let g = &v["stabilizing_gains"][0];
    assert!((g["lo"].as_f64().unwrap() - 1.0).abs() < 1e-12, "{g}");
    assert_eq!(g["hi"], "inf");
    let segs = v["exact"]["segments"].as_array().unwrap();
    assert_eq!(segs[0]["interval"]["lo"], "-inf");
    assert_eq!(v["paper_condition"]["class"]["form"], "first_order");
    // Margins at k = 2: the factors keeping k·f in (1, ∞) are (1/2, ∞), in dB (−6.02, ∞).
    let (_, out, _) = run(&["margins", "--first-order", "1,1,0", "--gain", "2", "--json"]);
    let m: Value = serde_json::from_str(&out).unwrap();
    let f = &m["gain_margin"]["factors"];
    assert!(
        (f["lo"].as_f64().unwrap() - 0.5).abs() < 1e-12 && f["hi"] == "inf",
        "{f}"
    );
    let db = m["gain_margin"]["db"]["lo"].as_f64().unwrap();
    assert!((db - 20.0 * 0.5f64.log10()).abs() < 1e-9);
}

/// Source: docs/json.md — `robust --json` prints JSON and writes no file (files only with
/// `--out`); with `--out DIR` the charts and the CSV are there.
#[test]
fn robust_writes_files_only_with_out() {
    let scratch = tempfile::TempDir::new().unwrap();
    let dir = scratch.path();
    let fig6 = example("fig6_nominal.toml");
    let out = Command::new(env!("CARGO_BIN_EXE_delaystab"))
        .args(["robust", &fig6, "--points", "21", "--json"])
        .current_dir(dir)
        .output()
        .unwrap();
    assert!(out.status.success());
    let made: Vec<_> = std::fs::read_dir(dir).unwrap().collect();
    assert!(made.is_empty(), "robust --json wrote {made:?}");
    let target = dir.join("charts");
    let out = Command::new(env!("CARGO_BIN_EXE_delaystab"))
        .args(["robust", &fig6, "--points", "21", "--json", "--out"])
        .arg(&target)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice::<Value>(&out.stdout).expect("stdout stays JSON with --out");
    for f in ["robust_delay.svg", "robust_gain.svg", "robust.csv"] {
        assert!(target.join(f).is_file(), "{f} missing");
    }
}
