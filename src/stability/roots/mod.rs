//! Rightmost characteristic roots of retarded delay equations
//! `x'(t) = A0 x(t) + Σ_j A_j x(t − τ_j)`, and of the static output-feedback
//! loop `D(s) + k N(s) e^(−τs)` of the paper (its characteristic equation, eq. 6 for the
//! first-order and eq. 10 for the third-order plant).
//!
//! ## Method
//! 1. **Spectral discretisation of the infinitesimal generator** (Breda, Maset & Vermiglio
//!    2005). The state `x_t(θ) = x(t + θ)`, `θ ∈ [−τ_max, 0]`, is represented by its values
//!    at the N + 1 Chebyshev extremal (Gauss–Lobatto) nodes `θ_i = τ_max (cos(iπ/N) − 1)/2`;
//!    `d/dθ` becomes the Chebyshev differentiation matrix and the boundary condition
//!    `x'(0) = A0 x(0) + Σ A_j x(−τ_j)` is imposed at `θ_0 = 0`, with `x(−τ_j)` taken from the
//!    barycentric Lagrange interpolant. The eigenvalues of the resulting matrix (faer's
//!    dense eigensolver, after a diagonal balancing when the matrix is far from balance) approximate the characteristic roots; the approximation converges
//!    spectrally (faster than any power of 1/N) for roots of modest modulus, roughly once
//!    `N ≳ |λ| τ_max / 2`.
//!
//!    *Reduced history.* Only the components `y = Qᵀx` that the delayed terms actually read need
//!    a history: with `Q` an orthonormal basis of the joint row space of the `A_j` (rank r),
//!    `A_j = (A_j Q) Qᵀ`, and the discretised state is `(x(0), y(θ_1), …, y(θ_N))` of size
//!    `d + rN` instead of `d(N + 1)`. For the static loop r = 1 (the delayed matrix `−k B C`
//!    has rank one), so a third-order loop with N = 16 needs a 19 × 19 eigenproblem. The
//!    collocation conditions are exactly those of Breda et al. restricted to `y`.
//! 2. **Newton refinement** of the rightmost approximations (those with `Im ≥ 0`; conjugates
//!    are added), to near machine precision:
//!    - general system ([`rightmost_roots`]): Newton on `det Δ(s)` with the logarithmic
//!      derivative `(det Δ)'/det Δ = trace(Δ(s)⁻¹ Δ'(s))`, `Δ'(s) = I + Σ τ_j A_j e^(−sτ_j)`,
//!      by a small complex LU with partial pivoting;
//!    - static loop ([`closed_loop_roots`]): Newton on the scalar quasi-polynomial
//!      [`QuasiPoly`] `Q(s) = D(s) + k N(s) e^(−τs)`.
//!
//!    Approximations `z` with `|z| > 1.5·R(Re z) + 1` (the modulus bound of step 3) are not
//!    refined: no root lies there, they are spurious eigenvalues of the unresolved part of the
//!    discretised spectrum. A start whose Newton iteration does not reach a residual ≤ 1e-9 is
//!    discarded (it never reaches the output); a step that cannot be formed (an overflowing
//!    `Δ(s)⁻¹` at a root hit to machine precision) ends the iteration, and the residual
//!    decides. Refined roots closer than `1e-6 (1 + |s|)` are merged. Starts are taken in
//!    order of decreasing real part until enough roots are found *and* no start is left right
//!    of the last of them: spurious eigenvalues can lie right of the resolved ones (a long
//!    delay with a tiny gain: a chain of hundreds of roots near `Re s ≈ ln(k|G|)/τ`, the
//!    unresolved end of the discretised chain right of its resolved start) and converge to
//!    roots far from themselves.
//! 3. **Certification by the argument principle.** Every root with `Re s ≥ σ` obeys
//!    `|s| ≤ R(σ)`: for the static loop `R` is the positive root of the Cauchy-type polynomial
//!    `ρⁿ − Σ_{i<n} (|d_i| + |k| e^(−στ) |n_i|) ρⁱ` (for larger `|s|`, `|D(s)| > |k N(s) e^(−τs)|`);
//!    for a general system `R` is the 1- or ∞-norm of `W(σ) = |A0| + Σ |A_j| e^(−στ_j)` after a
//!    diagonal (Osborne) balancing of `W(σ)` itself, since `s` is an eigenvalue of
//!    `A0 + Σ A_j e^(−sτ_j)` (balanced at each σ, the bound grows like the scalar one as
//!    `e^(−στ)` grows), and the same in the eigenbasis `V` of `A0` (`W(σ) = |V⁻¹A0V| +
//!    Σ |V⁻¹A_jV| e^(−στ_j)`, when `A0` has `d` independent eigenvectors), whichever is smaller:
//!    a state feedback with large gains makes `|A0|` large while its eigenvalues stay moderate
//!    (the predictor loop with gains ≈ 10⁶: R = 7·10⁶ in the original coordinates, 45 in the
//!    eigenbasis). The left edge `σ` is put halfway between the last returned root and the
//!    next one found, but at most `1/τ_max` left of the last returned root, so that `R(σ)` stays
//!    of the size those roots need when the next root is far left (small delays). The winding
//!    number of the characteristic function along the rectangle
//!    `[σ, R'] × [−R', R']` (`R'` slightly above `R`), tracked with adaptive steps (at most
//!    1/τ_max apart, so `e^(−sτ)` turns by at most one radian between samples, and refined until
//!    successive values differ by less than half their modulus and the step is no longer than
//!    the distance to the nearest root found), must equal the number of
//!    returned roots counted with multiplicity. This guards against both missed rightmost roots
//!    (an under-resolved discretisation) and spurious ones (every returned root is a
//!    Newton-verified zero of the true characteristic function).
//!
//! ## How N is chosen
//! With `nodes: None`, N starts at `N₀ = ⌈ρτ/2 + 2√(ρτ)⌉ + 10` (at least 12), where
//! `ρ = R(0)` bounds the modulus of every root in the closed right half plane — so that all
//! potentially unstable roots are resolved from the first try. If the argument-principle check
//! fails (a root right of `σ` is missing, or Newton failed on one), N is doubled, up to a cap
//! (`N ≤ 512` and a matrix size ≤ 1024); if the check still fails, [`Error::NotCertified`] is
//! returned — never a silently incomplete list. With `nodes: Some(N)` the same check is made at
//! that N only, and its failure is an error.
//!
//! `τ_max = 0` (no delayed terms, or only zero matrices): the roots are the eigenvalues of `A0`
//! (refined by Newton on `det(sI − A0)`); `nodes` is then reported as 0.
//!
//! ## Residuals
//! [`CharRoot::residual`] is dimensionless:
//! - [`rightmost_roots`]: `|det Δ(s)| / Π_i ‖S_i‖₂`, where `S` is the entrywise bound
//!   `S_ik = |s| δ_ik + |A0_ik| + Σ_j |A_j,ik| e^(−Re s τ_j)` of `Δ(s)` and `S_i` its rows; by
//!   Hadamard's inequality the ratio is ≤ 1 everywhere, and it is ≈ 1e-16 at a root computed
//!   to machine precision.
//! - [`closed_loop_roots`]: `|Q(s)| / Σ_j Σ_i |c_ij| |s|ⁱ |e^(−τ_j s)|`
//!   ([`QuasiPoly::scale_at`]), the size of `Q(s)` relative to its terms.
//!
//! Returned roots are sorted by decreasing real part (then decreasing imaginary part);
//! conjugate pairs are listed both, so the list may hold `count + 1` roots when the count-th
//! root is the first of a pair, and more when several roots share a real part.
//!
//! ## References
//! - D. Breda, S. Maset, R. Vermiglio, "Pseudospectral differencing methods for characteristic
//!   roots of delay differential equations", *SIAM J. Sci. Comput.* 27(2), 482–495, 2005.
//! - D. Breda, S. Maset, R. Vermiglio, "TRACE-DDE: a tool for robust analysis and
//!   characteristic equations for delay differential equations", in *Topics in Time Delay
//!   Systems*, LNCIS 388, Springer, 2009, pp. 145–155 (discretise, then Newton-correct).
//! - K. Engelborghs, T. Luzyanina, D. Roose, "Numerical bifurcation analysis of delay
//!   differential equations using DDE-BIFTOOL", *ACM Trans. Math. Softw.* 28(1), 1–21, 2002
//!   (Newton correction of approximate roots on the characteristic matrix).
//! - Z. Wu, W. Michiels, "Reliably computing all characteristic roots of delay differential
//!   equations in a given right half plane using a spectral method", *J. Comput. Appl. Math.*
//!   236(9), 2499–2514, 2012 (the modulus bound of roots in a right half plane).
//! - L. N. Trefethen, *Spectral Methods in MATLAB*, SIAM, 2000, ch. 6 (Chebyshev
//!   differentiation matrices); J.-P. Berrut, L. N. Trefethen, "Barycentric Lagrange
//!   interpolation", *SIAM Review* 46(3), 501–517, 2004.

