//! SISO state-space models `x' = A x + B u`, `y = C x + D u` and realisations of a plant's
//! delay-free part `G = N/D` (the paper's eq. (10)–(11), which does not say which realisation
//! it uses: ERRATA 7).
//!
//! Every realisation documents its **state order**. With `D(s) = sⁿ + d_{n−1}sⁿ⁻¹ + … + d₀`
//! (monic, as [`Plant`] stores it) and `N(s) = n_{n−1}sⁿ⁻¹ + … + n₀`:
//!
//! - [`Realization::Controllable`] (phase-variable form): `D(p) z = u`, `y = N(p) z`, states
//!   `x₁ = z, x₂ = z', …, x_n = z⁽ⁿ⁻¹⁾`. `A` has ones on the superdiagonal and last row
//!   `[−d₀ … −d_{n−1}]`, `B = e_n`, `C = [n₀ … n_{n−1}]`.
//! - [`Realization::MatlabTf2ss`]: MATLAB's `tf2ss` — the controllable form with the states
//!   reversed (`x₁ = z⁽ⁿ⁻¹⁾, …, x_n = z`): first row `[−d_{n−1} … −d₀]`, ones on the
//!   subdiagonal, `B = e₁`, `C = [n_{n−1} … n₀]`.
//! - [`Realization::Observable`]: the dual `(Aᵀ, Cᵀ, Bᵀ)` of the controllable form: ones on
//!   the subdiagonal, last column `[−d₀ … −d_{n−1}]ᵀ`, `B = [n₀ … n_{n−1}]ᵀ`, `C = e_nᵀ`, so
//!   `x_n = y`.
//! - [`Realization::Modal`] (real Jordan form, distinct poles only): one state per real pole
//!   `p` (`x' = p x + u`, output weight the residue `r = N(p)/D'(p)`), and per complex pair
//!   `σ ± jω` (listed with `ω > 0`, residue `r` at `σ + jω`) the block
//!   `[[σ, ω], [−ω, σ]]`, `B = [1, 0]ᵀ`, `C = [2 Re r, 2 Im r]`. Modes are ordered as
//!   [`Plant::poles`] returns them (decreasing real part).
//!
//! ## References
//! - T. Kailath, *Linear Systems*, Prentice Hall, 1980, §2.1 (canonical realisations).
//! - The MathWorks, `tf2ss` documentation (state order of the MATLAB realisation).
//! - U. J. J. Le Verrier (1840) / D. K. Faddeev: the characteristic polynomial recursion
//!   (here the equivalent eigenvalue route `N = det(sI − A + BC) − det(sI − A)` is used).

use crate::error::Param;
use crate::error::{Error, Result};
use crate::lti::Plant;
use crate::num::ComplexLu;
use crate::poly::Poly;
use faer::Mat;
use num_complex::Complex64;
use std::str::FromStr;

/// A SISO state-space model `x' = A x + B u`, `y = C x + d u`.
#[derive(Debug, Clone, PartialEq)]
pub struct StateSpace {
    /// State matrix `A` (n × n).
    pub a: Mat<f64>,
    /// Input vector `B` (length n).
    pub b: Vec<f64>,
    /// Output row `C` (length n).
    pub c: Vec<f64>,
    /// Feedthrough `D` (0 for a strictly proper plant).
    pub d: f64,
}

/// Which realisation of `G = N/D` to build; see the module docs for each state order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Realization {
    /// Controllable canonical (phase-variable) form, `B = e_n`.
    Controllable,
    /// Observable canonical form, `C = e_nᵀ`.
    Observable,
    /// Modal / real Jordan form (distinct poles).
    Modal,
    /// MATLAB `tf2ss`: controllable form with reversed states, `B = e₁`.
    MatlabTf2ss,
}

impl Realization {
    /// All realisations, in a fixed order (for reports).
    pub const ALL: [Realization; 4] = [
        Realization::Controllable,
        Realization::Observable,
        Realization::Modal,
        Realization::MatlabTf2ss,
    ];

    /// The command-line name (`controllable`, `observable`, `modal`, `tf2ss`).
    pub fn name(self) -> &'static str {
        match self {
            Realization::Controllable => "controllable",
            Realization::Observable => "observable",
            Realization::Modal => "modal",
            Realization::MatlabTf2ss => "tf2ss",
        }
    }
}

