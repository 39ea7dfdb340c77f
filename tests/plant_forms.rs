//! Plants from coefficient vectors, zeros–poles–gain and state space against the expression
//! parser and hand-computed transfer functions.

use delaystab::Error;
use delaystab::lti::forms::{
    parse_complex, parse_complex_list, parse_matrix, parse_vector, parse_zpk,
    state_space_from_toml_str,
};
use delaystab::lti::{Plant, parse_plant};
use num_complex::Complex64 as C;

/// Same plant: same delay and the same G(s) at a few complex points (relative 1e-12), and the
/// same (monic) denominator.
fn assert_same(p: &Plant, q: &Plant) {
    assert_eq!(p.delay(), q.delay());
    assert_eq!(p.order(), q.order(), "{p} vs {q}");
    for (a, b) in p.den().coeffs().iter().zip(q.den().coeffs()) {
        assert!((a - b).abs() <= 1e-12 * (1.0 + b.abs()), "{p} vs {q}");
    }
    for s in [C::new(0.3, 0.7), C::new(-0.2, 2.5), C::new(1.5, -4.0)] {
        let (g, h) = (p.g(s), q.g(s));
        assert!((g - h).norm() <= 1e-12 * h.norm(), "{p} vs {q} at {s}");
    }
}

#[test]
fn coefficients_equal_the_expression() {
    let p = Plant::from_coeffs(&[1.0, 2.0], &[1.0, 3.0, 2.0], 0.1).unwrap();
    assert_same(&p, &parse_plant("(s+2)/(s^2+3*s+2)*exp(-0.1*s)").unwrap());
    // Leading zeros and a non-monic denominator.
    let q = Plant::from_coeffs(&[0.0, 0.0, 4.0], &[2.0, -2.0, 0.0, 6.0], 0.0).unwrap();
    assert_same(&q, &parse_plant("4/(2*s^3-2*s^2+6)").unwrap());
}

#[test]
fn zpk_equals_the_expression() {
    let p = Plant::from_zpk(
        &[],
        &[C::new(1.0, 0.0), C::new(-2.0, 1.0), C::new(-2.0, -1.0)],
        3.0,
        0.2,
    )
    .unwrap();
    assert_same(
        &p,
        &parse_plant("3/((s-1)*(s^2+4*s+5))*exp(-0.2*s)").unwrap(),
    );
    // Complex zeros, a repeated pole, conjugates listed in any order.
    let q = Plant::from_zpk(
        &[C::new(-1.0, -3.0), C::new(-1.0, 3.0)],
        &[
            C::new(-0.5, 0.0),
            C::new(-0.5, 0.0),
            C::new(2.0, 0.0),
            C::new(-4.0, 0.0),
        ],
        -0.5,
        1.0,
    )
    .unwrap();
    assert_same(
        &q,
        &parse_plant("-0.5*(s^2+2*s+10)/((s+0.5)^2*(s-2)*(s+4))*exp(-1*s)").unwrap(),
    );
}

/// Source: hand computation. A = [[−1, 2], [0, −3]], B = [1, 1]ᵀ, C = [1, 1]:
/// (sI − A)⁻¹B = [(s + 5)/((s + 1)(s + 3)), 1/(s + 3)]ᵀ, so
/// C(sI − A)⁻¹B = (2s + 6)/((s + 1)(s + 3)) — the mode at −3 is unobservable and is kept.
#[test]
fn state_space_equals_hand_computed_transfer() {
    let a = vec![vec![-1.0, 2.0], vec![0.0, -3.0]];
    let p = Plant::from_state_space(&a, &[1.0, 1.0], &[1.0, 1.0], 0.0, 0.4).unwrap();
    assert_eq!(p.order(), 2, "hidden mode kept");
    for s in [C::new(0.3, 0.7), C::new(-2.0, 1.0), C::new(4.0, -9.0)] {
        let hand = (s * 2.0 + 6.0) / ((s + 1.0) * (s + 3.0));
        assert!((p.g(s) - hand).norm() <= 1e-13 * hand.norm());
    }
    assert_same(
        &p,
        &parse_plant("(2*s+6)/((s+1)*(s+3))*exp(-0.4*s)").unwrap(),
    );

    // Upper triangular 3 × 3, solved by back substitution by hand:
    // x3 = 1/(s + 3), x2 = x3/(s + 2), x1 = x2/(s − 1), y = x1.
    let a = vec![
        vec![1.0, 1.0, 0.0],
        vec![0.0, -2.0, 1.0],
        vec![0.0, 0.0, -3.0],
    ];
    let q = Plant::from_state_space(&a, &[0.0, 0.0, 1.0], &[1.0, 0.0, 0.0], 0.0, 0.0).unwrap();
    assert_same(&q, &parse_plant("1/((s-1)*(s+2)*(s+3))").unwrap());
}

