#!/usr/bin/env python3
"""The paper's Fig. 7 scenario (predictor-controller + outer PID) in jitcdde.

Written from the equations, independently of the Rust code:

  plant     G(s) = 0.0646 / ((s - 1.1772)(s^2 + 10.51 s + 29.26)),  delay tau = 0.25
            controllable canonical form, x1 phase variable, x2 = x1', x3 = x2':
            A = [[0,1,0],[0,0,1],[-d0,-d1,-d2]],  B = e3,  C = [0.0646, 0, 0]
            with s^3 + d2 s^2 + d1 s + d0 the monic denominator;
            x' = A x + B (u + d),   y(t) = C x(t - tau)
  predictor xh' = A xh + B u + B k (y(t) - C xh(t - tau_hat)),  k = 600, tau_hat = 0.25
  inner     u = v - F xh,  eig(A - B F) = {-1, -3, -5}
            (desired s^3 + 9 s^2 + 23 s + 15, so F = [15 - d0, 23 - d1, 9 - d2])
  outer PID v = kp e + ki z - kd y'(t),  z' = e = r - y,  y'(t) = C A x(t - tau) (CB = 0),
            kp = 108, ki = 0.3, kd = 0.8 (derivative on the measurement)
  inputs    r = 1 for t >= 0, d = -2 for t >= 50; zero initial state and history; t in [0, 100]
  state     [x (3), xh (3), z (1)]

Discontinuities (see jitcdde's docs, "Dealing with initial discontinuities"):
  * t = 0: the past is constant zero (anchors with zero derivative) but f(0+) != 0 because
    r = 1. `adjust_diff()` replaces the derivative of the last anchor by f(0+) through a
    zero-amplitude jump of width 1e-4. Only x3, xh3 and z have a nonzero f(0+); the delayed
    terms read x1, x2 and xh1 only, whose derivatives are continuous there, so the jump's
    interpolation bump never enters the right-hand side: the treatment is exact.
  * t = 50: the disturbance is a control parameter. Steps land exactly on t = 50, then
    `set_parameters(d=-2)` and `adjust_diff()` again (same argument: d enters x3' only).
  * Breaking points: steps are made to land exactly on t_b + j*tau (j = 1..3, tau = tau_hat =
    0.25) for t_b in {0, 50}, where the delayed terms carry the propagated kinks (what
    `step_on_discontinuities` does for the initial point, done here for both points).
  The stepping loop is jitcdde's own `integrate` loop (try_single_step / accept_step) with
  each step shortened to end on the next stop, so the cost per step is jitcdde's.

Sampling: both jitcdde's usual loop (advance + get_recent_state per output time) and a dense
variant (all anchors kept, jitcdde's cubic Hermite interpolant evaluated on the grid in numpy)
are timed; the faster is reported as the peer's time (`sampling` in the JSON).

Outputs: y(t) = C x(t - tau) and u(t) are reconstructed from the sampled state on the 0.01
grid (tau = 25 grid steps), so no extra interpolation is involved.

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
TAU = 0.25
TAU_HAT = 0.25
NUM = 0.0646
R_STEP = 1.0
D_STEP, T_DIST = -2.0, 50.0
T_END = 100.0
DT_OUT = 0.01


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


def simulate(dde, rtol, atol, sampling="dense"):
    """Run the scenario once; returns (t grid, full state samples, stats).

    sampling = "integrate": the usual jitcdde loop, one `integrate`-style advance and
    `get_recent_state` per output time (10 001 Python-level calls).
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
        rtol=rtol, atol=atol, first_step=1e-3, min_step=1e-12, max_step=TAU
    )
    dde.set_parameters(0.0)
    dde.adjust_diff()
    stops = [j * TAU for j in (1, 2, 3)] + [T_DIST] + [T_DIST + j * TAU for j in (1, 2, 3)]
    stops = sorted(set(stops))
    if sampling == "dense":
        _step_to(dde, T_DIST, stops)
        # adjust_diff (via get_state) forgets anchors older than max_delay: save them first.
        first = [(a[0], np.array(a[1]), np.array(a[2])) for a in dde.DDE.get_full_state()]
        dde.set_parameters(D_STEP)
        dde.adjust_diff()
        _step_to(dde, T_END, stops)
        second = dde.DDE.get_full_state()
        t_join = second[0][0]
        anchors = [a for a in first if a[0] < t_join] + list(second)
        X = _hermite(anchors, tgrid)[:, :7]
        return tgrid, X, {"steps": steps[0], "rejected": steps[1]}
    X = np.zeros((n_out, 7))
    X[0] = dde.DDE.get_current_state()[:7]
    switched = False
    for i in range(1, n_out):
        ti = tgrid[i]
        if not switched and ti > T_DIST:
            _step_to(dde, T_DIST, stops)
            dde.set_parameters(D_STEP)
            dde.adjust_diff()
            switched = True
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


