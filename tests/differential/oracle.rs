//! Oracles written here, independently of the library's algorithms: the Routh array on
//! `D + kN` (τ = 0), an argument-principle count of the roots of `D(s) + k N(s) e^(−τs)` in
//! Re s > 0 (any τ), and the first-order closed form of Lemma 1.

use num_complex::Complex64;

/// An oracle's answer about one loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Verdict {
    Stable,
    /// Roots with Re s > 0 (at least one).
    Unstable(usize),
    /// Too close to the boundary (or too costly) to decide; counted, never a pass.
    Undecided,
}

impl Verdict {
    pub fn stable(self) -> Option<bool> {
        match self {
            Verdict::Stable => Some(true),
            Verdict::Unstable(_) => Some(false),
            Verdict::Undecided => None,
        }
    }
}

/// Routh–Hurwitz on the real polynomial `p` (ascending coefficients, leading one nonzero).
/// A first-column entry below `1e-10` of its row's scale is a marginal case: undecided.
pub fn routh(p: &[f64]) -> Verdict {
    let n = p.len() - 1;
    let lead = p[n];
    // Descending, leading coefficient positive.
    let a: Vec<f64> = p.iter().rev().map(|c| c / lead).collect();
    let cols = n / 2 + 1;
    let mut r0: Vec<f64> = (0..cols)
        .map(|j| a.get(2 * j).copied().unwrap_or(0.0))
        .collect();
    let mut r1: Vec<f64> = (0..cols)
        .map(|j| a.get(2 * j + 1).copied().unwrap_or(0.0))
        .collect();
    let mut first = vec![r0[0]];
    for _ in 0..n {
        let scale = r1
            .iter()
            .fold(0.0f64, |m, x| m.max(x.abs()))
            .max(f64::MIN_POSITIVE);
        let pivot = r1[0];
        if pivot.abs() <= 1e-10 * scale || scale < 1e-300 {
            return Verdict::Undecided;
        }
        first.push(pivot);
        let next: Vec<f64> = (0..cols)
            .map(|j| {
                let a2 = r0.get(j + 1).copied().unwrap_or(0.0);
                let b2 = r1.get(j + 1).copied().unwrap_or(0.0);
                (pivot * a2 - r0[0] * b2) / pivot
            })
            .collect();
        r0 = r1;
        r1 = next;
    }
    first.truncate(n + 1);
    let changes = first
        .windows(2)
        .filter(|w| (w[0] > 0.0) != (w[1] > 0.0))
        .count();
    if changes == 0 {
        Verdict::Stable
    } else {
        Verdict::Unstable(changes)
    }
}

/// `D + k N` on ascending coefficients.
pub fn closed_poly(den: &[f64], num: &[f64], k: f64) -> Vec<f64> {
    let mut p = den.to_vec();
    for (i, c) in num.iter().enumerate() {
        p[i] += k * c;
    }
    p
}

fn horner(c: &[f64], s: Complex64) -> Complex64 {
    c.iter()
        .rev()
        .fold(Complex64::new(0.0, 0.0), |acc, &x| acc * s + x)
}

/// A radius beyond which `|P(s)| > |Q(s)|` everywhere in Re s ≥ 0 (so no root of
/// `P + Q e^(−τs)` there, as `|e^(−τs)| ≤ 1`): `|P| ≥ |p_n|R^n − Σ|p_i|R^i` against
/// `|Q| ≤ Σ|q_i|R^i`; with deg Q < deg P their difference over R^n grows with R, so the first
/// R where it is positive bounds every root. For several delayed terms `q` holds the sums of
/// their coefficients' moduli.
fn root_radius(p: &[f64], q: &[f64]) -> f64 {
    let n = p.len() - 1;
    let mut r = 1e-3f64;
    loop {
        let lower = p[n].abs() * r.powi(n as i32)
            - p[..n]
                .iter()
                .enumerate()
                .map(|(i, c)| c.abs() * r.powi(i as i32))
                .sum::<f64>();
        let upper = q
            .iter()
            .enumerate()
            .map(|(i, c)| c.abs() * r.powi(i as i32))
            .sum::<f64>();
        if lower > 1.01 * upper && lower > 0.0 {
            return 1.5 * r;
        }
        r *= 1.25;
        if r > 1e12 {
            return f64::INFINITY;
        }
    }
}

