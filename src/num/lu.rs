//! The small dense complex LU with partial pivoting (row-major), for characteristic matrices
//! `Δ(s)` of delay equations and `sI − A` of state-space models.
//!
//! ## References
//! - G. H. Golub, C. F. Van Loan, *Matrix Computations*, 4th ed., Johns Hopkins, 2013, §3.4
//!   (Gaussian elimination with partial pivoting).

use num_complex::Complex64;

/// `P A = L U` of a row-major `n × n` complex matrix, with its determinant.
#[derive(Debug, Clone)]
pub struct ComplexLu {
    /// `L` (unit diagonal, below) and `U` (on and above the diagonal), row-major.
    lu: Vec<Complex64>,
    /// `piv[i]` = the original row now at row `i`.
    piv: Vec<usize>,
    n: usize,
    det: Complex64,
}

impl ComplexLu {
    /// Factors `a` (row-major, `n × n`, consumed). A pivot of modulus `≤ rel_tol · max|a_ij|`
    /// counts as zero: `rel_tol = 0` rejects only exactly singular matrices (a root of
    /// `det Δ` is then recognised as such), `rel_tol = n ε` rejects numerically singular ones.
    /// `None` when a zero pivot is met or `a` is zero.
    ///
    /// # Example
    /// ```
    /// use delaystab::num::ComplexLu;
    /// use num_complex::Complex64 as C;
    /// let lu = ComplexLu::new(vec![C::new(0.0, 1.0), C::new(2.0, 0.0), C::new(1.0, 0.0), C::new(1.0, 0.0)], 2, 0.0).unwrap();
    /// assert!((lu.det() - C::new(-2.0, 1.0)).norm() < 1e-15); // i·1 − 2·1
    /// ```
    pub fn new(mut a: Vec<Complex64>, n: usize, rel_tol: f64) -> Option<ComplexLu> {
        debug_assert_eq!(a.len(), n * n);
        let scale = a.iter().map(|z| z.norm()).fold(0.0, f64::max);
        if scale == 0.0 && n > 0 {
            return None;
        }
        let tol = rel_tol * scale;
        let mut piv: Vec<usize> = (0..n).collect();
        let mut det = Complex64::new(1.0, 0.0);
        for k in 0..n {
            let (p, pv) = (k..n)
                .map(|i| (i, a[i * n + k].norm()))
                .fold((k, -1.0), |acc, x| if x.1 > acc.1 { x } else { acc });
            if pv <= tol || pv == 0.0 {
                return None;
            }
            if p != k {
                for j in 0..n {
                    a.swap(k * n + j, p * n + j);
                }
                piv.swap(k, p);
                det = -det;
            }
            let d = a[k * n + k];
            det *= d;
            for i in k + 1..n {
                let l = a[i * n + k] / d;
                a[i * n + k] = l;
                for j in k + 1..n {
                    let t = a[k * n + j];
                    a[i * n + j] -= l * t;
                }
            }
        }
        Some(ComplexLu { lu: a, piv, n, det })
    }

    /// The matrix size `n`.
    pub fn dim(&self) -> usize {
        self.n
    }

    /// `det A`.
    pub fn det(&self) -> Complex64 {
        self.det
    }

    /// `A⁻¹ b`.
    pub fn solve(&self, b: &[Complex64]) -> Vec<Complex64> {
        let mut x: Vec<Complex64> = self.piv.iter().map(|&p| b[p]).collect();
        self.substitute(&mut x);
        x
    }

    /// Column `col` of `A⁻¹ B` for a row-major `n × n` `B`, into `x`.
    pub fn solve_column(&self, b: &[Complex64], col: usize, x: &mut [Complex64]) {
        let n = self.n;
        for i in 0..n {
            x[i] = b[self.piv[i] * n + col];
        }
        self.substitute(x);
    }

    /// `trace(A⁻¹ B)` for a row-major `B` (e.g. `(det Δ)'/det Δ = trace(Δ⁻¹ Δ')`).
    pub fn trace_solve(&self, b: &[Complex64]) -> Complex64 {
        let mut x = vec![Complex64::new(0.0, 0.0); self.n];
        (0..self.n)
            .map(|col| {
                self.solve_column(b, col, &mut x);
                x[col]
            })
            .sum()
    }

