//! The PID planes' defects found by the differential harness (docs/verification.md, D3 and
//! D4), against the harness's oracle: the argument principle on the loop's characteristic
//! quasi-polynomial `s(1 + T_f s)·D + (kp s(1 + T_f s) + ki(1 + T_f s) + kd s²)·N·e^(−τs)`,
//! assembled from the plant's coefficients (not the state-space delay equation the library
//! solves).

#[path = "differential/oracle.rs"]
#[allow(dead_code)]
mod oracle;

use delaystab::design::pid_region::{PidLoop, PidRegion, Plane, RegionOptions, Window, pid_region};
use delaystab::lti::Plant;
use delaystab::poly::Poly;
use delaystab::stability::roots::roots_right_of;
use oracle::Verdict;

struct Case {
    num: Vec<f64>,
    den: Vec<f64>,
    tau: f64,
    n: Option<f64>,
}

impl Case {
    fn lp(&self) -> PidLoop {
        let p = Plant::new(
            Poly::new(self.num.clone()),
            Poly::new(self.den.clone()),
            self.tau,
        )
        .unwrap();
        let lp = PidLoop::alone(&p).unwrap();
        match self.n {
            Some(n) => lp.with_filter(n).unwrap(),
            None => lp,
        }
    }

    /// The oracle's RHP count (`None` when undecided).
    fn oracle(&self, kp: f64, ki: f64, kd: f64) -> Option<usize> {
        let tf = match self.n {
            Some(n) if kd != 0.0 => kd / (n * kp),
            _ => 0.0,
        };
        let (p, q) = oracle::pid_quasi_poly(&self.den, &self.num, kp, ki, kd, tf);
        match oracle::rhp_count_qp(&p, &q, self.tau) {
            Verdict::Stable => Some(0),
            Verdict::Unstable(m) => Some(m),
            Verdict::Undecided => None,
        }
    }
}

fn roots_poly(r: &[f64]) -> Vec<f64> {
    r.iter()
        .fold(Poly::constant(1.0), |a, &x| &a * &Poly::new(vec![-x, 1.0]))
        .coeffs()
        .to_vec()
}

/// Every grid point of the window whose oracle count is the same at four neighbours 1 % of
/// the window away (so not next to a boundary) lies in a region with that count, stable
/// exactly when the count is 0. Returns the number of points checked.
fn grid_against_oracle(c: &Case, set: &PidRegion, n: usize) -> usize {
    let (wx, wy) = (set.window.x, set.window.y);
    let (dx, dy) = (0.01 * (wx.1 - wx.0), 0.01 * (wy.1 - wy.0));
    let mut checked = 0;
    for i in 0..n {
        for j in 0..n {
            let x = wx.0 + (wx.1 - wx.0) * (i as f64 + 0.5) / n as f64;
            let y = wy.0 + (wy.1 - wy.0) * (j as f64 + 0.5) / n as f64;
            let at = |x: f64, y: f64| {
                let (kp, ki, kd) = set.plane.gains(x, y);
                c.oracle(kp, ki, kd)
            };
            let Some(want) = at(x, y) else { continue };
            let around = [(x + dx, y), (x - dx, y), (x, y + dy), (x, y - dy)];
            if around.iter().any(|&(u, v)| at(u, v) != Some(want)) {
                continue;
            }
            let r = set
                .region_at(x, y)
                .unwrap_or_else(|| panic!("{:?}: no region at ({x}, {y})", set.plane));
            assert_eq!(r.rhp_roots, want, "{:?} at ({x}, {y})", set.plane);
            assert_eq!(r.stable, want == 0, "{:?} at ({x}, {y})", set.plane);
            checked += 1;
        }
    }
    checked
}

/// D3: a chord clamped at a slab edge leaked a count-2 polygon over the stable cell, so the
/// plane missed a stable part (oracle: stable at (ki, kd) = (0.02736, 0.3227)).
#[test]
fn d3_stable_part_of_the_ki_kd_plane() {
    let c = Case {
        num: vec![6.697151999999999, 9.664],
        den: vec![-0.202498722665, 0.73223757702, -1.42892028, 1.0],
        tau: 0.1055,
        n: None,
    };
    let lp = c.lp();
    let kp = 0.026197288921558117;
    let set = pid_region(&lp, Plane::KiKd { kp }, &RegionOptions::default()).unwrap();
    assert!(set.confirmed && set.undecided == 0);
    let (ki, kd) = (0.027357878850809376, 0.3226854803733106);
    assert_eq!(c.oracle(kp, ki, kd), Some(0));
    let r = set.region_at(ki, kd).unwrap();
    assert!(r.stable && r.rhp_roots == 0);
    let n = grid_against_oracle(&c, &set, 14);
    assert!(n >= 100, "{n} points checked");
}

