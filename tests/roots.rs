//! Rightmost characteristic roots (`stability::roots`) against independent references:
//! Lambert W closed forms, similarity-invariant coupled systems, plain eigenvalues, and the
//! scalar quasi-polynomial path against the matrix path on random plants.

use delaystab::lti::{DelayEquation, Plant};
use delaystab::poly::Poly;
use delaystab::stability::roots::{
    RootsOptions, closed_loop_roots, rightmost_roots, spectral_abscissa,
};
use faer::Mat;
use num_complex::Complex64;

fn c(re: f64, im: f64) -> Complex64 {
    Complex64::new(re, im)
}

/// Principal branch W₀(z) of the Lambert W function, by continuation along the path
/// `z(t) = t z + j|z| sin(πt)/2` from W(0) = 0 (which stays in the upper half plane, so it never
/// crosses the branch cut (−∞, −1/e]) with Halley's iteration on `w e^w = z` at each step;
/// `W₀(z̄) = conj W₀(z)` for the lower half plane. On the cut this gives the limit from above
/// (Im W₀ > 0), the principal-branch convention of Corless et al., "On the Lambert W function",
/// Adv. Comput. Math. 5 (1996).
fn lambert_w0(z: Complex64) -> Complex64 {
    if z.im < 0.0 {
        return lambert_w0(z.conj()).conj();
    }
    let halley = |mut w: Complex64, z: Complex64| {
        for _ in 0..30 {
            let ew = w.exp();
            let f = w * ew - z;
            let wp1 = w + 1.0;
            let step = f / (ew * wp1 - (w + 2.0) * f / (2.0 * wp1));
            w -= step;
            if step.norm() < 1e-16 * (1.0 + w.norm()) {
                break;
            }
        }
        w
    };
    let mut w = c(0.0, 0.0);
    let m = 64;
    for j in 1..=m {
        let t = j as f64 / m as f64;
        let zt = z * t + c(0.0, 0.5 * z.norm() * (std::f64::consts::PI * t).sin());
        w = halley(w, zt);
    }
    assert!(
        (w * w.exp() - z).norm() < 1e-13 * (1.0 + z.norm()),
        "W({z}) did not converge: {w}"
    );
    w
}

/// The reference W₀ itself against values computed with mpmath 1.3 (`mpmath.lambertw`).
#[test]
fn lambert_reference_values() {
    let w = lambert_w0(c(-10.0, 0.0));
    assert!((w - c(1.36998096852127, 2.14019452707471)).norm() < 1e-12);
    let w = lambert_w0(c(-0.2, 0.0));
    assert!((w - c(-0.259171101819074, 0.0)).norm() < 1e-12);
    // Off the real axis, both half planes (mpmath.lambertw(3+4j) = 1.28156180612378+0.533095222020971j).
    let w = lambert_w0(c(3.0, 4.0));
    assert!((w - c(1.28156180612378, 0.533095222020971)).norm() < 1e-12);
    let w = lambert_w0(c(3.0, -4.0));
    assert!((w - c(1.28156180612378, -0.533095222020971)).norm() < 1e-12);
}

/// `x' = −k x(t − τ)`: the rightmost root is W₀(−kτ)/τ (real for kτ ≤ 1/e, a complex pair
/// above). Source: Shinozaki & Mori, Automatica 42 (2006), the principal branch is rightmost.
#[test]
fn scalar_delay_equation_matches_lambert_w() {
    for &(k, tau) in &[
        (0.2, 1.0),
        (0.3, 1.0),
        (1.0, 1.0),
        (std::f64::consts::FRAC_PI_2, 1.0),
        (5.0, 0.5),
        (20.0, 1.0),
        (0.7, 3.0),
        (-0.5, 2.0),
    ] {
        let a1 = Mat::from_fn(1, 1, |_, _| -k);
        let eq = DelayEquation::new(Mat::zeros(1, 1), vec![(tau, a1)]).unwrap();
        let r = rightmost_roots(&eq, &RootsOptions::default()).unwrap();
        let expect = lambert_w0(c(-k * tau, 0.0)) / tau;
        let top = r.roots[0].s;
        assert!(
            (top - expect).norm() < 1e-11 * (1.0 + expect.norm()),
            "k = {k}, τ = {tau}: {top} vs {expect}"
        );
        assert!((r.spectral_abscissa - expect.re).abs() < 1e-11 * (1.0 + expect.norm()));
        if expect.im.abs() > 1e-12 {
            assert!(
                (r.roots[1].s - expect.conj()).norm() < 1e-11 * (1.0 + expect.norm()),
                "k = {k}, τ = {tau}: {:?}",
                r.roots
            );
        }
        for root in &r.roots {
            // Independent residual of s + k e^(−sτ).
            let v = root.s + k * (-root.s * tau).exp();
            let sc = root.s.norm() + k.abs() * (-root.s.re * tau).exp();
            assert!(v.norm() <= 1e-12 * sc, "residual {v} at {}", root.s);
            assert!(root.residual < 1e-12);
        }
        // Ordering: decreasing real part.
        for p in r.roots.windows(2) {
            assert!(p[0].s.re >= p[1].s.re);
        }
    }
}