impl std::fmt::Display for Realization {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Realization {
    type Err = Error;
    /// Parses `controllable | observable | modal | tf2ss` (also `matlab`), case-insensitive.
    fn from_str(s: &str) -> Result<Self> {
        match s.trim().to_ascii_lowercase().as_str() {
            "controllable" | "ccf" => Ok(Realization::Controllable),
            "observable" | "ocf" => Ok(Realization::Observable),
            "modal" | "jordan" => Ok(Realization::Modal),
            "tf2ss" | "matlab" | "matlab-tf2ss" => Ok(Realization::MatlabTf2ss),
            other => Err(Error::invalid(
                Param::Realization,
                format!(
                    "unknown realisation `{other}` (expected controllable|observable|modal|tf2ss)"
                ),
            )),
        }
    }
}

/// Outcome of a controllability or observability rank test.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct RankTest {
    /// Numerical rank of the column-scaled controllability (observability) matrix.
    pub rank: usize,
    /// Order n of the system.
    pub order: usize,
    /// `rank == order`.
    pub full_rank: bool,
    /// Singular values of the scaled matrix, nonincreasing.
    pub singular_values: Vec<f64>,
    /// `σ_min/σ_max` of the scaled matrix (0 = exactly rank deficient; tiny = nearly so).
    pub relative_sigma_min: f64,
    /// Threshold used on `σ_i/σ_max` for the rank decision.
    pub tolerance: f64,
}

/// A transfer function `N(s)/D(s)`, `D` monic.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct TransferFunction {
    /// Numerator.
    pub num: Poly,
    /// Monic denominator `det(sI − A)`.
    pub den: Poly,
}

impl StateSpace {
    /// Builds a model, checking dimensions and finiteness.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a non-square `A`, mismatched lengths or non-finite entries.
    pub fn new(a: Mat<f64>, b: Vec<f64>, c: Vec<f64>, d: f64) -> Result<StateSpace> {
        let n = a.nrows();
        if a.ncols() != n {
            return Err(Error::invalid(
                Param::StateMatrix,
                format!("must be square, got {}×{}", n, a.ncols()),
            ));
        }
        if b.len() != n || c.len() != n {
            return Err(Error::invalid(
                Param::InputOutputMatrices,
                format!(
                    "lengths {}, {} do not match the order {n}",
                    b.len(),
                    c.len()
                ),
            ));
        }
        let finite = (0..n).all(|i| (0..n).all(|j| a[(i, j)].is_finite()))
            && b.iter().chain(c.iter()).all(|x| x.is_finite())
            && d.is_finite();
        if !finite {
            return Err(Error::invalid(Param::StateSpace, "entries must be finite"));
        }
        Ok(StateSpace { a, b, c, d })
    }

    /// Realises the delay-free part `G = N/D` of `plant` (the delay is not part of the model).
    ///
    /// # Errors
    /// [`Error::Design`] for the modal form of a plant with repeated poles; a zero-order plant
    /// is rejected with [`Error::InvalidParameter`].
    ///
    /// # Example
    /// ```
    /// use delaystab::{lti::Plant, lti::ss::{StateSpace, Realization}};
    /// let p = Plant::first_order(2.0, 1.0, 0.1).unwrap();
    /// let ss = StateSpace::from_plant(&p, Realization::Controllable).unwrap();
    /// assert_eq!((ss.a[(0, 0)], ss.b[0], ss.c[0]), (1.0, 1.0, 2.0));
    /// ```
    pub fn from_plant(plant: &Plant, realization: Realization) -> Result<StateSpace> {
        let n = plant.order();
        if n == 0 {
            return Err(Error::invalid(
                Param::Plant,
                "a static gain has no state-space realisation",
            ));
        }
        match realization {
            Realization::Controllable => Ok(controllable(plant)),
            Realization::Observable => Ok(controllable(plant).dual()),
            Realization::MatlabTf2ss => {
                let rev = Mat::<f64>::from_fn(n, n, |i, j| if i + j == n - 1 { 1.0 } else { 0.0 });
                controllable(plant).similarity(&rev)
            }
            Realization::Modal => modal(plant),
        }
    }

