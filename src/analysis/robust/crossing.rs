//! Grid of the spectral abscissa, crossings refined by Newton on `det Δ(jω; p) = 0`, and the
//! stable intervals between them (module docs of [`super`], Method).

use super::family::Family;
use super::{Boundary, Direction, Mismatch, ParameterRobustness, RobustInterval, UndecidedPoint};
use crate::error::Param;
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

/// Grid, crossings and intervals of a family over `range`. A grid point whose σ cannot be
/// computed (or a cell whose crossing cannot be refined) is undecided: it is reported, and no
/// stable interval is claimed across it (an interval next to it ends, or starts, at the last
/// decided stable grid point, without a crossing frequency).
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
    let samples: Vec<std::result::Result<GridPoint, Error>> = grid
        .par_iter()
        .map(|&p| sigma_at(fam, p).map(|(sigma, root)| GridPoint { p, sigma, root }))
        .collect();
    let mut undecided: Vec<UndecidedPoint> = samples
        .iter()
        .zip(&grid)
        .filter_map(|(g, &p)| {
            g.as_ref().err().map(|e| UndecidedPoint {
                value: p,
                reason: e.kind(),
                error: e.to_string(),
            })
        })
        .collect();
    let ok = |i: usize| samples[i].as_ref().ok().copied();
    let cells: Vec<(usize, GridPoint, GridPoint)> = (0..points - 1)
        .filter_map(|i| match (ok(i), ok(i + 1)) {
            (Some(a), Some(b)) if (a.sigma < 0.0) != (b.sigma < 0.0) => Some((i, a, b)),
            _ => None,
        })
        .collect();
    let refined: Vec<(usize, std::result::Result<Boundary, Error>)> = cells
        .par_iter()
        .map(|&(i, a, b)| (i, refine_boundary(fam, a, b)))
        .collect();
    let mut boundaries = Vec::new();
    // Per cell i (between grid i and i + 1): a refined boundary, or undecided.
    let mut cell_boundary: Vec<Option<Boundary>> = vec![None; points - 1];
    let mut cell_undecided = vec![false; points - 1];
    for (i, r) in refined {
        match r {
            Ok(b) => {
                cell_boundary[i] = Some(b);
                boundaries.push(b);
            }
            Err(e) => {
                cell_undecided[i] = true;
                undecided.push(UndecidedPoint {
                    value: 0.5 * (grid[i] + grid[i + 1]),
                    reason: e.kind(),
                    error: e.to_string(),
                });
            }
        }
    }
    undecided.sort_by(|a, b| a.value.total_cmp(&b.value));
    let decided: Vec<Option<(f64, f64)>> =
        (0..points).map(|i| ok(i).map(|g| (g.p, g.sigma))).collect();
    let intervals = stable_runs(&decided, &cell_boundary, &cell_undecided);
    let mut curve: Vec<(f64, f64)> = samples
        .iter()
        .filter_map(|g| g.as_ref().ok().map(|g| (g.p, g.sigma)))
        .collect();
    curve.extend(boundaries.iter().map(|b| (b.value, 0.0)));
    curve.sort_by(|x, y| x.0.total_cmp(&y.0));
    let nominal_interval = intervals.iter().copied().find(|iv| iv.contains(nominal));
    Ok(ParameterRobustness {
        parameter,
        name: None,
        nominal,
        range,
        intervals,
        boundaries,
        nominal_interval,
        curve,
        unstable_beyond: None,
        undecided,
    })
}

