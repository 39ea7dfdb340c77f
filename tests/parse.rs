//! Integration tests of the plant expression parser (`delaystab::lti::parse`).

use delaystab::Error;
use delaystab::lti::Plant;
use delaystab::lti::parse::{parse_first_order, parse_plant, parse_third_order};
use delaystab::poly::Poly;
use proptest::prelude::*;

/// Relative closeness of two coefficient vectors (scale: the largest magnitude).
fn close(a: &[f64], b: &[f64], rel: f64) -> bool {
    let scale = a
        .iter()
        .chain(b)
        .fold(0.0f64, |m, x| m.max(x.abs()))
        .max(f64::MIN_POSITIVE);
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() <= rel * scale)
}

fn same_plant(a: &Plant, b: &Plant, rel: f64) -> bool {
    close(a.num().coeffs(), b.num().coeffs(), rel)
        && close(a.den().coeffs(), b.den().coeffs(), rel)
        && (a.delay() - b.delay()).abs() <= rel * a.delay().abs().max(b.delay().abs())
}

/// The paper's plant built independently from `Poly` products.
/// Source: paper, Section 4 — G(s) = 0.0646/((s − 1.1772)(s² + 10.51s + 29.26))·e^(−0.25s).
fn paper_plant() -> Plant {
    let d = &Poly::new(vec![-1.1772, 1.0]) * &Poly::new(vec![29.26, 10.51, 1.0]);
    Plant::new(Poly::constant(0.0646), d, 0.25).unwrap()
}

/// Source: paper, Section 4 (the CSTR transfer function) and the closed-form expansion
/// (s − a)(s² + b s + c) = s³ + (b − a)s² + (c − ab)s − ac.
#[test]
fn paper_plant_coefficients() {
    let p = parse_plant("0.0646/((s-1.1772)*(s^2+10.51*s+29.26))*exp(-0.25*s)").unwrap();
    let (a, b, c) = (1.1772, 10.51, 29.26);
    let want = [-a * c, c - a * b, b - a, 1.0];
    assert!(close(p.den().coeffs(), &want, 1e-15), "{:?}", p.den());
    assert_eq!(p.num().coeffs(), &[0.0646]);
    assert_eq!(p.delay(), 0.25);
    assert!(same_plant(&p, &paper_plant(), 1e-15));
}

/// Every accepted spelling of the paper's plant gives the same plant as the canonical one.
/// Source: paper, Section 4.
#[test]
fn spellings_of_the_paper_plant() {
    let want = paper_plant();
    for input in [
        "0.0646/((s-1.1772)*(s^2+10.51*s+29.26))*exp(-0.25*s)",
        "0.0646/((s - 1.1772)(s^2 + 10.51s + 29.26)) e^{-.25s}", // the paper's own typography
        "0.0646/(s-1.1772)(s^2+10.51s+29.26) e^(-0.25s)", // juxtaposition binds tighter than '/'
        "exp(-0.25*s)*0.0646/((s-1.1772)*(s^2+10.51*s+29.26))",
        "0.0646*exp(-s*0.25)/((s-1.1772)*(s^2+10.51*s+29.26))",
        "0.0646 exp(-0.25 s) / ((s-1.1772)*(s**2+10.51*s+29.26))",
        "6.46e-2/[(s-1.1772)(s^2+10.51s+29.26)]*exp(-(0.2+0.05)*s)",
        "0.0646/((s−1.1772)·(s^2+10.51×s+29.26))*exp(−0.25*s)",
        "\t0.0646 / ( ( s - 1.1772 ) * ( s ^ 2 + 10.51 * s + 29.26 ) ) * exp ( - 0.25 * s ) ",
        "0.0646*(s-1.1772)^-1*(s^2+10.51*s+29.26)^(-1)*exp(-s/4)",
        "0.0646/((s-1.1772)*(s^2+10.51*s+29.26))*exp(-0.125*s)*exp(-0.125*s)", // merged delays
        "0.0646/((s-1.1772)*(s^2+10.51*s+29.26))*exp(-0.125*s)^2",
        "+0.0646/((-1.1772+s)*(29.26+s*10.51+s*s))*e^(-0.25*s)",
        "-0.0646/((1.1772-s)*(s^2+10.51*s+29.26))*exp(-25E-2*s)",
    ] {
        let p = parse_plant(input).unwrap_or_else(|e| panic!("{input}: {e}"));
        assert!(same_plant(&p, &want, 1e-14), "{input}: {p} vs {want}");
    }
}

