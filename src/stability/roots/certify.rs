//! Certification by the argument principle (step 3 of the method in [`super`]): modulus
//! bounds and the winding number of the characteristic function around a rectangle.

use super::*;

/// `R(σ)` for `D(s) + k N(s) e^(−τs)`, `D` monic of degree n: the positive root of
/// `ρⁿ − Σ_{i<n} (|d_i| + |k| e^(−στ) |n_i|) ρⁱ` ([`cauchy_bound`]).
pub(super) fn loop_bound(den: &Poly, num: &Poly, k: f64, tau: f64, sigma: f64) -> f64 {
    let e = k.abs() * (-sigma * tau).exp();
    let c: Vec<f64> = (0..den.degree())
        .map(|i| den.coeff(i).abs() + e * num.coeff(i).abs())
        .collect();
    cauchy_bound(&c)
}

/// The entrywise moduli of `T⁻¹ A0 T` and `T⁻¹ A_j T` for one similarity `T` (the roots do not
/// depend on `T`, the bound [`AbsForm::bound`] does).
pub(super) struct AbsForm {
    d: usize,
    a0: Vec<f64>,
    delayed: Vec<(f64, Vec<f64>)>,
}

impl AbsForm {
    /// `T = I`.
    pub(super) fn of(eq: &DelayEquation) -> AbsForm {
        let d = eq.dim();
        let abs = |m: &Mat<f64>| (0..d * d).map(|k| m[(k / d, k % d)].abs()).collect();
        AbsForm {
            d,
            a0: abs(eq.a0()),
            delayed: eq.delayed().iter().map(|(t, a)| (*t, abs(a))).collect(),
        }
    }

    /// `T = V`, the eigenvectors of `A0` (by inverse iteration), when `A0` has `d` independent
    /// ones: `V⁻¹ A0 V` is diagonal up to rounding, so a state feedback with large gains (a
    /// non-normal `A0` whose large entries cancel in its eigenvalues) no longer inflates the
    /// bound. The rounding of the products, `d ε ‖V⁻¹‖ ‖A‖ ‖V‖` (1-norms), is added to every
    /// entry. `None` when `V` is (numerically) singular.
    pub(super) fn eigenbasis(eq: &DelayEquation) -> Option<AbsForm> {
        let d = eq.dim();
        let c = |x: f64| Complex64::new(x, 0.0);
        let a0: Vec<Complex64> = (0..d * d).map(|k| c(eq.a0()[(k / d, k % d)])).collect();
        let lam = small_eigenvalues((0..d * d).map(|k| eq.a0()[(k / d, k % d)]).collect(), d)?;
        let scale = a0
            .iter()
            .map(|z| z.norm())
            .fold(0.0, f64::max)
            .max(f64::MIN_POSITIVE);
        // Columns of V, row-major.
        let mut v = vec![c(0.0); d * d];
        for (j, l) in lam.iter().enumerate() {
            let mu = l + Complex64::new(1e-10, 1e-10) * (scale + l.norm());
            let mut m = a0.clone();
            for i in 0..d {
                m[i * d + i] -= mu;
            }
            let lu = ComplexLu::new(m, d, 0.0)?;
            let mut x: Vec<Complex64> = (0..d).map(|i| c(1.0 + 0.37 * i as f64)).collect();
            for _ in 0..3 {
                x = lu.solve(&x);
                let n = x.iter().map(|z| z.norm()).fold(0.0, f64::max);
                if !(n.is_finite() && n > 0.0) {
                    return None;
                }
                x.iter_mut().for_each(|z| *z /= n);
            }
            for i in 0..d {
                v[i * d + j] = x[i];
            }
        }
        let lu = ComplexLu::new(v.clone(), d, 1e-12 * d as f64)?;
        let norm1 = |m: &[Complex64]| {
            (0..d)
                .map(|j| (0..d).map(|i| m[i * d + j].norm()).sum::<f64>())
                .fold(0.0, f64::max)
        };
        let mut vinv = vec![c(0.0); d * d];
        let mut col = vec![c(0.0); d];
        let eye: Vec<Complex64> = (0..d * d)
            .map(|k| c(if k / d == k % d { 1.0 } else { 0.0 }))
            .collect();
        for j in 0..d {
            lu.solve_column(&eye, j, &mut col);
            for i in 0..d {
                vinv[i * d + j] = col[i];
            }
        }
        let kappa = norm1(&v) * norm1(&vinv);
        if !kappa.is_finite() {
            return None;
        }
        let transform = |a: &Mat<f64>| -> Option<Vec<f64>> {
            let mut av = vec![c(0.0); d * d];
            for i in 0..d {
                for j in 0..d {
                    av[i * d + j] = (0..d).map(|k| v[k * d + j] * a[(i, k)]).sum();
                }
            }
            let an = (0..d)
                .map(|j| (0..d).map(|i| a[(i, j)].abs()).sum::<f64>())
                .fold(0.0, f64::max);
            let slack = 4.0 * d as f64 * f64::EPSILON * kappa * an;
            let w: Vec<f64> = (0..d * d)
                .map(|k| {
                    let (i, j) = (k / d, k % d);
                    let z: Complex64 = (0..d).map(|l| vinv[i * d + l] * av[l * d + j]).sum();
                    z.norm() + slack
                })
                .collect();
            w.iter().all(|x| x.is_finite()).then_some(w)
        };
        Some(AbsForm {
            d,
            a0: transform(eq.a0())?,
            delayed: eq
                .delayed()
                .iter()
                .map(|(t, a)| Some((*t, transform(a)?)))
                .collect::<Option<Vec<_>>>()?,
        })
    }