    /// Frobenius norm of `A⁻¹ B` for a row-major `B`.
    pub fn solve_norm(&self, b: &[Complex64]) -> f64 {
        let mut x = vec![Complex64::new(0.0, 0.0); self.n];
        let mut sum = 0.0;
        for col in 0..self.n {
            self.solve_column(b, col, &mut x);
            sum += x.iter().map(|v| v.norm_sqr()).sum::<f64>();
        }
        sum.sqrt()
    }

    /// The packed factors: `L` strictly below the diagonal (unit diagonal implied), `U` on and
    /// above it, row-major.
    pub fn factors(&self) -> &[Complex64] {
        &self.lu
    }

    /// The row permutation: row `i` of `L U` is row `pivots()[i]` of `A`.
    pub fn pivots(&self) -> &[usize] {
        &self.piv
    }

    fn substitute(&self, x: &mut [Complex64]) {
        substitute(&self.lu, self.n, x);
    }
}

/// Forward then back substitution with packed factors `lu` ([`ComplexLu::factors`]) on an
/// already permuted right-hand side `x` (overwritten by the solution).
pub(crate) fn substitute(m: &[Complex64], n: usize, x: &mut [Complex64]) {
    {
        for i in 0..n {
            for j in 0..i {
                let t = m[i * n + j] * x[j];
                x[i] -= t;
            }
        }
        for i in (0..n).rev() {
            for j in i + 1..n {
                let t = m[i * n + j] * x[j];
                x[i] -= t;
            }
            x[i] /= m[i * n + i];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn c(re: f64, im: f64) -> Complex64 {
        Complex64::new(re, im)
    }

    /// Source: closed forms — the 2 × 2 determinant `ad − bc`, and a 3 × 3 system whose
    /// solution is chosen first (`b = A x`), with a zero leading entry forcing a pivot.
    #[test]
    fn lu_against_closed_forms() {
        let m = vec![c(1.0, 2.0), c(3.0, -1.0), c(0.5, 0.0), c(-2.0, 1.0)];
        let expect = m[0] * m[3] - m[1] * m[2];
        let lu = ComplexLu::new(m, 2, 0.0).unwrap();
        assert!((lu.det() - expect).norm() < 1e-14);

        let a = vec![
            c(0.0, 0.0),
            c(2.0, 1.0),
            c(1.0, 0.0),
            c(1.0, -1.0),
            c(0.0, 3.0),
            c(2.0, 0.0),
            c(4.0, 0.0),
            c(1.0, 1.0),
            c(-1.0, 2.0),
        ];
        let x = [c(1.0, -1.0), c(0.5, 2.0), c(-3.0, 0.0)];
        let b: Vec<Complex64> = (0..3)
            .map(|i| (0..3).map(|j| a[i * 3 + j] * x[j]).sum())
            .collect();
        // Identity B: trace(A⁻¹) and A⁻¹ e_j columns; A·(A⁻¹ b) = b.
        let lu = ComplexLu::new(a.clone(), 3, 1e-14).unwrap();
        let got = lu.solve(&b);
        for (g, w) in got.iter().zip(&x) {
            assert!((g - w).norm() < 1e-13);
        }
        // det by cofactor expansion along the first row.
        let det = a[0] * (a[4] * a[8] - a[5] * a[7]) - a[1] * (a[3] * a[8] - a[5] * a[6])
            + a[2] * (a[3] * a[7] - a[4] * a[6]);
        assert!((lu.det() - det).norm() < 1e-13);
        // trace(A⁻¹ A) = n, ‖A⁻¹ A‖_F = √n.
        assert!((lu.trace_solve(&a) - c(3.0, 0.0)).norm() < 1e-13);
        assert!((lu.solve_norm(&a) - 3f64.sqrt()).abs() < 1e-13);
    }

    #[test]
    fn lu_detects_singular() {
        let m = vec![c(1.0, 1.0), c(2.0, 2.0), c(0.5, 0.5), c(1.0, 1.0)];
        assert!(ComplexLu::new(m, 2, 1e-12).is_none());
        assert!(ComplexLu::new(vec![c(0.0, 0.0); 4], 2, 0.0).is_none());
    }
}
