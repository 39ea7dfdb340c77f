//! Nelder–Mead on a cost that is +∞ outside the feasible set (private; to be replaced by the
//! `num` minimiser).

/// Minimises `f` from `x0` (initial simplex steps `rel·max(|x0ᵢ|, 1e-3)`), at most `max_eval`
/// evaluations; returns the best point and value (never worse than `f(x0)`).
pub(crate) fn nelder_mead(
    f: &dyn Fn(&[f64]) -> f64,
    x0: &[f64],
    rel: f64,
    max_eval: usize,
) -> (Vec<f64>, f64) {
    let n = x0.len();
    let mut pts: Vec<(Vec<f64>, f64)> = vec![(x0.to_vec(), f(x0))];
    for i in 0..n {
        let mut x = x0.to_vec();
        x[i] += rel * x0[i].abs().max(1e-3);
        let fx = f(&x);
        pts.push((x, fx));
    }
    let mut evals = n + 1;
    while evals < max_eval {
        pts.sort_by(|a, b| a.1.total_cmp(&b.1));
        let (best, worst) = (pts[0].1, pts[n].1);
        if best.is_finite() && (worst - best).abs() <= 1e-12 * best.abs().max(1e-12) {
            break;
        }
        let c: Vec<f64> = (0..n)
            .map(|j| pts[..n].iter().map(|p| p.0[j]).sum::<f64>() / n as f64)
            .collect();
        let at = |t: f64| -> Vec<f64> { (0..n).map(|j| c[j] + t * (pts[n].0[j] - c[j])).collect() };
        let xr = at(-1.0);
        let fr = f(&xr);
        evals += 1;
        if fr < pts[0].1 {
            let xe = at(-2.0);
            let fe = f(&xe);
            evals += 1;
            pts[n] = if fe < fr { (xe, fe) } else { (xr, fr) };
        } else if fr < pts[n - 1].1 {
            pts[n] = (xr, fr);
        } else {
            let xc = at(0.5);
            let fc = f(&xc);
            evals += 1;
            if fc < pts[n].1 {
                pts[n] = (xc, fc);
            } else {
                let x0 = pts[0].0.clone();
                for p in pts.iter_mut().skip(1) {
                    let x: Vec<f64> = (0..n).map(|j| x0[j] + 0.5 * (p.0[j] - x0[j])).collect();
                    let fx = f(&x);
                    *p = (x, fx);
                }
                evals += n;
            }
        }
    }
    pts.sort_by(|a, b| a.1.total_cmp(&b.1));
    pts.swap_remove(0)
}

#[cfg(test)]
mod tests {
    /// Source: the Rosenbrock function's minimum at (1, 1) (closed form).
    #[test]
    fn rosenbrock() {
        let f = |x: &[f64]| (1.0 - x[0]).powi(2) + 100.0 * (x[1] - x[0] * x[0]).powi(2);
        let (x, fx) = super::nelder_mead(&f, &[-1.2, 1.0], 0.1, 4000);
        assert!(fx < 1e-8 && (x[0] - 1.0).abs() < 1e-3, "{x:?} {fx}");
    }
}