/// Each syntax form against an equivalent canonical spelling (independent closed forms).
#[test]
fn syntax_forms_match_canonical() {
    let pairs = [
        ("1/((s-1)(s+2))", "1/((s-1)*(s+2))"),
        ("1/(10.51s^2+1)", "1/(10.51*s^2+1)"),
        ("2(s+1)/s^3", "2*(s+1)/s^3"),
        ("1/(s(s+1))", "1/(s*(s+1))"),
        ("1/s(s+1)", "1/(s*(s+1))"),
        ("1/2s", "1/(2*s)"),
        ("s^-1", "1/s"),
        ("s^-2", "1/(s*s)"),
        ("(s+1)/(s^3)", "(s+1)/(s*s*s)"),
        ("-1/(s+1)", "(-1)/(s+1)"),
        ("1/(-s-1)", "-1/(s+1)"),
        ("1/-(s+1)", "-1/(s+1)"),
        ("- -1/(s+1)", "1/(s+1)"),
        ("1e-3/(s+1)", "0.001/(s+1)"),
        ("2.5E+2/(s+1)", "250/(s+1)"),
        ("2e-3/(s+1)", "0.002/(s+1)"),
        ("2e^(-s)/(s+1)", "2*exp(-1*s)/(s+1)"),
        ("2e^(-3s)/(s+1)", "2*exp(-3*s)/(s+1)"),
        ("1/(s+1)*exp(-0.5 s)", "1/(s+1)*exp(-0.5*s)"),
        ("1/(s+1)*exp(-s*0.5)", "1/(s+1)*exp(-0.5*s)"),
        ("1/(s+1)*e^(-0.5s)", "1/(s+1)*exp(-0.5*s)"),
        ("1/(s+1) e^(-0.5s)", "1/(s+1)*exp(-0.5*s)"),
        (
            "(s+2)exp(-0.5s)/((s+1)(s+3))",
            "(s+2)/((s+1)*(s+3))*exp(-0.5*s)",
        ),
        (
            "1/(s+1) exp(-0.5s) (s+2)/(s^2+1)",
            "(s+2)/((s+1)*(s^2+1))*exp(-0.5*s)",
        ),
        ("exp(-(0.2+0.05)*s)/(s+1)", "exp(-0.25*s)/(s+1)"),
        ("exp(0*s)/(s+1)", "1/(s+1)"),
        ("1/(s+1) + 1/(s+2)", "(2*s+3)/((s+1)*(s+2))"),
        ("1/(s+1) - 1/(s+2)", "1/((s+1)*(s+2))"),
        ("1/(s+1) + 2/(s+1)", "3/(s+1)"),
        ("1/(1/(s+1) + s)", "(s+1)/(s^2+s+1)"),
        ("1/(s+1)^(1+1)", "1/(s^2+2*s+1)"),
        ("1/(s+1)^2.0", "1/(s^2+2*s+1)"),
        ("2^-1/(s+1)", "0.5/(s+1)"),
        ("1/(s^0 s)", "1/s"),
        ("1/[s+{1}]", "1/(s+1)"),
        ("1/(s²+2s+1)", "1/(s^2+2*s+1)"),
        ("(s+1)⁻¹ s⁻¹", "1/(s*(s+1))"),
        ("1/(s¹⁰+1)", "1/(s^10+1)"),
    ];
    for (a, b) in pairs {
        let pa = parse_plant(a).unwrap_or_else(|e| panic!("{a}: {e}"));
        let pb = parse_plant(b).unwrap_or_else(|e| panic!("{b}: {e}"));
        assert!(same_plant(&pa, &pb, 1e-14), "{a} = {pa}, {b} = {pb}");
    }
}