/// The stable intervals from the grid's decided points `(p, σ)` (`None`: undecided) and, per
/// cell between neighbours, its refined boundary or whether it is undecided: runs between
/// crossings, cut at every undecided point or cell.
fn stable_runs(
    pts: &[Option<(f64, f64)>],
    cell_boundary: &[Option<Boundary>],
    cell_undecided: &[bool],
) -> Vec<RobustInterval> {
    // Ends the open run at its last decided stable point (an undecided point or cell follows).
    fn cut(
        start: &mut Option<(f64, Option<f64>)>,
        last_stable: Option<f64>,
        intervals: &mut Vec<RobustInterval>,
    ) {
        if let (Some((lo, lo_omega)), Some(hi)) = (start.take(), last_stable) {
            intervals.push(RobustInterval {
                lo,
                hi: Some(hi),
                lo_omega,
                hi_omega: None,
            });
        }
    }
    let mut intervals = Vec::new();
    // The open stable run: its start and the crossing frequency there (None: range start or
    // after an undecided point).
    let mut start: Option<(f64, Option<f64>)> = None;
    let mut last_stable: Option<f64> = None;
    let points = pts.len();
    for i in 0..points {
        match pts[i] {
            None => {
                cut(&mut start, last_stable, &mut intervals);
                last_stable = None;
            }
            Some((p, sigma)) => {
                if sigma < 0.0 {
                    if start.is_none() && (i == 0 || pts[i - 1].is_none()) {
                        start = Some((p, None));
                    }
                    last_stable = Some(p);
                }
            }
        }
        if i + 1 == points {
            break;
        }
        if cell_undecided[i] {
            cut(&mut start, last_stable, &mut intervals);
            // The next grid point, if stable, starts a run without a crossing.
            if let Some((p, sigma)) = pts[i + 1]
                && sigma < 0.0
            {
                start = Some((p, None));
            }
        } else if let Some(b) = cell_boundary[i] {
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
    }
    if let Some((lo, lo_omega)) = start {
        intervals.push(RobustInterval {
            lo,
            hi: None,
            lo_omega,
            hi_omega: None,
        });
    }
    intervals
}

/// Most grid points per mismatch parameter of a robustness analysis (each point is one exact
/// stability check); more is refused as an input error naming this limit.
pub const MAX_ROBUST_POINTS: usize = 100_000;

pub(super) fn check_points(points: usize) -> Result<()> {
    if !(3..=MAX_ROBUST_POINTS).contains(&points) {
        return Err(Error::invalid(
            Param::CrossingPoints,
            format!("must be between 3 and {MAX_ROBUST_POINTS}, got {points}"),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn crossing(value: f64, direction: Direction) -> Option<Boundary> {
        Some(Boundary {
            value,
            omega: 1.0,
            direction,
            crossing_speed: 0.0,
            residual: 0.0,
            refined: true,
        })
    }

    /// Grid 0..=9: stable 0–2, a crossing at 2.5, unstable 3, stabilising crossing at 3.5,
    /// stable 4–5, undecided 6, stable 7–9. Expected by hand: [0, 2.5], [3.5, 5], [7, end):
    /// the stable run is cut at the undecided point, never bridged over it.
    #[test]
    fn no_interval_is_claimed_across_an_undecided_point() {
        let sig = [
            -1.0,
            -1.0,
            -1.0,
            1.0,
            -1.0,
            -1.0,
            f64::NAN,
            -1.0,
            -1.0,
            -1.0,
        ];
        let pts: Vec<Option<(f64, f64)>> = sig
            .iter()
            .enumerate()
            .map(|(i, &s)| (!s.is_nan()).then_some((i as f64, s)))
            .collect();
        let mut cells = vec![None; 9];
        cells[2] = crossing(2.5, Direction::Destabilizing);
        cells[3] = crossing(3.5, Direction::Stabilizing);
        let iv = stable_runs(&pts, &cells, &[false; 9]);
        let got: Vec<(f64, Option<f64>)> = iv.iter().map(|i| (i.lo, i.hi)).collect();
        assert_eq!(got, vec![(0.0, Some(2.5)), (3.5, Some(5.0)), (7.0, None)]);
        assert_eq!(iv[1].hi_omega, None);
        assert_eq!(iv[2].lo_omega, None);
        // An undecided cell (its crossing not refined) cuts the same way.
        let pts: Vec<Option<(f64, f64)>> = (0..4).map(|i| Some((i as f64, -1.0))).collect();
        let iv = stable_runs(&pts, &[None; 3], &[false, true, false]);
        let got: Vec<(f64, Option<f64>)> = iv.iter().map(|i| (i.lo, i.hi)).collect();
        assert_eq!(got, vec![(0.0, Some(1.0)), (2.0, None)]);
    }
}
