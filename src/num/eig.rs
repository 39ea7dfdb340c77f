//! The small dense real eigensolver: Hessenberg reduction and the Francis double-shift QR
//! iteration, for matrices of up to a few hundred rows (faer's solver is used above).
//!
//! ## References
//! - J. H. Wilkinson, C. Reinsch, *Handbook for Automatic Computation II: Linear Algebra*,
//!   Springer, 1971 (`elmhes`, `hqr`).
//! - W. H. Press et al., *Numerical Recipes*, 3rd ed., Cambridge, 2007, §11.6.

use num_complex::Complex64;

/// Reduces a real matrix (row-major, n × n) to upper Hessenberg form in place by stabilised
/// elementary similarity transformations (`elmhes` of Wilkinson & Reinsch, 1971); entries
/// below the subdiagonal are set to 0. An upper Hessenberg input is left unchanged.
pub fn hessenberg(a: &mut [f64], n: usize) {
    let idx = |i: usize, j: usize| i * n + j;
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
}

/// The characteristic polynomial `det(sI − H)` of an upper Hessenberg matrix (row-major,
/// n × n; entries below the subdiagonal are ignored), ascending and monic, by La Budde's
/// recurrence on the leading principal submatrices:
/// `p_i = (s − h_ii)p_{i−1} − Σ_{m=1}^{i−1} (h_{i,i−1}⋯h_{i−m+1,i−m}) h_{i−m,i} p_{i−m−1}`.
/// Companion forms come out exactly (their products are of ones).
///
/// # Example
/// ```
/// use delaystab::num::eig::hessenberg_char_poly;
/// // Observable companion form of s³ + 2s² + 0s + 0 (a double pole at 0).
/// let h = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, -2.0];
/// assert_eq!(hessenberg_char_poly(&h, 3), vec![0.0, 0.0, 2.0, 1.0]);
/// ```
///
/// ## References
/// R. Rehman, I. C. F. Ipsen, *La Budde's method for computing characteristic polynomials*,
/// arXiv:1104.3769 (2011).
pub fn hessenberg_char_poly(h: &[f64], n: usize) -> Vec<f64> {
    let at = |i: usize, j: usize| h[i * n + j];
    // p[i]: ascending coefficients of det(sI − H[..i, ..i]).
    let mut p: Vec<Vec<f64>> = vec![vec![1.0]];
    for i in 0..n {
        let prev = &p[i];
        let mut next = vec![0.0; i + 2];
        for (d, c) in prev.iter().enumerate() {
            next[d + 1] += c;
            next[d] -= at(i, i) * c;
        }
        let mut beta = 1.0;
        for m in 1..=i {
            beta *= at(i - m + 1, i - m);
            let w = beta * at(i - m, i);
            if w != 0.0 {
                for (d, c) in p[i - m].iter().enumerate() {
                    next[d] -= w * c;
                }
            }
        }
        p.push(next);
    }
    p.pop().unwrap_or_else(|| vec![1.0])
}

/// Eigenvalues of a small real matrix (row-major `a`, n × n): reduction to Hessenberg form by
/// stabilised elementary similarity transformations, then the Francis double-shift QR
/// iteration (`elmhes` + `hqr` of Wilkinson & Reinsch, *Handbook for Automatic Computation
/// II*, 1971; as in Press et al., *Numerical Recipes*, 3rd ed., §11.6). `None` when the QR
/// iteration does not converge (the caller then uses a general solver).
///
/// # Example
/// ```
/// use delaystab::num::eig::small_eigenvalues;
/// let mut ev = small_eigenvalues(vec![0.0, 1.0, -2.0, -3.0], 2).unwrap(); // s² + 3s + 2
/// ev.sort_by(|a, b| a.re.total_cmp(&b.re));
/// assert!((ev[0].re + 2.0).abs() < 1e-14 && (ev[1].re + 1.0).abs() < 1e-14);
/// ```
///
/// ## References
/// Wilkinson & Reinsch (1971); Press et al. (2007), §11.6.
pub fn small_eigenvalues(mut a: Vec<f64>, n: usize) -> Option<Vec<Complex64>> {
    let idx = |i: usize, j: usize| i * n + j;
    hessenberg(&mut a, n);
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
    use faer::Mat;

    /// Source: closed form — the companion matrix of (s − 1)(s² + 2s + 5) has eigenvalues
    /// 1 and −1 ± 2j.
    #[test]
    fn small_eigensolver_companion_closed_form() {
        // s³ + s² + 3s − 5
        let a = vec![0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 5.0, -3.0, -1.0];
        let ev = small_eigenvalues(a, 3).unwrap();
        for want in [
            Complex64::new(1.0, 0.0),
            Complex64::new(-1.0, 2.0),
            Complex64::new(-1.0, -2.0),
        ] {
            assert!(
                ev.iter().any(|z| (z - want).norm() < 1e-13),
                "{want} in {ev:?}"
            );
        }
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
    }
}