#[test]
fn state_space_from_toml_and_text() {
    let p = state_space_from_toml_str(
        "a = [[0.0, 1.0], [2.0, -1.0]]\nb = [0.0, 1.0]\nc = [1.0, 0.0]\ndelay = 0.3\n",
        None,
    )
    .unwrap();
    assert_same(&p, &parse_plant("1/(s^2+s-2)*exp(-0.3*s)").unwrap());
    let q = state_space_from_toml_str(
        "a = [[0.0, 1.0], [2.0, -1.0]]\nb = [0.0, 1.0]\nc = [1.0, 0.0]\n",
        Some(0.7),
    )
    .unwrap();
    assert_eq!(q.delay(), 0.7);
    let a = parse_matrix("--a", "0, 1; 2, -1").unwrap();
    assert_eq!(a, vec![vec![0.0, 1.0], vec![2.0, -1.0]]);
    assert_eq!(parse_vector("--b", "0; 1").unwrap(), vec![0.0, 1.0]);
    assert_eq!(parse_vector("--b", "0, 1").unwrap(), vec![0.0, 1.0]);
    assert!(parse_vector("--b", "0, 1; 1, 0").is_err());
    for bad in [
        "a = [[1.0]]\nb = [1.0]\n",
        "a = [[1.0]]\nb = [1.0]\nc = [1.0]\ne = 1\n",
    ] {
        assert!(matches!(
            state_space_from_toml_str(bad, None),
            Err(Error::Scenario { .. })
        ));
    }
}

#[test]
fn constructor_errors_are_typed() {
    let e = Plant::from_state_space(
        &[vec![1.0, 2.0], vec![3.0]],
        &[1.0, 0.0],
        &[1.0, 0.0],
        0.0,
        0.0,
    )
    .unwrap_err();
    assert!(e.param() == Some(delaystab::Param::StateMatrix), "{e}");
    let e = Plant::from_state_space(&[vec![1.0]], &[1.0, 0.0], &[1.0], 0.0, 0.0).unwrap_err();
    assert!(e.param() == Some(delaystab::Param::InputMatrix), "{e}");
    let e = Plant::from_state_space(&[vec![1.0]], &[1.0], &[1.0, 2.0], 0.0, 0.0).unwrap_err();
    assert!(e.param() == Some(delaystab::Param::OutputMatrix), "{e}");
    let e = Plant::from_state_space(&[vec![1.0]], &[1.0], &[1.0], 0.5, 0.1).unwrap_err();
    assert!(matches!(e, Error::NotStrictlyProper { .. }), "{e}");
    assert!(Plant::from_state_space(&[], &[], &[], 0.0, 0.0).is_err());

    let e = Plant::from_zpk(&[], &[C::new(-1.0, 2.0), C::new(-1.0, 2.0)], 1.0, 0.0).unwrap_err();
    assert!(
        matches!(&e, Error::InvalidParameter { param: delaystab::Param::Poles, reason } if reason.contains("conjugate")),
        "{e}"
    );
    assert!(Plant::from_zpk(&[], &[C::new(-1.0, 0.0)], 0.0, 0.0).is_err());
    assert!(matches!(
        Plant::from_zpk(&[C::new(1.0, 0.0)], &[C::new(-1.0, 0.0)], 1.0, 0.0),
        Err(Error::NotStrictlyProper { .. })
    ));
    assert!(matches!(
        Plant::from_coeffs(&[1.0, 0.0], &[1.0, 1.0], 0.0),
        Err(Error::NotStrictlyProper { .. })
    ));
    assert!(Plant::from_coeffs(&[1.0], &[0.0, 0.0], 0.0).is_err());
    assert!(Plant::from_coeffs(&[1.0], &[], 0.0).is_err());
    assert!(Plant::from_coeffs(&[f64::NAN], &[1.0, 1.0], 0.0).is_err());
    assert!(Plant::from_coeffs(&[1.0], &[1.0, 1.0], -1.0).is_err());
}

#[test]
fn complex_syntax() {
    let cases = [
        ("2", C::new(2.0, 0.0)),
        ("-1.5", C::new(-1.5, 0.0)),
        ("-1+2j", C::new(-1.0, 2.0)),
        ("3-0.5i", C::new(3.0, -0.5)),
        ("2j", C::new(0.0, 2.0)),
        ("-j", C::new(0.0, -1.0)),
        ("1e-3+2e1j", C::new(1e-3, 20.0)),
        (" -2 - 1j ", C::new(-2.0, -1.0)),
    ];
    for (t, z) in cases {
        assert_eq!(parse_complex("x", t).unwrap(), z, "{t}");
    }
    for bad in ["", "1+", "j2", "1+2jj", "nan", "1e400"] {
        assert!(parse_complex("x", bad).is_err(), "{bad}");
    }
    assert_eq!(parse_complex_list("x", "").unwrap(), vec![]);
    let (z, p, k) = parse_zpk("--zpk", ";1,-2+1j,-2-1j;3").unwrap();
    assert!(z.is_empty() && p.len() == 3 && k == 3.0);
    assert!(parse_zpk("--zpk", "1;2").is_err());
    assert!(parse_zpk("--zpk", ";-1;x").is_err());
}
