//! Grid of the spectral abscissa, crossings refined by Newton on `det Δ(jω; p) = 0`, and the
//! stable intervals between them (module docs of [`super`], Method).

use super::family::Family;
use super::{Boundary, Direction, Mismatch, ParameterRobustness, RobustInterval};
use crate::error::{Error, Result};
use crate::lti::DelayEquation;
use crate::num::{ComplexLu as Lu, bracketed_root};
use crate::stability::roots::{RootsOptions, rightmost_roots};
use num_complex::Complex64;
use rayon::prelude::*;

/// σ and the rightmost root (Im ≥ 0) at `p`.
pub(super) fn sigma_at(fam: &Family, p: f64) -> Result<(f64, Complex64)> {
    let eq = fam.equation(p)?;
    let r = rightmost_roots(
        &eq,
        &RootsOptions {
            count: 1,
            nodes: None,
        },
    )?;
    let s = r
        .roots
        .first()
        .map(|c| Complex64::new(c.s.re, c.s.im.abs()))
        .unwrap_or(Complex64::new(r.spectral_abscissa, 0.0));
    Ok((r.spectral_abscissa, s))
}

/// Row-major `Δ(s)` of an equation.
pub(super) fn char_rows(eq: &DelayEquation, s: Complex64) -> Vec<Complex64> {
    let m = eq.char_matrix(s);
    let d = m.nrows();
    (0..d * d).map(|k| m[(k / d, k % d)]).collect()
}

/// Row-major `∂Δ/∂s = I + Σ τ_j A_j e^(−sτ_j)`.
pub(super) fn dchar_ds(eq: &DelayEquation, s: Complex64) -> Vec<Complex64> {
    let d = eq.dim();
    let mut m = vec![Complex64::new(0.0, 0.0); d * d];
    for i in 0..d {
        m[i * d + i] = Complex64::new(1.0, 0.0);
    }
    for (t, a) in eq.delayed() {
        let e = (-s * *t).exp() * *t;
        for k in 0..d * d {
            m[k] += e * a[(k / d, k % d)];
        }
    }
    m
}

/// Relative residual `|det Δ(s)| / Π_i ‖S_i‖₂` (Hadamard bound, as in `roots`).
pub(super) fn residual(eq: &DelayEquation, s: Complex64) -> f64 {
    let d = eq.dim();
    let m = char_rows(eq, s);
    let det = Lu::new(m, d, 0.0).map_or(0.0, |lu| lu.det().norm());
    let mut scale = 1.0;
    for i in 0..d {
        let mut row = 0.0;
        for j in 0..d {
            let mut v = eq.a0()[(i, j)].abs() + if i == j { s.norm() } else { 0.0 };
            for (t, a) in eq.delayed() {
                v += a[(i, j)].abs() * (-s.re * t).exp();
            }
            row += v * v;
        }
        scale *= row.sqrt();
    }
    if scale > 0.0 { det / scale } else { det }
}

/// `(L_s, L_p)` at (ω, p), or None if Δ is exactly singular there.
pub(super) fn log_derivs(fam: &Family, w: f64, p: f64) -> Result<Option<(Complex64, Complex64)>> {
    let s = Complex64::new(0.0, w);
    let eq = fam.equation(p)?;
    let d = eq.dim();
    let Some(lu) = Lu::new(char_rows(&eq, s), d, 0.0) else {
        return Ok(None);
    };
    let ls = lu.trace_solve(&dchar_ds(&eq, s));
    let lp = lu.trace_solve(&fam.dchar(p, s)?);
    Ok(Some((ls, lp)))
}

