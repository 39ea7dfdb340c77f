//! Exact PID stabilising sets (`design::pid_region`) against independent sources: the static
//! gain sets (P-only limits), closed forms from the literature, the spectral method on a
//! brute-force grid, and simulation of the delay equation on both sides of boundaries.

use delaystab::design::pid_region::{
    PidLoop, PidRegion, Plane, RegionOptions, Window, kp_range, pid_region,
};
use delaystab::design::predictor::{PredictorController, ReferenceScaling};
use delaystab::lti::DelayEquation;
use delaystab::lti::{Plant, parse_plant, ss::Realization};
use delaystab::sim::dde::{DdeSystem, History, SolverOptions, solve};
use delaystab::stability::gains::stabilizing_gains;
use num_complex::Complex64;

fn paper_plant() -> Plant {
    parse_plant("0.0646/((s-1.1772)*(s^2+10.51*s+29.26))*exp(-0.25*s)").unwrap()
}

fn region(lp: &PidLoop, plane: Plane, x: (f64, f64), y: (f64, f64)) -> PidRegion {
    let opts = RegionOptions {
        window: Some(Window::new(x, y).unwrap()),
        ..RegionOptions::default()
    };
    pid_region(lp, plane, &opts).unwrap()
}

/// `x' = A0 x + Σ A_j x(t − τ_j)` for the integrator (independent of the spectral method).
struct Linear(DelayEquation, Vec<f64>);

impl DdeSystem for Linear {
    fn dim(&self) -> usize {
        self.0.dim()
    }
    fn delays(&self) -> &[f64] {
        &self.1
    }
    fn rhs(&self, _t: f64, x: &[f64], delayed: &[&[f64]], dx: &mut [f64]) {
        let d = self.0.dim();
        for i in 0..d {
            let mut v = 0.0;
            for j in 0..d {
                v += self.0.a0()[(i, j)] * x[j];
                for (k, (_, a)) in self.0.delayed().iter().enumerate() {
                    v += a[(i, j)] * delayed[k][j];
                }
            }
            dx[i] = v;
        }
    }
}

/// Max |x| over the last tenth of a simulation from a constant unit history, relative to the
/// first tenth: < 1e-2 decays, > 1e2 grows.
fn simulated_growth(lp: &PidLoop, kp: f64, ki: f64, kd: f64, t_end: f64) -> f64 {
    let eq = lp.delay_equation(kp, ki, kd).unwrap();
    let delays: Vec<f64> = eq.delayed().iter().map(|d| d.0).collect();
    let d = eq.dim();
    let sys = Linear(eq, delays);
    let opts = SolverOptions {
        rtol: 1e-8,
        atol: 1e-12,
        ..Default::default()
    };
    let r = solve(
        &sys,
        &History::Constant(vec![1.0; d]),
        0.0,
        t_end,
        t_end / 200.0,
        &opts,
    )
    .unwrap();
    let norm = |x: &Vec<f64>| x.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
    let n = r.x.len();
    let early = r.x[..n / 10].iter().map(norm).fold(0.0, f64::max);
    let late = r.x[n - n / 10..].iter().map(norm).fold(0.0, f64::max);
    late / early
}

