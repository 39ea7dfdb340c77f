//! D-subdivision: crossing frequencies of the phase, crossing directions, and the assembly of
//! the gain intervals from the root counts between crossings (see [`super`]).

use super::*;
use crate::error::Param;

/// Phase data of `G(jω)e^(−jωτ)`.
pub(super) struct Phase {
    pub(super) ph: PlantPhase,
    pub(super) evals: usize,
}

pub(super) const MAX_EVALS: usize = 4_000_000;

impl Phase {
    /// Continuous phase on an interval free of axis roots; `offset` carries the axis terms.
    fn theta(&mut self, w: f64, offset: f64) -> f64 {
        self.evals += 1;
        self.ph.off_axis(w) + offset - w * self.ph.tau
    }

    fn dtheta(&self, w: f64) -> f64 {
        self.ph.derivative(w)
    }

    /// `(sup |θ'|, sup |θ''|)` on `[a, b]`.
    fn bounds(&self, a: f64, b: f64) -> (f64, f64) {
        self.ph.derivative_bounds(a, b)
    }

    /// Axis-term constant for an interval whose midpoint is `w`.
    fn axis_offset(&self, w: f64) -> f64 {
        self.ph.axis_offset(w)
    }

    /// Crossing frequencies in `(lo, hi)`: where θ crosses a multiple of π.
    ///
    /// Intervals are resolved down to a width `eps(b) = 10⁻¹³·max(b, w_floor)` relative to
    /// their own frequency `b`, so a low-frequency crossing is as accurate in a wide window
    /// (small τ: Ω ~ 1/τ) as in a narrow one.
    fn crossings(&mut self, lo: f64, hi: f64, w_floor: f64, out: &mut Vec<f64>) -> Result<()> {
        let eps = |b: f64| freq_tol(b, w_floor);
        let mut cuts = vec![lo];
        cuts.extend(
            self.ph
                .axis
                .iter()
                .map(|a| a.0)
                .filter(|&b| b > lo && b < hi),
        );
        cuts.push(hi);
        cuts.sort_by(f64::total_cmp);
        for w in cuts.windows(2) {
            let (a0, b0) = (w[0], w[1]);
            if b0 - a0 <= eps(b0) {
                continue;
            }
            let off = self.axis_offset(0.5 * (a0 + b0));
            let ta = self.theta(a0, off);
            let tb = self.theta(b0, off);
            let mut stack = vec![(a0, ta, b0, tb)];
            while let Some((a, ta, b, tb)) = stack.pop() {
                if self.evals > MAX_EVALS {
                    return Err(Error::NoConvergence {
                        method: "D-subdivision",
                        detail: format!(
                            "crossing search did not resolve the phase in {MAX_EVALS} evaluations"
                        ),
                    });
                }
                let w = b - a;
                let (l1, m2) = self.bounds(a, b);
                let da = self.dtheta(a);
                // Envelopes: Lipschitz from both ends, Taylor from the left end.
                let lip_lo = 0.5 * (ta + tb - l1 * w);
                let lip_hi = 0.5 * (ta + tb + l1 * w);
                let tay_lo = ta + (da * w).min(0.0) - 0.5 * m2 * w * w;
                let tay_hi = ta + (da * w).max(0.0) + 0.5 * m2 * w * w;
                let (elo, ehi) = (lip_lo.max(tay_lo), lip_hi.min(tay_hi));
                if (ehi / PI).floor() < (elo / PI).ceil() {
                    continue; // no level in the envelope
                }
                let monotone = da.abs() > m2 * w;
                let eps = eps(b);
                if monotone || w <= eps {
                    // Levels crossed between the end values (half-open: (min, max]).
                    let (vmin, vmax) = (ta.min(tb), ta.max(tb));
                    let mut j = (vmin / PI).floor() + 1.0;
                    while j * PI <= vmax {
                        let level = j * PI;
                        let r = if w <= eps {
                            0.5 * (a + b)
                        } else {
                            let f = |x: f64| {
                                if x == a {
                                    ta - level
                                } else if x == b {
                                    tb - level
                                } else {
                                    self.theta(x, off) - level
                                }
                            };
                            bracketed_root(f, a, b, eps)?
                        };
                        out.push(r);
                        j += 1.0;
                    }
                    if monotone {
                        continue;
                    }
                    continue;
                }
                let m = 0.5 * (a + b);
                let tm = self.theta(m, off);
                stack.push((a, ta, m, tm));
                stack.push((m, tm, b, tb));
            }
        }
        Ok(())
    }
}