/// For kτ < 1/e the second root is the other real branch W₋₁(−kτ)/τ: for kτ = 0.2,
/// W₋₁(−0.2) = −2.54264135777353 (mpmath 1.3, `lambertw(-0.2, -1)`).
#[test]
fn scalar_second_real_root_is_w_minus_one() {
    let a1 = Mat::from_fn(1, 1, |_, _| -0.2);
    let eq = DelayEquation::new(Mat::zeros(1, 1), vec![(1.0, a1)]).unwrap();
    let r = rightmost_roots(&eq, &RootsOptions::default()).unwrap();
    assert!((r.roots[1].s - c(-2.54264135777353, 0.0)).norm() < 1e-12);
}

/// kτ = 1/e gives a double real root −1/τ: multiplicity must not break the certification.
#[test]
fn scalar_double_root() {
    let tau = 1.0;
    let k = (-1.0f64).exp();
    let a1 = Mat::from_fn(1, 1, |_, _| -k);
    let eq = DelayEquation::new(Mat::zeros(1, 1), vec![(tau, a1)]).unwrap();
    let r = rightmost_roots(&eq, &RootsOptions::default()).unwrap();
    assert!(
        (r.roots[0].s - c(-1.0, 0.0)).norm() < 1e-6,
        "{}",
        r.roots[0].s
    );
}

/// Same equation through `closed_loop_roots`: α/s·e^(−τs) with gain k gives s + kα e^(−sτ).
#[test]
fn integrator_loop_matches_lambert_w() {
    for &(alpha, k, tau) in &[(1.0, 0.2, 1.0), (2.0, 3.0, 0.4), (0.5, 7.0, 1.3)] {
        let plant = Plant::new(Poly::constant(alpha), Poly::s(), tau).unwrap();
        let r = closed_loop_roots(&plant, k, &RootsOptions::default()).unwrap();
        let expect = lambert_w0(c(-k * alpha * tau, 0.0)) / tau;
        assert!((r.roots[0].s - expect).norm() < 1e-12 * (1.0 + expect.norm()));
        assert!((spectral_abscissa(&plant, k).unwrap() - expect.re).abs() < 1e-12);
    }
}

fn mat2(a: [[f64; 2]; 2]) -> Mat<f64> {
    Mat::from_fn(2, 2, |i, j| a[i][j])
}

fn mul2(a: &Mat<f64>, b: &Mat<f64>) -> Mat<f64> {
    Mat::from_fn(2, 2, |i, j| a[(i, 0)] * b[(0, j)] + a[(i, 1)] * b[(1, j)])
}