/// Source: `stability::gains::stabilizing_gains` (P-only set, D-subdivision in k). With
/// `ki → 0⁺` and kd = 0 the root at s = 0 moves by `ds/dki = −G(0)/(1 + kp G(0))`, into the
/// LHP on the P-stable interval of this plant (G(0) < 0, 1 + kp G(0) < 0 there), so the PI
/// set's edge ki = 0⁺ stabilises exactly for the P-stable kp, and just below ki = 0 the count
/// is the P-count plus one.
#[test]
fn p_only_limits_match_static_gain_set() {
    let plant = paper_plant();
    let gs = stabilizing_gains(&plant).unwrap();
    let iv = gs.intervals[0];
    let (lo, hi) = (iv.lo.unwrap(), iv.hi.unwrap());
    let lp = PidLoop::alone(&plant).unwrap();
    let set = region(&lp, Plane::KpKi { kd: 0.0 }, (300.0, 1100.0), (-5.0, 5.0));
    let eps = 1e-3;
    for seg in &gs.segments {
        let k = seg.sample;
        if !(300.0..1100.0).contains(&k) {
            continue;
        }
        let above = set.region_at(k, eps).unwrap();
        let below = set.region_at(k, -eps).unwrap();
        assert_eq!(above.rhp_roots, seg.rhp_roots, "kp = {k}");
        assert_eq!(below.rhp_roots, seg.rhp_roots + 1, "kp = {k}");
    }
    // The stable region's edge on ki = 0⁺ is the P interval (533.20, 926.70).
    for (k, want) in [
        (lo + 0.5, true),
        (hi - 0.5, true),
        (0.5 * (lo + hi), true),
        (lo - 0.5, false),
        (hi + 0.5, false),
    ] {
        let r = set.region_at(k, eps).unwrap();
        assert_eq!(r.stable, want, "kp = {k}");
    }
    // The same limits from the (ki, kd) plane: at a P-stable kp the origin's neighbourhood
    // ki = 0⁺, kd = 0 is stable; at a P-unstable kp it is not.
    for (kp, want) in [
        (lo + 5.0, true),
        (hi - 5.0, true),
        (lo - 5.0, false),
        (hi + 5.0, false),
    ] {
        let s = region(&lp, Plane::KiKd { kp }, (-5.0, 5.0), (-3.0, 3.0));
        assert_eq!(s.region_at(eps, 0.0).unwrap().stable, want, "kp = {kp}");
    }
}

/// Source: spectral method (`PidLoop::spectral_count`) on a brute-force grid — an algorithm
/// independent of the crossing directions: every grid point's count equals its region's.
#[test]
fn counts_agree_with_spectral_grid() {
    let plant = paper_plant();
    let lp = PidLoop::alone(&plant).unwrap();
    let kp = 700.0;
    let set = region(&lp, Plane::KiKd { kp }, (-300.0, 900.0), (-20.0, 40.0));
    assert!(set.confirmed && set.stabilizable());
    let mut checked = 0;
    for i in 0..9 {
        for j in 0..9 {
            let ki = -300.0 + 1200.0 * (i as f64 + 0.37) / 9.0;
            let kd = -20.0 + 60.0 * (j as f64 + 0.41) / 9.0;
            let Some(r) = set.region_at(ki, kd) else {
                continue;
            };
            let (n, _) = lp.spectral_count(kp, ki, kd).unwrap();
            assert_eq!(n, r.rhp_roots, "ki = {ki}, kd = {kd}");
            checked += 1;
        }
    }
    assert!(checked > 60);
}

/// Source: simulation of the closed-loop delay equation (Dormand–Prince DDE integrator, no
/// spectral method): on each side of several boundaries of the (ki, kd) set at kp = 700 the
/// response decays inside the stable region and grows outside.
#[test]
fn simulation_on_both_sides_of_boundaries() {
    let plant = paper_plant();
    let lp = PidLoop::alone(&plant).unwrap();
    let kp = 700.0;
    let set = region(&lp, Plane::KiKd { kp }, (-300.0, 900.0), (-20.0, 40.0));
    let stable = set.regions.iter().find(|r| r.stable).unwrap();
    // Walk from points of the stable region outwards along ki until the region changes.
    let mut pairs = 0;
    for (s, dir) in [
        ([stable.sample[0], -10.0], 1.0),
        ([stable.sample[0], -10.0], -1.0),
        ([stable.sample[0], 30.0], 1.0),
        ([stable.sample[0], 30.0], -1.0),
    ] {
        let step = [dir * 1.0, 0.0];
        let mut t = 1.0;
        while set
            .region_at(s[0] + t * step[0], s[1] + t * step[1])
            .is_some_and(|r| r.stable)
        {
            t += 1.0;
            if t > 2000.0 {
                break;
            }
        }
        let inside = [s[0] + (t - 2.0) * step[0], s[1] + (t - 2.0) * step[1]];
        let outside = [s[0] + (t + 1.0) * step[0], s[1] + (t + 1.0) * step[1]];
        if set.region_at(outside[0], outside[1]).is_none() {
            continue;
        }
        let g_in = simulated_growth(&lp, kp, inside[0], inside[1], 200.0);
        let g_out = simulated_growth(&lp, kp, outside[0], outside[1], 200.0);
        assert!(g_in < 1.0, "inside {inside:?}: growth {g_in}");
        assert!(g_out > 1.0, "outside {outside:?}: growth {g_out}");
        pairs += 1;
    }
    assert_eq!(pairs, 4);
}

