//! State-feedback pole placement for SISO systems, `u = N̄·r − F x`, so that
//! `eig(A − B F)` is a prescribed conjugate-closed set (the paper's Note 1 and Section 4,
//! where `F` places the poles at {−1, −3, −5}).
//!
//! Two algorithms:
//! - [`ackermann`]: `F = e_nᵀ 𝒞⁻¹ Δ(A)` with `𝒞 = [B, AB, …, Aⁿ⁻¹B]` and `Δ` the desired
//!   characteristic polynomial. Simple, but it inverts the controllability matrix, whose
//!   condition number grows quickly with the order.
//! - [`place_hessenberg`] (the default of [`place`] above order 4): an orthogonal
//!   (Householder) reduction to controller-Hessenberg form `H = QᵀAQ` upper Hessenberg,
//!   `QᵀB = β e₁`. There the controllability matrix is upper triangular with diagonal
//!   `β·∏ h_{i+1,i}`, so Ackermann's formula becomes `f = e_nᵀ Δ(H) / (β ∏ h_{i+1,i})` with no
//!   inverse; `e_nᵀ Δ(H)` is a row recursion `r ← r (H − λ_i I)` (real quadratic steps for a
//!   complex pair), and `F = f Qᵀ`.
//!
//! ## References
//! - J. Ackermann, "Der Entwurf linearer Regelungssysteme im Zustandsraum",
//!   *Regelungstechnik* 20 (1972) 297–300.
//! - B. N. Datta, "An algorithm to assign eigenvalues in a Hessenberg matrix: single input
//!   case", *IEEE Trans. Automatic Control* 32 (1987) 414–417.
//! - P. Van Dooren, M. Verhaegen, "On the use of unitary state-space transformations",
//!   *Contemporary Mathematics* 47 (1985) (controller-Hessenberg form).

use crate::error::Param;
use crate::error::{DesignError, Error, Result, Uncontrollability};
use crate::lti::ss::{StateSpace, solve};
use crate::num::Complex64Json;
use faer::Mat;
use num_complex::Complex64;

/// Which placement algorithm to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PlacementMethod {
    /// Ackermann's formula with the controllability matrix.
    Ackermann,
    /// Orthogonal reduction to controller-Hessenberg form, then the triangular Ackermann
    /// formula (no inverse).
    Hessenberg,
    /// Ackermann up to order 4, Hessenberg above.
    Auto,
}

/// A placed state feedback.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Placement {
    /// Gain row `F` (`u = −F x`).
    pub f: Vec<f64>,
    /// The requested closed-loop poles, by decreasing real part.
    pub poles: Vec<Complex64Json>,
    /// `eig(A − B F)` computed back from `F`, by decreasing real part.
    pub achieved: Vec<Complex64Json>,
    /// Largest distance between requested and achieved poles (after matching).
    pub max_pole_error: f64,
    /// Algorithm used.
    pub method: PlacementMethod,
}

/// Checks a pole set: finite and closed under conjugation (with multiplicities); returns the
/// poles with exactly-real entries snapped real and pairs made exact conjugates, sorted by
/// decreasing real part.
///
/// # Errors
/// [`Error::Design`] naming the pole without a conjugate partner, or a non-finite pole.
pub fn check_poles(poles: &[Complex64]) -> Result<Vec<Complex64>> {
    if poles.iter().any(|p| !p.re.is_finite() || !p.im.is_finite()) {
        return Err(DesignError::NonFinitePole.into());
    }
    let scale = 1.0 + poles.iter().map(|p| p.norm()).fold(0.0, f64::max);
    let tol = 1e-10 * scale;
    let mut out: Vec<Complex64> = Vec::with_capacity(poles.len());
    let mut used = vec![false; poles.len()];
    for i in 0..poles.len() {
        if used[i] {
            continue;
        }
        used[i] = true;
        let p = poles[i];
        if p.im.abs() <= tol {
            out.push(Complex64::new(p.re, 0.0));
            continue;
        }
        let partner = (0..poles.len()).find(|&j| !used[j] && (poles[j] - p.conj()).norm() <= tol);
        match partner {
            Some(j) => {
                used[j] = true;
                let re = 0.5 * (p.re + poles[j].re);
                let im = 0.5 * (p.im.abs() + poles[j].im.abs());
                out.push(Complex64::new(re, im));
                out.push(Complex64::new(re, -im));
            }
            None => {
                return Err(DesignError::UnpairedPole { pole: p }.into());
            }
        }
    }
    crate::poly::sort_roots(&mut out);
    Ok(out)
}

