//! Ms, Mt and the disk margin against closed forms, a brute-force frequency grid and the exact
//! gain set.

use delaystab::freq::margins::margins;
use delaystab::freq::sensitivity::{DiskMargin, RTOL, disk_margin, sensitivity_peaks};
use delaystab::lti::{Plant, parse_plant};
use num_complex::Complex64 as C;

/// L(jω) evaluated independently of the library: Horner on the coefficients, then the delay.
fn loop_at(p: &Plant, k: f64, w: f64) -> C {
    let s = C::new(0.0, w);
    let horner = |c: &[f64]| c.iter().rev().fold(C::new(0.0, 0.0), |acc, &x| acc * s + x);
    k * horner(p.num().coeffs()) / horner(p.den().coeffs()) * C::from_polar(1.0, -w * p.delay())
}

/// Second algorithm: the maxima of |S|, |T| and |1 − L|/|1 + L| on a dense grid (linear up
/// to `w_lin` with 400 000 points, then log-spaced to 10⁴·w_lin).
fn brute(p: &Plant, k: f64, w_lin: f64) -> (f64, f64, f64) {
    let mut m = (0.0f64, 0.0f64, 0.0f64);
    let n = 400_000;
    let ws = (0..=n)
        .map(|i| w_lin * i as f64 / n as f64)
        .chain((1..=20_000).map(|i| w_lin * 10f64.powf(4.0 * i as f64 / 20_000.0)));
    for w in ws {
        let l = loop_at(p, k, w);
        if !(l.re.is_finite() && l.im.is_finite()) {
            continue;
        }
        let d = (1.0 + l).norm();
        m.0 = m.0.max(1.0 / d);
        m.1 = m.1.max(l.norm() / d);
        m.2 = m.2.max((1.0 - l).norm() / d);
    }
    m
}

/// Source: closed form — L = ω_n²/(s(s + 2ζω_n)) gives T = ω_n²/(s² + 2ζω_n s + ω_n²), whose
/// resonance peak is Mt = 1/(2ζ√(1 − ζ²)) at ω = ω_n√(1 − 2ζ²) (ζ < 1/√2).
#[test]
fn mt_of_a_second_order_loop_is_the_resonance_peak() {
    for (zeta, wn) in [(0.3f64, 2.0f64), (0.1, 0.5), (0.6, 10.0)] {
        let p = Plant::from_coeffs(&[wn * wn], &[1.0, 2.0 * zeta * wn, 0.0], 0.0).unwrap();
        let pk = sensitivity_peaks(&p, 1.0).unwrap();
        let mt = 1.0 / (2.0 * zeta * (1.0 - zeta * zeta).sqrt());
        assert!((pk.mt.value - mt).abs() < 1e-9 * mt, "{zeta}: {pk:?}");
        assert!((pk.mt.omega - wn * (1.0 - 2.0 * zeta * zeta).sqrt()).abs() < 1e-5 * wn);
        assert!(pk.mt.upper_bound >= mt * (1.0 - 1e-12));
        assert!(pk.mt.upper_bound <= mt * (1.0 + 2.0 * RTOL));
    }
}

/// Source: second algorithm (brute-force grid) on delayed loops: the certified value is at
/// least every grid value (up to rounding) and at most the grid maximum plus the grid's
/// resolution, and the certificate bounds both.
#[test]
fn peaks_with_delay_match_a_dense_grid() {
    let cases = [
        ("1/(s-1)*exp(-0.2*s)", 2.0, 20.0),
        (
            "0.0646/((s-1.1772)*(s^2+10.51*s+29.26))*exp(-0.25*s)",
            600.0,
            60.0,
        ),
        ("(s+3)/((s+1)*(s^2+0.4*s+4))*exp(-0.1*s)", 0.5, 40.0),
        ("1/s*exp(-1*s)", 0.5, 20.0),
    ];
    for (expr, k, w_lin) in cases {
        let p = parse_plant(expr).unwrap();
        let pk = sensitivity_peaks(&p, k).unwrap();
        let dm = disk_margin(&p, k).unwrap();
        let (ms, mt, q) = brute(&p, k, w_lin);
        for (name, v, ub, b) in [
            ("Ms", pk.ms.value, pk.ms.upper_bound, ms),
            ("Mt", pk.mt.value, pk.mt.upper_bound, mt),
            ("disk", 2.0 / dm.alpha, 2.0 / dm.alpha_lower_bound, q),
        ] {
            assert!(v >= b * (1.0 - 1e-12), "{expr} {name}: {v} < grid {b}");
            assert!(v <= b * (1.0 + 1e-5), "{expr} {name}: {v} ≫ grid {b}");
            assert!(
                ub >= v && ub <= v * (1.0 + 2.0 * RTOL),
                "{expr} {name}: {ub} vs {v}"
            );
        }
        // Where the peak is, the value is attained.
        let l = loop_at(&p, k, pk.ms.omega);
        assert!(((1.0 / (1.0 + l).norm()) - pk.ms.value).abs() < 1e-12 * pk.ms.value);
    }
}