/// Newton on `det Δ(jω; p) = 0` in (ω, p); `Some((ω, p))` when it converges inside the cell.
pub(super) fn newton_crossing(
    fam: &Family,
    w0: f64,
    p0: f64,
    cell: (f64, f64),
) -> Result<Option<(f64, f64)>> {
    let width = cell.1 - cell.0;
    let (mut w, mut p) = (w0, p0);
    let mut converged = false;
    for _ in 0..60 {
        let Some((ls, lp)) = log_derivs(fam, w, p)? else {
            converged = true;
            break;
        };
        // Re/Im of 1 + j L_s δω + L_p δp = 0.
        let (a11, a12, a21, a22) = (-ls.im, lp.re, ls.re, lp.im);
        let det = a11 * a22 - a12 * a21;
        if !(det.is_finite() && det != 0.0) {
            return Ok(None);
        }
        let mut dw = -a22 / det;
        let mut dp = a21 / det;
        if !(dw.is_finite() && dp.is_finite()) {
            return Ok(None);
        }
        let lim = 2.0 * width;
        if dp.abs() > lim {
            let f = lim / dp.abs();
            dw *= f;
            dp *= f;
        }
        w += dw;
        p = (p + dp).max(fam.min_param());
        if dw.abs() <= 1e-14 * (1.0 + w.abs()) && dp.abs() <= 1e-14 * (p.abs() + width) {
            converged = true;
            break;
        }
    }
    let slack = 1e-6 * width.max(f64::EPSILON);
    if converged && p >= cell.0 - slack && p <= cell.1 + slack {
        Ok(Some((w.abs(), p)))
    } else {
        Ok(None)
    }
}

/// A real root crossing: `det Δ(0; p)` (real) changes sign on the cell; the root of that sign
/// change by [`crate::num::bracketed_root`], to a few ulps of `p`.
pub(super) fn real_crossing(fam: &Family, cell: (f64, f64)) -> Result<Option<f64>> {
    let failure = std::cell::Cell::new(None);
    let g = |p: f64| -> f64 {
        let det = fam.equation(p).map(|eq| {
            let d = eq.dim();
            Lu::new(char_rows(&eq, Complex64::new(0.0, 0.0)), d, 0.0).map_or(0.0, |lu| lu.det().re)
        });
        det.unwrap_or_else(|e| {
            let first = failure.take().unwrap_or(e);
            failure.set(Some(first));
            f64::NAN
        })
    };
    let (lo, hi) = cell;
    let (glo, ghi) = (g(lo), g(hi));
    if let Some(e) = failure.take() {
        return Err(e);
    }
    if glo == 0.0 {
        return Ok(Some(lo));
    }
    if ghi == 0.0 {
        return Ok(Some(hi));
    }
    if glo.signum() == ghi.signum() {
        return Ok(None);
    }
    let tol = 4.0 * f64::EPSILON * lo.abs().max(hi.abs()).max(f64::MIN_POSITIVE);
    let p = bracketed_root(g, lo, hi, tol)?;
    match failure.take() {
        Some(e) => Err(e),
        None => Ok(Some(p)),
    }
}

/// One grid sample.
#[derive(Clone, Copy)]
pub(super) struct GridPoint {
    p: f64,
    sigma: f64,
    root: Complex64,
}

/// Refines the boundary inside the cell `[a, b]` whose σ signs differ.
pub(super) fn refine_boundary(fam: &Family, a: GridPoint, b: GridPoint) -> Result<Boundary> {
    let direction = if a.sigma < 0.0 {
        Direction::Destabilizing
    } else {
        Direction::Stabilizing
    };
    let (mut a, mut b) = (a, b);
    let mut found = None;
    for attempt in 0..2 {
        let unstable = if a.sigma >= 0.0 { a } else { b };
        let cell = (a.p, b.p);
        let guess = if a.sigma != b.sigma {
            (a.p + (b.p - a.p) * a.sigma / (a.sigma - b.sigma)).clamp(a.p, b.p)
        } else {
            0.5 * (a.p + b.p)
        };
        let w0 = unstable.root.im;
        let real = w0 <= 1e-7 * (1.0 + unstable.root.norm());
        if real && let Some(p) = real_crossing(fam, cell)? {
            found = Some((0.0, p));
            break;
        }
        if let Some(x) = newton_crossing(fam, w0.max(0.0), guess, cell)? {
            found = Some(x);
            break;
        }
        if attempt == 0 {
            // Bisect σ to isolate the first crossing, then retry from the narrowed cell.
            let target = b.p - a.p;
            while b.p - a.p > 1e-7 * target {
                let m = 0.5 * (a.p + b.p);
                let (sigma, root) = sigma_at(fam, m)?;
                let g = GridPoint { p: m, sigma, root };
                if (g.sigma < 0.0) == (a.sigma < 0.0) {
                    a = g;
                } else {
                    b = g;
                }
            }
        }
    }
    let (omega, value, refined) = match found {
        Some((w, p)) => (w, p, true),
        None => {
            let unstable = if a.sigma >= 0.0 { a } else { b };
            (unstable.root.im.abs(), 0.5 * (a.p + b.p), false)
        }
    };
    let eq = fam.equation(value)?;
    let s = Complex64::new(0.0, omega);
    let res = residual(&eq, s);
    let mut crossing_speed = f64::NAN;
    for nudge in [0.0, 1e-12, 1e-10] {
        if let Some((ls, lp)) = log_derivs(fam, omega + nudge * (1.0 + omega), value)? {
            crossing_speed = (-lp / ls).re;
            break;
        }
    }
    Ok(Boundary {
        value,
        omega,
        direction,
        crossing_speed,
        residual: res,
        refined,
    })
}

