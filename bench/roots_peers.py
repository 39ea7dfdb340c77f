#!/usr/bin/env python3
"""Rightmost roots of the paper's static loop D(s) + k N(s) e^(-tau s) with two peers.

  D(s) = (s - 1.1772)(s^2 + 10.51 s + 29.26),  N(s) = 0.0646,  k = 600,  tau = 0.25

Peers, each timed to the same accuracy (relative residual <= 1e-12 on every returned root):
  (a) qpmr (PyPI; Vyhlidal & Zitek's QPmR, mapping-based): `qpmr.qpmr(coefs, delays,
      region=..., e=...)`, then a vectorised Newton polish on the quasi-polynomial (timed too)
      because qpmr's own finite-difference Newton stops at its tolerance `e`. Two regions:
      a tight one just around the wanted roots (best case: assumes the answer is known) and
      qpmr's own heuristic region (no prior knowledge; 100 roots).
  (b) numpy Chebyshev collocation: Breda-Maset-Vermiglio spectral discretisation of the
      infinitesimal generator of x' = A0 x + A1 x(t - tau) on N+1 Chebyshev extremal nodes
      (written here from the paper of Breda et al. 2005), numpy.linalg.eigvals, then Newton on
      the quasi-polynomial. N is the smallest in a fixed ladder for which the rightmost roots are
      all found (checked against a reference set computed at large N).

Relative residual: |q(s)| / (sum_i |d_i| |s|^i + |k| sum_i |n_i| |s|^i |e^(-tau s)|).
Timing: fastest of `--repeat` x `--inner` calls after a warm-up (time.perf_counter). Prints JSON.

References: D. Breda, S. Maset, R. Vermiglio, Pseudospectral differencing methods for
characteristic roots of delay differential equations, SIAM J. Sci. Comput. 27(2) 482-495 (2005).
T. Vyhlidal, P. Zitek, Mapping based algorithm for large-scale computation of quasi-polynomial
zeros, IEEE Trans. Automat. Control 54(1) 171-177 (2009).
"""

import argparse
import json
import logging
import sys
import time
import warnings

import numpy as np

K = 600.0
TAU = 0.25
NUM = np.array([0.0646])  # ascending
DEN = np.polymul([1.0, -1.1772], [1.0, 10.51, 29.26])[::-1].copy()  # ascending, monic
COUNT = 6  # rightmost roots wanted (conjugates counted)
TARGET = 1e-12


def _horner(c, s):
    """Polynomial (ascending c) and its derivative at s, by Horner."""
    p = np.full(s.shape, c[-1], dtype=s.dtype)
    dp = np.zeros(s.shape, dtype=s.dtype)
    for ci in c[-2::-1]:
        dp = dp * s + p
        p = p * s + ci
    return p, dp


def q_eval(s):
    """q(s), q'(s) and the residual scale, vectorised over s."""
    s = np.asarray(s, dtype=complex)
    ex = np.exp(-TAU * s)
    d, dd = _horner(DEN, s)
    n, dn = _horner(NUM, s)
    q = d + K * n * ex
    dq = dd + K * (dn - TAU * n) * ex
    a = np.abs(s)
    scale = _horner(np.abs(DEN), a)[0] + abs(K) * _horner(np.abs(NUM), a)[0] * np.abs(ex)
    return q, dq, scale


def residual(s):
    q, _, scale = q_eval(s)
    return np.abs(q) / scale


def newton(s, iters=12):
    """Vectorised Newton on q; converged entries (residual <= 1e-15) are frozen, and the loop
    stops as soon as all are. Entries that do not converge are left as they are (callers
    filter on the residual)."""
    s = np.array(s, dtype=complex)
    active = np.ones(s.shape, dtype=bool)
    for _ in range(iters):
        q, dq, scale = q_eval(s[active])
        done = np.abs(q) <= 1e-15 * scale
        idx = np.flatnonzero(active)
        with np.errstate(all="ignore"):
            s[idx[~done]] -= q[~done] / dq[~done]
        active[idx[done]] = False
        if not active.any():
            break
    return s


def converged(s):
    """Drop non-finite entries and those whose residual misses the target."""
    s = s[np.isfinite(s)]
    with np.errstate(all="ignore"):
        return s[residual(s) <= TARGET]


def pick_rightmost(s, count=COUNT):
    """Unique roots (Im >= 0 kept, conjugates re-added) sorted by decreasing real part."""
    s = np.asarray(s)
    up = s[s.imag >= -1e-9]
    up = np.where(np.abs(up.imag) < 1e-9, up.real + 0j, up)
    up = up[np.argsort(-up.real)]
    uniq = []
    for z in up:
        if all(abs(z - w) > 1e-8 * (1 + abs(z)) for w in uniq):
            uniq.append(z)
    out = []
    for z in uniq:
        out.append(z)
        if z.imag != 0.0:
            out.append(np.conj(z))
        if len(out) >= count:
            break
    return np.array(out[:count])


# ---------------------------------------------------------------- (b) Chebyshev collocation
def cheb(n):
    """Chebyshev extremal nodes on [-1, 1] (x_0 = 1) and the differentiation matrix (Trefethen)."""
    x = np.cos(np.pi * np.arange(n + 1) / n)
    c = np.ones(n + 1)
    c[0] = c[-1] = 2.0
    c *= (-1.0) ** np.arange(n + 1)
    X = np.tile(x, (n + 1, 1)).T
    dX = X - X.T
    D = np.outer(c, 1.0 / c) / (dX + np.eye(n + 1))
    D -= np.diag(D.sum(axis=1))
    return x, D