/// Principal value of `arg(b/a)`.
fn darg(a: Complex64, b: Complex64) -> f64 {
    (b / a).arg()
}

/// Phase change of `f` along `z(t)`, t from 0 to 1, by recursive bisection until each piece
/// turns by less than 0.3 rad and agrees with its halves. `None`: a zero on the path (or the
/// budget spent).
fn phase_change(
    f: &dyn Fn(Complex64) -> Complex64,
    z: &dyn Fn(f64) -> Complex64,
    pieces: usize,
    budget: &mut usize,
) -> Option<f64> {
    fn piece(
        f: &dyn Fn(Complex64) -> Complex64,
        z: &dyn Fn(f64) -> Complex64,
        t0: f64,
        t1: f64,
        f0: Complex64,
        f1: Complex64,
        depth: u32,
        budget: &mut usize,
    ) -> Option<f64> {
        if *budget == 0 || depth > 48 {
            return None;
        }
        *budget -= 1;
        let tm = 0.5 * (t0 + t1);
        let fm = f(z(tm));
        if !(fm.norm() > 0.0) || !fm.re.is_finite() {
            return None;
        }
        let (d, d1, d2) = (darg(f0, f1), darg(f0, fm), darg(fm, f1));
        // Both halves small too: a half turning by more than π would alias (its principal
        // value off by 2π while the sum still agrees).
        if d.abs() < 0.3 && d1.abs() < 0.3 && d2.abs() < 0.3 && (d1 + d2 - d).abs() < 1e-9 {
            return Some(d);
        }
        Some(
            piece(f, z, t0, tm, f0, fm, depth + 1, budget)?
                + piece(f, z, tm, t1, fm, f1, depth + 1, budget)?,
        )
    }
    let mut total = 0.0;
    let mut fa = f(z(0.0));
    if !(fa.norm() > 0.0) {
        return None;
    }
    for i in 0..pieces {
        let (t0, t1) = (i as f64 / pieces as f64, (i + 1) as f64 / pieces as f64);
        let fb = f(z(t1));
        if !(fb.norm() > 0.0) {
            return None;
        }
        total += piece(f, z, t0, t1, fa, fb, 0, budget)?;
        fa = fb;
    }
    Some(total)
}

/// The number of roots of `D(s) + k N(s) e^(−τs)` in Re s > 0 (strictly proper plant).
pub fn rhp_count(den: &[f64], num: &[f64], k: f64, tau: f64) -> Verdict {
    let q: Vec<f64> = num.iter().map(|c| k * c).collect();
    rhp_count_qp(den, &q, tau)
}

/// The number of roots of the retarded quasi-polynomial `P(s) + Q(s) e^(−τs)` (real
/// coefficients, ascending, deg Q < deg P) in Re s > 0, by the argument principle on the
/// half-disc of [`root_radius`]; by conjugate symmetry its upper half: the axis from jR down
/// to 0 and the quarter circle from R to jR.
pub fn rhp_count_qp(p: &[f64], q: &[f64], tau: f64) -> Verdict {
    rhp_count_delays(p, &[(q.to_vec(), tau)])
}