/// A crossing frequency polished on the exact frequency response: the phase θ comes from the
/// computed poles and zeros, which a repeated pole entered as coefficients moves by ~ε^(1/m)
/// (a triple pole: the crossing of 1/(s + 1)³ at √3 found 2·10⁻⁶ off); the zero of
/// `Im q/|q|`, `q(ω) = −D(jω)e^(jωτ)/N(jω)` (real at a crossing: the gain), is as accurate as
/// the coefficients. The nearest bracket with a sign change, relative width 10⁻⁹ … 10⁻³, else
/// `w` as it is.
fn polish_crossing(plant: &Plant, w: f64, eps: f64) -> f64 {
    let tau = plant.delay();
    let q = |x: f64| {
        let s = Complex64::new(0.0, x);
        -(plant.eval_den_d(s).0 * (s * tau).exp() / plant.eval_num_d(s).0)
    };
    let q0 = q(w);
    if !q0.is_finite() || q0.im == 0.0 {
        return w;
    }
    let dir = q0.re.signum();
    let h = |x: f64| {
        let v = q(x);
        dir * v.im / v.norm()
    };
    for rel in [1e-9, 1e-7, 1e-5, 1e-3] {
        let (a, b) = (w * (1.0 - rel), w * (1.0 + rel));
        let (ha, hb) = (h(a), h(b));
        if ha.is_finite() && hb.is_finite() && ha * hb < 0.0 && ha.abs() < 0.5 && hb.abs() < 0.5 {
            return bracketed_root(h, a, b, eps).unwrap_or(w);
        }
    }
    w
}

/// Resolution of a crossing frequency near `w` (see [`Phase::crossings`]).
fn freq_tol(w: f64, w_floor: f64) -> f64 {
    1e-13 * w.max(w_floor).max(1e-300)
}

/// One crossing root (or conjugate pair) with its RHP membership just below / above the gain.
#[derive(Debug, Clone, Copy)]
pub(super) struct CrossRoot {
    omega: f64,
    gain: f64,
    /// Roots in the RHP at `gain − δ` / `gain + δ` (0 or `mult`); `None` if degenerate.
    before_after: Option<(i64, i64)>,
}

pub(super) fn crossing_direction(
    plant: &Plant,
    s0: Complex64,
    k0: f64,
    mult: i64,
) -> Option<(i64, i64)> {
    let tau = plant.delay();
    let e = (-s0 * tau).exp();
    let (d, dd) = plant.eval_den_d(s0);
    let (n, dn) = plant.eval_num_d(s0);
    let fs = dd + k0 * (dn - n * tau) * e;
    let scale = dd.norm() + (k0 * dn).norm() + (k0 * n * tau).norm() + d.norm() / (1.0 + s0.norm());
    // Also rejects a NaN derivative.
    if fs.norm().partial_cmp(&(1e-10 * scale)) != Some(std::cmp::Ordering::Greater) {
        return None;
    }
    let dsdk = -n * e / fs;
    if !dsdk.re.is_finite() || dsdk.re.abs() <= 1e-9 * dsdk.norm() {
        return None;
    }
    Some(if dsdk.re > 0.0 { (0, mult) } else { (mult, 0) })
}