use crate::error::{Error, Result};
use crate::lti::Plant;
use crate::num::cheb::{cheb, lagrange};
use crate::num::eig::small_eigenvalues;
use crate::num::{ComplexLu, tol};
use crate::poly::quasi::QuasiPoly;
use crate::poly::{Poly, cauchy_bound};
use faer::Mat;
use num_complex::Complex64;

use crate::lti::DelayEquation;

mod certify;
mod generator;
mod newton;

use certify::*;
use generator::*;
use newton::*;

/// A characteristic root with its residual.
///
/// Serialises as `{"value": {"re": x, "im": y}, "residual": r, "multiplicity": m}` (the
/// `roots --json` contract; a complex value is exactly `{re, im}`, docs/json.md).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CharRoot {
    /// The root.
    pub s: Complex64,
    /// Dimensionless residual: relative `|det Δ(s)|` from [`rightmost_roots`], relative
    /// `|Q(s)|` from [`closed_loop_roots`] (definitions in the module docs).
    pub residual: f64,
    /// Multiplicity (the winding number of the characteristic function around a small square
    /// about the root; 1 for a simple root).
    pub multiplicity: usize,
}

impl serde::Serialize for CharRoot {
    fn serialize<S: serde::Serializer>(&self, ser: S) -> std::result::Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let mut st = ser.serialize_struct("CharRoot", 3)?;
        st.serialize_field("value", &crate::num::Complex64Json::from(self.s))?;
        st.serialize_field("residual", &self.residual)?;
        st.serialize_field("multiplicity", &self.multiplicity)?;
        st.end()
    }
}

