//! A corpus of bad inputs to the library, each with the message (substring)
//! and the position (parse errors) or key (scenario errors) it must be reported with. The
//! expected messages are the rejections documented in `lti::parse` (module docs), the plant
//! constructors, `RootsOptions::validate`, `Plant::check_loop_gain` and the scenario format.

use delaystab::Error;
use delaystab::freq::margins::margins;
use delaystab::lti::parse::{parse_first_order, parse_third_order};
use delaystab::lti::{Plant, parse_plant};
use delaystab::poly::Poly;
use delaystab::sim::scenario::Scenario;
use delaystab::stability::roots::{RootsOptions, closed_loop_roots};

/// What the error must carry besides its message.
#[derive(Debug, Clone, Copy)]
enum Where {
    /// `Error::Parse` at this character position.
    At(usize),
    /// `Error::Scenario` with this key.
    Key(&'static str),
    /// `Error::InvalidParameter` with this name.
    Name(&'static str),
    /// Any other typed error (`NotStrictlyProper`).
    Typed,
}

fn check(label: &str, r: Result<(), Error>, want: &str, at: Where) {
    let e = match r {
        Ok(()) => panic!("{label}: accepted"),
        Err(e) => e,
    };
    let msg = e.to_string();
    assert!(msg.contains(want), "{label}: {msg:?} lacks {want:?}");
    assert!(e.is_input_error(), "{label}: not an input error: {e:?}");
    match (at, &e) {
        (Where::At(p), Error::Parse { position, .. }) => {
            assert_eq!(*position, p, "{label}: {msg}")
        }
        (Where::Key(k), Error::Scenario { key, .. }) => assert_eq!(key, k, "{label}: {msg}"),
        (Where::Name(n), Error::InvalidParameter { param, .. }) => {
            assert_eq!(param.name(), n, "{label}: {msg}")
        }
        (Where::Name(n), Error::InvalidInput { name, .. }) => {
            assert_eq!(name, n, "{label}: {msg}")
        }
        (Where::Typed, _) => {}
        _ => panic!("{label}: wrong kind {e:?} for {at:?}"),
    }
}

const PLANTS: &[(&str, &str, Where)] = &[
    ("", "empty input", Where::At(0)),
    ("   ", "empty input", Where::At(0)),
    ("1/(s-1", "expected ')' to close '('", Where::At(6)),
    ("1/(s-1))", "unmatched ')'", Where::At(7)),
    ("1/(s-1]", "expected ')' to close '('", Where::At(6)),
    ("1/(x-1)", "unknown identifier 'x'", Where::At(3)),
    ("1/(s-τ)", "unknown identifier 'τ'", Where::At(5)),
    ("1/(S+1)", "unknown identifier 'S'", Where::At(3)),
    ("1/(s+tau)", "unknown identifier 'tau'", Where::At(5)),
    ("nan/(s+1)", "non-finite literal 'nan'", Where::At(0)),
    ("1/(s+inf)", "non-finite literal 'inf'", Where::At(5)),
    ("1e400/(s+1)", "out of range", Where::At(0)),
    (
        "1/(s+1) 2",
        "expected an operator before the number '2'",
        Where::At(8),
    ),
    (
        "1/(s 2)",
        "expected an operator before the number '2'",
        Where::At(5),
    ),
    ("1/s^2^3", "chained powers", Where::At(5)),
    ("1/s^0.5", "non-integer power 0.5", Where::At(4)),
    (
        "1/s^s",
        "expected an integer exponent after '^', found 's'",
        Where::At(4),
    ),
    (
        "1/(s+1)^(s)",
        "the exponent must be a constant integer",
        Where::At(8),
    ),
    (
        "1/(s+1)^",
        "expected an integer exponent after '^', found end of input",
        Where::At(8),
    ),
    ("1/(s+1)+exp(-s)", "cannot be part of a sum", Where::At(8)),
    ("1/((s+1)*exp(-s))", "in a denominator", Where::At(9)),
    ("1/(s+1)*exp(0.5*s)", "time advance", Where::At(12)),
    (
        "1/(s+1)*exp(-0.1*s)*exp(+0.2*s)",
        "time advance",
        Where::At(24),
    ),
    ("1/(s+1)*exp(-s^2)", "polynomial of degree 2", Where::At(12)),
    ("1/(s+1)*exp(-1-s)", "constant term", Where::At(12)),
    (
        "1/(s+1)*exp(-s/(s+1))",
        "rational function of s",
        Where::At(12),
    ),
    ("1/(s+1)*exp(exp(-s))", "nested exp", Where::At(12)),
    ("1/(s+1)*exp-s", "expected '(' after 'exp'", Where::At(11)),
    ("1/(s+1)*e-s", "expected '^' after 'e'", Where::At(9)),
    ("1/(s+1)*e^-s", "expected '(' after 'e^'", Where::At(10)),
    (
        "1/(s+1)*exp(-s)^-1",
        "time advance, not a delay",
        Where::At(8),
    ),
    ("1/0", "division by zero", Where::At(2)),
    ("1/(s-s)", "division by zero", Where::At(2)),
    ("0/(s+1)", "identically zero", Where::At(0)),
    ("1e300^2/(s+1)", "coefficients overflow", Where::At(0)),
    ("1/(s+1)^201", "exceed the limit of 200", Where::At(8)),
    (
        "1/(s+1)^100000",
        "exponent 100000 is too large",
        Where::At(8),
    ),
    ("1/(s+1)*", "found end of input", Where::At(8)),
    ("*1/(s+1)", "found '*'", Where::At(0)),
    ("1/(s+1),2", "unexpected character ','", Where::At(7)),
    ("1/(s+1)$", "unexpected character '$'", Where::At(7)),
    ("(s+1)/(s-1)", "neutral delay equation", Where::Typed),
    ("s^2/(s+1)", "not strictly proper", Where::Typed),
    ("s/(s(s+1))*s", "not strictly proper", Where::Typed),
];

/// Each bad plant expression: an `Error::Parse` at the documented position, or the typed
/// properness error.
#[test]
fn bad_plant_expressions() {
    for &(input, want, at) in PLANTS {
        check(input, parse_plant(input).map(|_| ()), want, at);
    }
    // Nesting beyond MAX_DEPTH (64): the position is inside the brackets, not 0.
    let deep = format!("1/{}s{}", "(".repeat(100), ")".repeat(100));
    match parse_plant(&deep) {
        Err(Error::Parse { position, message }) => {
            assert!(
                position > 2 && message.contains("nested too deeply"),
                "{message}"
            )
        }
        other => panic!("{other:?}"),
    }
}

const FORMS: &[(&str, bool, &str, Where)] = &[
    (
        "1,2",
        false,
        "expected 3 comma-separated numbers",
        Where::At(3),
    ),
    ("1,2,3,4", false, "found 4", Where::At(5)),
    ("1,,3", false, "missing value for A", Where::At(2)),
    ("x,1,1", false, "ALPHA: expected a number", Where::At(0)),
    ("0,1,1", false, "gain must be nonzero", Where::Name("ALPHA")),
    ("1,1,-0.5", false, "must be ≥ 0", Where::Name("TAU")),
    (
        "1,inf,1",
        false,
        "must be a finite number",
        Where::Name("A"),
    ),
    (
        "1,1,0.5,0,0.1",
        true,
        "natural frequency must be > 0",
        Where::Name("WN"),
    ),
    (
        "1,1,NaN,2,0.1",
        true,
        "must be a finite number",
        Where::Name("ZETA"),
    ),
    (
        "1,1,0.5,2",
        true,
        "expected 5 comma-separated numbers",
        Where::At(9),
    ),
];

/// The command line's parametric forms: the field is named or its position given.
#[test]
fn bad_parametric_forms() {
    for &(spec, third, want, at) in FORMS {
        let r = if third {
            parse_third_order(spec)
        } else {
            parse_first_order(spec)
        };
        check(spec, r.map(|_| ()), want, at);
    }
}

/// Limits of the static-loop analyses, named in the message.
#[test]
fn out_of_range_values() {
    let p = parse_plant("1/(s-1)*exp(-0.1*s)").unwrap();
    let opts = |count, nodes| RootsOptions { count, nodes };
    let cases: Vec<(&str, Result<(), Error>, &str, Where)> = vec![
        (
            "count 0",
            opts(0, None).validate(),
            "at least 1",
            Where::Name("count"),
        ),
        (
            "count 1e6",
            opts(1_000_000, None).validate(),
            "MAX_ROOTS = 64",
            Where::Name("count"),
        ),
        (
            "nodes 1",
            opts(6, Some(1)).validate(),
            "between 2 and 512",
            Where::Name("nodes"),
        ),
        (
            "roots at k = 1e300",
            closed_loop_roots(&p, 1e300, &opts(6, None)).map(|_| ()),
            "loop-gain limit",
            Where::Name("gain"),
        ),
        (
            "roots at k = -1e300",
            closed_loop_roots(&p, -1e300, &opts(6, None)).map(|_| ()),
            "for this plant |k| ≤",
            Where::Name("gain"),
        ),
        (
            "roots count 1e6",
            closed_loop_roots(&p, 2.0, &opts(1_000_000, None)).map(|_| ()),
            "MAX_ROOTS",
            Where::Name("count"),
        ),
        (
            "margins at k = 1e300",
            margins(&p, 1e300).map(|_| ()),
            "loop-gain limit",
            Where::Name("gain"),
        ),
        (
            "gain NaN",
            p.check_loop_gain(f64::NAN).map(|_| ()),
            "finite",
            Where::Name("gain"),
        ),
        (
            "negative delay",
            Plant::new(Poly::constant(1.0), Poly::new(vec![-1.0, 1.0]), -1.0).map(|_| ()),
            "must be ≥ 0",
            Where::Name("delay"),
        ),
        (
            "zero denominator",
            Plant::new(Poly::constant(1.0), Poly::zero(), 0.0).map(|_| ()),
            "must not be zero",
            Where::Name("denominator"),
        ),
    ];
    for (label, r, want, at) in cases {
        check(label, r, want, at);
    }
    // The limit scales with the plant: 1e6/(s − 1) allows |k| up to 100, not 1e8.
    let big = parse_plant("1e6/(s-1)").unwrap();
    assert!(big.check_loop_gain(99.0).is_ok());
    assert!(big.check_loop_gain(101.0).is_err());
}

const BASE: &str = "[plant]\ntransfer = \"1/(s-1)\"\ndelay = 0.1\n[controller]\ntype = \"static\"\n\
    gain = 2.0\n[simulation]\nt_end = 5.0\n";

/// Bad scenario documents: each error names the offending key.
#[test]
fn bad_scenarios() {
    let cases: Vec<(String, &str, &str)> = vec![
        (
            BASE.replace("delay = 0.1", "delay = -0.1"),
            "plant.delay",
            "≥ 0",
        ),
        (
            BASE.replace("delay = 0.1", "delay = nan"),
            "plant.delay",
            "finite",
        ),
        (
            BASE.replace("t_end = 5.0", "t_end = 0.0"),
            "simulation.t_end",
            "> 0",
        ),
        (
            BASE.replace("gain = 2.0", "gain = 2.0\ngian = 3.0"),
            "controller.gian",
            "unknown field",
        ),
        (
            BASE.replace("\"static\"", "\"bang-bang\""),
            "controller.type",
            "unknown variant",
        ),
        (
            BASE.replace("gain = 2.0", "gain = \"two\""),
            "controller.gain",
            "invalid type",
        ),
        (
            BASE.replace("delay = 0.1\n", ""),
            "plant.delay",
            "missing field `delay`",
        ),
        (
            BASE.replace("t_end = 5.0", "t_end = 5.0\n[bogus]\nx = 1"),
            "bogus",
            "unknown field",
        ),
        (
            BASE.replace("t_end = 5.0", "t_end = \"5"),
            "simulation.t_end",
            "invalid",
        ),
    ];
    for (doc, key, want) in &cases {
        check(
            key,
            Scenario::from_toml_str(doc).map(|_| ()),
            want,
            Where::Key(key),
        );
    }
}