/// A pole of multiplicity `m ≥ 2` at the origin (`D = sᵐD₁`, the trailing coefficients of D
/// exactly zero, `D₁(0) ≠ 0`): the RHP counts before/after k = 0 of the cluster of m roots leaving `s = 0`
/// as k passes 0, or `None` when D has no such pole (or the computed poles disagree).
///
/// Near `k = 0` the roots solve `sᵐ = −k·a(s)`, `a = N e^(−τs)/D₁ = a₀ + a₁s + …` real on the
/// real axis, so `s ≈ z₀ + δ`: `z₀` the m-th roots of `−k a₀` (angles `π q/m`, `q = c + 2j`,
/// `c = 0` for `−k a₀ > 0`, else 1), in the RHP iff `|angle| < π/2` (integer test, exact).
/// A tangent root (`angle = ±π/2`, m even) is decided by the next term
/// `δ = −k a₁ z₀^(2−m)/m` (real there: `Re δ = −k a₁ |z₀|^(2−m) (−1)^t/m`, `t = q(2−m)/m`).
/// `a₀ = 0` or a tangent root with `a₁ ≈ 0` is degenerate (`Some(None)`).
fn origin_cluster(plant: &Plant, poles: &[Complex64], axis_tol: f64) -> Option<Option<(i64, i64)>> {
    let d = plant.den().coeffs();
    let m = d.iter().take_while(|&&c| c == 0.0).count();
    if m < 2 || poles.iter().filter(|p| p.norm() <= axis_tol).count() != m {
        return None;
    }
    let (n, tau) = (plant.num(), plant.delay());
    let (d1_0, d1_1) = (plant.den().coeff(m), plant.den().coeff(m + 1));
    let (n0, n1) = (n.coeff(0), n.coeff(1));
    let a0 = n0 / d1_0;
    let a1 = (n1 - tau * n0) / d1_0 - n0 * d1_1 / (d1_0 * d1_0);
    let scale = (n1.abs() + tau * n0.abs()) / d1_0.abs() + (n0 * d1_1 / (d1_0 * d1_0)).abs();
    if a0 == 0.0 || !a0.is_finite() || !a1.is_finite() {
        return Some(None);
    }
    let mi = m as i64;
    // RHP roots of the cluster for k of sign `ks`.
    let rhp = |ks: f64| -> Option<i64> {
        let c = if -ks * a0 > 0.0 { 0 } else { 1 };
        let mut count = 0;
        for j in 0..mi {
            let q = (c + 2 * j) % (2 * mi);
            if 2 * q < mi || 2 * q > 3 * mi {
                count += 1;
            } else if 2 * q == mi || 2 * q == 3 * mi {
                if a1.abs() <= 1e-9 * scale {
                    return None;
                }
                // t = q(2 − m)/m with 2q ∈ {m, 3m}: t = (2 − m)/2 or 3(2 − m)/2.
                let t = (2 * q / mi) * (2 - mi) / 2;
                let sign = if t.rem_euclid(2) == 0 { 1.0 } else { -1.0 };
                if -ks * a1 * sign > 0.0 {
                    count += 1;
                }
            }
        }
        Some(count)
    };
    Some(rhp(-1.0).zip(rhp(1.0)))
}

