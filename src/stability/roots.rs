//! Rightmost characteristic roots of retarded delay equations
//! `x'(t) = A0 x(t) + Σ_j A_j x(t − τ_j)` (issue 2, item 5), and of the static output-feedback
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
//!    dense eigensolver) approximate the characteristic roots; the approximation converges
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
//!    A start whose Newton iteration does not reach a residual ≤ 1e-9 is discarded (it never
//!    reaches the output). Refined roots closer than `1e-6 (1 + |s|)` are merged.
//! 3. **Certification by the argument principle.** Every root with `Re s ≥ σ` obeys
//!    `|s| ≤ R(σ)`: for the static loop `R` is the positive root of the Cauchy-type polynomial
//!    `ρⁿ − Σ_{i<n} (|d_i| + |k| e^(−στ) |n_i|) ρⁱ` (for larger `|s|`, `|D(s)| > |k N(s) e^(−τs)|`);
//!    for a general system `R = ‖A0‖ + Σ ‖A_j‖ e^(−στ_j)` in the 1- or ∞-norm after a diagonal
//!    (Osborne) balancing, since `s` is an eigenvalue of `A0 + Σ A_j e^(−sτ_j)`. The left edge
//!    `σ` is put halfway between the last returned root and the next one found. The winding
//!    number of the characteristic function along the rectangle
//!    `[σ, R'] × [−R', R']` (`R'` slightly above `R`), tracked with adaptive steps (at most
//!    1/τ_max apart, so `e^(−sτ)` turns by at most one radian between samples, and refined until
//!    successive values differ by less than half their modulus), must equal the number of
//!    returned roots counted with multiplicity. This guards against both missed rightmost roots
//!    (an under-resolved discretisation) and spurious ones (every returned root is a
//!    Newton-verified zero of the true characteristic function).
//!
//! ## How N is chosen
//! With `nodes: None`, N starts at `N₀ = ⌈ρτ/2 + 2√(ρτ)⌉ + 10` (at least 12), where
//! `ρ = R(0)` bounds the modulus of every root in the closed right half plane — so that all
//! potentially unstable roots are resolved from the first try. If the argument-principle check
//! fails (a root right of `σ` is missing, or Newton failed on one), N is doubled, up to a cap
//! (`N ≤ 512` and a matrix size ≤ 1024); if the check still fails, [`Error::Numerical`] is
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
use crate::poly::quasi::QuasiPoly;
use faer::Mat;
use num_complex::Complex64;

/// `x'(t) = A0 x(t) + Σ_j A_j x(t − τ_j)`, all `τ_j > 0` (a `τ_j = 0` term is folded into `A0`).
///
/// Delayed terms whose matrix is zero are dropped, so [`DelayEquation::max_delay`] is the largest
/// delay that matters.
#[derive(Debug, Clone)]
pub struct DelayEquation {
    a0: Mat<f64>,
    delayed: Vec<(f64, Mat<f64>)>,
}

impl DelayEquation {
    /// Builds the equation, validating sizes, finiteness and delays `τ_j ≥ 0`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a non-square or empty `A0`, a delayed matrix of another
    /// size, a non-finite entry, or a negative / non-finite delay.
    ///
    /// # Example
    /// ```
    /// use delaystab::stability::roots::DelayEquation;
    /// use faer::Mat;
    /// // x' = −x(t − 1)
    /// let eq = DelayEquation::new(Mat::zeros(1, 1), vec![(1.0, Mat::from_fn(1, 1, |_, _| -1.0))]).unwrap();
    /// assert_eq!(eq.max_delay(), 1.0);
    /// assert!(DelayEquation::new(Mat::zeros(1, 1), vec![(-1.0, Mat::zeros(1, 1))]).is_err());
    /// ```
    pub fn new(a0: Mat<f64>, delayed: Vec<(f64, Mat<f64>)>) -> Result<Self> {
        let d = a0.nrows();
        if d == 0 || a0.ncols() != d {
            return Err(Error::invalid(
                "A0",
                format!("must be square and non-empty, got {}×{}", d, a0.ncols()),
            ));
        }
        check_finite("A0", &a0)?;
        let mut a0 = a0;
        let mut kept = Vec::new();
        for (j, (tau, a)) in delayed.into_iter().enumerate() {
            let name = format!("A{}", j + 1);
            if a.nrows() != d || a.ncols() != d {
                return Err(Error::invalid(
                    name,
                    format!("must be {d}×{d}, got {}×{}", a.nrows(), a.ncols()),
                ));
            }
            check_finite(&name, &a)?;
            if !tau.is_finite() || tau < 0.0 {
                return Err(Error::invalid(
                    format!("tau{}", j + 1),
                    format!("delay must be finite and ≥ 0, got {tau}"),
                ));
            }
            if tau == 0.0 {
                a0 += &a;
            } else if max_abs(&a) > 0.0 {
                kept.push((tau, a));
            }
        }
        Ok(DelayEquation { a0, delayed: kept })
    }