/// Options of [`rightmost_roots`] and [`closed_loop_roots`].
#[derive(Debug, Clone, Copy)]
pub struct RootsOptions {
    /// Number of rightmost roots wanted (≥ 1; a conjugate partner is added when the count
    /// would split a pair).
    pub count: usize,
    /// Chebyshev discretisation size N (2 ≤ N ≤ 512); `None` = automatic (module docs).
    pub nodes: Option<usize>,
}

/// Most roots [`rightmost_roots`] / [`closed_loop_roots`] return: the discretised generator
/// has at most 1024 eigenvalues (N ≤ 512), of which only the rightmost part approximates
/// characteristic roots to Newton-refinable accuracy; beyond ~64 the certification fails even
/// for the paper's third-order plant (e.g. 100 roots at k = 600: 258 roots right of the last
/// found, 100 found), so a larger request is refused up front.
pub const MAX_ROOTS: usize = 64;

impl RootsOptions {
    /// Checks `1 ≤ count ≤ MAX_ROOTS` and `nodes ∈ 2..=512`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] named `count` or `nodes`, stating the limit.
    ///
    /// # Example
    /// ```
    /// use delaystab::stability::roots::RootsOptions;
    /// let e = RootsOptions { count: 1_000_000, nodes: None }.validate().unwrap_err();
    /// assert!(e.to_string().contains("MAX_ROOTS = 64"));
    /// ```
    pub fn validate(&self) -> Result<()> {
        if self.count == 0 {
            return Err(Error::invalid(
                crate::error::Param::RootsCount,
                "must be at least 1",
            ));
        }
        if self.count > MAX_ROOTS {
            return Err(Error::invalid(
                crate::error::Param::RootsCount,
                format!(
                    "at most MAX_ROOTS = {MAX_ROOTS} roots can be certified, got {}",
                    self.count
                ),
            ));
        }
        if let Some(n) = self.nodes
            && !(2..=N_MAX).contains(&n)
        {
            return Err(Error::invalid(
                crate::error::Param::RootsNodes,
                format!("must be between 2 and {N_MAX}, got {n}"),
            ));
        }
        Ok(())
    }
}