/// Source: closed form — the expanded coefficients of a few plants written by hand.
#[test]
fn expanded_coefficients() {
    let p = parse_plant("(s+2)/((s-1)(s+3))").unwrap(); // (s+2)/(s² + 2s − 3)
    assert_eq!(p.num().coeffs(), &[2.0, 1.0]);
    assert_eq!(p.den().coeffs(), &[-3.0, 2.0, 1.0]);
    let p = parse_plant("4/(2s^2+2)").unwrap(); // monic: 2/(s² + 1)
    assert_eq!(p.num().coeffs(), &[2.0]);
    assert_eq!(p.den().coeffs(), &[1.0, 0.0, 1.0]);
    let p = parse_plant("1/(s(s+1))").unwrap(); // pole at the origin kept
    assert_eq!(p.den().coeffs(), &[0.0, 1.0, 1.0]);
    let p = parse_plant("s/(s(s+1)^2)").unwrap(); // no cancellation: 3 poles, 1 zero
    assert_eq!(p.den().coeffs(), &[0.0, 1.0, 2.0, 1.0]);
    assert_eq!(p.num().coeffs(), &[0.0, 1.0]);
}

#[test]
fn round_trips_of_display() {
    let plants = [
        paper_plant(),
        Plant::first_order(2.0, 1.5, 0.1).unwrap(),
        Plant::first_order(-1e-7, 3.0, 0.0).unwrap(),
        Plant::third_order(0.0646, 1.1772, 0.97, 5.4, 0.25).unwrap(),
        Plant::pole_form(1.0, 0.5, 2.0, 3.0, 1.0 / 3.0).unwrap(),
        Plant::new(
            Poly::new(vec![0.0, -1.0, 3.0]),
            Poly::new(vec![7.0, 0.0, 0.0, 49.0]),
            1e-9,
        )
        .unwrap(),
        // Extreme exponents inside the coefficient limit (MAX_COEFFICIENT = 1e100).
        Plant::new(
            Poly::new(vec![1e-300, 1.0]),
            Poly::new(vec![1e99, 1.0, 1.0]),
            1e6,
        )
        .unwrap(),
    ];
    // Beyond it the plant is an input error naming the limit.
    let e = Plant::new(
        Poly::new(vec![1e-300, 1.0]),
        Poly::new(vec![1e300, 1.0, 1.0]),
        1e6,
    )
    .unwrap_err();
    assert!(e.to_string().contains("above the limit 1e100"), "{e}");
    for p in plants {
        let text = p.to_string();
        let q = parse_plant(&text).unwrap_or_else(|e| panic!("{text}: {e}"));
        assert!(same_plant(&p, &q, 1e-12), "{text}: {p} vs {q}");
    }
}