pub(super) fn d_subdivision(plant: &Plant) -> Result<GainSet> {
    let n = plant.order();
    if n == 0 {
        return Err(Error::invalid(
            Param::Plant,
            "has no dynamics (constant denominator)",
        ));
    }
    let tau = plant.delay();
    let poles = plant.poles()?;
    let zeros = plant.zeros()?;
    let rmax = poles
        .iter()
        .chain(zeros.iter())
        .map(|p| p.norm())
        .fold(0.0, f64::max);
    // Smallest nonzero root modulus: the frequency floor of the crossing resolution.
    let rmin = poles
        .iter()
        .chain(zeros.iter())
        .map(|p| p.norm())
        .filter(|&r| r > tol::scaled(tol::ON_AXIS, rmax))
        .fold(f64::INFINITY, f64::min);
    let rmin = if rmin.is_finite() { rmin } else { 0.0 };
    // The crossings accumulate at spacing ≈ 2π/τ: the search visits ~τ·Ω/π of them, with Ω
    // above the plant's largest pole/zero modulus. Beyond this the request is not a control
    // problem any more (the delay dwarfs every time constant) and would take unbounded time.
    if tau * (1.0 + rmax) > super::MAX_DELAY_SCALE {
        return Err(Error::invalid(
            Param::Delay,
            format!(
                "τ = {tau:e} is {:.1e} times the plant's fastest time constant; the exact \
                 analysis supports τ·(1 + |p|max) ≤ 1e6",
                tau * (1.0 + rmax)
            ),
        ));
    }
    let axis_tol = tol::scaled(tol::ON_AXIS, rmax);
    let c0 = poles.iter().filter(|p| p.re > axis_tol).count();
    let num = plant.num();

    if num.is_zero() {
        // k has no effect: stable for all k iff D is Hurwitz.
        let stable = poles.iter().all(|p| p.re < -axis_tol);
        let all = GainInterval { lo: None, hi: None };
        let count = poles.iter().filter(|p| p.re >= -axis_tol).count();
        return Ok(GainSet {
            intervals: if stable { vec![all] } else { vec![] },
            crossings: vec![],
            segments: vec![GainSegment {
                interval: all,
                rhp_roots: count,
                lower_bound: false,
                sample: 0.0,
            }],
            search_limit: 0.0,
            gain_limit: None,
            open_loop_rhp_poles: c0,
            counted_by_directions: true,
            confirmations: vec![],
            confirmed: false,
        });
    }

    let mut phase = Phase {
        ph: PlantPhase::from_roots(&poles, &zeros, num.leading() < 0.0, tau, axis_tol),
        evals: 0,
    };

    let mut roots: Vec<CrossRoot> = Vec::new();
    // k = 0: a multiple pole at the origin (D = sᵐD₁, m ≥ 2) is one cluster of m roots, its
    // directions from the Puiseux expansion; other axis poles one root each (conjugates
    // together for ω ≠ 0).
    let origin = origin_cluster(plant, &poles, axis_tol);
    if let Some(ba) = origin {
        roots.push(CrossRoot {
            omega: 0.0,
            gain: 0.0,
            before_after: ba,
        });
    }
    for p in poles.iter().filter(|p| {
        p.re.abs() <= axis_tol && p.im >= 0.0 && !(origin.is_some() && p.norm() <= axis_tol)
    }) {
        let mult = if p.im > axis_tol { 2 } else { 1 };
        let s0 = Complex64::new(0.0, p.im);
        roots.push(CrossRoot {
            omega: p.im,
            gain: 0.0,
            before_after: crossing_direction(plant, s0, 0.0, mult),
        });
    }
    // ω = 0 with D(0), N(0) ≠ 0.
    let (d0, n0) = (plant.den().coeff(0), num.coeff(0));
    let has_origin_pole = phase
        .ph
        .axis
        .iter()
        .any(|a| a.0.abs() <= axis_tol && a.1 < 0.0);
    if d0 != 0.0 && n0 != 0.0 && !has_origin_pole {
        let k0 = -d0 / n0;
        roots.push(CrossRoot {
            omega: 0.0,
            gain: k0,
            before_after: crossing_direction(plant, Complex64::new(0.0, 0.0), k0, 1),
        });
    }

    let gain_at = |w: f64| -> Option<f64> {
        let s = Complex64::new(0.0, w);
        let nv = plant.eval_num_d(s).0;
        if nv.norm() == 0.0 {
            return None;
        }
        let k = -(plant.eval_den_d(s).0 * (s * tau).exp() / nv).re;
        k.is_finite().then_some(k)
    };
    let lead = num.leading().abs();
    let lower_gain = |w: f64| -> f64 {
        let mut b = 1.0 / lead;
        for p in &poles {
            b *= w - p.norm();
        }
        for z in &zeros {
            b /= w + z.norm();
        }
        b
    };
    let axis_freqs: Vec<f64> = phase.ph.axis.iter().map(|a| a.0.abs()).collect();
    let add_freqs =
        |phase: &mut Phase, lo: f64, hi: f64, roots: &mut Vec<CrossRoot>| -> Result<()> {
            let w_floor = if rmin > 0.0 { rmin.min(hi) } else { hi };
            let mut ws = Vec::new();
            phase.crossings(lo, hi, w_floor, &mut ws)?;
            ws.sort_by(f64::total_cmp);
            ws.dedup_by(|x, y| (*x - *y).abs() <= 4.0 * freq_tol(x.max(*y), w_floor));
            for w in ws {
                let eps = freq_tol(w, w_floor);
                if w <= 4.0 * eps
                    || axis_freqs
                        .iter()
                        .any(|&b| (w - b).abs() <= 4.0 * eps + axis_tol)
                {
                    continue;
                }
                let w = polish_crossing(plant, w, eps);
                if let Some(k) = gain_at(w) {
                    let s0 = Complex64::new(0.0, w);
                    roots.push(CrossRoot {
                        omega: w,
                        gain: k,
                        before_after: crossing_direction(plant, s0, k, 2),
                    });
                }
            }
            Ok(())
        };

    let mut gain_limit = None;
    let search_limit;
    if tau == 0.0 {
        // Crossings are the positive roots of P_i(ω) = Im N(jω)conj(D(jω)).
        let (ne, no) = num.jw_parts();
        let (de, do_) = plant.den().jw_parts();
        let pi = &(&no * &de) - &(&ne * &do_);
        let scale = num.norm1() * plant.den().norm1();
        if pi.coeffs().iter().all(|c| c.abs() <= 1e-14 * scale) {
            return Ok(symmetric_unstabilizable(c0));
        }
        // P_i is odd: divide by ω, and drop rounding-level leading coefficients.
        let big = pi.coeffs().iter().fold(0.0f64, |m, c| m.max(c.abs()));
        let g = Poly::new(
            pi.coeffs()
                .iter()
                .skip(1)
                .map(|&c| if c.abs() <= 1e-14 * big { 0.0 } else { c })
                .collect(),
        );
        let cd = g.leading().abs();
        let cauchy = 1.0
            + g.coeffs()
                .iter()
                .rev()
                .skip(1)
                .map(|c| c.abs() / cd)
                .fold(0.0, f64::max);
        let omega = cauchy.max(rmax) * 1.01;
        add_freqs(&mut phase, 0.0, omega, &mut roots)?;
        search_limit = omega;
    } else {
        let omega1 = rmax + (n + num.degree()) as f64 / tau;
        add_freqs(&mut phase, 0.0, omega1, &mut roots)?;
        // Roots that low-frequency crossings can take out of the RHP as |k| grows, per side
        // (a degenerate crossing counts as a pair).
        let out_of_rhp = |pos: bool| -> i64 {
            roots
                .iter()
                .filter(|r| if pos { r.gain > 0.0 } else { r.gain < 0.0 })
                .map(|r| match r.before_after {
                    Some((b, a)) => (if pos { b - a } else { a - b }).max(0),
                    None => 2,
                })
                .sum()
        };
        let need = [out_of_rhp(false) / 2 + 1, out_of_rhp(true) / 2 + 1];
        let mut omega = omega1;
        let mut iter = 0;
        let limits = loop {
            // Complete below b; every crossing beyond Ω₁ adds a pair as |k| grows, so after
            // `need` of them (in gain order) the count stays positive.
            let b = lower_gain(omega);
            let mut high: [Vec<f64>; 2] = [vec![], vec![]];
            for r in roots
                .iter()
                .filter(|r| r.omega > omega1 && r.gain.abs() < b)
            {
                high[usize::from(r.gain > 0.0)].push(r.gain.abs());
            }
            let mut lim = [None, None];
            for side in 0..2 {
                high[side].sort_by(f64::total_cmp);
                lim[side] = high[side].get(need[side] as usize - 1).copied();
            }
            if let [Some(kn), Some(kp)] = lim {
                gain_limit = Some(b);
                break [kn, kp];
            }
            iter += 1;
            if iter > 60 {
                return Err(Error::NoConvergence {
                    method: "D-subdivision",
                    detail: "gain search did not close (60 doublings)".into(),
                });
            }
            add_freqs(&mut phase, omega, 2.0 * omega, &mut roots)?;
            omega *= 2.0;
        };
        let tol = 1e-12;
        roots.retain(|r| r.gain >= -limits[0] * (1.0 + tol) && r.gain <= limits[1] * (1.0 + tol));
        search_limit = omega;
    }
    assemble(plant, c0, roots, search_limit, gain_limit)
}