impl Default for RootsOptions {
    /// Six roots, automatic N.
    fn default() -> Self {
        RootsOptions {
            count: 6,
            nodes: None,
        }
    }
}

/// The rightmost roots found.
#[derive(Debug, Clone, serde::Serialize)]
pub struct RightmostRoots {
    /// Roots by decreasing real part (then decreasing imaginary part), conjugates both.
    pub roots: Vec<CharRoot>,
    /// Discretisation size N used (0 when there is no delay).
    pub nodes: usize,
    /// Largest real part of the characteristic roots.
    pub spectral_abscissa: f64,
    /// For [`closed_loop_roots`]: the conditioning of the plant's polynomials the
    /// characteristic function was evaluated from ([`Plant::conditioning`]); absent otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub conditioning: Option<crate::lti::plant::Conditioning>,
}

/// Largest N tried automatically / accepted.
const N_MAX: usize = 512;
/// Largest discretised matrix in automatic mode.
const SIZE_MAX: usize = 1024;
/// A Newton-refined point is accepted as a root when its residual is below this.
const RESIDUAL_OK: f64 = tol::ROOT_RESIDUAL;

/// The `count` rightmost characteristic roots of `x' = A0 x + Σ A_j x(t − τ_j)`, Newton-refined
/// on `det Δ(s)` and certified by the argument principle (module docs).
///
/// # Errors
/// [`Error::InvalidParameter`] for `count = 0` or `nodes` outside `2..=512`;
/// [`Error::NoConvergence`] when the eigensolver or the Newton refinement fails,
/// [`Error::NotCertified`] when the found roots cannot be certified complete (a root missing
/// right of the returned ones) at the largest N tried.
///
/// # Example
/// ```
/// use delaystab::{lti::DelayEquation, stability::roots::{RootsOptions, rightmost_roots}};
/// use faer::Mat;
/// // x' = −(π/2) x(t − 1) has the rightmost pair ±jπ/2 exactly.
/// let a1 = Mat::from_fn(1, 1, |_, _| -std::f64::consts::FRAC_PI_2);
/// let eq = DelayEquation::new(Mat::zeros(1, 1), vec![(1.0, a1)]).unwrap();
/// let r = rightmost_roots(&eq, &RootsOptions::default()).unwrap();
/// assert!(r.spectral_abscissa.abs() < 1e-12);
/// assert!((r.roots[0].s.im - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
/// ```
pub fn rightmost_roots(eq: &DelayEquation, opts: &RootsOptions) -> Result<RightmostRoots> {
    general_roots(eq, opts, false)
}