/// A coupled 2×2 system with two delays whose roots are known in closed form: a triangular
/// system `diag(s + k1 e^(−sτ1), s + k2 e^(−sτ2))` (plus couplings above the diagonal) under a
/// similarity `T·A·T⁻¹`, which leaves det Δ unchanged but couples every entry. The rightmost
/// root is the larger of W₀(−k_iτ_i)/τ_i.
#[test]
fn coupled_two_delay_system_matches_lambert_w() {
    let t = mat2([[1.0, 2.0], [-0.5, 1.5]]);
    let det_t = 1.0 * 1.5 - 2.0 * -0.5;
    let tinv = mat2([[1.5 / det_t, -2.0 / det_t], [0.5 / det_t, 1.0 / det_t]]);
    let sim = |a: [[f64; 2]; 2]| mul2(&mul2(&t, &mat2(a)), &tinv);
    for &(k1, tau1, k2, tau2) in &[
        (1.0, 1.0, 0.2, 0.5),
        (3.0, 0.3, 2.0, 0.8),
        (0.25, 2.0, 4.0, 0.1),
    ] {
        let eq = DelayEquation::new(
            sim([[0.0, 0.3], [0.0, 0.0]]),
            vec![
                (tau1, sim([[-k1, 1.0], [0.0, 0.0]])),
                (tau2, sim([[0.0, -0.7], [0.0, -k2]])),
            ],
        )
        .unwrap();
        let r = rightmost_roots(&eq, &RootsOptions::default()).unwrap();
        let r1 = lambert_w0(c(-k1 * tau1, 0.0)) / tau1;
        let r2 = lambert_w0(c(-k2 * tau2, 0.0)) / tau2;
        let expect = if r1.re >= r2.re { r1 } else { r2 };
        assert!(
            (r.spectral_abscissa - expect.re).abs() < 1e-10 * (1.0 + expect.norm()),
            "{} vs {}",
            r.spectral_abscissa,
            expect
        );
        // Each root is a root of one of the two scalar factors.
        for root in &r.roots {
            let s = root.s;
            let f1 = (s + k1 * (-s * tau1).exp()).norm() / (s.norm() + k1);
            let f2 = (s + k2 * (-s * tau2).exp()).norm() / (s.norm() + k2);
            assert!(f1.min(f2) < 1e-9, "{s} is not a root: {f1} {f2}");
        }
    }
}

/// Winding number of `f` along a rectangle, on a fixed fine uniform grid (independent of the
/// library's adaptive contour).
fn winding_count(f: impl Fn(Complex64) -> Complex64, x0: f64, x1: f64, h: f64, m: usize) -> i64 {
    let pts = [c(x0, -h), c(x1, -h), c(x1, h), c(x0, h)];
    let mut total = 0.0;
    for i in 0..4 {
        let (a, b) = (pts[i], pts[(i + 1) % 4]);
        let mut prev = f(a);
        for j in 1..=m {
            let z = a + (b - a) * (j as f64 / m as f64);
            let v = f(z);
            total += (v / prev).arg();
            prev = v;
        }
    }
    (total / std::f64::consts::TAU).round() as i64
}

/// A generic (non-triangular) 2×2 system with two delays: the roots returned right of a line
/// match the count from an independent fine-grid argument principle on the explicit 2×2
/// determinant, and each root zeroes that determinant.
#[test]
fn generic_two_delay_system_against_argument_principle() {
    let a0 = [[0.5, 1.0], [-1.0, -0.3]];
    let a1 = [[-1.2, 0.4], [0.3, -0.8]];
    let a2 = [[0.2, -0.6], [0.9, 0.1]];
    let (t1, t2) = (0.7, 1.3);
    let det = |s: Complex64| {
        let e1 = (-s * t1).exp();
        let e2 = (-s * t2).exp();
        let m = |i: usize, j: usize| {
            let d = if i == j { s } else { c(0.0, 0.0) };
            d - a0[i][j] - a1[i][j] * e1 - a2[i][j] * e2
        };
        m(0, 0) * m(1, 1) - m(0, 1) * m(1, 0)
    };
    let eq = DelayEquation::new(mat2(a0), vec![(t1, mat2(a1)), (t2, mat2(a2))]).unwrap();
    let r = rightmost_roots(
        &eq,
        &RootsOptions {
            count: 8,
            nodes: None,
        },
    )
    .unwrap();
    for root in &r.roots {
        let s = root.s;
        let scale = (s.norm() + 3.0).powi(2) * (1.0 + (-s.re * t2).exp()).powi(2);
        assert!(det(s).norm() < 1e-11 * scale, "{s}: {}", det(s));
    }
    // Line between the 8th root (or its pair) and the next: use the midpoint to the last one.
    let last = r.roots.last().unwrap().s.re;
    let sigma = last - 1e-3;
    let inside = winding_count(det, sigma, 60.0, 60.0, 40_000);
    // Roots strictly right of σ that the library returned:
    let listed = r.roots.iter().filter(|x| x.s.re > sigma).count() as i64;
    assert_eq!(inside, listed, "argument principle vs returned roots");
    // A characteristic root with |s| ≤ 60 in this strip is guaranteed by the norm bound
    // ‖A0‖ + ‖A1‖e^(−στ1) + ‖A2‖e^(−στ2) < 60 for the σ above:
    let bound = 2.0 + 2.0 * (-sigma * t1).exp() + 2.0 * (-sigma * t2).exp();
    assert!(bound < 60.0, "box too small: {bound}");
}

