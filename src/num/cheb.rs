//! Chebyshev extremal (Gauss–Lobatto) nodes, the Chebyshev differentiation matrix and
//! barycentric Lagrange interpolation on those nodes.
//!
//! ## References
//! - L. N. Trefethen, *Spectral Methods in MATLAB*, SIAM, 2000, ch. 6 (`cheb`).
//! - J.-P. Berrut, L. N. Trefethen, "Barycentric Lagrange interpolation", *SIAM Review* 46(3),
//!   501–517, 2004.

/// Chebyshev extremal nodes on `[−τ, 0]` (θ_0 = 0, θ_N = −τ) and the differentiation matrix
/// (Trefethen 2000, `cheb`, with the trigonometric form of `x_i − x_j` and the negative-sum
/// diagonal).
///
/// # Example
/// ```
/// use delaystab::num::cheb::cheb;
/// let (theta, d) = cheb(2, 2.0); // nodes 0, −1, −2
/// assert!((theta[1] + 1.0).abs() < 1e-15 && theta.len() == 3 && d.len() == 3);
/// // d/dθ of θ² at θ = 0 is 0, at θ = −2 is −4 (exact for degree ≤ N).
/// let dp: Vec<f64> = d.iter().map(|row| row.iter().zip(&theta).map(|(a, t)| a * t * t).sum()).collect();
/// assert!(dp[0].abs() < 1e-14 && (dp[2] + 4.0).abs() < 1e-14);
/// ```
///
/// ## References
/// Trefethen (2000), ch. 6.
#[allow(clippy::needless_range_loop)] // the formula is in the indices i, j
pub fn cheb(n: usize, tau: f64) -> (Vec<f64>, Vec<Vec<f64>>) {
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
///
/// # Example
/// ```
/// use delaystab::num::cheb::{cheb, lagrange};
/// let (theta, _) = cheb(4, 1.0);
/// let l = lagrange(&theta, -0.3);
/// assert!((l.iter().sum::<f64>() - 1.0).abs() < 1e-15); // reproduces constants
/// ```
///
/// ## References
/// Berrut & Trefethen, *SIAM Review* 46(3), 2004.
pub fn lagrange(theta: &[f64], t: f64) -> Vec<f64> {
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The differentiation matrix is exact on polynomials of degree ≤ N (closed-form
    /// derivative).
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
        // θ_i = τ(cos(iπ/N) − 1)/2 in closed form.
        assert!((th[3] + 1.0).abs() < 1e-15);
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
}