    /// Order n.
    pub fn order(&self) -> usize {
        self.b.len()
    }

    /// The dual system `(Aᵀ, Cᵀ, Bᵀ, D)`.
    pub fn dual(&self) -> StateSpace {
        StateSpace {
            a: self.a.transpose().to_owned(),
            b: self.c.clone(),
            c: self.b.clone(),
            d: self.d,
        }
    }

    /// Change of coordinates `x = T z`: returns `(T⁻¹AT, T⁻¹B, CT, D)`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] if `T` has the wrong size or is (numerically) singular.
    pub fn similarity(&self, t: &Mat<f64>) -> Result<StateSpace> {
        let n = self.order();
        if t.nrows() != n || t.ncols() != n {
            return Err(Error::invalid(
                Param::Similarity,
                format!("must be {n}×{n}"),
            ));
        }
        let ti = inverse(t).ok_or_else(|| Error::invalid(Param::Similarity, "is singular"))?;
        let a = &ti * &self.a * t;
        let b = mat_vec(&ti, &self.b);
        let c = (0..n)
            .map(|j| (0..n).map(|i| self.c[i] * t[(i, j)]).sum())
            .collect();
        StateSpace::new(a, b, c, self.d)
    }

    /// Eigenvalues of `A` (the poles), by decreasing real part.
    ///
    /// # Errors
    /// [`Error::NoConvergence`] if the eigenvalue solver fails.
    pub fn poles(&self) -> Result<Vec<Complex64>> {
        eigenvalues(&self.a)
    }

    /// `C (sI − A)⁻¹ B + D` at complex `s`.
    ///
    /// # Errors
    /// [`Error::Singular`] when `s` is (numerically) an eigenvalue of `A`.
    pub fn transfer_at(&self, s: Complex64) -> Result<Complex64> {
        let n = self.order();
        let m = cmat(n, |i, j| {
            let v = Complex64::new(-self.a[(i, j)], 0.0);
            if i == j { v + s } else { v }
        });
        let rhs: Vec<Complex64> = self.b.iter().map(|&x| Complex64::new(x, 0.0)).collect();
        let x = lu(n, m)
            .ok_or(Error::Singular {
                matrix: "sI − A",
                at: Some(s),
            })?
            .solve(&rhs);
        Ok(x.iter()
            .zip(&self.c)
            .map(|(xi, ci)| xi * ci)
            .sum::<Complex64>()
            + self.d)
    }

    /// State space → transfer function: `D(s) = det(sI − A)` and
    /// `N(s) = det(sI − A + BC) − det(sI − A) + d·D(s)` (both characteristic polynomials from
    /// eigenvalues), using `det(sI − A + BC) = det(sI − A)(1 + C(sI − A)⁻¹B)`.
    ///
    /// # Errors
    /// [`Error::NoConvergence`] if an eigenvalue computation fails.
    pub fn to_transfer(&self) -> Result<TransferFunction> {
        let n = self.order();
        let den = char_poly(&self.a)?;
        let abc = Mat::<f64>::from_fn(n, n, |i, j| self.a[(i, j)] - self.b[i] * self.c[j]);
        let cabc = char_poly(&abc)?;
        let mut num = &cabc - &den;
        // The leading sⁿ terms cancel exactly; the rest is a difference of two characteristic
        // polynomials, so rounding noise scales with their coefficients: drop it.
        let scale = den.norm1().max(cabc.norm1());
        let mut c = num.coeffs().to_vec();
        c.truncate(n);
        for x in c.iter_mut() {
            if x.abs() <= 64.0 * (n as f64) * f64::EPSILON * scale {
                *x = 0.0;
            }
        }
        num = &Poly::new(c) + &den.scale(self.d);
        Ok(TransferFunction { num, den })
    }

    /// The plant `C(sI − A)⁻¹B·e^(−τs)` of a strictly proper model.
    ///
    /// # Errors
    /// As [`StateSpace::to_transfer`] and [`Plant::new`] (`d ≠ 0` is not strictly proper).
    pub fn to_plant(&self, delay: f64) -> Result<Plant> {
        let tf = self.to_transfer()?;
        Plant::new(tf.num, tf.den, delay)
    }