/// τ = 0: the roots are the eigenvalues of A0 + A1 + A2 (quadratic formula).
#[test]
fn zero_delays_give_plain_eigenvalues() {
    let a0 = mat2([[0.5, 1.0], [-1.0, -0.3]]);
    let a1 = mat2([[-1.2, 0.4], [0.3, -0.8]]);
    let eq = DelayEquation::new(a0, vec![(0.0, a1)]).unwrap();
    assert_eq!(eq.max_delay(), 0.0);
    let r = rightmost_roots(&eq, &RootsOptions::default()).unwrap();
    let (a, b, cc, d) = (-0.7, 1.4, -0.7, -1.1);
    let tr = a + d;
    let disc = c(tr * tr / 4.0 - (a * d - b * cc), 0.0).sqrt();
    let l1 = tr / 2.0 + disc;
    let l2 = tr / 2.0 - disc;
    assert_eq!(r.roots.len(), 2);
    assert_eq!(r.nodes, 0);
    let (hi, lo) = if l1.im >= l2.im { (l1, l2) } else { (l2, l1) };
    assert!(
        (r.roots[0].s - hi).norm() < 1e-13,
        "{} vs {hi}",
        r.roots[0].s
    );
    assert!((r.roots[1].s - lo).norm() < 1e-13);
}

/// The paper's plant at k = 600 (Source: paper, example of Section 4; 600 is inside
/// 533.20 < k < 926.70 of ERRATA 2, so the loop is stable), via both paths.
#[test]
fn paper_plant_both_paths_agree() {
    let den = &Poly::new(vec![-1.1772, 1.0]) * &Poly::new(vec![29.26, 10.51, 1.0]);
    let plant = Plant::new(Poly::constant(0.0646), den, 0.25).unwrap();
    let q = closed_loop_roots(&plant, 600.0, &RootsOptions::default()).unwrap();
    let eq = DelayEquation::static_feedback(&plant, 600.0).unwrap();
    let m = rightmost_roots(&eq, &RootsOptions::default()).unwrap();
    assert!(q.spectral_abscissa < 0.0);
    assert_eq!(q.roots.len(), m.roots.len());
    for (a, b) in q.roots.iter().zip(&m.roots) {
        assert!(
            (a.s - b.s).norm() < 1e-10 * (1.0 + a.s.norm()),
            "{} vs {}",
            a.s,
            b.s
        );
    }
    // Outside the interval (k = 1000 > 926.70 and k = 500 < 533.20) the loop is unstable.
    assert!(spectral_abscissa(&plant, 1000.0).unwrap() > 0.0);
    assert!(spectral_abscissa(&plant, 500.0).unwrap() > 0.0);
}

/// SplitMix64 (Steele, Lea & Flood 2014), a seeded PRNG for the random plants.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * ((self.next() >> 11) as f64 / (1u64 << 53) as f64)
    }
    fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
}

/// Independent relative residual of `D(s) + k N(s) e^(−τs)`.
fn quasi_residual(plant: &Plant, k: f64, s: Complex64) -> f64 {
    let e = (-s * plant.delay()).exp();
    let v = plant.den().eval_c(s) + plant.num().eval_c(s) * e * k;
    let abs_eval = |p: &Poly| {
        p.coeffs()
            .iter()
            .rev()
            .fold(0.0, |acc, x| acc * s.norm() + x.abs())
    };
    let sc = abs_eval(plant.den()) + k.abs() * abs_eval(plant.num()) * e.norm();
    v.norm() / sc
}