/// [`rightmost_roots`] that settles for fewer roots than `opts.count` when the discretisation
/// resolves fewer at the largest N tried (small delays: the roots beyond the delay-free ones
/// lie near `Re s ≈ −ln(·)/τ`, far out): the roots returned are still certified by the
/// argument principle to be *all* the roots right of a line left of the last one, so the
/// spectral abscissa and a stability verdict stand. At least one root is returned.
///
/// # Errors
/// As [`rightmost_roots`], when not even one root can be certified.
///
/// # Example
/// ```
/// use delaystab::{lti::{DelayEquation, Plant}, stability::roots::{RootsOptions, rightmost_roots_available}};
/// let plant = Plant::third_order(0.0646, 1.1772, 0.9715, 5.409, 1e-6)?;
/// let eq = DelayEquation::static_feedback(&plant, 700.0)?;
/// let r = rightmost_roots_available(&eq, &RootsOptions::default())?;
/// assert!(!r.roots.is_empty() && r.spectral_abscissa < 0.0);
/// # Ok::<(), delaystab::Error>(())
/// ```
pub fn rightmost_roots_available(
    eq: &DelayEquation,
    opts: &RootsOptions,
) -> Result<RightmostRoots> {
    general_roots(eq, opts, true)
}

/// The number of characteristic roots with `Re s > σ`, by the argument principle alone: the
/// winding number of `det Δ` along the rectangle `[σ, R'] × [−R', R']`, `R'` above the modulus
/// bound `R(σ)` (module docs, step 3); no root is computed, so it answers where
/// [`rightmost_roots`] cannot certify a complete list. `None` when the contour cannot be
/// resolved (a root on or very near `Re s = σ`, or a bound too large to sample).
///
/// # Example
/// ```
/// use delaystab::{lti::DelayEquation, stability::roots::roots_right_of};
/// use faer::Mat;
/// // x' = −b·x(t − 1) is stable iff 0 < b < π/2 (Hayes); b = 2 has one pair right of the axis.
/// let eq = |b: f64| DelayEquation::new(Mat::zeros(1, 1), vec![(1.0, Mat::from_fn(1, 1, |_, _| -b))]);
/// assert_eq!(roots_right_of(&eq(1.0).unwrap(), 0.0), Some(0));
/// assert_eq!(roots_right_of(&eq(2.0).unwrap(), 0.0), Some(2));
/// ```
pub fn roots_right_of(eq: &DelayEquation, sigma: f64) -> Option<usize> {
    let f = DetFn::new(eq);
    let rb = general_bound(eq)(sigma);
    if !rb.is_finite() {
        return None;
    }
    let x = rb * 1.05 + 1e-3 * (1.0 + rb) + 0.1;
    if sigma >= x {
        return Some(0);
    }
    let box_ = [
        Complex64::new(sigma, -x),
        Complex64::new(x, -x),
        Complex64::new(x, x),
        Complex64::new(sigma, x),
    ];
    winding(&f, &box_, eq.max_delay(), &[]).and_then(|w| usize::try_from(w).ok())
}

/// The general path: Newton on `det Δ`, the σ-balanced modulus bound ([`general_bound`]).
fn general_roots(eq: &DelayEquation, opts: &RootsOptions, partial: bool) -> Result<RightmostRoots> {
    let f = DetFn::new(eq);
    solve(eq, &f, general_bound(eq), opts, partial)
}

/// Roots of the scalar quasi-polynomial `D(s) + k N(s) e^(−τs)` of the static loop
/// `u = −k y`; Newton is done on the scalar quasi-polynomial ([`QuasiPoly`]) — cheaper and
/// more accurate than on `det Δ`. Residuals are relative `|Q(s)|` (module docs).
///
/// # Errors
/// As [`rightmost_roots`], plus [`Error::InvalidParameter`] for a non-finite `k`, a `k` beyond
/// the loop-gain limit ([`Plant::check_loop_gain`]), a `count` above [`MAX_ROOTS`] or a plant
/// of order 0.
///
/// # Example
/// ```
/// use delaystab::{lti::Plant, poly::Poly, stability::roots::{closed_loop_roots, RootsOptions}};
/// let den = &Poly::new(vec![-1.1772, 1.0]) * &Poly::new(vec![29.26, 10.51, 1.0]);
/// let plant = Plant::new(Poly::constant(0.0646), den, 0.25).unwrap();
/// let r = closed_loop_roots(&plant, 600.0, &RootsOptions::default()).unwrap();
/// assert!(r.spectral_abscissa < 0.0); // k = 600 stabilises the paper's plant
/// assert!(r.roots.iter().all(|c| c.residual < 1e-12));
/// ```
pub fn closed_loop_roots(plant: &Plant, k: f64, opts: &RootsOptions) -> Result<RightmostRoots> {
    opts.validate()?;
    let k = plant.check_loop_gain(k)?;
    let mut r = loop_roots(plant, k, opts)?;
    r.conditioning = Some(plant.conditioning()?);
    Ok(r)
}