/// D3: near the corner (kp, ki) = (−1/H(0), 0) a boundary leaves with ω → 0 below the
/// frequency grid, and the counts of the slabs right of it were off (oracle: 1 root at
/// (kp, ki) = (7.29e-4, 4.71e-5)).
#[test]
fn d3_corner_of_the_kp_ki_plane() {
    let den = &Poly::new(vec![0.1126, 1.0]) * &Poly::new(vec![0.18524416, 0.3180656, 1.0]);
    let c = Case {
        num: vec![-14.68 * 3.019, 14.68],
        den: den.coeffs().to_vec(),
        tau: 0.07718,
        n: None,
    };
    let lp = c.lp();
    for (kd, kp, ki) in [
        (0.0, 7.289298250599588e-4, 4.713144375924057e-5),
        (-0.02277, 7.3466e-4, 9.6442e-4),
    ] {
        let set = pid_region(&lp, Plane::KpKi { kd }, &RegionOptions::default()).unwrap();
        assert!(set.confirmed && set.undecided == 0, "kd = {kd}");
        assert_eq!(c.oracle(kp, ki, kd), Some(1));
        assert_eq!(set.region_at(kp, ki).unwrap().rhp_roots, 1, "kd = {kd}");
        let n = grid_against_oracle(&c, &set, 12);
        assert!(n >= 60, "kd = {kd}: {n} points checked");
    }
}

/// D3: a pair of boundaries born at a fold of φ(ω) = −Re(1/H(jω)) − kp − kd·ω²T_f/(1 + ω²T_f²)
/// lay inside one step of the frequency grid (two roots 0.07 apart near ω = 23, the step
/// 0.23), so below kd ≈ −0.338 the lens between them was missed, and the reference count
/// taken inside it put the slabs' counts 2 low (oracle: 11 roots at (ki, kd) = (6.778,
/// −0.4202); the library said 9). With the filter N = 8.97 and kd < 0 the pole N·kp/|kd| is
/// right of the axis.
#[test]
fn d3_boundary_pair_inside_one_frequency_step() {
    let c = Case {
        num: vec![15.78],
        den: vec![-1.595, 1.0],
        tau: 1.15,
        n: Some(8.97),
    };
    let kp = 0.15154262699087667;
    // Closed form for K/(s − a)·e^(−τs): Re(1/H(jω)) = (−a·cos ωτ − ω·sin ωτ)/K. At kd = −0.34
    // φ changes sign twice on [23.10, 23.30] (its ends and middle: −, +, −), so the lens is
    // there.
    let kd = -0.34;
    let tf = kd / (8.97 * kp);
    let phi = |w: f64| {
        let re = (-1.595 * (w * 1.15).cos() - w * (w * 1.15).sin()) / 15.78;
        -re - kp - kd * w * w * tf / (1.0 + w * w * tf * tf)
    };
    let (a, m, b) = (phi(23.10), phi(23.19), phi(23.30));
    assert!(a * m < 0.0 && m * b < 0.0, "φ: {a} {m} {b}");
    let set = pid_region(&c.lp(), Plane::KiKd { kp }, &RegionOptions::default()).unwrap();
    assert!(set.undecided == 0);
    for (ki, kd, want) in [
        (6.777705176357182, -0.42015412776441347, 11),
        (-1.0, -0.36, 12),
        (-6.77, -0.335, 10),
        (-1.0, -0.335, 12),
    ] {
        assert_eq!(c.oracle(kp, ki, kd), Some(want), "oracle at ({ki}, {kd})");
        let r = set.region_at(ki, kd).unwrap();
        assert_eq!(r.rhp_roots, want, "region at ({ki}, {kd})");
        assert!(!r.stable);
    }
    let n = grid_against_oracle(&c, &set, 14);
    assert!(n >= 100, "{n} points checked");
}