    /// Controllability matrix `[B, AB, …, Aⁿ⁻¹B]`.
    pub fn controllability_matrix(&self) -> Mat<f64> {
        krylov(&self.a, &self.b)
    }

    /// Observability matrix `[C; CA; …; CAⁿ⁻¹]`.
    pub fn observability_matrix(&self) -> Mat<f64> {
        krylov(&self.a.transpose().to_owned(), &self.c)
            .transpose()
            .to_owned()
    }

    /// Controllability test: SVD of the controllability matrix with its columns scaled to unit
    /// norm; the rank counts `σ_i > tol·σ_max` with `tol = 1e3·n·ε` ([`RankTest::tolerance`]),
    /// and `σ_min/σ_max` is the conditioning figure (distance to rank deficiency).
    ///
    /// # Errors
    /// [`Error::NoConvergence`] if the SVD fails.
    pub fn controllability(&self) -> Result<RankTest> {
        rank_test(&self.controllability_matrix())
    }

    /// Observability test (dual of [`StateSpace::controllability`]).
    ///
    /// # Errors
    /// [`Error::NoConvergence`] if the SVD fails.
    pub fn observability(&self) -> Result<RankTest> {
        rank_test(&self.observability_matrix().transpose().to_owned())
    }
}

fn controllable(plant: &Plant) -> StateSpace {
    let n = plant.order();
    let den = plant.den();
    let a = Mat::<f64>::from_fn(n, n, |i, j| {
        if i + 1 == n {
            -den.coeff(j)
        } else if j == i + 1 {
            1.0
        } else {
            0.0
        }
    });
    let mut b = vec![0.0; n];
    b[n - 1] = 1.0;
    let c = (0..n).map(|i| plant.num().coeff(i)).collect();
    StateSpace { a, b, c, d: 0.0 }
}

fn modal(plant: &Plant) -> Result<StateSpace> {
    let n = plant.order();
    let poles = plant.poles()?;
    let scale = 1.0 + poles.iter().map(|p| p.norm()).fold(0.0, f64::max);
    // A double root is computed only to ~√ε relative accuracy: treat poles this close as
    // repeated (the modal form needs distinct poles).
    let tol = 1e-6 * scale;
    for i in 0..n {
        for j in i + 1..n {
            if (poles[i] - poles[j]).norm() < tol {
                return Err(crate::error::DesignError::RepeatedPoleModal { pole: poles[i] }.into());
            }
        }
    }
    let dd = plant.den().derivative();
    let mut a = Mat::<f64>::zeros(n, n);
    let mut b = vec![0.0; n];
    let mut c = vec![0.0; n];
    let mut i = 0;
    for p in poles.iter() {
        if p.im < -tol {
            continue; // the conjugate's block covers it
        }
        let r = plant.num().eval_c(*p) / dd.eval_c(*p);
        if p.im.abs() <= tol {
            a[(i, i)] = p.re;
            b[i] = 1.0;
            c[i] = r.re;
            i += 1;
        } else {
            a[(i, i)] = p.re;
            a[(i + 1, i + 1)] = p.re;
            a[(i, i + 1)] = p.im;
            a[(i + 1, i)] = -p.im;
            b[i] = 1.0;
            c[i] = 2.0 * r.re;
            c[i + 1] = 2.0 * r.im;
            i += 2;
        }
    }
    if i != n {
        return Err(Error::NoConvergence {
            method: "eigenvalues",
            detail: "modal realisation: computed poles are not conjugate-closed".into(),
        });
    }
    StateSpace::new(a, b, c, 0.0)
}

fn krylov(a: &Mat<f64>, b: &[f64]) -> Mat<f64> {
    let n = b.len();
    let mut k = Mat::<f64>::zeros(n, n);
    let mut v = b.to_vec();
    for j in 0..n {
        for i in 0..n {
            k[(i, j)] = v[i];
        }
        v = mat_vec(a, &v);
    }
    k
}

