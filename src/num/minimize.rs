//! One-dimensional minimisation without derivatives: golden-section search.
//!
//! ## References
//! - J. Kiefer, "Sequential minimax search for a maximum", *Proc. AMS* 4 (1953) 502–506.

/// The golden ratio's conjugate `(√5 − 1)/2`.
const INV_PHI: f64 = 0.618_033_988_749_894_9;

/// Minimum of a unimodal `f` on `[a, b]` by golden-section search, until the bracket is
/// narrower than `rel_tol·(1 + |a|)`; returns `(x, f(x))` for the best point evaluated.
///
/// `f` may fail; its first error is returned. Golden section needs no derivatives and
/// converges on V-shaped minima (where two branches of a spectral abscissa tie).
///
/// # Errors
/// The first error of `f`.
///
/// # Example
/// ```
/// use delaystab::num::golden_section;
/// let (x, fx) = golden_section(|x| Ok::<_, ()>((x - 0.3).abs()), 0.0, 1.0, 1e-10).unwrap();
/// assert!((x - 0.3).abs() < 1e-9 && fx < 1e-9);
/// ```
///
/// ## References
/// Kiefer, *Proc. AMS* 4 (1953).
pub fn golden_section<E>(
    mut f: impl FnMut(f64) -> Result<f64, E>,
    a: f64,
    b: f64,
    rel_tol: f64,
) -> Result<(f64, f64), E> {
    let (mut a, mut b) = (a.min(b), a.max(b));
    let mut x1 = b - INV_PHI * (b - a);
    let mut x2 = a + INV_PHI * (b - a);
    let (mut f1, mut f2) = (f(x1)?, f(x2)?);
    while b - a > rel_tol * (1.0 + a.abs()) {
        if f1 <= f2 {
            b = x2;
            x2 = x1;
            f2 = f1;
            x1 = b - INV_PHI * (b - a);
            f1 = f(x1)?;
        } else {
            a = x1;
            x1 = x2;
            f1 = f2;
            x2 = a + INV_PHI * (b - a);
            f2 = f(x2)?;
        }
    }
    Ok(if f1 <= f2 { (x1, f1) } else { (x2, f2) })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Source: closed forms — the minimum of x − ln x is at x = 1; of |x − 1/3| at 1/3 (a V).
    #[test]
    fn golden_section_finds_closed_form_minima() {
        let (x, fx) = golden_section(|x: f64| Ok::<_, ()>(x - x.ln()), 0.1, 5.0, 1e-10).unwrap();
        assert!((x - 1.0).abs() < 1e-6 && (fx - 1.0).abs() < 1e-12);
        let (x, _) =
            golden_section(|x: f64| Ok::<_, ()>((x - 1.0 / 3.0).abs()), 0.0, 1.0, 1e-12).unwrap();
        assert!((x - 1.0 / 3.0).abs() < 1e-11);
        assert_eq!(
            golden_section(|_| Err::<f64, _>("boom"), 0.0, 1.0, 1e-6),
            Err("boom")
        );
    }
}