/// Source: G. J. Silva, A. Datta, S. P. Bhattacharyya, "PI stabilization of first-order
/// systems with time delay", *Automatica* 37 (2001) 2025–2031: for `k e^(−Ls)/(Ts + 1)`
/// (k, T, L > 0) a stabilising PI needs `kp > −1/k`; the upper end is the P-loop's ultimate
/// gain (integral action only adds phase lag; ki → 0⁺ recovers the P loop), here taken from
/// `stability::gains::stabilizing_gains` (independent D-subdivision in k).
#[test]
fn pi_kp_range_of_first_order_lag() {
    let (k, t, l) = (2.0, 3.0, 1.0);
    let plant = Plant::new(
        delaystab::poly::Poly::constant(k),
        delaystab::poly::Poly::new(vec![1.0, t]),
        l,
    )
    .unwrap();
    let gs = stabilizing_gains(&plant).unwrap();
    let hi = gs.intervals[0].hi.unwrap();
    let lp = PidLoop::alone(&plant).unwrap();
    let r = kp_range(&lp, Plane::KpKi { kd: 0.0 }).unwrap().unwrap();
    let tol = 1e-5 * hi.abs();
    assert!((r.0 + 1.0 / k).abs() < tol, "low {} vs {}", r.0, -1.0 / k);
    assert!((r.1 - hi).abs() < tol, "high {} vs {hi}", r.1);
}

/// Source: Lemma 1 of the paper / Silva et al. 2005: `1/(s − 1)e^(−0.5s)` with PI — the
/// stabilising region meets kp only inside the P interval `1 < kp < √(1 + ω²)`,
/// `0.5 ω = arctan ω`, when ki → 0⁺ (root at 0 moves left iff `1 + kp G(0) < 0`).
#[test]
fn first_order_unstable_pi_edge() {
    let plant = Plant::first_order(1.0, 1.0, 0.5).unwrap();
    let lp = PidLoop::alone(&plant).unwrap();
    let set = region(&lp, Plane::KpKi { kd: 0.0 }, (0.0, 3.0), (-1.0, 1.0));
    // ω: 0.5 ω = atan ω.
    let (mut a, mut b) = (0.5_f64, 3.0_f64);
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if (0.5 * a - a.atan()) * (0.5 * m - m.atan()) <= 0.0 {
            b = m;
        } else {
            a = m;
        }
    }
    let khi = (1.0 + a * a).sqrt();
    assert!(set.region_at(1.02, 1e-4).unwrap().stable);
    assert!(set.region_at(khi - 0.02, 1e-4).unwrap().stable);
    assert!(!set.region_at(0.98, 1e-4).unwrap().stable);
    assert!(!set.region_at(khi + 0.02, 1e-4).unwrap().stable);
}

