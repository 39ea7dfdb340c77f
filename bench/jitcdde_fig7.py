#!/usr/bin/env python3
"""The paper's Fig. 7 scenario with the 12 % delay mismatch (predictor-controller + outer PID)
in jitcdde (bench/fig7_mismatch.toml).

Written from the equations, independently of the Rust code:

  plant     G(s) = 0.0646 / ((s - 1.1772)(s^2 + 10.51 s + 29.26)),  delay tau = 0.28
            controllable canonical form, x1 phase variable, x2 = x1', x3 = x2':
            A = [[0,1,0],[0,0,1],[-d0,-d1,-d2]],  B = e3,  C = [0.0646, 0, 0]
            with s^3 + d2 s^2 + d1 s + d0 the monic denominator;
            x' = A x + B (u + d),   y(t) = C x(t - tau)
  predictor xh' = A xh + B u + B k (y(t) - C xh(t - tau_hat)),  k = 600, tau_hat = 0.25
  inner     u = v - F xh,  eig(A - B F) = {-1, -3, -5}
            (desired s^3 + 9 s^2 + 23 s + 15, so F = [15 - d0, 23 - d1, 9 - d2])
  outer PID v = kp e + ki z - kd y'(t),  z' = e = r - y,  y'(t) = C A x(t - tau) (CB = 0),
            kp = 108, ki = 0.3, kd = 0.8 (derivative on the measurement)
  inputs    r = 1 for t >= 0, d = -2 for t >= 50, -4 for t >= 100; zero history; t in [0, 150]
  state     [x (3), xh (3), z (1)]

Discontinuities (see jitcdde's docs, "Dealing with initial discontinuities"):
  * t = 0: the past is constant zero (anchors with zero derivative) but f(0+) != 0 because
    r = 1. `adjust_diff()` replaces the derivative of the last anchor by f(0+) through a
    zero-amplitude jump of width 1e-4. Only x3, xh3 and z have a nonzero f(0+); the delayed
    terms read x1, x2 and xh1 only, whose derivatives are continuous there, so the jump's
    interpolation bump never enters the right-hand side: the treatment is exact.
  * t = 50, 100: the disturbance is a control parameter. Steps land exactly there, then
    `set_parameters(d)` and `adjust_diff()` again (same argument: d enters x3' only).
  * Breaking points: steps are made to land exactly on t_b + n1 tau + n2 tau_hat
    (1 <= n1 + n2 <= 3) for t_b in {0, 50, 100}, where the delayed terms carry the propagated
    kinks (what `step_on_discontinuities` does for the initial point, done for all of them).
  The stepping loop is jitcdde's own `integrate` loop (try_single_step / accept_step) with
  each step shortened to end on the next stop, so the cost per step is jitcdde's.

Sampling: both jitcdde's usual loop (advance + get_recent_state per output time) and a dense
variant (all anchors kept, jitcdde's cubic Hermite interpolant evaluated on the grid in numpy)
are timed; the faster is reported as the peer's time (`sampling` in the JSON).

Outputs: y(t) = C x(t - tau) and u(t) are reconstructed from the sampled state on the 0.01
grid (tau = 28 grid steps), so no extra interpolation is involved. Errors are measured against
the independent method-of-steps reference of fig7_reference.py (--reference), not against
jitcdde's own tightest run (which shares its systematic error).

Prints one JSON object. Wall times exclude the one-time C compilation (reported separately).
"""

import argparse
import csv
import json
import os
import sys
import time
import warnings

import numpy as np

KP, KI, KD = 108.0, 0.3, 0.8
K_INJ = 600.0
TAU = 0.28
TAU_HAT = 0.25
NUM = 0.0646
R_STEP = 1.0
DIST = [(50.0, -2.0), (100.0, -2.0)]  # steps of d (cumulative): -2 from 50, -4 from 100
T_END = 150.0
DT_OUT = 0.01
DEPTH = 3  # breaking points t_b + n1 tau + n2 tau_hat, n1 + n2 <= DEPTH, are stepped on


def plant_coefficients():
    """Monic denominator (s - 1.1772)(s^2 + 10.51 s + 29.26) -> (d0, d1, d2)."""
    den = np.polymul([1.0, -1.1772], [1.0, 10.51, 29.26])  # descending
    assert abs(den[0] - 1.0) < 1e-15
    d2, d1, d0 = den[1], den[2], den[3]
    return d0, d1, d2


def design():
    d0, d1, d2 = plant_coefficients()
    A = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [-d0, -d1, -d2]])
    B = np.array([0.0, 0.0, 1.0])
    C = np.array([NUM, 0.0, 0.0])
    F = np.array([15.0 - d0, 23.0 - d1, 9.0 - d2])
    eig = np.sort(np.linalg.eigvals(A - np.outer(B, F)).real)
    assert np.allclose(eig, [-5.0, -3.0, -1.0], atol=1e-9), eig
    assert abs(C @ B) == 0.0  # derivative of y is C A x(t - tau)
    return A, B, C, F, (d0, d1, d2)