fn rank_test(m: &Mat<f64>) -> Result<RankTest> {
    let n = m.ncols();
    let mut s = m.clone();
    for j in 0..n {
        let norm = (0..m.nrows())
            .map(|i| m[(i, j)] * m[(i, j)])
            .sum::<f64>()
            .sqrt();
        if norm > 0.0 {
            for i in 0..m.nrows() {
                s[(i, j)] /= norm;
            }
        }
    }
    let sv = s.singular_values().map_err(|e| Error::NoConvergence {
        method: "SVD",
        detail: format!("{e:?}"),
    })?;
    let smax = sv.first().copied().unwrap_or(0.0);
    let tolerance = 1e3 * (n.max(1) as f64) * f64::EPSILON;
    let rank = if smax == 0.0 {
        0
    } else {
        sv.iter().filter(|&&x| x > tolerance * smax).count()
    };
    let relative_sigma_min = if smax == 0.0 {
        0.0
    } else {
        sv.last().copied().unwrap_or(0.0) / smax
    };
    Ok(RankTest {
        rank,
        order: n,
        full_rank: rank == n,
        singular_values: sv,
        relative_sigma_min,
        tolerance,
    })
}

/// Eigenvalues of a real square matrix, by decreasing real part.
///
/// # Errors
/// [`Error::NoConvergence`] if the eigenvalue solver fails.
pub fn eigenvalues(a: &Mat<f64>) -> Result<Vec<Complex64>> {
    if a.nrows() == 0 {
        return Ok(vec![]);
    }
    let ev = a.eigenvalues().map_err(|e| Error::NoConvergence {
        method: "eigenvalues",
        detail: format!("{e:?}"),
    })?;
    let mut v: Vec<Complex64> = ev.into_iter().map(|z| Complex64::new(z.re, z.im)).collect();
    crate::poly::sort_roots(&mut v);
    Ok(v)
}

/// Characteristic polynomial `det(sI − A)` (monic): La Budde's recurrence on `A` or `Aᵀ` when
/// one of them is already upper Hessenberg (every canonical form, so their coefficients come
/// back exactly — a pole at 0 stays at 0), else after a Hessenberg reduction
/// ([`crate::num::eig::hessenberg_char_poly`]). Not from the eigenvalues: a multiple
/// eigenvalue is computed only to `ε^(1/m)`, which splits a double pole at 0 into `±√ε`.
///
/// # Errors
/// [`Error::InvalidParameter`] (`A`) for a non-finite or non-square matrix.
pub fn char_poly(a: &Mat<f64>) -> Result<Poly> {
    let n = a.nrows();
    if a.ncols() != n {
        return Err(Error::invalid(
            Param::StateMatrix,
            format!("{n} × {} is not square", a.ncols()),
        ));
    }
    let below = |t: bool| {
        (0..n)
            .flat_map(|i| (0..i.saturating_sub(1)).map(move |j| (i, j)))
            .filter(|&(i, j)| {
                if t {
                    a[(j, i)] != 0.0
                } else {
                    a[(i, j)] != 0.0
                }
            })
            .count()
    };
    let transpose = below(true) < below(false);
    let mut h: Vec<f64> = (0..n * n)
        .map(|k| {
            let (i, j) = (k / n, k % n);
            if transpose { a[(j, i)] } else { a[(i, j)] }
        })
        .collect();
    if h.iter().any(|x| !x.is_finite()) {
        return Err(Error::invalid(Param::StateMatrix, "has a non-finite entry"));
    }
    crate::num::eig::hessenberg(&mut h, n);
    Ok(Poly::new(crate::num::eig::hessenberg_char_poly(&h, n)))
}

/// `A x` for a dense matrix and a vector.
pub(crate) fn mat_vec(a: &Mat<f64>, x: &[f64]) -> Vec<f64> {
    (0..a.nrows())
        .map(|i| (0..a.ncols()).map(|j| a[(i, j)] * x[j]).sum())
        .collect()
}

/// Inverse by Gaussian elimination with partial pivoting; `None` if singular relative to
/// the matrix's scale.
pub(crate) fn inverse(a: &Mat<f64>) -> Option<Mat<f64>> {
    let n = a.nrows();
    let lu = lu(n, cmat(n, |i, j| Complex64::new(a[(i, j)], 0.0)))?;
    let mut inv = Mat::<f64>::zeros(n, n);
    for j in 0..n {
        let mut e = vec![Complex64::new(0.0, 0.0); n];
        e[j] = Complex64::new(1.0, 0.0);
        let x = lu.solve(&e);
        for i in 0..n {
            inv[(i, j)] = x[i].re;
        }
    }
    Some(inv)
}

