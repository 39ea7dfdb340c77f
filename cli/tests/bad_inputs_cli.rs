//! Every subcommand fed each kind of bad input — a bad plant, a bad number, an out-of-range
//! value, a missing file, bad TOML — exits 2 with nothing on stdout and a message on stderr
//! that ends in a newline and contains the expected text.

mod common;
use common::run;

const P: &str = "1/(s-1)*exp(-0.1*s)";

/// Bad input files in a scratch folder of their own, removed when dropped.
struct Files {
    scratch: tempfile::TempDir,
}

impl Files {
    fn new() -> Files {
        let scratch = tempfile::TempDir::new().unwrap();
        let dir = scratch.path();
        std::fs::write(dir.join("syntax.toml"), "[plant\ntransfer = 1").unwrap();
        std::fs::write(
            dir.join("plant.toml"),
            "[plant]\ntransfer = \"1/(s-1\"\ndelay = 0.1\n[controller]\ntype = \"static\"\n\
             gain = 2.0\n[simulation]\nt_end = 5.0\n",
        )
        .unwrap();
        std::fs::write(
            dir.join("range.toml"),
            "[plant]\ntransfer = \"1/(s-1)\"\ndelay = -0.1\n[controller]\ntype = \"static\"\n\
             gain = 2.0\n[simulation]\nt_end = 5.0\n",
        )
        .unwrap();
        Files { scratch }
    }

    fn path(&self, name: &str) -> String {
        self.scratch
            .path()
            .join(name)
            .to_string_lossy()
            .into_owned()
    }
}

