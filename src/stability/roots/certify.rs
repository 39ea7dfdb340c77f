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
    let w = winding(f, &box_, tau).ok_or_else(|| {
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
    winding(f, &sq, tau).unwrap_or(1).max(1) as usize
}

/// Winding number of `f` along the closed polygon `pts` (counter-clockwise), `None` if the
/// phase could not be tracked (a root on or very near the contour).
pub(super) fn winding<F: CharFn>(f: &F, pts: &[Complex64], tau: f64) -> Option<i64> {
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
        let mut za = a;
        let mut fa = f.value(za);
        for j in 1..=m {
            let zb = a + (b - a) * (j as f64 / m as f64);
            let fb = f.value(zb);
            total += seg_phase(f, za, zb, fa, fb, 48)?;
            za = zb;
            fa = fb;
        }
    }
    let w = total / std::f64::consts::TAU;
    let r = w.round();
    ((w - r).abs() < 0.05).then_some(r as i64)
}

pub(super) fn seg_phase<F: CharFn>(
    f: &F,
    a: Complex64,
    b: Complex64,
    fa: Complex64,
    fb: Complex64,
    depth: u32,
) -> Option<f64> {
    let (na, nb) = (fa.norm_sqr(), fb.norm_sqr());
    if !(na > 0.0 && nb > 0.0 && na.is_finite() && nb.is_finite()) {
        return None;
    }
    // |f_b − f_a| < |f|/2 keeps the chord away from 0 and the turn below 0.52 rad.
    if (fb - fa).norm_sqr() < 0.25 * na.min(nb) {
        return Some((fb / fa).arg());
    }
    if depth == 0 {
        return None;
    }
    let m = 0.5 * (a + b);
    let fm = f.value(m);
    Some(seg_phase(f, a, m, fa, fm, depth - 1)? + seg_phase(f, m, b, fm, fb, depth - 1)?)
}