    /// Closed loop of static output feedback `u = −k y` on a plant (controllable canonical
    /// realisation): `x' = A x − k B C x(t − τ)`; its characteristic function is
    /// `D(s) + k N(s) e^(−τs)` (`D` monic), eq. (6)/(10) of the paper for its plant classes.
    ///
    /// `A` is the companion matrix with last row `−d_0 … −d_{n−1}`, `B = e_n`,
    /// `C = (n_0 … n_{n−1})`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a non-finite gain or a plant without dynamics.
    pub fn static_feedback(plant: &Plant, k: f64) -> Result<Self> {
        let k = crate::error::finite("k", k)?;
        let n = plant.order();
        if n == 0 {
            return Err(Error::invalid(
                "plant",
                "has no dynamics (constant denominator)",
            ));
        }
        let ss = crate::lti::ss::StateSpace::from_plant(
            plant,
            crate::lti::ss::Realization::Controllable,
        )?;
        let bc = Mat::<f64>::from_fn(n, n, |i, j| -k * ss.b[i] * ss.c[j]);
        let a = ss.a;
        DelayEquation::new(a, vec![(plant.delay(), bc)])
    }

    /// State dimension d.
    pub fn dim(&self) -> usize {
        self.a0.nrows()
    }

    /// Largest delay (0 without delayed terms).
    pub fn max_delay(&self) -> f64 {
        self.delayed.iter().map(|t| t.0).fold(0.0, f64::max)
    }

    /// The undelayed matrix `A0`.
    pub fn a0(&self) -> &Mat<f64> {
        &self.a0
    }

    /// The delayed terms `(τ_j, A_j)`, all `τ_j > 0`.
    pub fn delayed(&self) -> &[(f64, Mat<f64>)] {
        &self.delayed
    }

    /// Characteristic matrix `Δ(s) = sI − A0 − Σ A_j e^(−sτ_j)`.
    pub fn char_matrix(&self, s: Complex64) -> Mat<Complex64> {
        let d = self.dim();
        let mut buf = vec![Complex64::new(0.0, 0.0); d * d];
        self.fill_char(s, &mut buf, None);
        Mat::<Complex64>::from_fn(d, d, |i, j| buf[i * d + j])
    }

    /// Row-major `Δ(s)` into `m`, and `Δ'(s)` into `dm` when given.
    fn fill_char(&self, s: Complex64, m: &mut [Complex64], dm: Option<&mut [Complex64]>) {
        let d = self.dim();
        let ex: Vec<Complex64> = self.delayed.iter().map(|(t, _)| (-s * *t).exp()).collect();
        for i in 0..d {
            for j in 0..d {
                let mut v = Complex64::new(-self.a0[(i, j)], 0.0);
                if i == j {
                    v += s;
                }
                for ((_, a), e) in self.delayed.iter().zip(&ex) {
                    v -= e * a[(i, j)];
                }
                m[i * d + j] = v;
            }
        }
        if let Some(dm) = dm {
            for i in 0..d {
                for j in 0..d {
                    let mut v = Complex64::new(if i == j { 1.0 } else { 0.0 }, 0.0);
                    for ((t, a), e) in self.delayed.iter().zip(&ex) {
                        v += e * (a[(i, j)] * t);
                    }
                    dm[i * d + j] = v;
                }
            }
        }
    }

    /// `R(σ)`: every root with `Re s ≥ σ` has `|s| ≤ R(σ)` (balanced 1-/∞-norm bound).
    fn modulus_bound(&self, sigma: f64) -> f64 {
        let d = self.dim();
        let scale = osborne(self);
        let norms = |a: &Mat<f64>| {
            let (mut n1, mut ninf) = (0.0f64, 0.0f64);
            for i in 0..d {
                let (mut r, mut c) = (0.0, 0.0);
                for j in 0..d {
                    r += (a[(i, j)] * scale[j] / scale[i]).abs();
                    c += (a[(j, i)] * scale[i] / scale[j]).abs();
                }
                ninf = ninf.max(r);
                n1 = n1.max(c);
            }
            (n1, ninf)
        };
        let (mut b1, mut binf) = norms(&self.a0);
        for (t, a) in &self.delayed {
            let (n1, ninf) = norms(a);
            let e = (-sigma * t).exp();
            b1 += n1 * e;
            binf += ninf * e;
        }
        b1.min(binf)
    }
}

fn max_abs(a: &Mat<f64>) -> f64 {
    let mut m = 0.0f64;
    for j in 0..a.ncols() {
        for i in 0..a.nrows() {
            m = m.max(a[(i, j)].abs());
        }
    }
    m
}

fn check_finite(name: &str, a: &Mat<f64>) -> Result<()> {
    for j in 0..a.ncols() {
        for i in 0..a.nrows() {
            if !a[(i, j)].is_finite() {
                return Err(Error::invalid(
                    name,
                    format!("entry ({i}, {j}) is not finite"),
                ));
            }
        }
    }
    Ok(())
}