/// The number of roots of `P(s) + Σ_j Q_j(s) e^(−τ_j s)` (real coefficients, ascending, every
/// deg Q_j < deg P, τ_j ≥ 0) in Re s > 0, as [`rhp_count_qp`].
pub fn rhp_count_delays(p: &[f64], terms: &[(Vec<f64>, f64)]) -> Verdict {
    let width = terms.iter().map(|(q, _)| q.len()).max().unwrap_or(0);
    let mut q_abs = vec![0.0; width];
    for (q, _) in terms {
        for (i, c) in q.iter().enumerate() {
            q_abs[i] += c.abs();
        }
    }
    let big_r = root_radius(p, &q_abs);
    if !big_r.is_finite() {
        return Verdict::Undecided;
    }
    let tau_max = terms.iter().map(|t| t.1).fold(0.0f64, f64::max);
    let f = |s: Complex64| {
        terms.iter().fold(horner(p, s), |acc, (q, tau)| {
            acc + horner(q, s) * (-tau * s).exp()
        })
    };
    let n = p.len() - 1;
    let mut budget = 4_000_000usize;
    let axis_pieces = (128.0 + 16.0 * n as f64 + 8.0 * big_r * tau_max).min(2e6) as usize;
    // ω = R(1 − t)³: pieces dense near ω = 0, where the roots of the plant's scale sit (R
    // can be far beyond it, e.g. past a fast derivative-filter pole).
    let axis = |t: f64| Complex64::new(0.0, big_r * (1.0 - t).powi(3));
    let arc = |t: f64| Complex64::from_polar(big_r, 0.5 * std::f64::consts::PI * t);
    let Some(a1) = phase_change(&f, &axis, axis_pieces, &mut budget) else {
        return Verdict::Undecided;
    };
    let Some(a2) = phase_change(&f, &arc, 16 + 4 * n, &mut budget) else {
        return Verdict::Undecided;
    };
    let w = (a1 + a2) / std::f64::consts::PI; // 2·(a1 + a2)/(2π)
    let c = w.round();
    if (w - c).abs() > 1e-3 || c < 0.0 {
        return Verdict::Undecided;
    }
    if c == 0.0 {
        Verdict::Stable
    } else {
        Verdict::Unstable(c as usize)
    }
}

/// Ascending product of two polynomials.
pub fn mul(a: &[f64], b: &[f64]) -> Vec<f64> {
    let mut c = vec![0.0; a.len() + b.len() - 1];
    for (i, x) in a.iter().enumerate() {
        for (j, y) in b.iter().enumerate() {
            c[i + j] += x * y;
        }
    }
    c
}

/// The PID loop's characteristic quasi-polynomial `(P, Q)` for `C = kp + ki/s + kd s/(1 +
/// T_f s)` on `N/D·e^(−τs)`: `P = s(1 + T_f s)D`, `Q = [kp s(1 + T_f s) + ki(1 + T_f s) +
/// kd s²]N` (T_f = 0: `P = sD`, `Q = (kd s² + kp s + ki)N`). With ki = 0 both carry the
/// factor s (the integral state feeds nothing): it is divided out.
pub fn pid_quasi_poly(
    den: &[f64],
    num: &[f64],
    kp: f64,
    ki: f64,
    kd: f64,
    tf: f64,
) -> (Vec<f64>, Vec<f64>) {
    let lag = [1.0, tf];
    let s = [0.0, 1.0];
    let mut c = vec![0.0; 3];
    // kp s(1 + T_f s) + ki(1 + T_f s) + kd s²
    c[0] += ki;
    c[1] += ki * tf + kp;
    c[2] += kp * tf + kd;
    let mut p = mul(&mul(&s, &lag), den);
    let mut q = mul(&c, num);
    if ki == 0.0 {
        p.remove(0);
        q.remove(0);
    }
    trim(&mut p);
    trim(&mut q);
    (p, q)
}

fn trim(p: &mut Vec<f64>) {
    while p.len() > 1 && *p.last().unwrap() == 0.0 {
        p.pop();
    }
}

/// Lemma 1: `α/(s − a)·e^(−τs)`, a > 0, α > 0, is stabilised exactly by
/// `a/α < k < √(a² + ω²)/α`, ω ∈ (0, π/(2τ)) solving `tan ωτ = ω/a`; empty iff `aτ ≥ 1`.
/// The root of `a sin ωτ − ω cos ωτ` is bracketed (negative near 0 when aτ < 1, `a` at
/// π/(2τ)) and bisected to the last bit.
pub fn first_order_set(alpha: f64, a: f64, tau: f64) -> Option<(f64, f64)> {
    if a * tau >= 1.0 {
        return None;
    }
    if tau == 0.0 {
        return Some((a / alpha, f64::INFINITY));
    }
    let g = |w: f64| a * (w * tau).sin() - w * (w * tau).cos();
    let mut hi = std::f64::consts::FRAC_PI_2 / tau;
    // Move lo off 0 to a point where g < 0 (g ≈ ω(aτ − 1) near 0).
    let mut t = hi * 1e-3;
    while g(t) >= 0.0 && t > hi * 1e-12 {
        t *= 0.5;
    }
    let mut lo = t;
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid == lo || mid == hi {
            break;
        }
        if g(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let w = 0.5 * (lo + hi);
    Some((a / alpha, (a * a + w * w).sqrt() / alpha))
}