/// D4 cases: plant, N, kp and the spectral check (ki, kd) that failed "rightmost roots not
/// certified".
fn d4_cases() -> Vec<(Case, f64, f64, f64)> {
    let c = |num: Vec<f64>, den: Vec<f64>, tau: f64, n: f64| Case {
        num,
        den,
        tau,
        n: Some(n),
    };
    vec![
        (
            c(
                roots_poly(&[-0.3865, -0.6603])
                    .iter()
                    .map(|x| 11.66 * x)
                    .collect(),
                roots_poly(&[2.264, -3.675, -1.282]),
                0.01304,
                5.66,
            ),
            3.585,
            1.1307760992334345e2,
            -3.7369478599700093e-4,
        ),
        (
            c(vec![0.1284], roots_poly(&[1.69]), 0.8913, 6.44),
            21.019,
            1.8601428750172087e2,
            -2.9153874254631873e-1,
        ),
        (
            c(vec![-0.8648], roots_poly(&[0.5743, 2.127]), 0.07455, 20.9),
            1.918,
            -2.9543625631934697e2,
            1.9922938617383812e-2,
        ),
        (
            c(
                vec![0.1812],
                vec![12.201049, -0.35370118, 1.0],
                0.1485,
                13.8,
            ),
            125.99472553425362,
            -3.2064402951472504e4,
            -3.960696448700993e-1,
        ),
        (
            c(vec![1.389], roots_poly(&[2.567, -0.2128]), 0.01527, 27.6),
            0.36906867588532083,
            -2.992230042136883e2,
            -3.6417437323092716e-4,
        ),
    ]
}

/// D4: the spectral checks that failed now certify, with the oracle's count; the
/// argument-principle count alone (the fallback of an undecided check) agrees too.
#[test]
fn d4_spectral_checks_certify() {
    for (c, kp, ki, kd) in d4_cases() {
        let lp = c.lp();
        let want = c.oracle(kp, ki, kd).expect("oracle decides");
        let (n, a) = lp.spectral_count(kp, ki, kd).unwrap();
        assert_eq!(n, want, "spectral_count at ({kp}, {ki}, {kd})");
        assert_eq!(n == 0, a < 0.0);
        let eq = lp.delay_equation(kp, ki, kd).unwrap();
        assert_eq!(roots_right_of(&eq, 0.0), Some(want), "({kp}, {ki}, {kd})");
    }
}

/// D4: the filtered planes answer, every check decided, every region's count at its sample
/// as the oracle's.
#[test]
fn d4_filtered_planes_answer() {
    for (c, kp, _, _) in d4_cases() {
        let lp = c.lp();
        let set = pid_region(&lp, Plane::KiKd { kp }, &RegionOptions::default()).unwrap();
        assert_eq!(set.undecided, 0, "kp = {kp}");
        for r in &set.regions {
            let (kp, ki, kd) = set.plane.gains(r.sample[0], r.sample[1]);
            if let Some(want) = c.oracle(kp, ki, kd) {
                assert_eq!(r.rhp_roots, want, "sample ({kp}, {ki}, {kd})");
                assert_eq!(r.stable, want == 0, "sample ({kp}, {ki}, {kd})");
            }
        }
    }
}