/// Osborne balancing of `W = |A0| + Σ|A_j|`: a diagonal scaling `D` (powers of 2) making row and
/// column sums of `D⁻¹ W D` comparable; returns the diagonal.
fn osborne(eq: &DelayEquation) -> Vec<f64> {
    let d = eq.dim();
    let mut w = vec![0.0; d * d];
    for i in 0..d {
        for j in 0..d {
            if i != j {
                w[i * d + j] = eq.a0[(i, j)].abs()
                    + eq.delayed.iter().map(|(_, a)| a[(i, j)].abs()).sum::<f64>();
            }
        }
    }
    let mut dg = vec![1.0f64; d];
    for _ in 0..20 {
        let mut changed = false;
        for i in 0..d {
            let (mut r, mut c) = (0.0, 0.0);
            for j in 0..d {
                r += w[i * d + j] * dg[j] / dg[i];
                c += w[j * d + i] * dg[i] / dg[j];
            }
            if r == 0.0 || c == 0.0 {
                continue;
            }
            // Scale dg[i] by f = 2^p so that r/f and c·f are closest (f ≈ √(r/c)).
            let f = (r / c).sqrt().log2().round().exp2();
            if f != 1.0 && (r / f + c * f) < 0.95 * (r + c) {
                dg[i] *= f;
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    dg
}

/// A characteristic root with its residual.
///
/// Serialises as `{"re": x, "im": y, "residual": r}` (the `roots --json` contract).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CharRoot {
    /// The root.
    pub s: Complex64,
    /// Dimensionless residual: relative `|det Δ(s)|` from [`rightmost_roots`], relative
    /// `|Q(s)|` from [`closed_loop_roots`] (definitions in the module docs).
    pub residual: f64,
}

impl serde::Serialize for CharRoot {
    fn serialize<S: serde::Serializer>(&self, ser: S) -> std::result::Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let mut st = ser.serialize_struct("CharRoot", 3)?;
        st.serialize_field("re", &self.s.re)?;
        st.serialize_field("im", &self.s.im)?;
        st.serialize_field("residual", &self.residual)?;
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
            return Err(Error::invalid("count", "must be at least 1"));
        }
        if self.count > MAX_ROOTS {
            return Err(Error::invalid(
                "count",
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
                "nodes",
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
const RESIDUAL_OK: f64 = 1e-9;

/// The `count` rightmost characteristic roots of `x' = A0 x + Σ A_j x(t − τ_j)`, Newton-refined
/// on `det Δ(s)` and certified by the argument principle (module docs).
///
/// # Errors
/// [`Error::InvalidParameter`] for `count = 0` or `nodes` outside `2..=512`;
/// [`Error::Numerical`] when the eigensolver fails or the found roots cannot be certified
/// complete (a root missing right of the returned ones) at the largest N tried.
///
/// # Example
/// ```
/// use delaystab::stability::roots::{DelayEquation, RootsOptions, rightmost_roots};
/// use faer::Mat;
/// // x' = −(π/2) x(t − 1) has the rightmost pair ±jπ/2 exactly.
/// let a1 = Mat::from_fn(1, 1, |_, _| -std::f64::consts::FRAC_PI_2);
/// let eq = DelayEquation::new(Mat::zeros(1, 1), vec![(1.0, a1)]).unwrap();
/// let r = rightmost_roots(&eq, &RootsOptions::default()).unwrap();
/// assert!(r.spectral_abscissa.abs() < 1e-12);
/// assert!((r.roots[0].s.im - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
/// ```
pub fn rightmost_roots(eq: &DelayEquation, opts: &RootsOptions) -> Result<RightmostRoots> {
    let f = DetFn::new(eq);
    solve(eq, &f, |sigma| eq.modulus_bound(sigma), opts)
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

/// [`closed_loop_roots`] without the loop-gain limit (internal sweeps over gains).
fn loop_roots(plant: &Plant, k: f64, opts: &RootsOptions) -> Result<RightmostRoots> {
    let eq = DelayEquation::static_feedback(plant, k)?;
    let q = QuasiPoly::closed_loop(plant.den(), plant.num(), k, plant.delay());
    let f = QuasiFn {
        q,
        plant: Some(plant),
        k,
    };
    let (den, num, tau) = (plant.den(), plant.num(), plant.delay());
    solve(&eq, &f, |sigma| cauchy_bound(den, num, k, tau, sigma), opts)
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
// Characteristic functions

/// A characteristic function: value (for the argument principle), Newton step, residual.
trait CharFn {
    fn value(&self, s: Complex64) -> Complex64;
    /// `f(s)/f'(s)`; `None` when it cannot be formed.
    fn newton_step(&self, s: Complex64) -> Option<Complex64>;
    fn residual(&self, s: Complex64) -> f64;
}

/// `Q(s)` of the static loop; evaluated through the plant's factors when it has them.
struct QuasiFn<'a> {
    q: QuasiPoly,
    /// The plant, when its factored form should be used.
    plant: Option<&'a Plant>,
    k: f64,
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
struct DetFn<'a> {
    eq: &'a DelayEquation,
}

impl<'a> DetFn<'a> {
    fn new(eq: &'a DelayEquation) -> Self {
        DetFn { eq }
    }
}

impl CharFn for DetFn<'_> {
    fn value(&self, s: Complex64) -> Complex64 {
        let d = self.eq.dim();
        let mut m = vec![Complex64::new(0.0, 0.0); d * d];
        self.eq.fill_char(s, &mut m, None);
        lu_in_place(&mut m, d).map_or(Complex64::new(0.0, 0.0), |(det, _)| det)
    }
    fn newton_step(&self, s: Complex64) -> Option<Complex64> {
        let d = self.eq.dim();
        let mut m = vec![Complex64::new(0.0, 0.0); d * d];
        let mut dm = vec![Complex64::new(0.0, 0.0); d * d];
        self.eq.fill_char(s, &mut m, Some(&mut dm));
        let Some((_, piv)) = lu_in_place(&mut m, d) else {
            return Some(Complex64::new(0.0, 0.0)); // exactly singular: at a root
        };
        // trace(Δ⁻¹ Δ') column by column.
        let mut tr = Complex64::new(0.0, 0.0);
        let mut col = vec![Complex64::new(0.0, 0.0); d];
        for c in 0..d {
            for i in 0..d {
                col[i] = dm[piv[i] * d + c];
            }
            lu_solve(&m, d, &mut col);
            tr += col[c];
        }
        let st = tr.inv();
        st.is_finite().then_some(st)
    }
    fn residual(&self, s: Complex64) -> f64 {
        let eq = self.eq;
        let d = eq.dim();
        let ex: Vec<f64> = eq.delayed.iter().map(|(t, _)| (-s.re * t).exp()).collect();
        let mut scale = 1.0;
        for i in 0..d {
            let mut row = 0.0;
            for j in 0..d {
                let mut v = eq.a0[(i, j)].abs();
                if i == j {
                    v += s.norm();
                }
                for ((_, a), e) in eq.delayed.iter().zip(&ex) {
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

/// LU with partial pivoting of a row-major d×d matrix; returns the determinant and the row
/// permutation (`piv[i]` = original row now at i), or `None` if exactly singular.
pub(crate) fn lu_in_place(m: &mut [Complex64], d: usize) -> Option<(Complex64, Vec<usize>)> {
    let mut piv: Vec<usize> = (0..d).collect();
    let mut det = Complex64::new(1.0, 0.0);
    for k in 0..d {
        let p = (k..d)
            .max_by(|&a, &b| m[a * d + k].norm().total_cmp(&m[b * d + k].norm()))
            .unwrap_or(k);
        if m[p * d + k].norm() == 0.0 {
            return None;
        }
        if p != k {
            for j in 0..d {
                m.swap(k * d + j, p * d + j);
            }
            piv.swap(k, p);
            det = -det;
        }
        let pk = m[k * d + k];
        det *= pk;
        for i in k + 1..d {
            let l = m[i * d + k] / pk;
            m[i * d + k] = l;
            for j in k + 1..d {
                let v = m[k * d + j];
                m[i * d + j] -= l * v;
            }
        }
    }
    Some((det, piv))
}

/// Solves `LU x = b` in place (b already permuted).
pub(crate) fn lu_solve(m: &[Complex64], d: usize, b: &mut [Complex64]) {
    for i in 0..d {
        for j in 0..i {
            let v = m[i * d + j] * b[j];
            b[i] -= v;
        }
    }
    for i in (0..d).rev() {
        for j in i + 1..d {
            let v = m[i * d + j] * b[j];
            b[i] -= v;
        }
        b[i] /= m[i * d + i];
    }
}

/// `R(σ)` for `D(s) + k N(s) e^(−τs)`, `D` monic of degree n: the positive root of
/// `ρⁿ − Σ_{i<n} (|d_i| + |k| e^(−στ) |n_i|) ρⁱ`.
fn cauchy_bound(
    den: &crate::poly::Poly,
    num: &crate::poly::Poly,
    k: f64,
    tau: f64,
    sigma: f64,
) -> f64 {
    let n = den.degree();
    let e = (k.abs()) * (-sigma * tau).exp();
    let c: Vec<f64> = (0..n)
        .map(|i| den.coeff(i).abs() + e * num.coeff(i).abs())
        .collect();
    // g(ρ) = Σ c_i ρ^(i−n) = Σ c_i u^(n−i), u = 1/ρ, is decreasing in ρ; find g(ρ) = 1.
    let g = |r: f64| {
        let u = 1.0 / r;
        c.iter().fold(0.0, |acc, ci| (acc + ci) * u)
    };
    let mut hi = 1.0 + c.iter().fold(0.0f64, |a, b| a.max(*b));
    if !hi.is_finite() {
        return f64::INFINITY;
    }
    let mut lo = 0.0;
    for _ in 0..48 {
        let mid = 0.5 * (lo + hi);
        if g(mid) > 1.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    hi
}

// ---------------------------------------------------------------------------------------------
// The driver

fn solve<F: CharFn>(
    eq: &DelayEquation,
    f: &F,
    bound: impl Fn(f64) -> f64,
    opts: &RootsOptions,
) -> Result<RightmostRoots> {
    opts.validate()?;
    let count = opts.count;
    let tau = eq.max_delay();
    if tau == 0.0 {
        let ev = eigenvalues(eq.a0.clone())?;
        let found = refine(f, &ev, usize::MAX);
        let missing = ev.len().saturating_sub(found.iter().map(|r| r.1).sum());
        if found.is_empty() || missing > 0 && found.len() < count {
            return Err(Error::Numerical(format!(
                "Newton refinement of the eigenvalues of A0 failed ({missing} of {} lost)",
                ev.len()
            )));
        }
        let sel = select(&found, count).0;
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
    loop {
        let ev = eigenvalues(generator_matrix(eq, n))?;
        let found = refine(f, &ev, count + 3);
        let check = if found.is_empty() {
            Err("no eigenvalue approximation converged under Newton".to_string())
        } else {
            let (sel, sigma) = select(&found, count);
            certify(f, &found, sel.len(), sigma, bound(sigma), tau).map(|_| sel)
        };
        match check {
            Ok(sel) => return Ok(finish(sel, n)),
            Err(why) => {
                if opts.nodes.is_some() || n >= n_cap {
                    return Err(Error::Numerical(format!(
                        "rightmost roots not certified with N = {n} Chebyshev nodes: {why}"
                    )));
                }
                n = (2 * n).min(n_cap);
            }
        }
    }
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

fn eigenvalues(m: Mat<f64>) -> Result<Vec<Complex64>> {
    let n = m.nrows();
    if n <= SMALL_EIG {
        let a: Vec<f64> = (0..n * n).map(|k| m[(k / n, k % n)]).collect();
        if let Some(ev) = small_eigenvalues(a, n) {
            return Ok(ev);
        }
    }
    let ev = m.eigenvalues().map_err(|e| {
        Error::Numerical(format!("eigenvalues of the discretised generator: {e:?}"))
    })?;
    if ev.iter().any(|z| !z.is_finite()) {
        return Err(Error::Numerical(
            "eigensolver returned non-finite values".into(),
        ));
    }
    Ok(ev)
}

/// Newton on `f` from `s0`; `None` unless the residual ends ≤ [`RESIDUAL_OK`].
fn newton<F: CharFn>(f: &F, s0: Complex64) -> Option<CharRoot> {
    let mut s = s0;
    let lim = 1e3 * (1.0 + s0.norm());
    let mut small = 0;
    for _ in 0..60 {
        let st = f.newton_step(s)?;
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
    (residual <= RESIDUAL_OK).then_some(CharRoot { s, residual })
}

/// Refines approximations in order of decreasing real part (those with `Im ≥ 0`; conjugates are
/// added) until `want` distinct roots are found. Returns distinct roots, sorted, with the
/// number of starts that converged to each (a multiplicity hint).
fn refine<F: CharFn>(f: &F, ev: &[Complex64], want: usize) -> Vec<(CharRoot, usize)> {
    let mut cand: Vec<Complex64> = ev
        .iter()
        .copied()
        .filter(|z| z.im >= -1e-12 * (1.0 + z.norm()))
        .collect();
    cand.sort_by(|a, b| b.re.total_cmp(&a.re));
    let mut out: Vec<(CharRoot, usize)> = Vec::new();
    let limit = want.saturating_mul(3).saturating_add(20);
    for (i, &z) in cand.iter().enumerate() {
        if i >= limit || out.len() >= want {
            break;
        }
        let Some(r) = newton(f, z) else { continue };
        for s in [r.s, r.s.conj()] {
            if let Some(e) = out.iter_mut().find(|e| same(e.0.s, s)) {
                e.1 += 1;
                if r.residual < e.0.residual {
                    e.0 = CharRoot {
                        s,
                        residual: r.residual,
                    };
                }
            } else {
                out.push((
                    CharRoot {
                        s,
                        residual: r.residual,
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

fn same(a: Complex64, b: Complex64) -> bool {
    (a - b).norm() <= 1e-6 * (1.0 + a.norm())
}

fn cmp_roots(a: Complex64, b: Complex64) -> std::cmp::Ordering {
    b.re.total_cmp(&a.re).then(b.im.total_cmp(&a.im))
}

/// The first `count` roots, extended over conjugates and ties, and the abscissa `σ` of a
/// vertical line separating them from the rest.
fn select(found: &[(CharRoot, usize)], count: usize) -> (Vec<CharRoot>, f64) {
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
    let sigma = match found.get(k) {
        Some(next) => 0.5 * (last + next.0.s.re),
        None => last - 0.5 - 0.25 * last.abs(),
    };
    (found[..k].iter().map(|e| e.0).collect(), sigma)
}

/// Checks by the argument principle that exactly the `expected` roots (with multiplicity
/// hints from `found`) lie right of `σ`.
fn certify<F: CharFn>(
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
        let sel = &found[..expected];
        let mut total = 0i64;
        for (i, e) in sel.iter().enumerate() {
            let mut rad = 1e-4 * (1.0 + e.0.s.norm());
            for (j, o) in found.iter().enumerate() {
                if j != i {
                    rad = rad.min(0.25 * (o.0.s - e.0.s).norm());
                }
            }
            rad = rad.min(0.5 * (e.0.s.re - sigma));
            let c = e.0.s;
            let sq = [
                c + Complex64::new(-rad, -rad),
                c + Complex64::new(rad, -rad),
                c + Complex64::new(rad, rad),
                c + Complex64::new(-rad, rad),
            ];
            total += winding(f, &sq, tau).unwrap_or(1).max(1);
        }
        if total == w {
            return Ok(());
        }
    }
    Err(format!(
        "{w} roots right of Re s = {sigma:.6} by the argument principle, {expected} found"
    ))
}

/// Winding number of `f` along the closed polygon `pts` (counter-clockwise), `None` if the
/// phase could not be tracked (a root on or very near the contour).
fn winding<F: CharFn>(f: &F, pts: &[Complex64], tau: f64) -> Option<i64> {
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

fn seg_phase<F: CharFn>(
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

// ---------------------------------------------------------------------------------------------
// The discretisation

/// Orthonormal basis `Q` (d × r) of the joint row space of the delayed matrices (pivoted
/// modified Gram–Schmidt on their rows).
fn history_basis(eq: &DelayEquation) -> Mat<f64> {
    let d = eq.dim();
    let mut rows: Vec<Vec<f64>> = Vec::new();
    for (_, a) in &eq.delayed {
        for i in 0..d {
            rows.push((0..d).map(|j| a[(i, j)]).collect());
        }
    }
    let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    let scale = rows.iter().map(|r| norm(r)).fold(0.0, f64::max);
    let mut q: Vec<Vec<f64>> = Vec::new();
    while q.len() < d && scale > 0.0 {
        let (best, bn) = rows
            .iter()
            .enumerate()
            .map(|(i, r)| (i, norm(r)))
            .fold((0, 0.0), |acc, x| if x.1 > acc.1 { x } else { acc });
        if bn <= 1e-13 * scale {
            break;
        }
        let mut v: Vec<f64> = rows[best].iter().map(|x| x / bn).collect();
        // Re-orthogonalise against the basis for stability.
        for u in &q {
            let p: f64 = u.iter().zip(&v).map(|(a, b)| a * b).sum();
            v.iter_mut().zip(u).for_each(|(x, y)| *x -= p * y);
        }
        let vn = norm(&v);
        v.iter_mut().for_each(|x| *x /= vn);
        for r in rows.iter_mut() {
            let p: f64 = r.iter().zip(&v).map(|(a, b)| a * b).sum();
            r.iter_mut().zip(&v).for_each(|(x, y)| *x -= p * y);
        }
        q.push(v);
    }
    Mat::<f64>::from_fn(d, q.len(), |i, j| q[j][i])
}

/// The discretised generator of size `d + rN` on the reduced history (module docs).
fn generator_matrix(eq: &DelayEquation, n: usize) -> Mat<f64> {
    let d = eq.dim();
    let tau = eq.max_delay();
    let q = history_basis(eq);
    let r = q.ncols();
    let (theta, dm) = cheb(n, tau);
    let size = d + r * n;
    let mut m = Mat::<f64>::zeros(size, size);
    for i in 0..d {
        for j in 0..d {
            m[(i, j)] = eq.a0[(i, j)];
        }
    }
    for (t, a) in &eq.delayed {
        let b = a * &q; // d × r
        let l = lagrange(&theta, -t);
        // Node 0 is x(0) itself: y_0 = Qᵀ x.
        let b0q = &b * q.transpose();
        for i in 0..d {
            for j in 0..d {
                m[(i, j)] += l[0] * b0q[(i, j)];
            }
        }
        for (k, lk) in l.iter().enumerate().skip(1) {
            if *lk == 0.0 {
                continue;
            }
            for i in 0..d {
                for c in 0..r {
                    m[(i, d + (k - 1) * r + c)] += lk * b[(i, c)];
                }
            }
        }
    }
    for bi in 1..=n {
        let row = d + (bi - 1) * r;
        for c in 0..r {
            for j in 0..d {
                m[(row + c, j)] = dm[bi][0] * q[(j, c)];
            }
            for bk in 1..=n {
                m[(row + c, d + (bk - 1) * r + c)] = dm[bi][bk];
            }
        }
    }
    m
}

/// Chebyshev extremal nodes on `[−τ, 0]` (θ_0 = 0, θ_N = −τ) and the differentiation matrix
/// (Trefethen 2000, `cheb`, with the trigonometric form of `x_i − x_j` and the negative-sum
/// diagonal).
fn cheb(n: usize, tau: f64) -> (Vec<f64>, Vec<Vec<f64>>) {
    let nf = n as f64;
    let h = std::f64::consts::PI / (2.0 * nf);
    let x: Vec<f64> = (0..=n)
        .map(|i| (std::f64::consts::PI * i as f64 / nf).cos())
        .collect();
    let c = |i: usize| if i == 0 || i == n { 2.0 } else { 1.0 };
    let mut dm = vec![vec![0.0; n + 1]; n + 1];
    for i in 0..=n {
        let mut sum = 0.0;
        for j in 0..=n {
            if i != j {
                let sign = if (i + j) % 2 == 0 { 1.0 } else { -1.0 };
                // x_i − x_j = 2 sin((i + j)h) sin((j − i)h)
                let diff =
                    2.0 * (((i + j) as f64) * h).sin() * (((j as f64) - (i as f64)) * h).sin();
                let v = c(i) / c(j) * sign / diff * 2.0 / tau;
                dm[i][j] = v;
                sum += v;
            }
        }
        dm[i][i] = -sum;
    }
    let theta = x.iter().map(|xi| tau * (xi - 1.0) / 2.0).collect();
    (theta, dm)
}

/// Lagrange basis values at `t` on the Chebyshev extremal nodes (barycentric formula, weights
/// `(−1)^k`, halved at the ends).
fn lagrange(theta: &[f64], t: f64) -> Vec<f64> {
    let n = theta.len() - 1;
    let mut l = vec![0.0; n + 1];
    let tol = 1e-14 * theta[n].abs();
    if let Some(k) = theta.iter().position(|&th| (th - t).abs() <= tol) {
        l[k] = 1.0;
        return l;
    }
    let mut total = 0.0;
    for k in 0..=n {
        let s = if k % 2 == 0 { 1.0 } else { -1.0 };
        let w = if k == 0 || k == n { s / 2.0 } else { s };
        l[k] = w / (t - theta[k]);
        total += l[k];
    }
    l.iter_mut().for_each(|v| *v /= total);
    l
}

// ---------------------------------------------------------------------------------------------
// A small dense eigensolver (for the discretised generator up to `SMALL_EIG` rows; faer above).

/// Matrices up to this size use [`small_eigenvalues`]; larger ones faer's solver.
const SMALL_EIG: usize = 160;

/// Eigenvalues of a small real matrix (row-major `a`, n × n): reduction to Hessenberg form by
/// stabilised elementary similarity transformations, then the Francis double-shift QR
/// iteration (`elmhes` + `hqr` of Wilkinson & Reinsch, *Handbook for Automatic Computation
/// II*, 1971; as in Press et al., *Numerical Recipes*, 3rd ed., §11.6). `None` when the QR
/// iteration does not converge (the caller then uses faer).
fn small_eigenvalues(mut a: Vec<f64>, n: usize) -> Option<Vec<Complex64>> {
    let idx = |i: usize, j: usize| i * n + j;
    // elmhes
    for m in 1..n.saturating_sub(1) {
        let mut x = 0.0f64;
        let mut i = m;
        for j in m..n {
            if a[idx(j, m - 1)].abs() > x.abs() {
                x = a[idx(j, m - 1)];
                i = j;
            }
        }
        if i != m {
            for j in m - 1..n {
                a.swap(idx(i, j), idx(m, j));
            }
            for j in 0..n {
                a.swap(idx(j, i), idx(j, m));
            }
        }
        if x != 0.0 {
            for i in m + 1..n {
                let mut y = a[idx(i, m - 1)];
                if y != 0.0 {
                    y /= x;
                    a[idx(i, m - 1)] = 0.0;
                    for j in m..n {
                        a[idx(i, j)] -= y * a[idx(m, j)];
                    }
                    for j in 0..n {
                        a[idx(j, m)] += y * a[idx(j, i)];
                    }
                }
            }
        }
    }
    for i in 0..n {
        for j in 0..i.saturating_sub(1) {
            a[idx(i, j)] = 0.0;
        }
    }
    // hqr
    let mut wr = vec![Complex64::new(0.0, 0.0); n];
    let eps = f64::EPSILON;
    let mut anorm = 0.0;
    for i in 0..n {
        for j in i.saturating_sub(1)..n {
            anorm += a[idx(i, j)].abs();
        }
    }
    let sign = |a: f64, b: f64| if b >= 0.0 { a.abs() } else { -a.abs() };
    let mut nn = n as isize - 1;
    let mut t = 0.0;
    while nn >= 0 {
        let mut its = 0;
        loop {
            let nu = nn as usize;
            let mut l = nu;
            while l > 0 {
                let mut s = a[idx(l - 1, l - 1)].abs() + a[idx(l, l)].abs();
                if s == 0.0 {
                    s = anorm;
                }
                if a[idx(l, l - 1)].abs() <= eps * s {
                    a[idx(l, l - 1)] = 0.0;
                    break;
                }
                l -= 1;
            }
            let mut x = a[idx(nu, nu)];
            if l == nu {
                wr[nu] = Complex64::new(x + t, 0.0);
                nn -= 1;
            } else {
                let mut y = a[idx(nu - 1, nu - 1)];
                let mut w = a[idx(nu, nu - 1)] * a[idx(nu - 1, nu)];
                if l == nu - 1 {
                    let p = 0.5 * (y - x);
                    let q = p * p + w;
                    let mut z = q.abs().sqrt();
                    x += t;
                    if q >= 0.0 {
                        z = p + sign(z, p);
                        wr[nu - 1] = Complex64::new(x + z, 0.0);
                        wr[nu] = wr[nu - 1];
                        if z != 0.0 {
                            wr[nu] = Complex64::new(x - w / z, 0.0);
                        }
                    } else {
                        wr[nu] = Complex64::new(x + p, -z);
                        wr[nu - 1] = wr[nu].conj();
                    }
                    nn -= 2;
                } else {
                    if its == 60 {
                        return None;
                    }
                    if its == 10 || its == 20 || its == 40 {
                        t += x;
                        for i in 0..=nu {
                            a[idx(i, i)] -= x;
                        }
                        let s = a[idx(nu, nu - 1)].abs() + a[idx(nu - 1, nu - 2)].abs();
                        x = 0.75 * s;
                        y = x;
                        w = -0.4375 * s * s;
                    }
                    its += 1;
                    let (mut p, mut q, mut r);
                    let mut m = nu - 2;
                    loop {
                        let z = a[idx(m, m)];
                        r = x - z;
                        let s = y - z;
                        p = (r * s - w) / a[idx(m + 1, m)] + a[idx(m, m + 1)];
                        q = a[idx(m + 1, m + 1)] - z - r - s;
                        r = a[idx(m + 2, m + 1)];
                        let s = p.abs() + q.abs() + r.abs();
                        p /= s;
                        q /= s;
                        r /= s;
                        if m == l {
                            break;
                        }
                        let u = a[idx(m, m - 1)].abs() * (q.abs() + r.abs());
                        let v = p.abs()
                            * (a[idx(m - 1, m - 1)].abs() + z.abs() + a[idx(m + 1, m + 1)].abs());
                        if u <= eps * v {
                            break;
                        }
                        m -= 1;
                    }
                    for i in m..nu - 1 {
                        a[idx(i + 2, i)] = 0.0;
                        if i != m {
                            a[idx(i + 2, i - 1)] = 0.0;
                        }
                    }
                    for k in m..nu {
                        if k != m {
                            p = a[idx(k, k - 1)];
                            q = a[idx(k + 1, k - 1)];
                            r = 0.0;
                            if k + 1 != nu {
                                r = a[idx(k + 2, k - 1)];
                            }
                            x = p.abs() + q.abs() + r.abs();
                            if x != 0.0 {
                                p /= x;
                                q /= x;
                                r /= x;
                            }
                        }
                        let s = sign((p * p + q * q + r * r).sqrt(), p);
                        if s != 0.0 {
                            if k == m {
                                if l != m {
                                    a[idx(k, k - 1)] = -a[idx(k, k - 1)];
                                }
                            } else {
                                a[idx(k, k - 1)] = -s * x;
                            }
                            p += s;
                            x = p / s;
                            y = q / s;
                            let z = r / s;
                            q /= p;
                            r /= p;
                            for j in k..=nu {
                                let mut pp = a[idx(k, j)] + q * a[idx(k + 1, j)];
                                if k + 1 != nu {
                                    pp += r * a[idx(k + 2, j)];
                                    a[idx(k + 2, j)] -= pp * z;
                                }
                                a[idx(k + 1, j)] -= pp * y;
                                a[idx(k, j)] -= pp * x;
                            }
                            let mmin = if nu < k + 3 { nu } else { k + 3 };
                            for i in l..=mmin {
                                let mut pp = x * a[idx(i, k)] + y * a[idx(i, k + 1)];
                                if k + 1 != nu {
                                    pp += z * a[idx(i, k + 2)];
                                    a[idx(i, k + 2)] -= pp * r;
                                }
                                a[idx(i, k + 1)] -= pp * q;
                                a[idx(i, k)] -= pp;
                            }
                        }
                    }
                }
            }
            if !(nn >= 0 && (l as isize) + 1 < nn) {
                break;
            }
        }
    }
    wr.iter().all(|z| z.is_finite()).then_some(wr)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The differentiation matrix is exact on polynomials of degree ≤ N.
    #[test]
    fn cheb_differentiates_polynomials_exactly() {
        let (th, dm) = cheb(6, 2.0);
        let p = |t: f64| 1.0 + t - 2.0 * t.powi(3) + 0.5 * t.powi(6);
        let dp = |t: f64| 1.0 - 6.0 * t * t + 3.0 * t.powi(5);
        for i in 0..=6 {
            let v: f64 = (0..=6).map(|j| dm[i][j] * p(th[j])).sum();
            assert!((v - dp(th[i])).abs() < 1e-11, "{i}: {v} vs {}", dp(th[i]));
        }
        assert_eq!(th[0], 0.0);
        assert!((th[6] + 2.0).abs() < 1e-15);
    }

    /// Barycentric interpolation reproduces polynomials of degree ≤ N.
    #[test]
    fn lagrange_interpolates_polynomials() {
        let (th, _) = cheb(5, 1.5);
        let p = |t: f64| 3.0 - t + t.powi(4) - 0.2 * t.powi(5);
        for t in [-0.3, -1.1, -1.5, 0.0, -0.77] {
            let l = lagrange(&th, t);
            let v: f64 = l.iter().zip(&th).map(|(a, b)| a * p(*b)).sum();
            assert!((v - p(t)).abs() < 1e-12);
        }
    }

    /// The complex LU determinant against the 2×2 formula.
    #[test]
    fn lu_determinant() {
        let c = |re, im| Complex64::new(re, im);
        let mut m = vec![c(1.0, 2.0), c(3.0, -1.0), c(0.5, 0.0), c(-2.0, 1.0)];
        let expect = m[0] * m[3] - m[1] * m[2];
        let (det, _) = lu_in_place(&mut m, 2).unwrap();
        assert!((det - expect).norm() < 1e-14);
    }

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
            let rc = cauchy_bound(plant.den(), plant.num(), 1.2, 0.4, c.s.re);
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

    /// The small eigensolver against faer's on random matrices (a second algorithm).
    #[test]
    fn small_eigensolver_matches_faer() {
        let mut state = 0x1234_5678_9abc_def0u64;
        let mut rnd = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for n in (1..40).chain([60, 100]) {
            let m = Mat::<f64>::from_fn(n, n, |_, _| rnd());
            let a: Vec<f64> = (0..n * n).map(|k| m[(k / n, k % n)]).collect();
            let mine = small_eigenvalues(a, n).unwrap();
            let theirs = m.eigenvalues().unwrap();
            assert_eq!(mine.len(), n);
            for z in &theirs {
                let d = mine
                    .iter()
                    .map(|w| (w - z).norm())
                    .fold(f64::INFINITY, f64::min);
                assert!(d < 1e-9 * (1.0 + z.norm()), "n = {n}: {z} missing ({d})");
            }
        }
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
        assert_eq!(winding(&f, &sq, 0.0), Some(2));
    }
}