pub(super) fn symmetric_unstabilizable(c0: usize) -> GainSet {
    GainSet {
        intervals: vec![],
        crossings: vec![],
        segments: vec![],
        search_limit: 0.0,
        gain_limit: None,
        open_loop_rhp_poles: c0,
        counted_by_directions: true,
        confirmations: vec![],
        confirmed: false,
    }
}

/// The plant's gain scale `‖D‖₁/‖N‖₁` (the size of `|D(jω)/N(jω)|` at `|ω| ≈ 1`); 1 when
/// `N = 0`.
pub(super) fn gain_scale(plant: &Plant) -> f64 {
    let r = plant.den().norm1() / plant.num().norm1();
    if r.is_finite() && r > 0.0 { r } else { 1.0 }
}

/// Crossing gains `a`, `b` are one boundary: equal up to rounding relative to the gains
/// themselves, plus an absolute `floor` (a rounding-level multiple of [`gain_scale`]) that
/// merges a gain computed as ~0 with an exact `k = 0` (axis poles). Never relative to the
/// largest gain of the search: at small τ the far crossings have `|k| ≫` the ones that matter.
pub(super) fn same_gain(a: f64, b: f64, floor: f64) -> bool {
    (a - b).abs() <= 1e-12 * a.abs().max(b.abs()) + floor
}