/// Grid, crossings and intervals of a family over `range`.
pub(super) fn analyze(
    fam: &Family,
    parameter: Mismatch,
    nominal: f64,
    range: (f64, f64),
    points: usize,
) -> Result<ParameterRobustness> {
    let grid: Vec<f64> = (0..points)
        .map(|i| range.0 + (range.1 - range.0) * i as f64 / (points - 1) as f64)
        .collect();
    let samples: Vec<GridPoint> = grid
        .par_iter()
        .map(|&p| sigma_at(fam, p).map(|(sigma, root)| GridPoint { p, sigma, root }))
        .collect::<Result<_>>()?;
    let cells: Vec<usize> = (0..points - 1)
        .filter(|&i| (samples[i].sigma < 0.0) != (samples[i + 1].sigma < 0.0))
        .collect();
    let boundaries: Vec<Boundary> = cells
        .par_iter()
        .map(|&i| refine_boundary(fam, samples[i], samples[i + 1]))
        .collect::<Result<_>>()?;
    let mut intervals = Vec::new();
    let mut start = (samples[0].sigma < 0.0).then_some((range.0, None));
    for b in &boundaries {
        match b.direction {
            Direction::Destabilizing => {
                if let Some((lo, lo_omega)) = start.take() {
                    intervals.push(RobustInterval {
                        lo,
                        hi: Some(b.value),
                        lo_omega,
                        hi_omega: Some(b.omega),
                    });
                }
            }
            Direction::Stabilizing => start = Some((b.value, Some(b.omega))),
        }
    }
    if let Some((lo, lo_omega)) = start {
        intervals.push(RobustInterval {
            lo,
            hi: None,
            lo_omega,
            hi_omega: None,
        });
    }
    let mut curve: Vec<(f64, f64)> = samples.iter().map(|g| (g.p, g.sigma)).collect();
    curve.extend(boundaries.iter().map(|b| (b.value, 0.0)));
    curve.sort_by(|x, y| x.0.total_cmp(&y.0));
    let nominal_interval = intervals.iter().copied().find(|iv| iv.contains(nominal));
    Ok(ParameterRobustness {
        parameter,
        nominal,
        range,
        intervals,
        boundaries,
        nominal_interval,
        curve,
        unstable_beyond: None,
    })
}

/// Most grid points per mismatch parameter of a robustness analysis (each point is one exact
/// stability check); more is refused as an input error naming this limit.
pub const MAX_ROBUST_POINTS: usize = 100_000;

pub(super) fn check_points(points: usize) -> Result<()> {
    if !(3..=MAX_ROBUST_POINTS).contains(&points) {
        return Err(Error::invalid(
            "points",
            format!("must be between 3 and MAX_ROBUST_POINTS = {MAX_ROBUST_POINTS}, got {points}"),
        ));
    }
    Ok(())
}