/// P2: (s + 0.1082)(s + 0.2983)·0.7962/((s + 2.764)(s² − 0.5106s + 1.641))·e^(−0.0166s), N = 28.9,
/// kp = 12.69: a boundary near ω = 155 sweeps ki from −1.8·10⁴ to +1.9·10³ while kd goes from
/// 0.70 to 1.50, through the whole window within a fraction of one slab (ki = −196 at
/// kd = 1.40, 843 at 1.45: closed form of φ and ki below). The slabs work on the boundaries
/// near the window only, and one passing through it between two samples must still split the
/// slab: counted from the wrong side it left the counts 2 low (library 0 roots at (ki, kd) =
/// (30.05, 1.452), oracle 2).
#[test]
fn p2_boundary_through_the_window_between_samples() {
    let c = Case {
        num: roots_poly(&[-0.1082, -0.2983])
            .iter()
            .map(|x| 0.7962 * x)
            .collect(),
        den: (&Poly::new(vec![2.764, 1.0]) * &Poly::new(vec![1.640961, -0.5106066, 1.0]))
            .coeffs()
            .to_vec(),
        tau: 0.0166,
        n: Some(28.9),
    };
    let kp = 12.69;
    let set = pid_region(&c.lp(), Plane::KiKd { kp }, &RegionOptions::default()).unwrap();
    assert!(set.confirmed && set.undecided == 0 && set.stabilizable());
    for (ki, kd) in [
        (30.05486763184258, 1.4520683172644147),
        (-8.877408952319767, 1.4520683172644147),
    ] {
        let want = c.oracle(kp, ki, kd).expect("oracle decides");
        let r = set.region_at(ki, kd).unwrap();
        assert_eq!(r.rhp_roots, want, "({ki}, {kd})");
    }
    let n = grid_against_oracle(&c, &set, 14);
    assert!(n >= 100, "{n} points checked");
    // No boundary beyond the frequency bound in the window's box: φ(ω) = −Re(1/H(jω)) − kp −
    // kd ω²T_f/(1 + ω²T_f²) from the plant's coefficients, scanned on [ω_max, 16 ω_max], and
    // ki = ω Im(1/H) + kd ω²/(1 + ω²T_f²) at each sign change outside |ki| ≤ max |ki| of the
    // window.
    let ev = |p: &[f64], s: num_complex::Complex64| {
        p.iter()
            .rev()
            .fold(num_complex::Complex64::new(0.0, 0.0), |a, &x| a * s + x)
    };
    let ki_max = set.window.x.0.abs().max(set.window.x.1.abs());
    for i in 0..=20 {
        let kd = set.window.y.0 + (set.window.y.1 - set.window.y.0) * f64::from(i) / 20.0;
        let tf = kd / (28.9 * kp);
        let at = |w: f64| {
            let s = num_complex::Complex64::new(0.0, w);
            let ih = ev(&c.den, s) / ev(&c.num, s) * (s * c.tau).exp();
            let q = 1.0 + w * w * tf * tf;
            (
                -ih.re - kp - kd * w * w * tf / q,
                w * ih.im + kd * w * w / q,
            )
        };
        let (mut w, mut f) = (set.omega_max, at(set.omega_max).0);
        while w < 16.0 * set.omega_max {
            let w2 = w + 0.01;
            let (f2, ki) = at(w2);
            if f * f2 <= 0.0 {
                assert!(
                    ki.abs() > ki_max,
                    "boundary at ω = {w2}, kd = {kd}: ki = {ki}"
                );
            }
            (w, f) = (w2, f2);
        }
    }
}

/// P2: 0.06907(s + 0.1464)(s + 0.1715)/((s + 0.4726)(s² − 4.027s + 18.46))·e^(−0.2592s),
/// N = 8.49, at kp = 8494 (1/|G(0)| scale; no stable PI region): the automatic (ki, kd) window
/// is ±5.8·10⁵ × ±3.2·10⁴, where boundary pairs are born at hundreds of kd values on a
/// 7 600-point frequency grid. The decomposition is refused with an input error naming
/// MAX_SCAN_POINTS within seconds (it ran for over 10 minutes and 1.8 GB), and a small window
/// of the same plane answers, against the oracle.
#[test]
fn p2_huge_window_refused_by_the_scan_limit() {
    let c = Case {
        num: vec![0.0017341819320000002, 0.021957353000000002, 0.06907],
        den: vec![8.7261851734, 16.560978666159997, -3.5545484, 1.0],
        tau: 0.2592,
        n: Some(8.49),
    };
    let lp = c.lp();
    let kp = 8493.713156407593;
    let t0 = std::time::Instant::now();
    let e = pid_region(&lp, Plane::KiKd { kp }, &RegionOptions::default()).unwrap_err();
    assert!(
        e.is_input_error() && e.to_string().contains("MAX_SCAN_POINTS"),
        "{e}"
    );
    assert!(t0.elapsed().as_secs_f64() < 120.0, "{:?}", t0.elapsed());
    let opts = RegionOptions {
        window: Some(Window::new((-2e3, 2e3), (1.0, 2.0)).unwrap()),
        ..RegionOptions::default()
    };
    let set = pid_region(&lp, Plane::KiKd { kp }, &opts).unwrap();
    assert_eq!(set.undecided, 0);
    let n = grid_against_oracle(&c, &set, 6);
    assert!(n >= 10, "{n} points checked");
}
