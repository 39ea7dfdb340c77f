//! Regressions of the PID sets and the filtered-PID loop's spectrum, on the plant
//! (s + 0.5)/((s − 1)(s + 2)(s + 3))·e^(−0.3s), against the characteristic quasi-polynomial
//! of the loop solved as a scalar static loop (polynomial assembly, Newton on the scalar
//! quasi-polynomial — not the state-space delay equation the PID code uses).

use delaystab::design::pid::Pid;
use delaystab::design::pid_region::{PidLoop, Plane, RegionOptions, pid_region};
use delaystab::design::predictor::pid_closed_loop;
use delaystab::lti::Plant;
use delaystab::lti::ss::{Realization, StateSpace};
use delaystab::poly::Poly;
use delaystab::stability::roots::{
    RightmostRoots, RootsOptions, closed_loop_roots, rightmost_roots,
};

struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn in_range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

fn plant_b(num: &Poly, den: &Poly, tau: f64) -> Plant {
    Plant::new(num.clone(), den.clone(), tau).unwrap()
}

fn nominal() -> (Poly, Poly, f64) {
    let num = Poly::new(vec![0.5, 1.0]);
    let den =
        &(&Poly::new(vec![-1.0, 1.0]) * &Poly::new(vec![2.0, 1.0])) * &Poly::new(vec![3.0, 1.0]);
    (num, den, 0.3)
}

/// The PID loop's characteristic quasi-polynomial
/// `s(1 + T_f s)D(s) + [kp s(1 + T_f s) + ki(1 + T_f s) + kd s²] N(s) e^(−τs)` as the static
/// loop `den + 1·num·e^(−τs)` of a plant (`den` made monic), solved on the scalar path.
fn quasi_poly_roots(
    (num, den, tau): &(Poly, Poly, f64),
    kp: f64,
    ki: f64,
    kd: f64,
    tf: f64,
    count: usize,
) -> RightmostRoots {
    let s = Poly::new(vec![0.0, 1.0]);
    let lag = Poly::new(vec![1.0, tf]);
    let c = &(&(&(&s * &lag) * &Poly::constant(kp)) + &(&lag * &Poly::constant(ki)))
        + &(&(&s * &s) * &Poly::constant(kd));
    let d = &(&s * &lag) * den;
    let lead = d.coeff(d.degree());
    let nn = &(&c * num) * &Poly::constant(1.0 / lead);
    let dd = &d * &Poly::constant(1.0 / lead);
    let p = Plant::new(nn, dd, *tau).unwrap();
    closed_loop_roots(&p, 1.0, &RootsOptions { count, nodes: None }).unwrap()
}

/// Oracle verdict: RHP root count and spectral abscissa of the quasi-polynomial (unfiltered).
fn oracle(kp: f64, ki: f64, kd: f64) -> (usize, f64) {
    let r = quasi_poly_roots(&nominal(), kp, ki, kd, 0.0, 10);
    (
        r.roots.iter().filter(|c| c.s.re > 0.0).count(),
        r.spectral_abscissa,
    )
}

