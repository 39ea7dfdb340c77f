//! Named tolerances. Each is relative and scales with the problem: the absolute tolerance is
//! `rel · (1 + scale)` with `scale` the size of the data it is compared with (a root modulus,
//! the largest pole modulus, a matrix norm), see [`scaled`].

/// A pole or zero `q` of a plant lies on the imaginary axis when
/// `|Re q| ≤ ON_AXIS · (1 + max |pole or zero|)` (used by every phase computation).
pub const ON_AXIS: f64 = 1e-10;

/// Two refined characteristic roots `a`, `b` are the same when
/// `|a − b| ≤ SAME_ROOT · (1 + |a|)`.
pub const SAME_ROOT: f64 = 1e-6;

/// A Newton-refined characteristic root is accepted when its dimensionless residual is at
/// most this.
pub const ROOT_RESIDUAL: f64 = 1e-9;

/// The absolute tolerance `rel · (1 + |scale|)`.
///
/// # Example
/// ```
/// use delaystab::num::tol::{scaled, SAME_ROOT};
/// assert!((scaled(SAME_ROOT, 9.0) - 1e-5).abs() < 1e-20);
/// ```
pub fn scaled(rel: f64, scale: f64) -> f64 {
    rel * (1.0 + scale.abs())
}