/// [`closed_loop_roots`] that settles for fewer roots than asked when no discretisation
/// resolves more (small delays), as [`rightmost_roots_available`]: the roots returned are
/// certified to be all the roots right of a line left of the last one.
///
/// # Errors
/// As [`closed_loop_roots`], when not even one root can be certified.
pub fn closed_loop_roots_available(
    plant: &Plant,
    k: f64,
    opts: &RootsOptions,
) -> Result<RightmostRoots> {
    opts.validate()?;
    let k = plant.check_loop_gain(k)?;
    let mut r = loop_roots_with(plant, k, opts, true)?;
    r.conditioning = Some(plant.conditioning()?);
    Ok(r)
}

/// [`closed_loop_roots`] without the loop-gain limit (internal sweeps over gains).
fn loop_roots(plant: &Plant, k: f64, opts: &RootsOptions) -> Result<RightmostRoots> {
    loop_roots_with(plant, k, opts, false)
}

fn loop_roots_with(
    plant: &Plant,
    k: f64,
    opts: &RootsOptions,
    partial: bool,
) -> Result<RightmostRoots> {
    let eq = DelayEquation::static_feedback(plant, k)?;
    let q = QuasiPoly::closed_loop(plant.den(), plant.num(), k, plant.delay());
    let f = QuasiFn {
        q,
        plant: Some(plant),
        k,
    };
    let (den, num, tau) = (plant.den(), plant.num(), plant.delay());
    solve(
        &eq,
        &f,
        |sigma| loop_bound(den, num, k, tau, sigma),
        opts,
        partial,
    )
}

/// max Re over the characteristic roots of the static loop with gain k.
///
/// # Errors
/// As [`closed_loop_roots`].
///
/// # Example
/// ```
/// use delaystab::{lti::Plant, stability::roots::spectral_abscissa};
/// // α/(s − a) without delay: the single root is a − kα.
/// let plant = Plant::first_order(2.0, 1.0, 0.0).unwrap();
/// assert!((spectral_abscissa(&plant, 3.0).unwrap() + 5.0).abs() < 1e-12);
/// ```
pub fn spectral_abscissa(plant: &Plant, k: f64) -> Result<f64> {
    let opts = RootsOptions {
        count: 1,
        nodes: None,
    };
    Ok(loop_roots(plant, k, &opts)?.spectral_abscissa)
}

// ---------------------------------------------------------------------------------------------
// The driver