def write_reference(path, tgrid, yv, u, meta):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w", newline="") as fh:
        fh.write(f"# Fig. 7 reference from jitcdde {meta['jitcdde']}, rtol={meta['rtol']:g}, "
                 f"atol={meta['atol']:g}; y = C x(t - tau), u = v - F xh\n")
        w = csv.writer(fh)
        w.writerow(["t", "y", "u"])
        for ti, yi, ui in zip(tgrid, yv, u):
            w.writerow([f"{ti:.2f}", repr(float(yi)), repr(float(ui))])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tol", action="append", default=None,
                    help="RTOL:ATOL to time (repeatable); default a ladder 1e-4:1e-7 ... 1e-11:1e-14")
    ap.add_argument("--ref-tol", default="1e-13:1e-16", help="RTOL:ATOL of the reference run")
    ap.add_argument("--repeat", type=int, default=5, help="timed runs per tolerance (best kept)")
    ap.add_argument("--reference", default=os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                                        "results", "fig7_reference.csv"))
    args = ap.parse_args()
    tols = args.tol or [f"1e-{p}:1e-{p + 3}" for p in range(4, 12)]

    import jitcdde
    from importlib.metadata import version

    t0 = time.perf_counter()
    dde = build()
    dde.compile_C(simplify=False)  # expressions are already minimal (and sympy is not needed)
    compile_s = time.perf_counter() - t0

    rr, ra = (float(s) for s in args.ref_tol.split(":"))
    t0 = time.perf_counter()
    tg, Xref, st_ref = simulate(dde, rr, ra)
    ref_s = time.perf_counter() - t0
    y_ref, u_ref = outputs(tg, Xref)
    # Self-check of the reference: one notch looser must agree to well below the timed errors.
    _, Xchk, _ = simulate(dde, rr * 10, ra * 10)
    y_chk, u_chk = outputs(tg, Xchk)
    meta = {"jitcdde": version("jitcdde"), "rtol": rr, "atol": ra}
    write_reference(args.reference, tg, y_ref, u_ref, meta)

    runs = []
    for spec in tols:
        rtol, atol = (float(s) for s in spec.split(":"))
        row = {"rtol": rtol, "atol": atol}
        for sampling in ("dense", "integrate"):
            best = None
            for _ in range(max(1, args.repeat)):
                t0 = time.perf_counter()
                tgi, X, st = simulate(dde, rtol, atol, sampling)
                wall = time.perf_counter() - t0
                best = wall if best is None else min(best, wall)
            yv, u = outputs(tgi, X)
            row[sampling] = {
                "wall_s": best,
                "max_err_y": float(np.max(np.abs(yv - y_ref))),
                "max_err_u": float(np.max(np.abs(u - u_ref))),
            }
        fast = min(("dense", "integrate"), key=lambda k: row[k]["wall_s"])
        row.update({
            "wall_s": row[fast]["wall_s"], "sampling": fast,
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
            "rtol": rr, "atol": ra, "wall_s": ref_s, "steps": st_ref["steps"],
            "file": os.path.relpath(args.reference),
            "self_check_max_diff_y": float(np.max(np.abs(y_chk - y_ref))),
            "self_check_max_diff_u": float(np.max(np.abs(u_chk - u_ref))),
            "y_final": float(y_ref[-1]), "y_peak": float(np.max(y_ref)),
        },
        "runs": runs,
    }
    json.dump(out, sys.stdout, indent=2)
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