def build(verbose=False):
    """Build the jitcdde model (symbolic) with the disturbance as a control parameter."""
    import symengine
    from jitcdde import jitcdde, t, y  # noqa: F401

    A, B, C, F, _ = design()
    dist = symengine.Symbol("dist")
    x = [y(i) for i in range(3)]
    xh = [y(3 + i) for i in range(3)]
    z = y(6)
    y_meas = C[0] * y(0, t - TAU)
    dy_meas = C[0] * y(1, t - TAU)  # C A x(t - tau) = 0.0646 x2(t - tau)
    yh_del = C[0] * y(3, t - TAU_HAT)
    e = R_STEP - y_meas
    v = KP * e + KI * z - KD * dy_meas
    u = v - sum(F[i] * xh[i] for i in range(3))
    f = []
    for i in range(3):
        f.append(sum(A[i, j] * x[j] for j in range(3)) + B[i] * (u + dist))
    for i in range(3):
        f.append(
            sum(A[i, j] * xh[j] for j in range(3)) + B[i] * u + B[i] * K_INJ * (y_meas - yh_del)
        )
    f.append(e)
    dde = jitcdde(
        f, n=7, delays=[TAU, TAU_HAT], max_delay=max(TAU, TAU_HAT), control_pars=[dist],
        verbose=verbose,
    )
    return dde


def _step_to(dde, target, stops):
    """jitcdde's `integrate` loop up to `target` (overshooting it, as `integrate` does; the
    caller interpolates), with steps shortened to land exactly on the next stop."""
    DDE = dde.DDE
    while DDE.get_t() < target:
        cur = DDE.get_t()
        while stops and stops[0] <= cur + 1e-12:
            stops.pop(0)
        h = dde.dt
        if stops and cur + 1.000001 * h >= stops[0]:  # land on the stop (no sliver)
            h = stops[0] - cur
        if dde.try_single_step(h):
            DDE.accept_step()
            steps[0] += 1
        else:
            steps[1] += 1


steps = [0, 0]


def _hermite(anchors, tq):
    """jitcdde's history interpolant (cubic Hermite between anchors), vectorised over tq."""
    ts = np.array([a[0] for a in anchors])
    ys = np.array([a[1] for a in anchors])  # copies out of the integrator's memory
    ds = np.array([a[2] for a in anchors])
    i = np.clip(np.searchsorted(ts, tq, side="left") - 1, 0, len(ts) - 2)
    h = (ts[i + 1] - ts[i])[:, None]
    th = ((tq - ts[i]) / (ts[i + 1] - ts[i]))[:, None]
    h00 = (1 + 2 * th) * (1 - th) ** 2
    h10 = th * (1 - th) ** 2
    h01 = th**2 * (3 - 2 * th)
    h11 = th**2 * (th - 1)
    return h00 * ys[i] + h10 * h * ds[i] + h01 * ys[i + 1] + h11 * h * ds[i + 1]


def stops_list():
    pts = set()
    for tb in [0.0] + [at for at, _ in DIST]:
        for n1 in range(DEPTH + 1):
            for n2 in range(DEPTH + 1 - n1):
                p = tb + n1 * TAU + n2 * TAU_HAT
                if 0.0 < p < T_END:
                    pts.add(round(p, 12))
    return sorted(pts)


def simulate(dde, rtol, atol, sampling="dense"):
    """Run the scenario once; returns (t grid, full state samples, stats).

    sampling = "integrate": the usual jitcdde loop, one `integrate`-style advance and
    `get_recent_state` per output time (15 001 Python-level calls).
    sampling = "dense": step straight through, keep every anchor, and evaluate jitcdde's own
    cubic Hermite interpolant on the whole grid at once in numpy (same values, far fewer
    Python calls: the faster way to use jitcdde here, so the fairer peer)."""
    steps[0] = steps[1] = 0
    n_out = int(round(T_END / DT_OUT)) + 1
    tgrid = np.arange(n_out) * DT_OUT
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # "spline already contains points": intended reset
        dde.constant_past(np.zeros(7), time=0.0)
    dde.set_integration_parameters(
        rtol=rtol, atol=atol, first_step=1e-3, min_step=1e-12, max_step=TAU_HAT
    )
    dde.set_parameters(0.0)
    dde.adjust_diff()
    stops = stops_list()
    switches = []
    level = 0.0
    for at, v in DIST:
        level += v
        switches.append((at, level))
    if sampling == "dense":
        anchors = []
        for at, level in switches:
            _step_to(dde, at, stops)
            # adjust_diff (via get_state) forgets anchors older than max_delay: save them first.
            part = [(a[0], np.array(a[1]), np.array(a[2])) for a in dde.DDE.get_full_state()]
            anchors = [a for a in anchors if a[0] < part[0][0]] + part
            dde.set_parameters(level)
            dde.adjust_diff()
        _step_to(dde, T_END, stops)
        last = list(dde.DDE.get_full_state())
        anchors = [a for a in anchors if a[0] < last[0][0]] + last
        X = _hermite(anchors, tgrid)[:, :7]
        return tgrid, X, {"steps": steps[0], "rejected": steps[1]}
    X = np.zeros((n_out, 7))
    X[0] = dde.DDE.get_current_state()[:7]
    pending = list(switches)
    for i in range(1, n_out):
        ti = tgrid[i]
        while pending and ti > pending[0][0]:
            _step_to(dde, pending[0][0], stops)
            dde.set_parameters(pending[0][1])
            dde.adjust_diff()
            pending.pop(0)
        _step_to(dde, ti, stops)
        X[i] = dde.DDE.get_recent_state(ti)[:7]
        dde.DDE.forget(dde.max_delay)
    return tgrid, X, {"steps": steps[0], "rejected": steps[1]}