fn solve<F: CharFn>(
    eq: &DelayEquation,
    f: &F,
    bound: impl Fn(f64) -> f64,
    opts: &RootsOptions,
    partial: bool,
) -> Result<RightmostRoots> {
    opts.validate()?;
    let count = opts.count;
    let tau = eq.max_delay();
    if tau == 0.0 {
        let ev = eigenvalues(eq.a0().clone())?;
        let found = refine(f, &ev, usize::MAX);
        // Counted with multiplicity (a double root, e.g. (s + 1)² of a PI loop, is one start
        // and two eigenvalues).
        let all: Vec<CharRoot> = found.iter().map(|r| r.0).collect();
        let counted: usize = with_multiplicity(f, &found, all, f64::NEG_INFINITY, 0.0)
            .iter()
            .map(|r| r.multiplicity)
            .sum();
        let missing = ev.len().saturating_sub(counted);
        if found.is_empty() || missing > 0 && counted < count {
            return Err(Error::NoConvergence {
                method: "Newton",
                detail: format!(
                    "refinement of the eigenvalues of A0 ({missing} of {} lost)",
                    ev.len()
                ),
            });
        }
        let (sel, sigma) = select(&found, count, 0.0);
        let sel = with_multiplicity(f, &found, sel, sigma, 0.0);
        let got: usize = sel.iter().map(|r| r.multiplicity).sum();
        if got < count.min(ev.len()) {
            return Err(Error::NoConvergence {
                method: "Newton",
                detail: format!("only {got} of the {count} roots asked converged"),
            });
        }
        return Ok(finish(sel, 0));
    }
    let r_dim = history_basis(eq).ncols();
    let mut n = match opts.nodes {
        Some(n) => n,
        None => {
            let rt = bound(0.0) * tau;
            let n0 = (0.5 * rt + 2.0 * rt.sqrt()).ceil() + 10.0;
            (n0.min(N_MAX as f64) as usize).max(12)
        }
    };
    let n_cap = ((SIZE_MAX.saturating_sub(eq.dim())) / r_dim.max(1)).clamp(2, N_MAX);
    if opts.nodes.is_none() {
        n = n.min(n_cap);
    }
    // With `partial`: the first certified answer with fewer roots than asked, kept in case a
    // finer N resolves no more.
    let mut fallback: Option<RightmostRoots> = None;
    loop {
        // An approximation beyond the modulus bound of its own real part is no root's: a
        // spurious eigenvalue of the unresolved part of the discretised spectrum (they can
        // crowd out the resolved roots to the left of the first few).
        let ev: Vec<Complex64> = eigenvalues(generator_matrix(eq, n))?
            .into_iter()
            .filter(|z| {
                let r = 1.5 * bound(z.re) + 1.0;
                r.is_nan() || z.norm() <= r
            })
            .collect();
        let found = refine(f, &ev, count + 3);
        let check = if found.is_empty() {
            Err("no eigenvalue approximation converged under Newton".to_string())
        } else {
            let (sel, sigma) = select(&found, count, tau);
            certify(f, &found, sel.len(), sigma, bound(sigma), tau).map(|_| (sel, sigma))
        };
        match check {
            // Certified, and as many roots as asked: done.
            Ok((sel, sigma)) if sel.len() >= count => {
                return Ok(finish(with_multiplicity(f, &found, sel, sigma, tau), n));
            }
            // Certified but fewer roots than asked: N resolves too few. Refine, or say so.
            Ok((sel, sigma)) => {
                if partial && fallback.as_ref().is_none_or(|b| b.roots.len() < sel.len()) {
                    fallback = Some(finish(
                        with_multiplicity(f, &found, sel.clone(), sigma, tau),
                        n,
                    ));
                }
                if opts.nodes.is_some() || n >= n_cap {
                    if let Some(b) = fallback {
                        return Ok(b);
                    }
                }
                if opts.nodes.is_some() {
                    return Err(Error::NotCertified {
                        what: "rightmost roots",
                        detail: format!(
                            "N = {n} Chebyshev nodes resolve only {} of the {count} roots asked; \
                             give a larger N (nodes) or leave it automatic",
                            sel.len()
                        ),
                    });
                }
                if n >= n_cap {
                    return Err(Error::NotCertified {
                        what: "rightmost roots",
                        detail: format!(
                            "only {} of the {count} roots asked resolved with N = {n} Chebyshev \
                             nodes (the largest tried)",
                            sel.len()
                        ),
                    });
                }
                n = (2 * n).min(n_cap);
            }
            Err(why) => {
                if opts.nodes.is_some() || n >= n_cap {
                    if let Some(b) = fallback {
                        return Ok(b);
                    }
                    return Err(Error::NotCertified {
                        what: "rightmost roots",
                        detail: format!("with N = {n} Chebyshev nodes: {why}"),
                    });
                }
                n = (2 * n).min(n_cap);
            }
        }
    }
}