/// Places the poles of `A − B F` with the chosen method.
///
/// # Errors
/// [`Error::Design`] if `(A, B)` is not controllable, the number of poles differs from the
/// order, or the poles are not conjugate-closed; [`Error::NoConvergence`] on solver failure.
///
/// # Example
/// ```
/// use delaystab::{lti::Plant, lti::ss::{StateSpace, Realization}};
/// use delaystab::design::place::{place, PlacementMethod};
/// use num_complex::Complex64;
/// let ss = StateSpace::from_plant(&Plant::first_order(2.0, 1.0, 0.0).unwrap(), Realization::Controllable).unwrap();
/// let p = place(&ss, &[Complex64::new(-3.0, 0.0)], PlacementMethod::Auto).unwrap();
/// assert!((p.f[0] - 4.0).abs() < 1e-12); // 1 − F = −3
/// ```
pub fn place(ss: &StateSpace, poles: &[Complex64], method: PlacementMethod) -> Result<Placement> {
    let n = ss.order();
    let poles = check_poles(poles)?;
    if poles.len() != n {
        return Err(DesignError::PoleCount {
            given: poles.len(),
            order: n,
        }
        .into());
    }
    let ctrb = ss.controllability()?;
    if !ctrb.full_rank {
        return Err(DesignError::Uncontrollable {
            evidence: Uncontrollability::Rank {
                rank: ctrb.rank,
                order: n,
                relative_sigma_min: ctrb.relative_sigma_min,
            },
        }
        .into());
    }
    let method = match method {
        PlacementMethod::Auto if n > 4 => PlacementMethod::Hessenberg,
        PlacementMethod::Auto => PlacementMethod::Ackermann,
        m => m,
    };
    let f = match method {
        PlacementMethod::Hessenberg => hessenberg_gain(ss, &poles)?,
        _ => ackermann_gain(ss, &poles)?,
    };
    let acl = closed_loop_matrix(ss, &f);
    let achieved = crate::lti::ss::eigenvalues(&acl)?;
    let max_pole_error = match_error(&poles, &achieved);
    Ok(Placement {
        f,
        poles: poles.into_iter().map(Into::into).collect(),
        achieved: achieved.into_iter().map(Into::into).collect(),
        max_pole_error,
        method,
    })
}

/// Ackermann's formula `F = e_nᵀ 𝒞⁻¹ Δ(A)`.
///
/// # Errors
/// As [`place`].
pub fn ackermann(ss: &StateSpace, poles: &[Complex64]) -> Result<Vec<f64>> {
    Ok(place(ss, poles, PlacementMethod::Ackermann)?.f)
}

/// Pole placement through the controller-Hessenberg form (see the module docs).
///
/// # Errors
/// As [`place`].
pub fn place_hessenberg(ss: &StateSpace, poles: &[Complex64]) -> Result<Vec<f64>> {
    Ok(place(ss, poles, PlacementMethod::Hessenberg)?.f)
}

/// `A − B F`.
pub fn closed_loop_matrix(ss: &StateSpace, f: &[f64]) -> Mat<f64> {
    let n = ss.order();
    Mat::<f64>::from_fn(n, n, |i, j| ss.a[(i, j)] - ss.b[i] * f[j])
}

/// Reference gain `N̄ = 1/(C (B F − A)⁻¹ B)`, so that `u = N̄ r − F x` gives the state-feedback
/// loop unit DC gain from `r` to `y`.
///
/// # Errors
/// [`Error::Design`] if `A − B F` is singular (closed-loop pole at 0) or the closed loop has a
/// zero at `s = 0` (DC gain 0, cannot be scaled to 1).
pub fn reference_gain(ss: &StateSpace, f: &[f64]) -> Result<f64> {
    let n = ss.order();
    if f.len() != n {
        return Err(Error::invalid(
            Param::StateFeedback,
            format!("length {} does not match order {n}", f.len()),
        ));
    }
    let m = Mat::<f64>::from_fn(n, n, |i, j| ss.b[i] * f[j] - ss.a[(i, j)]);
    let x = solve(&m, &ss.b).ok_or_else(|| Error::from(DesignError::ClosedLoopPoleAtOrigin))?;
    let g0: f64 = x.iter().zip(&ss.c).map(|(a, b)| a * b).sum::<f64>() + ss.d;
    let scale: f64 = x.iter().zip(&ss.c).map(|(a, b)| (a * b).abs()).sum::<f64>() + ss.d.abs();
    if g0 == 0.0 || g0.abs() <= 1e-12 * scale {
        return Err(DesignError::ZeroDcGain.into());
    }
    Ok(1.0 / g0)
}

fn ackermann_gain(ss: &StateSpace, poles: &[Complex64]) -> Result<Vec<f64>> {
    let n = ss.order();
    // Solve 𝒞ᵀ w = e_n, then F = wᵀ Δ(A).
    let ct = ss.controllability_matrix().transpose().to_owned();
    let mut en = vec![0.0; n];
    en[n - 1] = 1.0;
    let w = solve(&ct, &en).ok_or_else(|| {
        Error::from(DesignError::Uncontrollable {
            evidence: Uncontrollability::SingularControllabilityMatrix,
        })
    })?;
    Ok(row_times_delta(&w, &ss.a, poles))
}