    /// `R(σ)`: every root with `Re s ≥ σ` is an eigenvalue of `T⁻¹ M(s) T`,
    /// `M(s) = A0 + Σ A_j e^(−sτ_j)`, and `|T⁻¹ M(s) T| ≤ W(σ) = |T⁻¹A0T| + Σ |T⁻¹A_jT| e^(−στ_j)`
    /// entrywise, so `|s| ≤ ‖D⁻¹ W(σ) D‖` in the 1- and ∞-norms for every positive diagonal `D`.
    /// `D` is an Osborne balancing of `W(σ)` itself (powers of 2, iterated to convergence): for
    /// a companion-like matrix whose last row grows like `e^(−στ)` the balanced norm grows like
    /// its n-th root, as the scalar loop's Cauchy bound does, instead of linearly.
    pub(super) fn bound(&self, sigma: f64) -> f64 {
        let d = self.d;
        let ex: Vec<f64> = self
            .delayed
            .iter()
            .map(|(t, _)| (-sigma * t).exp())
            .collect();
        let mut w = self.a0.clone();
        for ((_, a), e) in self.delayed.iter().zip(&ex) {
            w.iter_mut().zip(a).for_each(|(x, y)| *x += y * e);
        }
        if w.iter().any(|v| !v.is_finite()) {
            return f64::INFINITY;
        }
        let mut dg = vec![1.0f64; d];
        for _ in 0..200 {
            let mut changed = false;
            for i in 0..d {
                let (mut r, mut c) = (0.0, 0.0);
                for j in 0..d {
                    if j != i {
                        r += w[i * d + j] * dg[j];
                        c += w[j * d + i] / dg[j];
                    }
                }
                if r == 0.0 || c == 0.0 {
                    continue;
                }
                // Row sum r/dg[i], column sum c·dg[i]: dg[i] → f·dg[i] with f ≈ √(r/c)/dg[i].
                let (ri, ci) = (r / dg[i], c * dg[i]);
                let f = (ri / ci).sqrt().log2().round().exp2();
                if f != 1.0 && (ri / f + ci * f) < 0.95 * (ri + ci) {
                    dg[i] *= f;
                    changed = true;
                }
            }
            if !changed {
                break;
            }
        }
        let (mut n1, mut ninf) = (0.0f64, 0.0f64);
        for i in 0..d {
            let (mut r, mut c) = (0.0, 0.0);
            for j in 0..d {
                r += w[i * d + j] * dg[j] / dg[i];
                c += w[j * d + i] * dg[i] / dg[j];
            }
            ninf = ninf.max(r);
            n1 = n1.max(c);
        }
        n1.min(ninf)
    }
}

/// `R(σ)` of a general equation: the smallest of the balanced bounds in the original
/// coordinates and in the eigenbasis of `A0`, and [`DelayEquation::modulus_bound`].
pub(super) fn general_bound(eq: &DelayEquation) -> impl Fn(f64) -> f64 + '_ {
    let forms: Vec<AbsForm> = std::iter::once(AbsForm::of(eq))
        .chain(AbsForm::eigenbasis(eq))
        .collect();
    move |sigma| {
        forms
            .iter()
            .map(|f| f.bound(sigma))
            .fold(eq.modulus_bound(sigma), f64::min)
    }
}

/// Checks by the argument principle that exactly the `expected` roots (with multiplicity
/// hints from `found`) lie right of `σ`.
pub(super) fn certify<F: CharFn>(
    f: &F,
    found: &[(CharRoot, usize)],
    expected: usize,
    sigma: f64,
    rb: f64,
    tau: f64,
) -> std::result::Result<(), String> {
    if !rb.is_finite() {
        return Err("modulus bound is not finite".into());
    }
    let x = rb * 1.05 + 1e-3 * (1.0 + rb) + 0.1;
    let h = x;
    if sigma >= x {
        return Err(format!("σ = {sigma} beyond the modulus bound {rb}"));
    }
    let box_ = [
        Complex64::new(sigma, -h),
        Complex64::new(x, -h),
        Complex64::new(x, h),
        Complex64::new(sigma, h),
    ];
    let known: Vec<Complex64> = found.iter().map(|e| e.0.s).collect();
    let w = winding(f, &box_, tau, &known).ok_or_else(|| {
        format!("argument-principle contour at Re s = {sigma:.6} did not resolve")
    })?;
    if w == expected as i64 {
        return Ok(());
    }
    if w > expected as i64 {
        // Multiple roots count more than once: measure local multiplicities.
        let total: i64 = (0..expected)
            .map(|i| local_multiplicity(f, found, i, sigma, tau) as i64)
            .sum();
        if total == w {
            return Ok(());
        }
    }
    Err(format!(
        "{w} roots right of Re s = {sigma:.6} by the argument principle, {expected} found"
    ))
}