/// Neutral loops are refused with a clear message (relative degree 1, kd ≠ 0, unfiltered);
/// with a filter the same plane is computed.
#[test]
fn neutral_loop_refused_filtered_accepted() {
    let plant = Plant::first_order(1.0, 1.0, 0.2).unwrap();
    let lp = PidLoop::alone(&plant).unwrap();
    let e = pid_region(&lp, Plane::KiKd { kp: 2.0 }, &RegionOptions::default()).unwrap_err();
    assert!(e.to_string().contains("neutral"), "{e}");
    assert!(pid_region(&lp, Plane::KpKi { kd: 0.5 }, &RegionOptions::default()).is_err());
    let lpf = lp.clone().with_filter(10.0).unwrap();
    let set = region(&lpf, Plane::KiKd { kp: 2.0 }, (-1.0, 4.0), (-0.5, 0.5));
    assert!(set.stabilizable());
    // Spectral spot checks of the filtered counts.
    for r in &set.regions {
        let (kp, ki, kd) = Plane::KiKd { kp: 2.0 }.gains(r.sample[0], r.sample[1]);
        assert_eq!(lpf.spectral_count(kp, ki, kd).unwrap().0, r.rhp_roots);
    }
}

/// Source: the structure of the predictor loop — with τ̂ = τ and model = plant the outer
/// loop's transfer is `N̄·N(s)/D_F(s)·e^(−τs)` (closed form, eq. (13) with e = 0) — and the
/// spectral method on the full `[x_p; x̂; z]` delay equation for the counts.
#[test]
fn around_predictor_transfer_and_counts() {
    let plant = paper_plant();
    let poles = [-1.0, -3.0, -5.0].map(|p| Complex64::new(p, 0.0));
    let pc = PredictorController::design(
        &plant,
        Realization::Controllable,
        600.0,
        &poles,
        ReferenceScaling::None,
    )
    .unwrap();
    let lp = PidLoop::around_predictor(&plant, &pc).unwrap();
    for w in [0.0, 0.3, 1.7, 6.0] {
        let s = Complex64::new(0.0, w);
        let closed = 0.0646 / ((s + 1.0) * (s + 3.0) * (s + 5.0)) * (-0.25 * s).exp();
        assert!((lp.h(s) - closed).norm() < 1e-9 * closed.norm(), "ω = {w}");
    }
    let set = region(
        &lp,
        Plane::KiKd { kp: 108.0 },
        (-50.0, 150.0),
        (-10.0, 25.0),
    );
    assert!(set.confirmed);
    let paper = set.region_at(0.3, 0.8).unwrap();
    assert!(
        paper.stable,
        "the paper's PID 108/0.3/0.8 lies in a stable region"
    );
    for r in set.regions.iter().take(6) {
        let (kp, ki, kd) = set.plane.gains(r.sample[0], r.sample[1]);
        assert_eq!(lp.spectral_count(kp, ki, kd).unwrap().0, r.rhp_roots);
    }
}

/// Source: spectral method on a kp grid — the kp range of the paper's plant (some (ki, kd)
/// stabilises) contains the P interval and its ends are where the spectral search over a
/// (ki, kd) grid stops finding a stable point.
#[test]
fn kp_range_contains_p_interval() {
    let plant = paper_plant();
    let lp = PidLoop::alone(&plant).unwrap();
    let r = kp_range(&lp, Plane::KiKd { kp: 700.0 }).unwrap().unwrap();
    // The lower end is the P-loop's lower end −1/G(0) = 533.20 (for kp below it the root at
    // s = 0 moves right for every ki > 0); the upper end exceeds the P interval (derivative
    // lead), and is checked against a spectral grid search just inside and outside.
    assert!((r.0 - 533.2024).abs() < 1e-5 * 533.2, "{r:?}");
    assert!(r.1 > 926.7, "{r:?}");
    let best = |kp: f64| {
        let mut b = f64::INFINITY;
        for i in 0..40 {
            for j in 0..40 {
                let ki = 1.0 + 8000.0 * i as f64 / 40.0;
                let kd = 1500.0 * j as f64 / 40.0;
                b = b.min(lp.spectral_count(kp, ki, kd).map_or(f64::INFINITY, |c| c.1));
            }
        }
        b
    };
    assert!(
        best(r.1 - 0.03 * (r.1 - r.0)) < 0.0,
        "a stabilising (ki, kd) inside the upper end"
    );
    assert!(
        best(r.1 + 0.03 * (r.1 - r.0)) > 0.0,
        "none beyond it on the grid"
    );
}
