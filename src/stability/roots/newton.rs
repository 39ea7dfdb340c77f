//! Characteristic functions and their Newton refinement (step 2 of the method in
//! [`super`]).

use super::*;
use crate::lti::Plant;

/// A characteristic function: value (for the argument principle), Newton step, residual.
pub(super) trait CharFn {
    fn value(&self, s: Complex64) -> Complex64;
    /// `f(s)/f'(s)`; `None` when it cannot be formed.
    fn newton_step(&self, s: Complex64) -> Option<Complex64>;
    fn residual(&self, s: Complex64) -> f64;
    /// `f(s)` and its logarithmic derivative `f'(s)/f(s)` (`None` when it cannot be formed),
    /// from one evaluation.
    fn value_log_d(&self, s: Complex64) -> (Complex64, Option<Complex64>);
}

/// `Q(s)` of the static loop.
pub(super) struct QuasiFn<'a> {
    pub(super) q: QuasiPoly,
    /// The plant, when its factored form should be used.
    pub(super) plant: Option<&'a Plant>,
    pub(super) k: f64,
}

impl QuasiFn<'_> {
    fn eval_d(&self, s: Complex64) -> (Complex64, Complex64) {
        let Some(plant) = self.plant.filter(|p| p.factored().is_some()) else {
            return self.q.eval_d(s);
        };
        let (d, dd) = plant.eval_den_d(s);
        let (n, dn) = plant.eval_num_d(s);
        let tau = plant.delay();
        let e = (-s * tau).exp() * self.k;
        (d + n * e, dd + (dn - n * tau) * e)
    }
}

impl CharFn for QuasiFn<'_> {
    fn value(&self, s: Complex64) -> Complex64 {
        self.eval_d(s).0
    }
    fn newton_step(&self, s: Complex64) -> Option<Complex64> {
        let (v, d) = self.eval_d(s);
        if v == Complex64::new(0.0, 0.0) {
            return Some(v);
        }
        let st = v / d;
        st.is_finite().then_some(st)
    }
    fn value_log_d(&self, s: Complex64) -> (Complex64, Option<Complex64>) {
        let (v, d) = self.eval_d(s);
        let g = d / v;
        (v, g.is_finite().then_some(g))
    }
    fn residual(&self, s: Complex64) -> f64 {
        let sc = self.q.scale_at(s);
        if sc > 0.0 {
            self.value(s).norm() / sc
        } else {
            0.0
        }
    }
}

/// `det Δ(s)` of a general equation.
pub(super) struct DetFn<'a> {
    eq: &'a DelayEquation,
    /// An orthonormal basis `P` (d × r, column-major) of the joint column space of the `A_j`.
    cols: Vec<Vec<f64>>,
    /// `τ_j Pᵀ A_j` (r × d, row-major) for each delayed term.
    proj: Vec<Vec<f64>>,
}

impl<'a> DetFn<'a> {
    pub(super) fn new(eq: &'a DelayEquation) -> Self {
        let d = eq.dim();
        // The column space of the A_j is the row space of the A_jᵀ.
        let tr = |a: &Mat<f64>| Mat::<f64>::from_fn(d, d, |i, j| a[(j, i)]);
        let cols: Vec<Vec<f64>> = DelayEquation::new(
            Mat::zeros(d, d),
            eq.delayed().iter().map(|(t, a)| (*t, tr(a))).collect(),
        )
        .map(|t| {
            let q = history_basis(&t);
            (0..q.ncols())
                .map(|c| (0..d).map(|i| q[(i, c)]).collect())
                .collect()
        })
        .unwrap_or_default();
        let proj = eq
            .delayed()
            .iter()
            .map(|(t, a)| {
                let mut m = vec![0.0; cols.len() * d];
                for (c, p) in cols.iter().enumerate() {
                    for j in 0..d {
                        m[c * d + j] = t * (0..d).map(|i| p[i] * a[(i, j)]).sum::<f64>();
                    }
                }
                m
            })
            .collect();
        DetFn { eq, cols, proj }
    }