/// Bad inputs: exact position and a keyword of the message.
#[test]
fn error_positions() {
    let cases: &[(&str, usize, &str)] = &[
        ("", 0, "empty"),
        ("   ", 0, "empty"),
        ("1/(s+1", 6, "expected ')' to close '(' at 2"),
        ("1/((s+1)*(s+2)", 14, "to close '(' at 2"),
        ("1/(s+1))", 7, "unmatched ')'"),
        ("1/(s+1]", 6, "expected ')'"),
        ("1/(s+x)", 5, "unknown identifier 'x'"),
        ("1/(s+τ)", 5, "unknown identifier 'τ'"),
        ("1/(S+1)", 3, "the variable is 's'"),
        ("1/(s+1)*exp(-tau*s)", 13, "unknown identifier 'tau'"),
        ("1/(s+1)*exp(0.25*s)", 12, "advance"),
        ("1/(s+1)*e^(0.25s)", 11, "advance"),
        ("1/(s+1)*exp(-0.25*s+1)", 12, "constant term"),
        ("1/(s+1)*exp(-0.25*s^2)", 12, "degree 2"),
        ("1/(s+1)*exp(-1/s)", 12, "rational"),
        ("1/(s+1)*exp(-exp(-s))", 13, "nested"),
        ("1/(s+1)*exp -s", 12, "expected '('"),
        ("1/(s+1)*e(-s)", 9, "expected '^'"),
        ("1/(s+1)*e^-s", 10, "expected '('"),
        ("1/(s+1) + exp(-s)", 10, "sum"),
        ("exp(-s)/(s+1) + 1/(s+2)", 0, "sum"),
        ("1/((s+1)*exp(-s))", 9, "denominator"),
        ("1/(s exp(-s))", 5, "denominator"),
        ("1/(s+1)*exp(-s)^-1", 8, "negative power"),
        ("1/(s+1)^0.5", 8, "non-integer"),
        ("1/(s+1)^(1/2)", 8, "non-integer"),
        ("1/(s+1)^s", 8, "integer exponent"),
        ("1/(s+1)^(s)", 8, "constant integer"),
        ("1/s^2^3", 5, "chained"),
        ("1/(s+1)/(s-s)", 8, "division by zero"),
        ("1/0", 2, "division by zero"),
        ("0^-1", 0, "division by zero"),
        ("1/(s+nan)", 5, "non-finite"),
        ("inf/(s+1)", 0, "non-finite"),
        ("1e400/(s+1)", 0, "out of range"),
        ("1/(s+1) 2", 8, "operator"),
        ("1/(s+1.2.3)", 8, "operator"),
        ("1/(s+1)#", 7, "unexpected character '#'"),
        ("1/(s²^2+1)", 5, "chained"),
        ("1/(s⁻+1)", 4, "malformed superscript"),
        ("1/(s+1)@", 7, "unexpected character '@'"),
        ("1/(s+1)+", 8, "end of input"),
        ("1/(s+)", 5, "found ')'"),
        ("*s", 0, "found '*'"),
        ("1/(s+1)^", 8, "expected an integer exponent"),
        ("0/(s+1)", 0, "identically zero"),
        ("1/s2", 2, "unknown identifier 's2'"),
        ("−1/(s+τ)", 6, "unknown identifier 'τ'"), // U+2212 accepted, positions in characters
        ("2e-s/(s+1)", 2, "expected '^'"),
    ];
    for &(input, want_pos, keyword) in cases {
        match parse_plant(input) {
            Err(Error::Parse { position, message }) => {
                assert_eq!(position, want_pos, "{input:?}: {message}");
                assert!(
                    message.contains(keyword),
                    "{input:?}: '{message}' lacks '{keyword}'"
                );
            }
            other => panic!("{input:?}: expected a parse error, got {other:?}"),
        }
    }
}

#[test]
fn improper_plants_are_rejected_by_plant_new() {
    for (input, n, d) in [
        ("s+1", 1, 0),
        ("(s+1)/(s+2)", 1, 1),
        ("5", 0, 0),
        ("s^2/(s(s+1))", 2, 2),
    ] {
        match parse_plant(input) {
            Err(Error::NotStrictlyProper {
                num_degree,
                den_degree,
            }) => {
                assert_eq!((num_degree, den_degree), (n, d), "{input}");
            }
            other => panic!("{input}: {other:?}"),
        }
    }
}

/// Source: eq. (5) and eq. (4) with the sign of eq. (9), expanded by hand.
#[test]
fn parametric_forms() {
    let p = parse_first_order("2,1.5,0.1").unwrap();
    assert!(same_plant(
        &p,
        &parse_plant("2/(s-1.5)*exp(-0.1*s)").unwrap(),
        0.0
    ));
    let p = parse_third_order(" 0.0646 , 1.1772 , 0.97 , 5.4 , 0.25 ").unwrap();
    let q = parse_plant("0.0646/((s-1.1772)(s^2+2*0.97*5.4*s+5.4^2))*exp(-0.25s)").unwrap();
    assert!(same_plant(&p, &q, 1e-14), "{p} vs {q}");
    let p = parse_first_order("−1,2,0").unwrap();
    assert_eq!(p.num().coeffs(), &[-1.0]);
}