/// The multiplicity of `found[i]` as a root: the winding number of `f` around a small square
/// about it (side below a quarter of the distance to every other root found and half the
/// distance to Re s = σ); 1 when the contour cannot be resolved.
pub(super) fn local_multiplicity<F: CharFn>(
    f: &F,
    found: &[(CharRoot, usize)],
    i: usize,
    sigma: f64,
    tau: f64,
) -> usize {
    let c = found[i].0.s;
    let mut rad = 1e-4 * (1.0 + c.norm());
    for (j, o) in found.iter().enumerate() {
        if j != i {
            rad = rad.min(0.25 * (o.0.s - c).norm());
        }
    }
    if c.re > sigma {
        rad = rad.min(0.5 * (c.re - sigma));
    }
    let sq = [
        c + Complex64::new(-rad, -rad),
        c + Complex64::new(rad, -rad),
        c + Complex64::new(rad, rad),
        c + Complex64::new(-rad, rad),
    ];
    let known: Vec<Complex64> = found.iter().map(|e| e.0.s).collect();
    winding(f, &sq, tau, &known).unwrap_or(1).max(1) as usize
}

/// Winding number of `f` along the closed polygon `pts` (counter-clockwise), `None` if the
/// phase could not be tracked (a root on or very near the contour). A step is accepted when
/// `f` at its ends and midpoint agrees to within half its modulus (each half turns by less
/// than 0.52 rad), its length `h` keeps `h·|f'/f| ≤ 1` at all three points (a root within
/// about `h` of the step shows there: end values that agree can hide a pair of roots beside
/// the step whose turns add up to a full one, and a conjugate pair can cancel in `f'/f` at
/// one point, not at three), and it is no longer than the distance from its midpoint to the
/// nearest of `known`, the roots found.
pub(super) fn winding<F: CharFn>(
    f: &F,
    pts: &[Complex64],
    tau: f64,
    known: &[Complex64],
) -> Option<i64> {
    let mut total = 0.0;
    for i in 0..pts.len() {
        let (a, b) = (pts[i], pts[(i + 1) % pts.len()]);
        let len = (b - a).norm();
        let mut steps = 16.0f64;
        if tau > 0.0 {
            steps = steps.max(len * tau);
        }
        if steps > 1e6 {
            return None;
        }
        let m = steps.ceil() as usize;
        let mut pa = Sample::at(f, a);
        for j in 1..=m {
            let pb = Sample::at(f, a + (b - a) * (j as f64 / m as f64));
            total += seg_phase(f, pa, pb, 48, known)?;
            pa = pb;
        }
    }
    let w = total / std::f64::consts::TAU;
    let r = w.round();
    ((w - r).abs() < 0.05).then_some(r as i64)
}

/// A point of the contour with `f` and `f'/f` there.
#[derive(Clone, Copy)]
pub(super) struct Sample {
    z: Complex64,
    f: Complex64,
    log_d: Option<Complex64>,
}

impl Sample {
    pub(super) fn at<F: CharFn>(f: &F, z: Complex64) -> Sample {
        let (v, g) = f.value_log_d(z);
        Sample { z, f: v, log_d: g }
    }

    fn usable(&self) -> bool {
        let n = self.f.norm_sqr();
        n > 0.0 && n.is_finite()
    }

    /// `h·|f'/f| ≤ 1` here.
    fn slow(&self, h: f64) -> bool {
        self.log_d.is_some_and(|g| h * g.norm() <= 1.0)
    }
}

/// `|f_b − f_a| < |f|/2`: the chord stays away from 0 and turns by less than 0.52 rad.
fn close(a: Complex64, b: Complex64) -> bool {
    (b - a).norm_sqr() < 0.25 * a.norm_sqr().min(b.norm_sqr())
}

pub(super) fn seg_phase<F: CharFn>(
    f: &F,
    pa: Sample,
    pb: Sample,
    depth: u32,
    known: &[Complex64],
) -> Option<f64> {
    if !(pa.usable() && pb.usable()) {
        return None;
    }
    let (a, b) = (pa.z, pb.z);
    let pm = Sample::at(f, 0.5 * (a + b));
    if !pm.usable() {
        return None;
    }
    let h = (b - a).norm();
    let near = known
        .iter()
        .map(|r| (r - pm.z).norm())
        .fold(f64::INFINITY, f64::min);
    if close(pa.f, pm.f) && close(pm.f, pb.f) && h <= near && pa.slow(h) && pm.slow(h) && pb.slow(h)
    {
        return Some((pm.f / pa.f).arg() + (pb.f / pm.f).arg());
    }
    if depth == 0 {
        return None;
    }
    Some(seg_phase(f, pa, pm, depth - 1, known)? + seg_phase(f, pm, pb, depth - 1, known)?)
}