    /// `(det Δ)'/det Δ = trace(Δ⁻¹ Δ')` with `Δ' = I + Σ τ_j e^(−sτ_j) A_j`, from the LU of
    /// `Δ(s)`: `trace(Δ⁻¹)` from the inverses of the triangular factors (d³/3 operations
    /// instead of d solves, d³), and `trace(Δ⁻¹ A_j) = trace(Pᵀ A_j Δ⁻¹ P)` from r solves
    /// (`A_j = P Pᵀ A_j`; r = 1 for the static loop and the predictor).
    fn log_d(&self, lu: &ComplexLu, s: Complex64) -> Complex64 {
        let d = self.eq.dim();
        let f = lu.factors();
        let piv = lu.pivots();
        let zero = Complex64::new(0.0, 0.0);
        // L⁻¹ (unit lower) and U⁻¹ (upper), row-major.
        let mut li = vec![zero; d * d];
        for m in 0..d {
            li[m * d + m] = Complex64::new(1.0, 0.0);
            for k in m + 1..d {
                let mut v = zero;
                for l in m..k {
                    v -= f[k * d + l] * li[l * d + m];
                }
                li[k * d + m] = v;
            }
        }
        let mut ui = vec![zero; d * d];
        for j in 0..d {
            ui[j * d + j] = f[j * d + j].inv();
            for k in j + 1..d {
                let mut v = zero;
                for l in j..k {
                    v -= ui[j * d + l] * f[l * d + k];
                }
                ui[j * d + k] = v / f[k * d + k];
            }
        }
        // Δ⁻¹ = U⁻¹ L⁻¹ P, P e_j = e_m with piv[m] = j.
        let mut g = zero;
        for (m, &j) in piv.iter().enumerate() {
            for k in j.max(m)..d {
                g += ui[j * d + k] * li[k * d + m];
            }
        }
        if self.cols.is_empty() {
            return g;
        }
        // X = Δ⁻¹ P (d × r).
        let xs: Vec<Vec<Complex64>> = self
            .cols
            .iter()
            .map(|p| {
                let b: Vec<Complex64> = p.iter().map(|v| Complex64::new(*v, 0.0)).collect();
                lu.solve(&b)
            })
            .collect();
        let r = self.cols.len();
        for ((t, _), pa) in self.eq.delayed().iter().zip(&self.proj) {
            let e = (-s * *t).exp();
            let mut tr = zero;
            for c in 0..r {
                for (i, x) in xs[c].iter().enumerate() {
                    tr += x * pa[c * d + i];
                }
            }
            g += e * tr;
        }
        g
    }
}

impl CharFn for DetFn<'_> {
    fn value(&self, s: Complex64) -> Complex64 {
        let d = self.eq.dim();
        let mut m = vec![Complex64::new(0.0, 0.0); d * d];
        self.eq.fill_char(s, &mut m, None);
        ComplexLu::new(m, d, 0.0).map_or(Complex64::new(0.0, 0.0), |lu| lu.det())
    }
    fn newton_step(&self, s: Complex64) -> Option<Complex64> {
        let d = self.eq.dim();
        let mut m = vec![Complex64::new(0.0, 0.0); d * d];
        self.eq.fill_char(s, &mut m, None);
        let Some(lu) = ComplexLu::new(m, d, 0.0) else {
            return Some(Complex64::new(0.0, 0.0)); // exactly singular: at a root
        };
        // (det Δ)'/det Δ = trace(Δ⁻¹ Δ').
        let st = self.log_d(&lu, s).inv();
        st.is_finite().then_some(st)
    }
    fn value_log_d(&self, s: Complex64) -> (Complex64, Option<Complex64>) {
        let d = self.eq.dim();
        let mut m = vec![Complex64::new(0.0, 0.0); d * d];
        self.eq.fill_char(s, &mut m, None);
        let Some(lu) = ComplexLu::new(m, d, 0.0) else {
            return (Complex64::new(0.0, 0.0), None);
        };
        let g = self.log_d(&lu, s);
        (lu.det(), g.is_finite().then_some(g))
    }
    fn residual(&self, s: Complex64) -> f64 {
        let eq = self.eq;
        let d = eq.dim();
        let ex: Vec<f64> = eq
            .delayed()
            .iter()
            .map(|(t, _)| (-s.re * t).exp())
            .collect();
        let mut scale = 1.0;
        for i in 0..d {
            let mut row = 0.0;
            for j in 0..d {
                let mut v = eq.a0()[(i, j)].abs();
                if i == j {
                    v += s.norm();
                }
                for ((_, a), e) in eq.delayed().iter().zip(&ex) {
                    v += a[(i, j)].abs() * e;
                }
                row += v * v;
            }
            scale *= row.sqrt();
        }
        let v = self.value(s).norm();
        if scale > 0.0 { v / scale } else { v }
    }
}

/// Newton on `f` from `s0`; `None` unless the residual ends ≤ [`RESIDUAL_OK`].
pub(super) fn newton<F: CharFn>(f: &F, s0: Complex64) -> Option<CharRoot> {
    let mut s = s0;
    let lim = 1e3 * (1.0 + s0.norm());
    let mut small = 0;
    for _ in 0..60 {
        // No step (e.g. `Δ(s)⁻¹` overflows at a root hit to machine precision): the residual
        // below decides.
        let Some(st) = f.newton_step(s) else { break };
        s -= st;
        if !s.is_finite() || s.norm() > lim {
            return None;
        }
        if st.norm() <= 1e-14 * (1.0 + s.norm()) {
            small += 1;
            if small >= 2 {
                break;
            }
        }
    }
    if s.im.abs() <= 1e-13 * (1.0 + s.norm()) {
        s.im = 0.0;
    }
    let residual = f.residual(s);
    (residual <= RESIDUAL_OK).then_some(CharRoot {
        s,
        residual,
        multiplicity: 1,
    })
}