/// kp = 12 = −1/H(0) makes s = 0 a double root on the ki = 0 boundary of the (ki, kd) plane.
/// Both planes' verdicts at sampled points against the quasi-polynomial's roots, and the two
/// planes against each other on their common line kp = 12, kd = 1.
#[test]
fn pid_planes_agree_at_degenerate_kp() {
    let (num, den, tau) = nominal();
    let lp = PidLoop::alone(&plant_b(&num, &den, tau)).unwrap();
    let kikd = pid_region(&lp, Plane::KiKd { kp: 12.0 }, &RegionOptions::default()).unwrap();
    assert!(kikd.stabilizable(), "kp = 12 has a stable (ki, kd) region");
    let kpki = pid_region(&lp, Plane::KpKi { kd: 1.0 }, &RegionOptions::default()).unwrap();
    let mut checked = 0;
    let mut check = |set: &delaystab::design::pid_region::PidRegion, x: f64, y: f64| {
        let Some(r) = set.region_at(x, y) else {
            return None;
        };
        let (kp, ki, kd) = set.plane.gains(x, y);
        let (n, a) = oracle(kp, ki, kd);
        if a.abs() < 1e-3 {
            return None; // on a boundary
        }
        assert_eq!(r.stable, a < 0.0, "{:?} at ({x}, {y}): σ = {a}", set.plane);
        if n < 10 {
            assert_eq!(r.rhp_roots, n, "{:?} at ({x}, {y}): σ = {a}", set.plane);
        }
        checked += 1;
        Some(r.stable)
    };
    let (wx, wy) = (kikd.window.x, kikd.window.y);
    for i in 0..9 {
        for j in 0..9 {
            let x = wx.0 + (wx.1 - wx.0) * (i as f64 + 0.5) / 9.0;
            let y = wy.0 + (wy.1 - wy.0) * (j as f64 + 0.5) / 9.0;
            check(&kikd, x, y);
        }
    }
    let (wx, wy) = (kpki.window.x, kpki.window.y);
    for i in 0..9 {
        for j in 0..9 {
            let x = wx.0 + (wx.1 - wx.0) * (i as f64 + 0.5) / 9.0;
            let y = wy.0 + (wy.1 - wy.0) * (j as f64 + 0.5) / 9.0;
            check(&kpki, x, y);
        }
    }
    // The common line: (ki, kd) = (ki, 1) and (kp, ki) = (12, ki).
    let mut both = 0;
    for ki in [-2.0, -0.5, 0.5, 2.0, 4.0, 7.0, 10.0, 15.0] {
        if let (Some(a), Some(b)) = (check(&kikd, ki, 1.0), check(&kpki, 12.0, ki)) {
            assert_eq!(a, b, "planes disagree at kp = 12, ki = {ki}, kd = 1");
            both += 1;
        }
    }
    assert!(kikd.region_at(7.0, 1.0).is_some_and(|r| r.stable));
    assert!(
        checked >= 80 && both >= 4,
        "{checked} points, {both} common"
    );
}

/// The filtered PID loop (state-space delay equation, general det Δ path) against the
/// quasi-polynomial's roots (scalar path), at the gains and at seeded random gains,
/// filters and plant perturbations.
#[test]
fn filtered_pid_rightmost_roots_match_quasi_polynomial() {
    let mut rng = Lcg(17);
    // (kp, ki, kd, N, plant factors ±16 % on n0, n1, d0, d1, d2, τ)
    let mut cases: Vec<(f64, f64, f64, f64, [f64; 6])> = vec![(12.0, 7.0, 1.0, 10.0, [1.0; 6])];
    for _ in 0..120 {
        cases.push((
            rng.in_range(1.0, 20.0),
            rng.in_range(0.0, 10.0),
            rng.in_range(0.05, 2.0),
            rng.in_range(2.0, 50.0),
            std::array::from_fn(|_| rng.in_range(0.84, 1.16)),
        ));
    }
    for (i, &(kp, ki, kd, n, fs)) in cases.iter().enumerate() {
        let (_, den, tau) = nominal();
        let f = |k: usize| fs[k];
        let num = Poly::new(vec![0.5 * f(0), f(1)]);
        let den = Poly::new(vec![
            den.coeff(0) * f(2),
            den.coeff(1) * f(3),
            den.coeff(2) * f(4),
            1.0,
        ]);
        let tau = tau * f(5);
        let plant = plant_b(&num, &den, tau);
        let ss = StateSpace::from_plant(&plant, Realization::Controllable).unwrap();
        let pid = Pid::new(kp, ki, kd).unwrap().with_filter(n).unwrap();
        let eq = pid_closed_loop(&pid, &ss, tau).unwrap();
        for count in [1, 4] {
            let g = rightmost_roots(&eq, &RootsOptions { count, nodes: None })
                .unwrap_or_else(|e| panic!("case {i} {:?}: {e}", cases[i]));
            let q = quasi_poly_roots(
                &(num.clone(), den.clone(), tau),
                kp,
                ki,
                kd,
                kd / (kp * n),
                count,
            );
            assert_eq!(g.roots.len(), q.roots.len(), "case {i}");
            for (a, b) in g.roots.iter().zip(&q.roots) {
                assert!(
                    (a.s - b.s).norm() <= 1e-7 * (1.0 + b.s.norm()),
                    "case {i} {:?}: {} vs {}",
                    cases[i],
                    a.s,
                    b.s
                );
            }
        }
    }
}