/// Source: closed forms — L = k/s: |S − ½| = ½ at every ω, so α = 2, gains (0, ∞), ±90°.
/// L = k/(s + 1), k > 0: |S| < 1 and increases to 1 as ω → ∞ (a supremum at infinity).
#[test]
fn closed_form_disk_and_peak_at_infinity() {
    let d = disk_margin(&parse_plant("1/s").unwrap(), 3.0).unwrap();
    assert!((d.alpha - 2.0).abs() < 1e-9, "{d:?}");
    assert!((d.phase_deg - 90.0).abs() < 1e-6);
    assert_eq!(d.gain_factors.hi, f64::INFINITY);
    let pk = sensitivity_peaks(&parse_plant("1/(s+1)").unwrap(), 2.0).unwrap();
    assert!(
        (pk.ms.value - 1.0).abs() < 1e-12 && pk.ms.omega == f64::INFINITY,
        "{pk:?}"
    );
    // T = 2/(s + 3): Mt = 2/3 at ω = 0.
    assert!((pk.mt.value - 2.0 / 3.0).abs() < 1e-12 && pk.mt.omega == 0.0);
}

/// Source: MathWorks, Robust Control Toolbox, `gm2dm` documentation — a symmetric gain
/// variation of ±6 dB (`db2mag(6)` = 1.9953) is the balanced disk α = 0.6646.
#[test]
fn disk_gain_range_matches_gm2dm() {
    let d = DiskMargin::from_alpha(0.6646, 0.6646, 1.0);
    assert!((d.gain_factors.hi - 10f64.powf(6.0 / 20.0)).abs() < 2e-4);
    assert!((d.gain_factors.lo * d.gain_factors.hi - 1.0).abs() < 1e-12);
    assert!((d.gain_db.hi - 6.0).abs() < 1e-3 && (d.gain_db.lo + 6.0).abs() < 1e-3);
}

/// Source: second algorithm — the disk margin's guarantees checked against the exact gain set
/// (D-subdivision) and the classical phase margins: the disk's gain range lies inside the
/// exact stabilising factors, and its phase range is at most every classical phase margin.
#[test]
fn disk_margin_is_inside_the_exact_margins() {
    let cases = [
        ("1/(s-1)*exp(-0.2*s)", 2.0),
        ("1/(s-1)*exp(-0.2*s)", 1.3),
        (
            "0.0646/((s-1.1772)*(s^2+10.51*s+29.26))*exp(-0.25*s)",
            600.0,
        ),
        ("2/((s+1)*(s+2)*(s+3))", 5.0),
        ("(s+3)/((s+1)*(s^2+0.4*s+4))*exp(-0.1*s)", 0.5),
    ];
    for (expr, k) in cases {
        let p = parse_plant(expr).unwrap();
        let m = margins(&p, k).unwrap();
        assert!(m.stable, "{expr}");
        let d = m.disk_margin.unwrap();
        let gm = m.gain_margin.unwrap();
        let lo = gm.lower_factor.unwrap_or(f64::NEG_INFINITY);
        let hi = gm.upper_factor.unwrap_or(f64::INFINITY);
        assert!(
            d.gain_factors.lo >= lo * (1.0 - 1e-9) && d.gain_factors.hi <= hi * (1.0 + 1e-9),
            "{expr} k={k}: disk {:?} vs exact ({lo}, {hi})",
            d.gain_factors
        );
        for pm in &m.phase_margins {
            assert!(
                d.phase_deg <= pm.degrees.abs() + 1e-6,
                "{expr}: {pm:?} vs {d:?}"
            );
        }
        // Ms and Mt reported with the margins are those of sensitivity_peaks.
        assert!(m.ms.unwrap().value >= 1.0 && m.mt.unwrap().value > 0.0);
    }
}

/// An unstable loop has no margins: `stable` false, every margin absent, crossovers as data.
/// Source: a user's report — 1/(s − 1)e^(−0.2 s) … here the paper's plant at k = 8 (outside
/// 533.20 < k < 926.70).
#[test]
fn unstable_loop_reports_no_margins() {
    let p = parse_plant("1/(s-1)*exp(-0.2*s)").unwrap();
    // k = 8 is above the Lemma 1 limit √(1 + ω²) with 0.2ω = atan ω (ω ≈ 7.0, limit ≈ 7.1).
    let m = margins(&p, 8.0).unwrap();
    assert!(!m.stable);
    assert!(m.phase_margins.is_empty() && m.gain_margin.is_none() && m.delay_margin.is_none());
    assert!(m.ms.is_none() && m.mt.is_none() && m.disk_margin.is_none());
    assert_eq!(m.gain_crossovers.len(), 1);
    let w = m.gain_crossovers[0].omega;
    assert!(
        (w - (64.0f64 - 1.0).sqrt()).abs() < 1e-9,
        "|8/(jω − 1)| = 1"
    );
}