/// Refines approximations in order of decreasing real part (those with `Im ≥ 0`; conjugates are
/// added) until `want` distinct roots are found. Returns distinct roots, sorted, with the
/// number of starts that converged to each (a multiplicity hint).
pub(super) fn refine<F: CharFn>(f: &F, ev: &[Complex64], want: usize) -> Vec<(CharRoot, usize)> {
    let mut cand: Vec<Complex64> = ev
        .iter()
        .copied()
        .filter(|z| z.im >= -1e-12 * (1.0 + z.norm()))
        .collect();
    cand.sort_by(|a, b| b.re.total_cmp(&a.re));
    let mut out: Vec<(CharRoot, usize)> = Vec::new();
    let limit = want.saturating_mul(3).saturating_add(20).saturating_mul(4);
    for (i, &z) in cand.iter().enumerate() {
        if i >= limit {
            break;
        }
        // Enough roots, and no start left right of the `want`-th: done. A start right of it
        // may still approximate a root further right (spurious eigenvalues of the unresolved
        // spectrum can lie right of the resolved ones and converge to roots far from them).
        if out.len() >= want {
            let mut re: Vec<f64> = out.iter().map(|e| e.0.s.re).collect();
            re.sort_by(|a, b| b.total_cmp(a));
            let w = re[want - 1];
            if z.re < w - 1e-9 * (1.0 + w.abs()) {
                break;
            }
        }
        let Some(r) = newton(f, z) else { continue };
        for s in [r.s, r.s.conj()] {
            if let Some(e) = out.iter_mut().find(|e| same(e.0.s, s)) {
                e.1 += 1;
                if r.residual < e.0.residual {
                    e.0 = CharRoot {
                        s,
                        residual: r.residual,
                        multiplicity: 1,
                    };
                }
            } else {
                out.push((
                    CharRoot {
                        s,
                        residual: r.residual,
                        multiplicity: 1,
                    },
                    1,
                ));
            }
            if r.s.im == 0.0 {
                break;
            }
        }
    }
    out.sort_by(|a, b| cmp_roots(a.0.s, b.0.s));
    // Conjugate partners share the real part exactly.
    out
}

pub(super) fn same(a: Complex64, b: Complex64) -> bool {
    (a - b).norm() <= tol::scaled(tol::SAME_ROOT, a.norm())
}

pub(super) fn cmp_roots(a: Complex64, b: Complex64) -> std::cmp::Ordering {
    b.re.total_cmp(&a.re).then(b.im.total_cmp(&a.im))
}

/// The first `count` roots, extended over conjugates and ties, and the abscissa `σ` of a
/// vertical line separating them from the rest: halfway to the next root found, but never more
/// than `1/τ` (one e-fold of `e^(−sτ)`) left of the last returned root, so that the modulus
/// bound `R(σ)` and the contour stay of the size the returned roots need.
pub(super) fn select(found: &[(CharRoot, usize)], count: usize, tau: f64) -> (Vec<CharRoot>, f64) {
    let mut k = count.min(found.len());
    while k < found.len() {
        let last = found[k - 1].0.s.re;
        if found[k].0.s.re >= last - 1e-9 * (1.0 + last.abs()) {
            k += 1;
        } else {
            break;
        }
    }
    let last = found[k - 1].0.s.re;
    let cap = if tau > 0.0 { 1.0 / tau } else { f64::INFINITY };
    let margin = match found.get(k) {
        Some(next) => 0.5 * (last - next.0.s.re),
        None => 0.5 + 0.25 * last.abs(),
    };
    let sigma = last - margin.min(cap);
    (found[..k].iter().map(|e| e.0).collect(), sigma)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The log-derivative from the triangular inverses and the column basis against
    /// `trace(Δ⁻¹ Δ')` by d solves (a second algorithm), on two delays with full and rank-one
    /// matrices.
    #[test]
    fn log_derivative_matches_trace_solve() {
        let d = 5;
        let a0 = Mat::<f64>::from_fn(d, d, |i, j| ((3 * i + 7 * j) % 11) as f64 - 5.0);
        let a1 = Mat::<f64>::from_fn(d, d, |i, j| (i as f64 + 1.0) * (j as f64 - 2.0) * 0.3);
        let a2 = Mat::<f64>::from_fn(d, d, |i, j| ((i * j + 1) % 4) as f64 - 1.5);
        let eq = DelayEquation::new(a0, vec![(0.7, a1), (1.3, a2)]).unwrap();
        let f = DetFn::new(&eq);
        for s in [
            Complex64::new(0.3, 2.0),
            Complex64::new(-1.5, -7.0),
            Complex64::new(4.0, 0.1),
        ] {
            let mut m = vec![Complex64::new(0.0, 0.0); d * d];
            let mut dm = vec![Complex64::new(0.0, 0.0); d * d];
            eq.fill_char(s, &mut m, Some(&mut dm));
            let lu = ComplexLu::new(m, d, 0.0).unwrap();
            let want = lu.trace_solve(&dm);
            let (v, g) = f.value_log_d(s);
            assert!((v - lu.det()).norm() <= 1e-13 * v.norm());
            let g = g.unwrap();
            assert!(
                (g - want).norm() <= 1e-12 * (1.0 + want.norm()),
                "{g} vs {want}"
            );
        }
    }
}
