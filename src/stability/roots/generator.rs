//! Spectral discretisation of the infinitesimal generator (step 1 of the method in
//! [`super`]): the reduced history basis, the collocation matrix and its eigenvalues.

use super::*;

/// Orthonormal basis `Q` (d × r) of the joint row space of the delayed matrices (pivoted
/// modified Gram–Schmidt on their rows).
pub(super) fn history_basis(eq: &DelayEquation) -> Mat<f64> {
    let d = eq.dim();
    let mut rows: Vec<Vec<f64>> = Vec::new();
    for (_, a) in eq.delayed() {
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
pub(super) fn generator_matrix(eq: &DelayEquation, n: usize) -> Mat<f64> {
    let d = eq.dim();
    let tau = eq.max_delay();
    let q = history_basis(eq);
    let r = q.ncols();
    let (theta, dm) = cheb(n, tau);
    let size = d + r * n;
    let mut m = Mat::<f64>::zeros(size, size);
    for i in 0..d {
        for j in 0..d {
            m[(i, j)] = eq.a0()[(i, j)];
        }
    }
    for (t, a) in eq.delayed() {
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

/// Matrices up to this size use [`small_eigenvalues`]; larger ones faer's solver.
pub(super) const SMALL_EIG: usize = 160;

/// Diagonal balancing `D⁻¹ M D` (powers of 2, so the eigenvalues are exactly those of `M`)
/// making each row and column of the off-diagonal part comparable in 1-norm (Parlett &
/// Reinsch, *Numer. Math.* 13, 293–304, 1969; LAPACK `dgebal` without permutation). The
/// eigensolver's backward error is then small relative to the balanced entries: a state
/// feedback with gains ≈ 10⁸ (a nearly uncontrollable model) makes `A0`'s entries large where
/// they cancel in the eigenvalues, and unbalanced the placed poles come out O(1) wrong.
pub(super) fn balance(m: &mut Mat<f64>) {
    let n = m.nrows();
    for _ in 0..100 {
        let mut changed = false;
        for i in 0..n {
            let (mut c, mut r) = (0.0f64, 0.0f64);
            for j in 0..n {
                if j != i {
                    c += m[(j, i)].abs();
                    r += m[(i, j)].abs();
                }
            }
            if c == 0.0 || r == 0.0 || !(c + r).is_finite() {
                continue;
            }
            // f = 2^p with c·f ≈ r/f.
            let f = (r / c).sqrt().log2().round().exp2();
            if f != 1.0 && c * f + r / f < 0.95 * (c + r) {
                for j in 0..n {
                    m[(i, j)] /= f;
                    m[(j, i)] *= f;
                }
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
}

/// The largest off-diagonal modulus.
fn off_diagonal_max(m: &Mat<f64>) -> f64 {
    let n = m.nrows();
    let mut t = 0.0f64;
    for j in 0..n {
        for i in 0..n {
            if i != j {
                t = t.max(m[(i, j)].abs());
            }
        }
    }
    t
}

pub(super) fn eigenvalues(m: Mat<f64>) -> Result<Vec<Complex64>> {
    let n = m.nrows();
    // Balanced when that shrinks the largest off-diagonal entry by more than 8 (the
    // predictor loop of a nearly uncontrollable model: 14); a matrix nearer balance keeps its
    // eigenvalue approximations, and the Newton starts from them, as they were.
    let mut b = m.clone();
    balance(&mut b);
    let m = if off_diagonal_max(&m) > 8.0 * off_diagonal_max(&b) {
        b
    } else {
        m
    };
    if n <= SMALL_EIG {
        let a: Vec<f64> = (0..n * n).map(|k| m[(k / n, k % n)]).collect();
        if let Some(ev) = small_eigenvalues(a, n) {
            return Ok(ev);
        }
    }
    let ev = m.eigenvalues().map_err(|e| Error::NoConvergence {
        method: "QR iteration",
        detail: format!("eigenvalues of the discretised generator: {e:?}"),
    })?;
    if ev.iter().any(|z| !z.is_finite()) {
        return Err(Error::NoConvergence {
            method: "QR iteration",
            detail: "the eigensolver returned non-finite values".into(),
        });
    }
    Ok(ev)
}