/// The absolute floor of [`same_gain`] for `plant`.
pub(super) fn gain_floor(plant: &Plant) -> f64 {
    1e-13 * gain_scale(plant)
}

/// Groups crossing roots by gain ([`same_gain`]) and returns the group gains, the moved
/// counts and the segment counts (one more than the groups), or `None` if a crossing is
/// degenerate or a count would go negative.
pub(super) fn segment_counts(
    c0: usize,
    roots: &[CrossRoot],
    floor: f64,
) -> Option<(Vec<(f64, i64)>, Vec<i64>)> {
    let mut rs: Vec<CrossRoot> = roots.to_vec();
    rs.sort_by(|a, b| a.gain.total_cmp(&b.gain));
    let mut groups: Vec<(f64, i64, i64)> = Vec::new(); // gain, before, after
    for r in &rs {
        let (bf, af) = r.before_after?;
        match groups.last_mut() {
            Some(g) if same_gain(r.gain, g.0, floor) => {
                g.1 += bf;
                g.2 += af;
            }
            _ => groups.push((r.gain, bf, af)),
        }
    }
    let c0 = c0 as i64;
    let mut counts = vec![0i64; groups.len() + 1];
    let zero = groups.iter().position(|g| g.0 == 0.0);
    let (start, c_start) = match zero {
        Some(z) => {
            counts[z] = c0 + groups[z].1;
            counts[z + 1] = c0 + groups[z].2;
            (z, c0 + groups[z].1)
        }
        None => {
            let i0 = groups.iter().filter(|g| g.0 < 0.0).count();
            counts[i0] = c0;
            (i0, c0)
        }
    };
    let _ = c_start;
    let right_from = if zero.is_some() { start + 1 } else { start };
    for j in right_from..groups.len() {
        counts[j + 1] = counts[j] + groups[j].2 - groups[j].1;
    }
    for j in (0..start).rev() {
        counts[j] = counts[j + 1] - (groups[j].2 - groups[j].1);
    }
    if counts.iter().any(|&c| c < 0) {
        return None;
    }
    Some((groups.iter().map(|g| (g.0, g.2 - g.1)).collect(), counts))
}

/// An interior gain of a segment, on the scale of its own ends: the midpoint of a bounded one;
/// for a half-line, one `max(|end|, scale)` inside (for τ > 0 at most half-way to the gain
/// limit `glim`, beyond which the count is only a lower bound).
pub(super) fn segment_sample(
    iv: &GainInterval,
    tau_pos: bool,
    glim: Option<f64>,
    scale: f64,
) -> f64 {
    let g = glim.unwrap_or(f64::INFINITY);
    match (iv.lo, iv.hi) {
        (Some(l), None) if tau_pos => l + 0.5 * (g - l).min(l.abs().max(scale)),
        (None, Some(h)) if tau_pos => h - 0.5 * (h + g).min(h.abs().max(scale)),
        _ => iv.interior_point(scale),
    }
}