#[test]
fn every_subcommand_rejects_each_kind_of_bad_input() {
    let f = Files::new();
    let svg = f.path("out.svg");
    let (syntax, plant, range) = (
        f.path("syntax.toml"),
        f.path("plant.toml"),
        f.path("range.toml"),
    );
    let missing = f.path("missing.toml");
    let svg = svg.as_str();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        // analyze
        (vec!["analyze", "1/(s-1"], "position 6"),
        (
            vec!["analyze", "--first-order", "1,x,1"],
            "A: expected a number",
        ),
        (vec!["analyze", "--first-order", "1,1,-0.5"], "must be ≥ 0"),
        (vec!["analyze", "1/(s+1)^201"], "limit of 200"),
        (
            vec!["analyze", "--third-order", "1,1,0.5,0,0.1"],
            "natural frequency",
        ),
        (vec!["analyze"], "give the plant"),
        // roots
        (vec!["roots", "1/(s-1", "--gain", "2"], "position 6"),
        (vec!["roots", P, "--gain", "abc"], "invalid value 'abc'"),
        (vec!["roots", P, "--gain", "1e300"], "loop-gain limit"),
        (vec!["roots", P, "--gain", "-1e300"], "for this plant |k| ≤"),
        (
            vec!["roots", P, "--gain", "2", "--count", "1000000"],
            "MAX_ROOTS = 64",
        ),
        (
            vec!["roots", P, "--gain", "2", "--count", "0"],
            "at least 1",
        ),
        (
            vec!["roots", P, "--gain", "2", "--nodes", "1"],
            "between 2 and 512",
        ),
        (vec!["roots", P, "--gain", "nan"], "finite"),
        // margins
        (
            vec!["margins", "x/(s-1)", "--gain", "2"],
            "unknown identifier 'x'",
        ),
        (vec!["margins", P, "--gain", "2..5"], "invalid value '2..5'"),
        (vec!["margins", P, "--gain", "1e300"], "loop-gain limit"),
        // design
        (
            vec!["design", "1/(s-1", "--gain", "2", "--poles", "-1"],
            "position 6",
        ),
        (
            vec!["design", P, "--gain", "x", "--poles", "-1"],
            "invalid value 'x'",
        ),
        (
            vec!["design", P, "--gain", "2", "--poles", "a,b"],
            "--poles",
        ),
        (
            vec!["design", P, "--gain", "1e300", "--poles", "-1"],
            "loop-gain limit",
        ),
        (
            vec![
                "design",
                P,
                "--gain",
                "2",
                "--poles",
                "-1",
                "--realization",
                "bogus",
            ],
            "bogus",
        ),
        // cstr
        (vec!["cstr", "--set", "Tjf=abc"], "not a number"),
        (vec!["cstr", "--set", "Bogus=1"], "unknown CSTR parameter"),
        (vec!["cstr", "--state", "99"], "steady states"),
        (vec!["cstr", "--state=-1"], "invalid value '-1'"),
        // plot
        (
            vec!["plot", "nyquist", "1/(s-1", "--gain", "2", "--out", svg],
            "position 6",
        ),
        (
            vec!["plot", "nyquist", P, "--gain", "two", "--out", svg],
            "invalid value 'two'",
        ),
        (
            vec![
                "plot", "nyquist", P, "--gain", "2", "--w-min", "-1", "--out", svg,
            ],
            "--w-min",
        ),
        (
            vec!["plot", "roots", P, "--gain", "1e300", "--out", svg],
            "loop-gain limit",
        ),
        (
            vec![
                "plot", "roots", P, "--gain", "2", "--count", "1000000", "--out", svg,
            ],
            "MAX_ROOTS",
        ),
        (vec!["plot", "chart", "1/(s-1", "--out", svg], "position 6"),
        (
            vec!["plot", "chart", P, "--nx", "0", "--out", svg],
            "raster size",
        ),
        (
            vec!["plot", "response", &missing, "--out", svg],
            "cannot read",
        ),
        (
            vec!["plot", "response", &syntax, "--out", svg],
            "scenario: `plant`",
        ),
        (
            vec!["plot", "response", &plant, "--out", svg],
            "plant.transfer",
        ),
        // robust
        (vec!["robust", &missing], "cannot read"),
        (vec!["robust", &syntax], "unclosed table"),
        (vec!["robust", &plant], "plant.transfer"),
        (vec!["robust", &range], "plant.delay"),
        (vec!["robust", &plant, "--points", "0"], "--points"),
        (
            vec!["robust", &plant, "--points", "many"],
            "invalid value 'many'",
        ),
        // sweep
        (vec!["sweep", &missing], "cannot read"),
        (vec!["sweep", &syntax], "unclosed table"),
        (vec!["sweep", &plant], "plant.transfer"),
        (vec!["sweep", &range], "plant.delay"),
        (vec!["sweep", &plant, "--samples", "0"], "--samples"),
        (vec!["sweep", &plant, "--spread", "2"], "--spread"),
        (
            vec!["sweep", &plant, "--spread", "lots"],
            "invalid value 'lots'",
        ),
        // region
        (vec!["region", "--zeta", "x"], "not a number"),
        (vec!["region", "--zeta", "1:0:5"], "--zeta"),
        (vec!["region", "--wn-over-a", "1:10:0"], "N must be"),
        // reproduce
        (
            vec!["reproduce", "--bogus"],
            "unexpected argument '--bogus'",
        ),
        // simulate
        (vec!["simulate", &missing], "cannot read"),
        (vec!["simulate", &syntax], "unclosed table"),
        (vec!["simulate", &plant], "plant.transfer"),
        (vec!["simulate", &range], "plant.delay"),
        (vec!["simulate", &range, "--csv"], "a value is required"),
    ];
    assert!(cases.len() >= 55);
    let mut failures = Vec::new();
    for (args, want) in &cases {
        let (code, out, err) = run(args);
        if code != 2 || !out.is_empty() || !err.ends_with('\n') || !err.contains(want) {
            failures.push(format!(
                "{args:?}: exit {code}, stdout {} bytes, stderr {err:?} (want {want:?})",
                out.len()
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// A conditioning warning goes to stderr and leaves stdout a single JSON object.
#[test]
fn conditioning_warning_on_stderr_json_on_stdout() {
    // (s − 1)^12 written expanded: one factor of degree 12, ill-conditioned.
    let c: Vec<String> = (0..=12u32)
        .map(|i| {
            let b: f64 = (1..=i).map(|j| f64::from(13 - j) / f64::from(j)).product();
            let sign = if (12 - i) % 2 == 0 { 1.0 } else { -1.0 };
            format!("({})*s^{i}", (sign * b).round())
        })
        .collect();
    let expr = format!("1/({})*exp(-0.1*s)", c.join("+"));
    let (code, out, err) = run(&["analyze", &expr, "--json"]);
    assert_eq!(code, 0, "{err}");
    assert!(err.starts_with("warning: ") && err.ends_with('\n'), "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(v["plant"]["conditioning"]["warning"].is_string());
    assert!(
        v["plant"]["conditioning"]["condition_estimate"]
            .as_f64()
            .unwrap()
            > 1e8
    );
    // The same plant in factors: no warning, one pole of multiplicity 12.
    let (code, out, err) = run(&["analyze", "1/(s-1)^12*exp(-0.1*s)", "--json"]);
    assert_eq!(code, 0, "{err}");
    assert!(err.is_empty(), "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(v["plant"]["conditioning"]["warning"].is_null());
    assert_eq!(v["plant"]["distinct_poles"][0]["multiplicity"], 12);
    let (_, out, err) = run(&["roots", "1/(s-1)^12*exp(-0.1*s)", "--gain", "2", "--json"]);
    assert!(err.is_empty(), "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["conditioning"]["basis"], "factored");
}
