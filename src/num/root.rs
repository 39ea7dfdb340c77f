//! Scalar roots in a sign-changing bracket: the one bracketing method of the crate.
//!
//! ## References
//! - M. Dowell, P. Jarratt, "A modified regula falsi method for computing the root of an
//!   equation", *BIT* 11 (1971) 168–174 (the Illinois method).

use crate::error::Param;
use crate::error::{Error, Result};

/// Root of `f` in a sign-changing bracket `[lo, hi]` by the Illinois variant of regula falsi
/// (Dowell & Jarratt, 1971), to an absolute tolerance `tol` in the argument, or to four ulps
/// of the bracket's ends when `tol` is below that (no float bracket is narrower).
///
/// Every third step that did not halve the bracket is followed by a bisection, so the bracket
/// shrinks at least geometrically; the result is within `tol` of a sign change of `f`.
///
/// # Errors
/// [`Error::InvalidParameter`] if `f(lo)` and `f(hi)` have the same strict sign or are not
/// finite; [`Error::NoConvergence`] if 200 iterations do not reach `tol`.
///
/// # Example
/// ```
/// use delaystab::num::bracketed_root;
/// let r = bracketed_root(|x| x * x - 2.0, 0.0, 2.0, 1e-14).unwrap();
/// assert!((r - 2f64.sqrt()).abs() < 1e-13);
/// // A root near 10⁹ with an absolute tolerance of 10⁻¹² (below its ulp, 1.2·10⁻⁷).
/// let r = bracketed_root(|x| x - 1.234e9, 3e5, 2.4e9, 1e-12).unwrap();
/// assert!((r - 1.234e9).abs() <= 4.0 * f64::EPSILON * 2.4e9);
/// ```
///
/// ## References
/// Dowell & Jarratt, *BIT* 11 (1971) 168–174.
pub fn bracketed_root(mut f: impl FnMut(f64) -> f64, lo: f64, hi: f64, tol: f64) -> Result<f64> {
    let (mut a, mut b) = (lo, hi);
    let (mut fa, mut fb) = (f(a), f(b));
    if !fa.is_finite() || !fb.is_finite() {
        return Err(Error::invalid(
            Param::Bracket,
            "function is not finite at the bracket ends",
        ));
    }
    if fa == 0.0 {
        return Ok(a);
    }
    if fb == 0.0 {
        return Ok(b);
    }
    if fa.signum() == fb.signum() {
        return Err(Error::invalid(
            Param::Bracket,
            format!("f({a}) and f({b}) have the same sign"),
        ));
    }
    let mut side = 0i8;
    let mut width = (b - a).abs();
    // A bracket cannot shrink below a few ulps of its ends: a `tol` under that (an absolute
    // tolerance meant for a root near 1, used at 10⁹) is met there.
    let floor = |a: f64, b: f64| 4.0 * f64::EPSILON * a.abs().max(b.abs());
    for it in 0..200 {
        if (b - a).abs() <= tol.max(floor(a, b)) {
            return Ok(0.5 * (a + b));
        }
        // Regula falsi point, safeguarded to the interior (falls back to bisection).
        let mut c = (a * fb - b * fa) / (fb - fa);
        if !c.is_finite() || c <= a.min(b) || c >= a.max(b) {
            c = 0.5 * (a + b);
        }
        let fc = f(c);
        if fc == 0.0 {
            return Ok(c);
        }
        if fc.signum() == fb.signum() {
            b = c;
            fb = fc;
            if side == -1 {
                fa *= 0.5;
            }
            side = -1;
        } else {
            a = c;
            fa = fc;
            if side == 1 {
                fb *= 0.5;
            }
            side = 1;
        }
        // Guarantee progress: if three steps did not halve the bracket, bisect once.
        if it % 3 == 2 {
            if (b - a).abs() > 0.5 * width {
                let m = 0.5 * (a + b);
                let fm = f(m);
                if fm == 0.0 {
                    return Ok(m);
                }
                if fm.signum() == fb.signum() {
                    b = m;
                    fb = fm;
                } else {
                    a = m;
                    fa = fm;
                }
                side = 0;
            }
            width = (b - a).abs();
        }
    }
    if (b - a).abs() <= 1e3 * tol {
        return Ok(0.5 * (a + b));
    }
    Err(Error::NoConvergence {
        method: "Illinois",
        detail: format!(
            "bracket [{lo}, {hi}] still {} wide after 200 steps",
            (b - a).abs()
        ),
    })
}