/// The selected roots with their multiplicities ([`certify::local_multiplicity`]).
fn with_multiplicity<F: CharFn>(
    f: &F,
    found: &[(CharRoot, usize)],
    mut sel: Vec<CharRoot>,
    sigma: f64,
    tau: f64,
) -> Vec<CharRoot> {
    for (i, r) in sel.iter_mut().enumerate() {
        r.multiplicity = local_multiplicity(f, found, i, sigma, tau);
    }
    sel
}

fn finish(sel: Vec<CharRoot>, nodes: usize) -> RightmostRoots {
    let spectral_abscissa = sel.first().map_or(f64::NEG_INFINITY, |r| r.s.re);
    RightmostRoots {
        roots: sel,
        nodes,
        spectral_abscissa,
        conditioning: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every root found satisfies the modulus bound it is certified with.
    #[test]
    fn bounds_contain_roots() {
        let plant = Plant::third_order(2.0, 1.0, 0.5, 3.0, 0.4).unwrap();
        let r = closed_loop_roots(
            &plant,
            1.2,
            &RootsOptions {
                count: 12,
                nodes: None,
            },
        )
        .unwrap();
        let eq = DelayEquation::static_feedback(&plant, 1.2).unwrap();
        for c in &r.roots {
            let rc = loop_bound(plant.den(), plant.num(), 1.2, 0.4, c.s.re);
            assert!(c.s.norm() <= rc * (1.0 + 1e-12));
            assert!(c.s.norm() <= eq.modulus_bound(c.s.re) * (1.0 + 1e-12));
        }
    }

    /// The static loop needs a one-dimensional history.
    #[test]
    fn static_loop_history_rank_one() {
        let plant = Plant::third_order(2.0, 1.0, 0.5, 3.0, 0.4).unwrap();
        let eq = DelayEquation::static_feedback(&plant, 1.2).unwrap();
        assert_eq!(history_basis(&eq).ncols(), 1);
        assert_eq!(generator_matrix(&eq, 10).nrows(), 13);
    }

    /// The small eigensolver against faer's (a second algorithm) on the generator of the
    /// paper's loop, stiff and unbalanced.
    #[test]
    fn small_eigensolver_matches_faer_on_generator() {
        // The generator of the paper's loop, stiff and unbalanced.
        let plant = Plant::third_order(0.0646, 1.1772, 0.9715, 5.409, 0.25).unwrap();
        let eq = DelayEquation::static_feedback(&plant, 600.0).unwrap();
        let g = generator_matrix(&eq, 40);
        let n = g.nrows();
        let a: Vec<f64> = (0..n * n).map(|k| g[(k / n, k % n)]).collect();
        let mine = small_eigenvalues(a, n).unwrap();
        for z in &g.eigenvalues().unwrap() {
            let d = mine
                .iter()
                .map(|w| (w - z).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(d < 1e-7 * (1.0 + z.norm()), "{z} missing ({d})");
        }
    }

    /// Winding number of a polynomial with known roots (2 inside the box).
    #[test]
    fn winding_counts_polynomial_roots() {
        let q = QuasiPoly {
            terms: vec![(
                crate::poly::Poly::from_roots(&[
                    Complex64::new(1.0, 0.0),
                    Complex64::new(-3.0, 0.0),
                    Complex64::new(2.0, 0.0),
                ]),
                0.0,
            )],
        };
        let f = QuasiFn {
            q,
            plant: None,
            k: 0.0,
        };
        let sq = [
            Complex64::new(0.0, -5.0),
            Complex64::new(5.0, -5.0),
            Complex64::new(5.0, 5.0),
            Complex64::new(0.0, 5.0),
        ];
        assert_eq!(winding(&f, &sq, 0.0, &[]), Some(2));
    }
}