/// `r Δ(A)` with `Δ(s) = ∏ (s − λ_i)`, real arithmetic (pairs as quadratics).
fn row_times_delta(r0: &[f64], a: &Mat<f64>, poles: &[Complex64]) -> Vec<f64> {
    let n = r0.len();
    let mut r = r0.to_vec();
    let row_mat = |r: &[f64]| -> Vec<f64> {
        (0..n)
            .map(|j| (0..n).map(|i| r[i] * a[(i, j)]).sum())
            .collect()
    };
    let mut i = 0;
    while i < poles.len() {
        let p = poles[i];
        if p.im == 0.0 {
            let ra = row_mat(&r);
            r = (0..n).map(|j| ra[j] - p.re * r[j]).collect();
            i += 1;
        } else {
            // (A − λ)(A − λ̄) = A² − 2Re λ A + |λ|²
            let ra = row_mat(&r);
            let raa = row_mat(&ra);
            let (t, d) = (2.0 * p.re, p.norm_sqr());
            r = (0..n).map(|j| raa[j] - t * ra[j] + d * r[j]).collect();
            i += 2; // check_poles put the conjugate right after
        }
    }
    r
}

fn hessenberg_gain(ss: &StateSpace, poles: &[Complex64]) -> Result<Vec<f64>> {
    let n = ss.order();
    let mut h = ss.a.clone();
    let mut q = Mat::<f64>::identity(n, n);
    let mut b = ss.b.clone();
    // Reflector on rows/cols k..n mapping v to ±‖v‖e_k; applied H ← P H P, Q ← Q P, b ← P b.
    let reflect = |h: &mut Mat<f64>, q: &mut Mat<f64>, b: &mut Vec<f64>, k: usize, v: &[f64]| {
        let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        if norm == 0.0 {
            return;
        }
        let alpha = if v[0] >= 0.0 { -norm } else { norm };
        let mut u = v.to_vec();
        u[0] -= alpha;
        let un = u.iter().map(|x| x * x).sum::<f64>();
        if un == 0.0 {
            return;
        }
        let m = n - k;
        // rows: H[k.., :] -= 2u (uᵀ H[k.., :]) / un
        for j in 0..n {
            let s: f64 = (0..m).map(|i| u[i] * h[(k + i, j)]).sum::<f64>() * 2.0 / un;
            for i in 0..m {
                h[(k + i, j)] -= s * u[i];
            }
        }
        for i in 0..n {
            let s: f64 = (0..m).map(|j| h[(i, k + j)] * u[j]).sum::<f64>() * 2.0 / un;
            for j in 0..m {
                h[(i, k + j)] -= s * u[j];
            }
            let s: f64 = (0..m).map(|j| q[(i, k + j)] * u[j]).sum::<f64>() * 2.0 / un;
            for j in 0..m {
                q[(i, k + j)] -= s * u[j];
            }
        }
        let s: f64 = (0..m).map(|i| u[i] * b[k + i]).sum::<f64>() * 2.0 / un;
        for i in 0..m {
            b[k + i] -= s * u[i];
        }
    };
    let b0 = b.clone();
    reflect(&mut h, &mut q, &mut b, 0, &b0);
    for k in 0..n.saturating_sub(2) {
        let v: Vec<f64> = (k + 1..n).map(|i| h[(i, k)]).collect();
        reflect(&mut h, &mut q, &mut b, k + 1, &v);
    }
    let beta = b[0];
    let scale = (0..n)
        .flat_map(|i| (0..n).map(move |j| (i, j)))
        .map(|(i, j)| h[(i, j)].abs())
        .fold(0.0, f64::max);
    let mut prod = beta;
    for i in 0..n - 1 {
        let hi = h[(i + 1, i)];
        if hi.abs() <= 1e3 * (n as f64) * f64::EPSILON * scale.max(f64::MIN_POSITIVE) {
            return Err(DesignError::Uncontrollable {
                evidence: Uncontrollability::HessenbergSubdiagonal {
                    row: i + 2,
                    col: i + 1,
                },
            }
            .into());
        }
        prod *= hi;
    }
    if beta == 0.0 {
        return Err(DesignError::Uncontrollable {
            evidence: Uncontrollability::ZeroInput,
        }
        .into());
    }
    let mut en = vec![0.0; n];
    en[n - 1] = 1.0;
    let r = row_times_delta(&en, &h, poles);
    let fh: Vec<f64> = r.iter().map(|x| x / prod).collect();
    // F = f_H Qᵀ: F_j = Σ_i f_i Q[j, i]
    let qt = q.transpose().to_owned();
    let f = (0..n)
        .map(|j| (0..n).map(|i| fh[i] * qt[(i, j)]).sum())
        .collect();
    Ok(f)
}

/// Largest distance between two pole sets, greedy nearest matching.
fn match_error(want: &[Complex64], got: &[Complex64]) -> f64 {
    let mut used = vec![false; got.len()];
    let mut worst: f64 = 0.0;
    for w in want {
        let mut best = (usize::MAX, f64::INFINITY);
        for (j, g) in got.iter().enumerate() {
            if !used[j] && (g - w).norm() < best.1 {
                best = (j, (g - w).norm());
            }
        }
        if best.0 != usize::MAX {
            used[best.0] = true;
        }
        worst = worst.max(best.1);
    }
    worst
}