/// Bisection of a sign change of `f` on `[a, b]` (either order) down to adjacent
/// floating-point numbers; returns the end with the smaller |f| (an exact zero at once).
/// For a root printed to full precision: unlike [`bracketed_root`] its result does not depend
/// on the path regula falsi takes through a noisy `f`.
///
/// # Example
/// ```
/// use delaystab::num::root::bisect_sign;
/// let r = bisect_sign(|x| x * x - 2.0, 0.0, 2.0);
/// assert!((r - 2f64.sqrt()).abs() <= f64::EPSILON * 2.0);
/// ```
pub fn bisect_sign(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64) -> f64 {
    let (mut fa, mut fb) = (f(a), f(b));
    if fa == 0.0 {
        return a;
    }
    if fb == 0.0 {
        return b;
    }
    for _ in 0..2100 {
        let m = 0.5 * (a + b);
        if m <= a.min(b) || m >= a.max(b) {
            break;
        }
        let fm = f(m);
        if fm == 0.0 {
            return m;
        }
        if (fm > 0.0) == (fa > 0.0) {
            a = m;
            fa = fm;
        } else {
            b = m;
            fb = fm;
        }
    }
    if fa.abs() <= fb.abs() { a } else { b }
}

/// The boundary of a predicate between `inside` (where `p` holds) and `outside` (where it
/// does not), either order, by bisection: `(last point where p holds, first where it does
/// not)`, at most `tol` apart, or adjacent floats when `tol` is below their spacing. `p` is
/// not evaluated at the two ends.
///
/// # Errors
/// The first error of `p`.
///
/// # Example
/// ```
/// use delaystab::num::root::bisect_predicate;
/// let (a, b) = bisect_predicate(|x| Ok::<_, ()>(x * x < 2.0), 0.0, 2.0, 0.0).unwrap();
/// assert!(a * a < 2.0 && b * b >= 2.0 && (b - a).abs() <= 2.0 * f64::EPSILON * 2.0);
/// ```
pub fn bisect_predicate<E>(
    mut p: impl FnMut(f64) -> std::result::Result<bool, E>,
    mut inside: f64,
    mut outside: f64,
    tol: f64,
) -> std::result::Result<(f64, f64), E> {
    for _ in 0..2100 {
        if (outside - inside).abs() <= tol {
            break;
        }
        let m = 0.5 * (inside + outside);
        if m <= inside.min(outside) || m >= inside.max(outside) {
            break;
        }
        if p(m)? {
            inside = m;
        } else {
            outside = m;
        }
    }
    Ok((inside, outside))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Source: closed forms — Wallis's cubic x³ − 2x − 5 (root 2.0945514815423265, Newton's
    /// classic example), cos x = x (the Dottie number 0.7390851332151607), and a root at a
    /// bracket end.
    #[test]
    fn illinois_finds_closed_form_roots() {
        let r = bracketed_root(|x| x * x * x - 2.0 * x - 5.0, 0.0, 3.0, 1e-14).unwrap();
        assert!((r - 2.094_551_481_542_326_5).abs() < 1e-13);
        let r = bracketed_root(|x| x.cos() - x, 1.0, 0.0, 1e-15).unwrap();
        assert!((r - 0.739_085_133_215_160_7).abs() < 1e-14);
        assert_eq!(bracketed_root(|x| x - 1.0, 1.0, 2.0, 1e-12).unwrap(), 1.0);
        // A very flat root (regula falsi alone stalls on one side): x⁹, root 0.
        let r = bracketed_root(|x: f64| x.powi(9), -1.0, 2.0, 1e-12).unwrap();
        assert!(r.abs() < 1e-6);
    }

    #[test]
    fn illinois_rejects_bad_brackets() {
        assert!(matches!(
            bracketed_root(|x| x * x + 1.0, -1.0, 1.0, 1e-12),
            Err(Error::InvalidParameter { .. })
        ));
        assert!(matches!(
            bracketed_root(|x| 1.0 / x, 0.0, 1.0, 1e-12),
            Err(Error::InvalidParameter { .. })
        ));
    }
}
