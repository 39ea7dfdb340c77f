//! Command-line ranges and extreme magnitudes.
//!
//! Ranges: every range or list flag accepts `LO:HI:N` with N = 1 (LO = HI), comma lists and
//! negative values without `=`, and refuses N = 0, NaN and LO > HI with exit 2, nothing on
//! stdout and a message ending in a newline. Magnitudes: values that would leave double
//! precision or bounded time exit 2 stating the limit's value (each a named, documented
//! constant of the library, e.g. `lti::MAX_LOOP_GAIN`), never "numerical failure".

mod common;
use common::run;

const P: &str = "1/(s-1)*exp(-0.1*s)";
const P2: &str = "1/((s-1)*(s+2))*exp(-0.1*s)";

/// Checks each case: exit 2, empty stdout, stderr ending in a newline and containing `want`.
fn expect_input_errors(cases: &[(Vec<&str>, &str)]) {
    let mut failures = Vec::new();
    for (args, want) in cases {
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

/// The ζ column of `region`'s per-point table (first column of the rows after the header).
fn region_zetas(out: &str) -> Vec<f64> {
    out.lines()
        .skip_while(|l| !l.trim_start().starts_with("zeta"))
        .skip(1)
        .filter_map(|l| l.split_whitespace().next()?.parse().ok())
        .collect()
}

#[test]
fn region_accepts_one_node_lists_and_negative_starts() {
    // One node written as a range with N = 1 (refused before: "needs LO < HI").
    let (code, out, err) = run(&["region", "--zeta", "0.3:0.3:1", "--wn-over-a", "4"]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(region_zetas(&out), vec![0.3]);
    // A comma list, given out of order: sorted.
    let (code, out, err) = run(&["region", "--zeta", "0.3,0.05,0.1", "--wn-over-a", "4"]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(region_zetas(&out), vec![0.05, 0.1, 0.3]);
    // The single-node result agrees with Lemma 2's interlacing limit θ = 1 − 2ζ/w where it is
    // the mechanism (ζ = 0.3, w = 4: 1 − 0.15 = 0.85), the independent closed form.
    let (_, out, _) = run(&["region", "--zeta", "0.3", "--wn-over-a", "4"]);
    let row = out
        .lines()
        .find(|l| l.trim_start().starts_with("0.3000"))
        .expect("a row");
    let paper: f64 = row.split_whitespace().nth(3).unwrap().parse().unwrap();
    assert!((paper - 0.85).abs() < 1e-6, "{row}");
    // A negative start without `=` reaches the parser (and the ζ ≥ 0 check), not clap.
    let (code, out, err) = run(&["region", "--zeta", "-1:1:5"]);
    assert_eq!((code, out.as_str()), (2, ""));
    assert!(
        err.contains("ζ must be ≥ 0, got -1") && err.ends_with('\n'),
        "{err}"
    );
}

#[test]
fn range_flags_refuse_bad_ranges_with_a_newline() {
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["region", "--zeta", "0:1:0"], "N must be ≥ 1"),
        (vec!["region", "--zeta", "nan"], "not a finite number"),
        (vec!["region", "--zeta", "0:nan:3"], "not a finite number"),
        (vec!["region", "--zeta", "1:0:5"], "needs LO ≤ HI"),
        (vec!["region", "--zeta", "0:1:1"], "N = 1 is one node"),
        (vec!["region", "--zeta", "0.5:0.5:3"], "N must be 1"),
        (vec!["region", "--zeta", "0.1,0.1"], "listed twice"),
        (vec!["region", "--zeta", "0:1:2,3"], "a list takes values"),
        (vec!["region", "--zeta", "0:1"], "expected LO:HI:N"),
        (vec!["region", "--zeta", "0:1:x"], "must be an integer"),
        (vec!["region", "--wn-over-a", "-2:3:4"], "ω_n/a must be > 0"),
        (
            vec!["robust", "x.toml", "--factor-range", "3:1"],
            "needs LO < HI",
        ),
        (
            vec!["robust", "x.toml", "--factor-range", "-1:2"],
            "must be > 0",
        ),
        (
            vec!["robust", "x.toml", "--factor-range", "nan:2"],
            "not a finite number",
        ),
        (
            vec!["pid-region", P2, "--kp", "2", "--range", "1:0,0:1"],
            "needs LO < HI",
        ),
        (
            vec!["pid-region", P2, "--kp", "2", "--range", "0:1"],
            "expected XLO:XHI,YLO:YHI",
        ),
        (
            vec!["pid-region", P2, "--kp", "2", "--range", "0:1,nan:1"],
            "not a finite number",
        ),
        (vec!["bode", P, "--points", "0"], "--points"),
        (
            vec!["bode", P, "--w-min", "10", "--w-max", "1"],
            "w-min < w-max",
        ),
        (
            vec!["locus", P, "--k-min", "5", "--k-max", "1"],
            "k-min < k-max",
        ),
        (vec!["locus", P, "--points", "1"], "--points"),
    ];
    expect_input_errors(&cases);
}

#[test]
fn pid_region_window_takes_negative_ranges() {
    let (code, out, err) = run(&["pid-region", P2, "--kp", "2", "--range", "-1:1,-2:2"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("[-1.000000, 1.000000]"), "{out}");
}

#[test]
fn extreme_magnitudes_are_input_errors_naming_the_limit() {
    let scratch = tempfile::TempDir::new().unwrap();
    let f = scratch.path();
    let svg = f.join("x.svg").to_string_lossy().into_owned();
    let svg = svg.as_str();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["roots", P, "--gain", "1e300"], "1e8"),
        (
            vec!["roots", P, "--gain", "1e-300"],
            "≥ 1e-8 (for this plant",
        ),
        (
            vec!["roots", P, "--gain", "2", "--count", "1000000"],
            "MAX_ROOTS",
        ),
        (vec!["margins", P, "--gain", "1e300"], "1e8"),
        (vec!["margins", P, "--gain", "-1e-300"], "≥ 1e-8"),
        (vec!["design", P, "--gain", "1e300", "--poles", "-1"], "1e8"),
        (vec!["bode", P, "--gain", "1e300"], "1e8"),
        (
            vec!["bode", P, "--points", "100000000"],
            "need 2 to 1000000 points",
        ),
        (
            vec!["locus", P, "--points", "100000000"],
            "need 2 to 100000 gains",
        ),
        (vec!["locus", P, "--count", "1000000"], "MAX_ROOTS"),
        (vec!["locus", P, "--k-max", "1e300"], "1e8"),
        (vec!["cstr", "--set", "Tjf=1e308"], "above the limit 1e4 °F"),
        (vec!["cstr", "--set", "Tf=1e308"], "above the limit 1e4 °F"),
        (vec!["cstr", "--set", "V=1e-308"], "more than 1e6 away"),
        (vec!["cstr", "--set", "k0=1e300"], "more than 1e6 away"),
        (
            vec!["analyze", "--first-order", "1e300,1,0.1"],
            "above the limit 1e100",
        ),
        (
            vec!["analyze", "--first-order", "1e-300,1,0.1"],
            "below the limit 1e-100",
        ),
        (vec!["analyze", "1/(s-1e120)"], "above the limit 1e100"),
        (vec!["analyze", "--first-order", "1,1,1e300"], "≤ 1e6"),
        (
            vec!["region", "--zeta", "0:1:1000", "--wn-over-a", "1:10:1000"],
            "above the limit 250000",
        ),
        (vec!["region", "--zeta", "0:1:100000000"], "1000000"),
        (vec!["pid-region", P2, "--kp", "1e300"], "1e8"),
        (
            vec!["pid-region", P2, "--kp", "2", "--range", "0:1e300,0:1"],
            "1e8",
        ),
        (
            vec!["pid-region", P2, "--kp", "2", "--filter", "1e300"],
            "outside [1e-8, 1e8]",
        ),
        (
            vec!["plot", "chart", P, "--tau-max", "1e300", "--out", svg],
            "≤ 1e6",
        ),
        (
            vec!["plot", "chart", P, "--k-max", "1e300", "--out", svg],
            "1e8",
        ),
        (
            vec!["plot", "chart", P, "--nx", "100000", "--out", svg],
            "1..=10000",
        ),
        (
            vec!["plot", "nyquist", P, "--gain", "1e300", "--out", svg],
            "1e8",
        ),
        (
            vec!["plot", "roots", P, "--gain", "1e300", "--out", svg],
            "1e8",
        ),
        (
            vec!["robust", "x.toml", "--points", "100000000"],
            "between 3 and 100000",
        ),
    ];
    expect_input_errors(&cases);
}

/// A library parameter is named by the flag that sets it (the command line's map), the
/// library's own name never leaks through.
#[test]
fn library_parameters_are_named_by_their_flags() {
    for (args, flag, library) in [
        (
            vec!["bode", P, "--points", "1"],
            "`--points`",
            "bode points",
        ),
        (
            vec!["locus", P, "--k-min", "5", "--k-max", "1"],
            "`--k-min/--k-max`",
            "locus gain range",
        ),
        (
            vec!["bode", P, "--w-min", "10", "--w-max", "1"],
            "`--w-min/--w-max`",
            "frequency range",
        ),
    ] {
        let (code, _, err) = run(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(flag), "{args:?}: {err}");
        assert!(!err.contains(library), "{args:?}: {err}");
    }
}