/// Solves `A x = b` (real); `None` if `A` is singular relative to its scale.
pub(crate) fn solve(a: &Mat<f64>, b: &[f64]) -> Option<Vec<f64>> {
    let n = a.nrows();
    let rhs: Vec<Complex64> = b.iter().map(|&x| Complex64::new(x, 0.0)).collect();
    let lu = lu(n, cmat(n, |i, j| Complex64::new(a[(i, j)], 0.0)))?;
    Some(lu.solve(&rhs).into_iter().map(|z| z.re).collect())
}

/// Row-major complex copy of an `n × n` matrix given entrywise.
fn cmat(n: usize, f: impl Fn(usize, usize) -> Complex64) -> Vec<Complex64> {
    (0..n * n).map(|k| f(k / n, k % n)).collect()
}

/// LU of a complex matrix, `None` if singular relative to its scale (pivot ≤ n ε max|a_ij|).
fn lu(n: usize, m: Vec<Complex64>) -> Option<ComplexLu> {
    ComplexLu::new(m, n, n as f64 * f64::EPSILON)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Source: closed form — G = (s + 2)/((s + 1)(s + 3)) at s = j: (2 + j)/((1 + j)(3 + j)).
    #[test]
    fn realizations_evaluate_g() {
        let p = Plant::new(
            Poly::new(vec![2.0, 1.0]),
            Poly::new(vec![3.0, 4.0, 1.0]),
            0.0,
        )
        .unwrap();
        let s = Complex64::new(0.0, 1.0);
        let want = (s + 2.0) / ((s + 1.0) * (s + 3.0));
        for r in Realization::ALL {
            let ss = StateSpace::from_plant(&p, r).unwrap();
            assert!((ss.transfer_at(s).unwrap() - want).norm() < 1e-14, "{r}");
        }
    }

    /// Source: the realisations are built from the coefficients, so the round trip is exact
    /// in exact arithmetic; a double pole at 0 must stay at 0 (an eigenvalue route splits it
    /// into ±1.5e-8 and the plant becomes unstable).
    #[test]
    fn canonical_forms_round_trip_exactly() {
        let num = vec![0.548];
        let den = vec![0.0, 0.0, 1.5650009999999996, -0.09815346, 1.0];
        let p = Plant::new(Poly::new(num.clone()), Poly::new(den.clone()), 0.1).unwrap();
        for r in [
            Realization::Controllable,
            Realization::Observable,
            Realization::MatlabTf2ss,
        ] {
            let back = StateSpace::from_plant(&p, r)
                .unwrap()
                .to_plant(0.1)
                .unwrap();
            assert_eq!(back.den().coeffs(), &den[..], "{r}");
            let lead = back.num().coeffs()[0];
            assert!((lead - 0.548).abs() <= 4.0 * f64::EPSILON, "{r}: {lead}");
        }
    }

    /// Source: a second algorithm — `det(sI − A)` at 12 points by LU (`lu`), against the
    /// polynomial from La Budde's recurrence, for seeded dense random matrices n = 1…8.
    #[test]
    fn char_poly_matches_determinants() {
        let mut r = crate::num::rng::SplitMix64::new(7);
        for n in 1..=8 {
            let a = Mat::<f64>::from_fn(n, n, |_, _| 2.0 * r.next_f64() - 1.0);
            let p = char_poly(&a).unwrap();
            for k in 0..12 {
                let s = Complex64::from_polar(0.5 + 0.25 * k as f64, 0.7 * k as f64);
                let m = cmat(n, |i, j| {
                    let d = if i == j { s } else { Complex64::new(0.0, 0.0) };
                    d - a[(i, j)]
                });
                let det = lu(n, m).map(|f| f.det()).unwrap();
                let got = p.eval_c(s);
                assert!(
                    (got - det).norm()
                        <= 1e-12 * (1.0 + det.norm()) * (1.0 + s.norm()).powi(n as i32),
                    "n = {n}, s = {s}: {got} vs {det}"
                );
            }
        }
    }
}