/// ~200 seeded random plants (order ≤ 5, stable and unstable poles, random numerators, gains
/// of both signs, delays 0–2): the matrix path (`rightmost_roots` on the companion
/// realisation, Newton on det Δ) and the scalar path (`closed_loop_roots`, Newton on Q) agree on
/// the spectral abscissa, and every root of both has a small quasi-polynomial residual.
#[test]
fn random_plants_matrix_and_scalar_paths_agree() {
    let mut rng = SplitMix64(0x5EED_2024);
    let mut checked = 0;
    for _ in 0..200 {
        let n = 1 + rng.below(5) as usize;
        let mut poles = Vec::new();
        while poles.len() < n {
            let re = rng.uniform(-4.0, 2.0);
            if n - poles.len() >= 2 && rng.below(2) == 0 {
                let im = rng.uniform(0.2, 4.0);
                poles.push(c(re, im));
                poles.push(c(re, -im));
            } else {
                poles.push(c(re, 0.0));
            }
        }
        let den = Poly::from_roots(&poles);
        let m = rng.below(n as u64) as usize;
        let mut nc: Vec<f64> = (0..=m).map(|_| rng.uniform(-2.0, 2.0)).collect();
        if nc[m].abs() < 0.1 {
            nc[m] = 0.5;
        }
        let tau = if rng.below(8) == 0 {
            0.0
        } else {
            rng.uniform(0.05, 2.0)
        };
        let plant = Plant::new(Poly::new(nc), den, tau).unwrap();
        let k = rng.uniform(-3.0, 3.0);
        let opts = RootsOptions {
            count: 4,
            nodes: None,
        };
        let q = closed_loop_roots(&plant, k, &opts).unwrap();
        let eq = DelayEquation::static_feedback(&plant, k).unwrap();
        let mm = rightmost_roots(&eq, &opts).unwrap();
        let scale = 1.0 + q.roots[0].s.norm();
        assert!(
            (q.spectral_abscissa - mm.spectral_abscissa).abs() < 1e-7 * scale,
            "plant {plant:?} k = {k}: {} vs {}",
            q.spectral_abscissa,
            mm.spectral_abscissa
        );
        for root in q.roots.iter().chain(&mm.roots) {
            let res = quasi_residual(&plant, k, root.s);
            assert!(
                res < 1e-10,
                "residual {res} at {} for {plant:?}, k = {k}",
                root.s
            );
        }
        checked += 1;
    }
    assert_eq!(checked, 200);
}

/// Bad input is an `Err`, never a panic.
#[test]
fn bad_input_is_an_error() {
    let one = || Mat::from_fn(1, 1, |_, _| 1.0);
    assert!(DelayEquation::new(Mat::zeros(2, 3), vec![]).is_err());
    assert!(DelayEquation::new(Mat::zeros(0, 0), vec![]).is_err());
    assert!(DelayEquation::new(Mat::zeros(2, 2), vec![(1.0, one())]).is_err());
    assert!(DelayEquation::new(Mat::from_fn(1, 1, |_, _| f64::NAN), vec![]).is_err());
    assert!(
        DelayEquation::new(one(), vec![(1.0, Mat::from_fn(1, 1, |_, _| f64::INFINITY))]).is_err()
    );
    assert!(DelayEquation::new(one(), vec![(-0.5, one())]).is_err());
    assert!(DelayEquation::new(one(), vec![(f64::NAN, one())]).is_err());
    let eq = DelayEquation::new(one(), vec![(1.0, one())]).unwrap();
    assert!(
        rightmost_roots(
            &eq,
            &RootsOptions {
                count: 0,
                nodes: None
            }
        )
        .is_err()
    );
    assert!(
        rightmost_roots(
            &eq,
            &RootsOptions {
                count: 3,
                nodes: Some(1)
            }
        )
        .is_err()
    );
    assert!(
        rightmost_roots(
            &eq,
            &RootsOptions {
                count: 3,
                nodes: Some(100_000)
            }
        )
        .is_err()
    );
    let plant = Plant::first_order(1.0, 1.0, 0.5).unwrap();
    assert!(closed_loop_roots(&plant, f64::NAN, &RootsOptions::default()).is_err());
    assert!(spectral_abscissa(&plant, f64::INFINITY).is_err());
    assert!(DelayEquation::static_feedback(&plant, f64::NAN).is_err());
}

/// A too-small fixed N is reported as an error, not as an incomplete list.
#[test]
fn fixed_small_n_fails_visibly_or_is_right() {
    let a1 = Mat::from_fn(1, 1, |_, _| -20.0);
    let eq = DelayEquation::new(Mat::zeros(1, 1), vec![(1.0, a1)]).unwrap();
    let expect = lambert_w0(c(-20.0, 0.0));
    for n in [2, 3, 4, 6, 10] {
        match rightmost_roots(
            &eq,
            &RootsOptions {
                count: 6,
                nodes: Some(n),
            },
        ) {
            Ok(r) => assert!((r.roots[0].s - expect).norm() < 1e-10, "N = {n}"),
            Err(e) => assert!(!e.is_input_error(), "N = {n}: {e}"),
        }
    }
}
