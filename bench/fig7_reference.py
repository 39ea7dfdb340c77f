#!/usr/bin/env python3
"""Independent reference for the Fig. 7 mismatch scenario: method of steps with scipy.

The scenario (bench/fig7_mismatch.toml; written here from the equations, not from either
integrator under test):

  plant     G(s) = 0.0646 / ((s - 1.1772)(s^2 + 10.51 s + 29.26)), true delay tau = 0.28,
            controllable canonical form: x' = A x + B (u + d), y(t) = C x(t - tau)
  predictor xh' = A xh + B u + B k (y(t) - C xh(t - tau_hat)), k = 600, model delay 0.25
  inner     u = v - F xh, eig(A - B F) = {-1, -3, -5}, F = [15 - d0, 23 - d1, 9 - d2]
  outer PID v = kp (r - y) + ki z - kd y'(t), z' = r - y, y'(t) = C A x(t - tau) (CB = 0),
            kp = 108, ki = 0.3, kd = 0.8; reference_gain = "none"
  inputs    r = 1 for t >= 0, d = -2 from t = 50 and -4 from t = 100; zero history; t in [0, 150]

Method of steps (Bellen & Zennaro 2003, Sec. 2.1 and 4.1): the interval [0, 150] is cut at
every breaking point t_b + n1 tau + n2 tau_hat (t_b in {0, 50, 100}, n1 + n2 <= 8) and into
pieces no longer than tau_hat, so on each piece every delayed argument lies in pieces already
solved; each piece is an ODE solved by solve_ivp DOP853 (rtol 1e-13, atol 1e-15) with its
7th-order dense output, which supplies the delayed values later. The solution is smooth
inside every piece, so the reference is accurate to ~1e-13 in y.

Writes t,y,u on the 0.01 grid (y = C x(t - tau), u = v - F xh, from the dense output).
"""

import argparse
import bisect
import os
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp

NUM, K_INJ = 0.0646, 600.0
TAU, TAU_HAT = 0.28, 0.25
KP, KI, KD = 108.0, 0.3, 0.8
R_STEP = 1.0
DIST = [(50.0, -2.0), (100.0, -2.0)]
T_END, DT_OUT = 150.0, 0.01
DEPTH = 8


def coefficients():
    den = np.polymul([1.0, -1.1772], [1.0, 10.51, 29.26])
    d2, d1, d0 = den[1], den[2], den[3]
    return np.array([d0, d1, d2]), np.array([15.0 - d0, 23.0 - d1, 9.0 - d2])


D, F = coefficients()


def dist(t):
    return sum(v for at, v in DIST if t >= at)


class Past:
    """Dense outputs of the solved pieces; zero before t = 0."""

    def __init__(self):
        self.starts, self.sols = [], []

    def __call__(self, s):
        if s <= 0.0:
            return np.zeros(7)
        i = bisect.bisect_right(self.starts, s) - 1
        return self.sols[i](s)


def rhs(t, x, past, d):
    xd = past(t - TAU)
    xhd = past(t - TAU_HAT)
    y = NUM * xd[0]
    dy = NUM * xd[1]
    v = KP * (R_STEP - y) + KI * x[6] - KD * dy
    u = v - F @ x[3:6]
    f = np.empty(7)
    f[0], f[1] = x[1], x[2]
    f[2] = -D @ x[0:3] + u + d
    f[3], f[4] = x[4], x[5]
    f[5] = -D @ x[3:6] + u + K_INJ * (y - NUM * xhd[3])
    f[6] = R_STEP - y
    return f


def breaking_points():
    pts = set()
    for tb in [0.0] + [at for at, _ in DIST]:
        for n1 in range(DEPTH + 1):
            for n2 in range(DEPTH + 1 - n1):
                p = tb + n1 * TAU + n2 * TAU_HAT
                if 0.0 < p < T_END:
                    pts.add(round(p, 12))
    pts.add(T_END)
    return sorted(pts)


def solve(rtol, atol):
    past = Past()
    x = np.zeros(7)
    t = 0.0
    nfev = 0
    for b in breaking_points():
        while t < b - 1e-12:
            e = min(b, t + TAU_HAT)
            d = dist(t)  # constant on the piece (d's steps are breaking points)
            sol = solve_ivp(rhs, (t, e), x, method="DOP853", rtol=rtol, atol=atol,
                            dense_output=True, args=(past, d))
            if not sol.success:
                raise RuntimeError(sol.message)
            nfev += sol.nfev
            past.starts.append(t)
            past.sols.append(sol.sol)
            x, t = sol.y[:, -1].copy(), e
    return past, nfev


def outputs(past):
    n = int(round(T_END / DT_OUT)) + 1
    tg = np.arange(n) * DT_OUT
    y, u = np.empty(n), np.empty(n)
    for i, t in enumerate(tg):
        xd, x = past(t - TAU), past(t)
        y[i] = NUM * xd[0]
        u[i] = KP * (R_STEP - y[i]) + KI * x[6] - KD * NUM * xd[1] - F @ x[3:6]
    return tg, y, u


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True, help="CSV to write (t,y,u)")
    ap.add_argument("--check", action="store_true",
                    help="also solve at 100x looser tolerances and report the difference")
    a = ap.parse_args()
    t0 = time.perf_counter()
    past, nfev = solve(1e-13, 1e-15)
    tg, y, u = outputs(past)
    wall = time.perf_counter() - t0
    os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
    with open(a.out, "w") as fh:
        fh.write(f"# Fig. 7 mismatch reference: method of steps, scipy DOP853 rtol 1e-13 atol 1e-15, "
                 f"{len(past.sols)} pieces, {nfev} rhs evaluations\n")
        fh.write("t,y,u\n")
        for ti, yi, ui in zip(tg, y, u):
            fh.write(f"{ti:.2f},{float(yi)!r},{float(ui)!r}\n")
    msg = f"reference: {len(past.sols)} pieces, {nfev} rhs evaluations, {wall:.1f} s"
    if a.check:
        p2, _ = solve(1e-11, 1e-13)
        _, y2, _ = outputs(p2)
        msg += f"; max |y - y(rtol 1e-11)| = {np.max(np.abs(y - y2)):.2e}"
    print(msg, file=sys.stderr)


if __name__ == "__main__":
    main()
