//! Rightmost characteristic roots of retarded delay equations (first version, being improved).

use crate::error::{Error, Result};
use crate::lti::Plant;
use crate::poly::quasi::QuasiPoly;
use faer::Mat;
use num_complex::Complex64;

/// `x'(t) = A0 x(t) + Σ_j A_j x(t − τ_j)`, all `τ_j > 0` (a `τ_j = 0` term is folded into `A0`).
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
            } else {
                kept.push((tau, a));
            }
        }
        Ok(DelayEquation { a0, delayed: kept })
    }

    /// Closed loop of static output feedback `u = −k y` on a plant (controllable canonical
    /// realisation): `x' = A x − k B C x(t − τ)`; its characteristic function is
    /// `D(s) + k N(s) e^(−τs)` (`D` monic).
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
        let den = plant.den();
        let num = plant.num();
        let a = Mat::<f64>::from_fn(n, n, |i, j| {
            if i + 1 == n {
                -den.coeff(j)
            } else if j == i + 1 {
                1.0
            } else {
                0.0
            }
        });
        let bc = Mat::<f64>::from_fn(
            n,
            n,
            |i, j| if i + 1 == n { -k * num.coeff(j) } else { 0.0 },
        );
        DelayEquation::new(a, vec![(plant.delay(), bc)])
    }

    /// State dimension.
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
        let ex: Vec<Complex64> = self.delayed.iter().map(|(t, _)| (-s * *t).exp()).collect();
        Mat::<Complex64>::from_fn(d, d, |i, j| {
            let mut v = Complex64::new(-self.a0[(i, j)], 0.0);
            if i == j {
                v += s;
            }
            for ((_, a), e) in self.delayed.iter().zip(&ex) {
                v -= e * a[(i, j)];
            }
            v
        })
    }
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

/// A characteristic root with its residual.
///
/// Serialises as `{"re": x, "im": y, "residual": r}` (the `roots --json` contract).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CharRoot {
    /// The root.
    pub s: Complex64,
    /// Relative residual (see the module docs).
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
    /// Number of rightmost roots wanted.
    pub count: usize,
    /// Chebyshev discretisation size N; `None` = automatic.
    pub nodes: Option<usize>,
}

impl Default for RootsOptions {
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
    /// Roots by decreasing real part.
    pub roots: Vec<CharRoot>,
    /// Discretisation size N used.
    pub nodes: usize,
    /// Largest real part.
    pub spectral_abscissa: f64,
}

/// Rightmost roots of a delay equation.
///
/// # Errors
/// Bad options or numerical failure.
pub fn rightmost_roots(eq: &DelayEquation, opts: &RootsOptions) -> Result<RightmostRoots> {
    let n = opts.nodes.unwrap_or(24);
    let m = generator_matrix(eq, n);
    let ev = m
        .eigenvalues()
        .map_err(|e| Error::Numerical(format!("eigenvalues: {e:?}")))?;
    let mut roots: Vec<CharRoot> = ev
        .into_iter()
        .map(|s| CharRoot {
            s,
            residual: f64::NAN,
        })
        .collect();
    roots.sort_by(|a, b| b.s.re.total_cmp(&a.s.re));
    roots.truncate(opts.count.max(1));
    let spectral_abscissa = roots[0].s.re;
    Ok(RightmostRoots {
        roots,
        nodes: n,
        spectral_abscissa,
    })
}

/// Roots of the static loop `D(s) + k N(s) e^(−τs)`.
///
/// # Errors
/// Bad input or numerical failure.
pub fn closed_loop_roots(plant: &Plant, k: f64, opts: &RootsOptions) -> Result<RightmostRoots> {
    let eq = DelayEquation::static_feedback(plant, k)?;
    let q = QuasiPoly::closed_loop(plant.den(), plant.num(), k, plant.delay());
    let mut r = rightmost_roots(&eq, opts)?;
    for c in &mut r.roots {
        c.residual = q.eval(c.s).norm() / q.scale_at(c.s);
    }
    Ok(r)
}

/// max Re over the characteristic roots of the static loop with gain k.
///
/// # Errors
/// As [`closed_loop_roots`].
pub fn spectral_abscissa(plant: &Plant, k: f64) -> Result<f64> {
    Ok(closed_loop_roots(
        plant,
        k,
        &RootsOptions {
            count: 1,
            nodes: None,
        },
    )?
    .spectral_abscissa)
}

/// Breda–Maset–Vermiglio discretisation of the infinitesimal generator.
fn generator_matrix(eq: &DelayEquation, n: usize) -> Mat<f64> {
    let d = eq.dim();
    let tau = eq.max_delay();
    if tau == 0.0 {
        return eq.a0.clone();
    }
    let (theta, dm) = cheb(n, tau);
    let size = d * (n + 1);
    let mut m = Mat::<f64>::zeros(size, size);
    for i in 0..d {
        for j in 0..d {
            m[(i, j)] = eq.a0[(i, j)];
        }
    }
    for (t, a) in &eq.delayed {
        let l = lagrange(&theta, -t);
        for (k, lk) in l.iter().enumerate() {
            for i in 0..d {
                for j in 0..d {
                    m[(i, k * d + j)] += lk * a[(i, j)];
                }
            }
        }
    }
    for bi in 1..=n {
        for bk in 0..=n {
            for i in 0..d {
                m[(bi * d + i, bk * d + i)] = dm[bi][bk];
            }
        }
    }
    m
}

/// Chebyshev extremal nodes on `[−τ, 0]` (θ_0 = 0, θ_N = −τ) and the differentiation matrix.
fn cheb(n: usize, tau: f64) -> (Vec<f64>, Vec<Vec<f64>>) {
    let nf = n as f64;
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
                let v = c(i) / c(j) * sign / (x[i] - x[j]);
                dm[i][j] = v * 2.0 / tau;
                sum += dm[i][j];
            }
        }
        dm[i][i] = -sum;
    }
    let theta = x.iter().map(|xi| tau * (xi - 1.0) / 2.0).collect();
    (theta, dm)
}

/// Lagrange basis values at `t` on the Chebyshev extremal nodes (barycentric formula).
fn lagrange(theta: &[f64], t: f64) -> Vec<f64> {
    let n = theta.len() - 1;
    if let Some(k) = theta.iter().position(|&th| th == t) {
        let mut l = vec![0.0; n + 1];
        l[k] = 1.0;
        return l;
    }
    let w: Vec<f64> = (0..=n)
        .map(|k| {
            let s = if k % 2 == 0 { 1.0 } else { -1.0 };
            if k == 0 || k == n { s / 2.0 } else { s }
        })
        .collect();
    let terms: Vec<f64> = (0..=n).map(|k| w[k] / (t - theta[k])).collect();
    let total: f64 = terms.iter().sum();
    terms.iter().map(|v| v / total).collect()
}