pub(super) fn assemble(
    plant: &Plant,
    c0: usize,
    mut roots: Vec<CrossRoot>,
    search_limit: f64,
    gain_limit: Option<f64>,
) -> Result<GainSet> {
    roots.sort_by(|a, b| a.gain.total_cmp(&b.gain).then(a.omega.total_cmp(&b.omega)));
    let tau_pos = plant.delay() > 0.0;
    let kscale = roots.iter().map(|r| r.gain.abs()).fold(0.0, f64::max);
    let kscale = if kscale > 0.0 { kscale } else { 1.0 };
    let kref = gain_scale(plant);
    let floor = gain_floor(plant);
    let (groups, counts, by_directions) = match segment_counts(c0, &roots, floor) {
        Some((g, c)) => (g, c, true),
        None => {
            // Degenerate: group by gain without directions, count spectrally per segment.
            let mut g: Vec<(f64, i64)> = Vec::new();
            for r in &roots {
                match g.last() {
                    Some(x) if same_gain(r.gain, x.0, floor) => {}
                    _ => g.push((r.gain, 0)),
                }
            }
            let mut c = Vec::with_capacity(g.len() + 1);
            for j in 0..=g.len() {
                let iv = GainInterval {
                    lo: (j > 0).then(|| g[j - 1].0),
                    hi: g.get(j).map(|x| x.0),
                };
                // Only the verdict matters here (0 = stable, 1 = at least one RHP root): one
                // rightmost root is cheap even far out in k, where a full count is not. A segment
                // the spectral method cannot certify (e.g. a sliver between almost coincident
                // crossings at a double root s = 0, τ exactly at the stabilisability limit) is not
                // claimed stable: the degenerate case is conservative.
                let count = match spectral_abscissa(plant, segment_sample(&iv, tau_pos, None, kref))
                {
                    Ok(a) if a < 0.0 => 0,
                    _ => 1,
                };
                c.push(count);
            }
            for j in 0..g.len() {
                g[j].1 = c[j + 1] - c[j];
            }
            (g, c, false)
        }
    };
    let crossings: Vec<Crossing> = if by_directions {
        roots
            .iter()
            .map(|r| {
                let (b, a) = r.before_after.unwrap_or((0, 0));
                Crossing {
                    omega: r.omega,
                    gain: r.gain,
                    roots_moved: (a - b) as i32,
                }
            })
            .collect()
    } else {
        roots
            .iter()
            .map(|r| Crossing {
                omega: r.omega,
                gain: r.gain,
                roots_moved: 0,
            })
            .collect()
    };
    let mut segments = Vec::with_capacity(counts.len());
    let glim = gain_limit.unwrap_or(f64::INFINITY);
    for (j, &c) in counts.iter().enumerate() {
        let lo = (j > 0).then(|| groups[j - 1].0);
        let hi = groups.get(j).map(|g| g.0);
        let interval = GainInterval { lo, hi };
        let outer = tau_pos && (lo.is_none() || hi.is_none());
        let sample = segment_sample(
            &interval,
            tau_pos,
            Some(glim),
            if tau_pos { kref } else { kscale },
        );
        segments.push(GainSegment {
            interval,
            rhp_roots: c.max(0) as usize,
            lower_bound: outer,
            sample,
        });
    }
    let intervals = segments
        .iter()
        .filter(|s| s.rhp_roots == 0 && !s.lower_bound)
        .map(|s| s.interval)
        .collect();
    Ok(GainSet {
        intervals,
        crossings,
        segments,
        search_limit,
        gain_limit,
        open_loop_rhp_poles: c0,
        counted_by_directions: by_directions,
        confirmations: vec![],
        confirmed: false,
    })
}
