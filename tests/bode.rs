//! Bode data against closed forms and a second phase computation.

use delaystab::freq::bode::bode;
use delaystab::lti::{Plant, parse_plant};
use num_complex::Complex64 as C;

/// Source: closed form — for k/(s + a)·e^(−τs): |L| = k/√(a² + ω²) and the continuous phase
/// −atan(ω/a) − ωτ (radians), however many turns the delay adds.
#[test]
fn first_order_with_delay_closed_form() {
    let (k, a, tau) = (3.0f64, 2.0f64, 0.7f64);
    let p = Plant::from_coeffs(&[1.0], &[1.0, a], tau).unwrap();
    let b = bode(&p, k, 1e-3, 1e3, 600).unwrap();
    assert_eq!(b.points.len(), 600);
    assert_eq!((b.points[0].omega, b.points[599].omega), (1e-3, 1e3));
    for pt in &b.points {
        let w = pt.omega;
        let mag = k / (a * a + w * w).sqrt();
        assert!((pt.magnitude - mag).abs() <= 1e-13 * mag);
        assert!((pt.magnitude_db - 20.0 * mag.log10()).abs() <= 1e-11);
        let ph = (-(w / a).atan() - w * tau).to_degrees();
        assert!(
            (pt.phase_deg - ph).abs() <= 1e-9 * (1.0 + ph.abs()),
            "{w}: {} vs {ph}",
            pt.phase_deg
        );
    }
    // 700 rad of delay phase at the top: ~111 turns, still continuous.
    assert!(b.points[599].phase_deg < -40_000.0);
}

/// Source: second algorithm — the phase agrees modulo 360° with arg of the directly evaluated
/// response (Horner, independent of the library), and with a sample-by-sample unwrapping on a
/// grid fine enough that consecutive samples turn by less than 180°.
#[test]
fn phase_is_arg_modulo_a_turn_and_matches_fine_unwrapping() {
    let cases = [
        (
            "0.0646/((s-1.1772)*(s^2+10.51*s+29.26))*exp(-0.25*s)",
            600.0,
        ),
        ("(s+3)/((s+1)*(s^2+0.4*s+4))*exp(-0.1*s)", -2.0),
        ("(s-2)/(s*(s^2-2*s+5))*exp(-1*s)", 1.5),
        ("1/(s^3+2*s^2+2*s+1)", 1.0),
    ];
    for (expr, k) in cases {
        let p = parse_plant(expr).unwrap();
        let n = 20_000;
        let b = bode(&p, k, 1e-2, 1e2, n).unwrap();
        let horner = |c: &[f64], s: C| c.iter().rev().fold(C::new(0.0, 0.0), |acc, &x| acc * s + x);
        let mut unwrapped = Vec::with_capacity(n);
        for (i, pt) in b.points.iter().enumerate() {
            let s = C::new(0.0, pt.omega);
            let l = k * horner(p.num().coeffs(), s) / horner(p.den().coeffs(), s)
                * C::from_polar(1.0, -pt.omega * p.delay());
            let arg = l.arg().to_degrees();
            let d = (pt.phase_deg - arg).rem_euclid(360.0);
            assert!(
                d.min(360.0 - d) < 1e-7,
                "{expr}: {} vs arg {arg}",
                pt.phase_deg
            );
            // Unwrap the sampled angle, starting in (−180°, 180°].
            let u = if i == 0 {
                arg
            } else {
                let prev: f64 = unwrapped[i - 1];
                let mut x = arg;
                while x - prev > 180.0 {
                    x -= 360.0;
                }
                while x - prev <= -180.0 {
                    x += 360.0;
                }
                x
            };
            unwrapped.push(u);
            assert!(
                (pt.phase_deg - u).abs() < 1e-7,
                "{expr} at ω = {}: {} vs {u}",
                pt.omega,
                pt.phase_deg
            );
        }
    }
}

/// Source: closed form — 1/(s − 1): G(jω) = −(1 + jω)/(1 + ω²), phase −180° + atan ω (MATLAB
/// shows −180° → −90°), and 1/s³: +90° at every ω (the angle of 1/(jω)³ = j/ω³).
#[test]
fn phase_conventions_at_low_frequency() {
    let b = bode(&parse_plant("1/(s-1)").unwrap(), 1.0, 1e-3, 1e3, 50).unwrap();
    for pt in &b.points {
        assert!((pt.phase_deg - (-180.0 + pt.omega.atan().to_degrees())).abs() < 1e-9);
    }
    let b = bode(&parse_plant("1/s^3").unwrap(), 1.0, 1e-2, 1e2, 20).unwrap();
    assert!(b.points.iter().all(|pt| (pt.phase_deg - 90.0).abs() < 1e-9));
}

#[test]
fn bad_arguments_are_rejected() {
    let p = parse_plant("1/(s+1)").unwrap();
    assert!(bode(&p, 1.0, 0.0, 1.0, 10).is_err());
    assert!(bode(&p, 1.0, 2.0, 1.0, 10).is_err());
    assert!(bode(&p, 1.0, 0.1, 1.0, 1).is_err());
    assert!(bode(&p, f64::NAN, 0.1, 1.0, 10).is_err());
    assert!(bode(&p, 0.0, 0.1, 1.0, 10).is_err());
    let csv = bode(&p, 1.0, 0.1, 1.0, 3).unwrap().csv();
    assert_eq!(
        csv.lines().next(),
        Some("omega,magnitude,magnitude_db,phase_deg,re,im")
    );
    assert_eq!(csv.lines().count(), 4);
}
