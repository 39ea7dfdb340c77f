//! Retarded delay equations `x'(t) = A0 x(t) + Σ_j A_j x(t − τ_j)`: the model whose
//! characteristic roots [`crate::stability::roots`] computes and which [`crate::sim`] integrates.
//! The static output-feedback loop of the paper is one ([`DelayEquation::static_feedback`],
//! characteristic equation eq. 6 / eq. 10).
//!
//! ## References
//! - J. K. Hale, S. M. Verduyn Lunel, *Introduction to Functional Differential Equations*,
//!   Springer, 1993, ch. 1 (characteristic matrix `Δ(s)`).
//! - E. E. Osborne, "On pre-conditioning of matrices", *J. ACM* 7(4), 338–345, 1960 (the
//!   balancing used by the modulus bound).

use crate::error::Param;
use crate::error::{Error, Result};
use crate::lti::Plant;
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
    /// use delaystab::lti::DelayEquation;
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
                Param::DelayFreeMatrix,
                format!("must be square and non-empty, got {}×{}", d, a0.ncols()),
            ));
        }
        check_finite(Param::DelayFreeMatrix, "A0", &a0)?;
        let mut a0 = a0;
        let mut kept = Vec::new();
        for (j, (tau, a)) in delayed.into_iter().enumerate() {
            let name = format!("A{}", j + 1);
            if a.nrows() != d || a.ncols() != d {
                return Err(Error::invalid(
                    Param::DelayedMatrix,
                    format!("{name} must be {d}×{d}, got {}×{}", a.nrows(), a.ncols()),
                ));
            }
            check_finite(Param::DelayedMatrix, &name, &a)?;
            if !tau.is_finite() || tau < 0.0 {
                return Err(Error::invalid(
                    Param::DelayedTau,
                    format!("delay tau{} must be finite and ≥ 0, got {tau}", j + 1),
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
        let k = crate::error::finite(Param::Gain, k)?;
        let n = plant.order();
        if n == 0 {
            return Err(Error::invalid(
                Param::Plant,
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
    pub(crate) fn fill_char(
        &self,
        s: Complex64,
        m: &mut [Complex64],
        dm: Option<&mut [Complex64]>,
    ) {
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
    pub(crate) fn modulus_bound(&self, sigma: f64) -> f64 {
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

fn check_finite(param: Param, name: &str, a: &Mat<f64>) -> Result<()> {
    for j in 0..a.ncols() {
        for i in 0..a.nrows() {
            if !a[(i, j)].is_finite() {
                return Err(Error::invalid(
                    param,
                    format!("{name}: entry ({i}, {j}) is not finite"),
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