def outputs(tgrid, X):
    """y(t) = C x(t - tau), u(t) = v - F xh from the sampled state."""
    A, B, C, F, _ = design()
    lag = int(round(TAU / DT_OUT))
    lag_h = int(round(TAU_HAT / DT_OUT))
    assert abs(lag * DT_OUT - TAU) < 1e-12 and abs(lag_h * DT_OUT - TAU_HAT) < 1e-12
    n = len(tgrid)
    xd = np.zeros((n, 7))
    xd[lag:] = X[: n - lag]
    yv = C[0] * xd[:, 0]
    dyv = C[0] * xd[:, 1]
    e = R_STEP - yv
    v = KP * e + KI * X[:, 6] - KD * dyv
    u = v - X[:, 3:6] @ F
    return yv, u


def read_reference(path):
    """t, y, u columns of the method-of-steps reference (fig7_reference.py)."""
    with open(path) as fh:
        lines = [ln for ln in fh if not ln.startswith("#") and not ln.startswith("t,")]
    data = np.loadtxt(lines, delimiter=",", ndmin=2)
    return data[:, 0], data[:, 1], data[:, 2]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tol", action="append", default=None,
                    help="RTOL:ATOL to time (repeatable); default a ladder 1e-4:1e-7 ... 1e-11:1e-14")
    ap.add_argument("--own-tol", default="1e-12:1e-15",
                    help="RTOL:ATOL of jitcdde's own tightest run, compared with the reference")
    ap.add_argument("--repeat", type=int, default=5, help="timed runs per tolerance (best kept)")
    ap.add_argument("--reference", default=os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                                        "results", "fig7_reference.csv"))
    args = ap.parse_args()
    tols = args.tol or [f"1e-{p}:1e-{p + 3}" for p in range(4, 12)]

    from importlib.metadata import version

    t0 = time.perf_counter()
    dde = build()
    dde.compile_C(simplify=False)  # expressions are already minimal (and sympy is not needed)
    compile_s = time.perf_counter() - t0

    t_ref, y_ref, u_ref = read_reference(args.reference)
    rr, ra = (float(s) for s in args.own_tol.split(":"))
    tg, Xown, st_own = simulate(dde, rr, ra)
    assert len(tg) == len(t_ref) and np.max(np.abs(tg - t_ref)) < 1e-9
    y_own, _ = outputs(tg, Xown)

    runs = []
    for spec in tols:
        rtol, atol = (float(s) for s in spec.split(":"))
        row = {"rtol": rtol, "atol": atol}
        for sampling in ("dense", "integrate"):
            best = cpu = None
            for _ in range(max(1, args.repeat)):
                t0, c0 = time.perf_counter(), time.process_time()
                tgi, X, st = simulate(dde, rtol, atol, sampling)
                wall, c = time.perf_counter() - t0, time.process_time() - c0
                best = wall if best is None else min(best, wall)
                cpu = c if cpu is None else min(cpu, c)
            yv, u = outputs(tgi, X)
            row[sampling] = {
                "wall_s": best,
                "cpu_s": cpu,
                "max_err_y": float(np.max(np.abs(yv - y_ref))),
                "max_err_u": float(np.max(np.abs(u - u_ref))),
            }
        fast = min(("dense", "integrate"), key=lambda k: row[k]["wall_s"])
        row.update({
            "wall_s": row[fast]["wall_s"], "cpu_s": row[fast]["cpu_s"], "sampling": fast,
            "steps": st["steps"], "rejected": st["rejected"],
            "steps_per_s": st["steps"] / row[fast]["wall_s"],
            "max_err_y": row[fast]["max_err_y"], "max_err_u": row[fast]["max_err_u"],
        })
        runs.append(row)
    out = {
        "peer": "jitcdde",
        "version": version("jitcdde"),
        "method": "Bogacki-Shampine 3(2), cubic Hermite history (jitcdde), C right-hand side",
        "compile_s": compile_s,
        "reference": {
            "file": os.path.relpath(args.reference),
            "own_tightest": {"rtol": rr, "atol": ra, "steps": st_own["steps"],
                             "max_err_y": float(np.max(np.abs(y_own - y_ref)))},
        },
        "runs": runs,
    }
    json.dump(out, sys.stdout, indent=2)
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