def state_space():
    d = DEN  # ascending, monic, degree 3
    A0 = np.zeros((3, 3))
    A0[0, 1] = A0[1, 2] = 1.0
    A0[2, :] = -d[:3]
    B = np.array([0.0, 0.0, 1.0])
    C = np.array([NUM[0], 0.0, 0.0])
    A1 = -K * np.outer(B, C)
    return A0, A1


def generator_matrix(n, A0, A1):
    """BMV discretisation: state (x(theta_0=0), ..., x(theta_N=-tau)), theta_j = tau (x_j - 1)/2."""
    _, D = cheb(n)
    m = A0.shape[0]
    I = np.eye(m)
    M = np.kron((2.0 / TAU) * D, I)  # d/dtheta on rows 1..N
    M[:m, :] = 0.0
    M[:m, :m] = A0  # boundary row: x'(0) = A0 x(0) + A1 x(-tau); node N is theta = -tau
    M[:m, n * m:] += A1
    return M


def cheb_roots(n, A0, A1):
    """All eigenvalues -> Newton -> keep converged -> rightmost COUNT. Spurious eigenvalues of
    the discretisation (large modulus, moderately negative real part, sometimes right of true
    roots) either fail Newton or land on true roots, and are removed by the residual filter
    and the de-duplication."""
    ev = np.linalg.eigvals(generator_matrix(n, A0, A1))
    return pick_rightmost(converged(newton(ev)))


# ---------------------------------------------------------------- (a) qpmr
def qpmr_roots(region, e=1e-6):
    import qpmr

    coefs = np.array([DEN, np.concatenate([K * NUM, np.zeros(len(DEN) - len(NUM))])])
    delays = np.array([0.0, TAU])
    kw = {"e": e}
    if region is not None:
        kw["region"] = region
    roots, _info = qpmr.qpmr(coefs, delays, **kw)
    return pick_rightmost(converged(newton(roots)))


def bench(fn, repeat, inner, warm=True):
    """Fastest of repeat * inner timed calls (after one warm-up call), in seconds."""
    if warm:
        fn()
    best = None
    for _ in range(repeat * inner):
        t0 = time.perf_counter()
        r = fn()
        dt = time.perf_counter() - t0
        best = dt if best is None else min(best, dt)
    return best, r


def describe(roots, ref):
    return {
        "max_residual": float(np.max(residual(roots))) if len(roots) else None,
        "matches_reference": bool(len(roots) == len(ref) and np.allclose(roots, ref, rtol=0, atol=1e-9)),
        "max_dist_to_reference": float(np.max(np.abs(roots - ref))) if len(roots) == len(ref) else None,
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--inner", type=int, default=20)
    args = ap.parse_args()
    logging.getLogger("qpmr").setLevel(logging.ERROR)
    warnings.simplefilter("ignore")

    A0, A1 = state_space()
    # Reference set: large N, Newton-polished, eigenvalues of modulus < 150 only (the
    # discretisation resolves those; the wanted roots have modulus < 50).
    ev = np.linalg.eigvals(generator_matrix(160, A0, A1))
    ref = pick_rightmost(converged(newton(ev[np.abs(ev) < 150.0], iters=40)))
    assert np.all(residual(ref) <= TARGET), residual(ref)

    # (b) smallest N in the ladder that finds exactly the reference rightmost roots
    cheb_out = None
    for n in (6, 8, 10, 12, 14, 16, 20, 24, 32, 48):
        r = cheb_roots(n, A0, A1)
        if len(r) == COUNT and np.allclose(r, ref, rtol=0, atol=1e-9) and np.all(residual(r) <= TARGET):
            t, r = bench(lambda: cheb_roots(n, A0, A1), args.repeat, args.inner)
            cheb_out = {"nodes": n, "matrix_size": 3 * (n + 1), "time_s": t, **describe(r, ref)}
            break
    # also the unpolished eigenvalue accuracy at that N, for information
    if cheb_out:
        n = cheb_out["nodes"]
        ev = np.linalg.eigvals(generator_matrix(n, A0, A1))
        near = np.array([ev[np.argmin(np.abs(ev - z))] for z in ref])
        cheb_out["eig_only_max_residual"] = float(np.max(residual(near)))

    # (a) qpmr: tight region around the wanted roots (upper half plane), and its heuristic one
    re_lo = float(np.min(ref.real)) - 1.0
    re_hi = float(np.max(ref.real)) + 1.0
    im_hi = float(np.max(ref.imag)) + 1.0
    tight = (re_lo, re_hi, 0.0, im_hi)
    qp = {}
    for name, region in (("tight_region", tight), ("heuristic_region", None)):
        try:
            # the heuristic region (100 roots) takes seconds: timed once
            reps, inner = (args.repeat, max(1, args.inner // 4)) if region else (1, 1)
            t, r = bench(lambda: qpmr_roots(region), reps, inner, warm=region is not None)
            qp[name] = {"region": list(region) if region else "qpmr.region_heuristic (100 roots)",
                        "time_s": t, **describe(r, ref)}
        except Exception as exc:  # report, do not hide
            qp[name] = {"error": f"{type(exc).__name__}: {exc}"}

    from importlib.metadata import version

    out = {
        "problem": "D(s) + k N(s) e^(-tau s), paper plant, k = 600, tau = 0.25",
        "count": COUNT,
        "target_residual": TARGET,
        "reference_roots": [[float(z.real), float(z.imag)] for z in ref],
        "versions": {"numpy": np.__version__, "qpmr": version("qpmr"), "python": sys.version.split()[0]},
        "numpy_chebyshev": cheb_out,
        "qpmr": qp,
    }
    json.dump(out, sys.stdout, indent=2)
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