#[test]
fn parametric_errors_name_the_field() {
    let field = |r: Result<Plant, Error>| match r {
        Err(Error::InvalidInput { name, .. }) => name,
        other => panic!("{other:?}"),
    };
    assert_eq!(field(parse_third_order("1,1,nan,5,0.1")), "ZETA");
    assert_eq!(field(parse_third_order("1,1,0.5,0,0.1")), "WN");
    assert_eq!(field(parse_third_order("1,1,0.5,-2,0.1")), "WN");
    assert_eq!(field(parse_third_order("0,1,0.5,2,0.1")), "ALPHA");
    assert_eq!(field(parse_third_order("1,1,0.5,2,-0.1")), "TAU");
    assert_eq!(field(parse_first_order("1,inf,0.1")), "A");
    assert_eq!(field(parse_first_order("1,1,-1")), "TAU");
    let parse_pos = |r: Result<Plant, Error>| match r {
        Err(Error::Parse { position, message }) => (position, message),
        other => panic!("{other:?}"),
    };
    let (p, m) = parse_pos(parse_first_order("1,x,0.1"));
    assert_eq!(p, 2);
    assert!(m.contains("A: expected a number"), "{m}");
    let (p, m) = parse_pos(parse_third_order("1, 2, 0.5, abc, 3"));
    assert_eq!(p, 11);
    assert!(m.contains("WN"), "{m}");
    let (p, m) = parse_pos(parse_first_order("1,2"));
    assert_eq!(p, 3);
    assert!(m.contains("expected 3"), "{m}");
    let (p, m) = parse_pos(parse_first_order("1,2,3,4"));
    assert_eq!(p, 5);
    assert!(m.contains("found 4"), "{m}");
    let (p, m) = parse_pos(parse_first_order("1,,3"));
    assert_eq!(p, 2);
    assert!(m.contains("missing value for A"), "{m}");
    let (p, _) = parse_pos(parse_first_order("τ,1,1"));
    assert_eq!(p, 0);
}

/// Strategy: a random plant with strictly proper G (random coefficient vectors).
fn arb_plant() -> impl Strategy<Value = Plant> {
    let coef = prop_oneof![
        -1e3..1e3f64,
        (-6i32..6, -1.0..1.0f64).prop_map(|(e, m)| m * 10f64.powi(e)),
        Just(0.0),
        Just(1.0),
        Just(-1.0),
    ];
    (
        1usize..7,
        prop::collection::vec(coef, 14),
        0.0..10.0f64,
        any::<bool>(),
    )
        .prop_filter_map(
            "needs a nonzero leading denominator coefficient",
            |(deg, c, tau, delayed)| {
                let den = Poly::new(c[..=deg].to_vec());
                let num = Poly::new(c[7..7 + deg].to_vec());
                if den.degree() != deg || num.is_zero() {
                    return None;
                }
                Plant::new(num, den, if delayed { tau } else { 0.0 }).ok()
            },
        )
}

/// Tokens of the grammar, glued into random (mostly invalid) inputs.
fn arb_token_soup() -> impl Strategy<Value = String> {
    let tok = prop_oneof![
        Just("s"),
        Just("exp"),
        Just("e"),
        Just("^"),
        Just("**"),
        Just("("),
        Just(")"),
        Just("["),
        Just("}"),
        Just("+"),
        Just("-"),
        Just("−"),
        Just("*"),
        Just("/"),
        Just(" "),
        Just("1"),
        Just("2.5"),
        Just("1e-3"),
        Just("2e"),
        Just("."),
        Just("0"),
        Just("-1"),
        Just("99"),
        Just("τ"),
        Just("x"),
        Just("nan"),
        Just("1e400"),
        Just("200"),
        Just(","),
    ];
    prop::collection::vec(tok, 0..40).prop_map(|v| v.concat())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn display_round_trips(p in arb_plant()) {
        let text = p.to_string();
        let q = parse_plant(&text);
        prop_assert!(q.is_ok(), "{}: {:?}", text, q);
        let q = q.unwrap();
        prop_assert!(same_plant(&p, &q, 1e-12), "{} vs {}", p, q);
    }

    #[test]
    fn arbitrary_strings_never_panic(s in "\\PC{0,60}") {
        let _ = parse_plant(&s);
        let _ = parse_first_order(&s);
        let _ = parse_third_order(&s);
    }

    #[test]
    fn token_soup_never_panics(s in arb_token_soup()) {
        if let Err(Error::Parse { position, .. }) = parse_plant(&s) {
            prop_assert!(position <= s.chars().count());
        }
    }
}

/// Strategy: a plant written in factors — a gain over a product of `(s − a)^m`,
/// `(s² + bs + c)^m` and constants, optionally with a factored numerator and a delay.
fn arb_factored_expr() -> impl Strategy<Value = (String, Vec<(f64, usize)>)> {
    let real =
        (-5.0..5.0f64, 1usize..4).prop_map(|(a, m)| (format!("(s-({a}))^{m}"), vec![(a, m)]));
    let pair = (0.1..4.0f64, 0.1..9.0f64, 1usize..3)
        .prop_map(|(b, c, m)| (format!("(s^2+{b}*s+{c})^{m}"), vec![]));
    let factor = prop_oneof![3 => real, 1 => pair];
    (
        -9.0..9.0f64,
        prop::collection::vec(factor, 1..5),
        prop::option::of(-3.0..3.0f64),
        0.0..2.0f64,
    )
        .prop_filter("nonzero gain", |t| t.0 != 0.0)
        .prop_map(|(g, fs, zero, tau)| {
            let den: Vec<String> = fs.iter().map(|f| f.0.clone()).collect();
            let mut poles: Vec<(f64, usize)> = fs.iter().flat_map(|f| f.1.clone()).collect();
            poles.sort_by(|x, y| y.0.total_cmp(&x.0));
            let num = zero.map_or(format!("{g}"), |z| format!("{g}*(s-({z}))"));
            // The zero needs a denominator of degree ≥ 2: use an extra (s+1)^2 factor.
            let extra = if zero.is_some() { "*(s+1)^2" } else { "" };
            if zero.is_some() {
                poles.push((-1.0, 2));
            }
            (
                format!("{num}/({}{extra})*exp(-{tau}*s)", den.join("*")),
                poles,
            )
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    /// Source: second computation — the factored form agrees with the expanded coefficients
    /// (Horner on N and D) away from the poles, and every written real pole `a` of power `m`
    /// is reported exactly with multiplicity ≥ m.
    #[test]
    fn factored_form_agrees_with_the_coefficients((text, poles) in arb_factored_expr()) {
        let p = parse_plant(&text).unwrap();
        prop_assert!(p.factored().is_some(), "{}", text);
        for w in [0.37, 3.1, 17.0] {
            let s = num_complex::Complex64::new(0.5, w);
            let horner = p.num().eval_c(s) / p.den().eval_c(s);
            let prod = p.g(s);
            prop_assert!((horner - prod).norm() <= 1e-7 * prod.norm(), "{}: {} vs {}", text, horner, prod);
        }
        let groups = p.pole_groups().unwrap();
        for &(a, m) in &poles {
            let g = groups.iter().find(|g| g.re == a && g.im == 0.0);
            prop_assert!(g.is_some_and(|g| g.multiplicity >= m), "{}: {} ×{} in {:?}", text, a, m, groups);
        }
        let total: usize = groups.iter().map(|g| g.multiplicity).sum();
        prop_assert_eq!(total, p.order());
        prop_assert_eq!(p.poles().unwrap().len(), p.order());
    }

    /// Mangled factored expressions (a character dropped, duplicated or replaced) never panic:
    /// Ok, a parse error inside the input, the properness error, or the coefficient limit.
    #[test]
    fn mangled_factored_expressions_give_typed_errors(
        (text, _) in arb_factored_expr(),
        at in any::<prop::sample::Index>(),
        op in 0..3u8,
        c in prop::sample::select(vec!['(', ')', '^', '-', '*', '/', 's', 'e', '9', '.', ' ', 'x']),
    ) {
        let mut chars: Vec<char> = text.chars().collect();
        let i = at.index(chars.len());
        match op {
            0 => { chars.remove(i); }
            1 => chars.insert(i, chars[i]),
            _ => chars[i] = c,
        }
        let s: String = chars.iter().collect();
        match parse_plant(&s) {
            Ok(p) => prop_assert!(p.order() >= 1),
            Err(Error::Parse { position, message }) => {
                prop_assert!(position <= chars.len(), "{}: {} at {}", s, message, position);
                prop_assert!(!message.is_empty());
            }
            Err(Error::NotStrictlyProper { .. }) => {}
            // A mangled exponent (`…e59`) can take a coefficient past the named limit.
            Err(Error::InvalidParameter { reason, .. }) if reason.contains("the limit 1e") => {}
            Err(e) => return Err(TestCaseError::fail(format!("{s}: untyped {e:?}"))),
        }
    }
}
