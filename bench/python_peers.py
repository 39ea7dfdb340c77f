#!/usr/bin/env python3
"""delaystab from Python, side by side in one process with its peers (issue 11, item 6).

  1. `delaystab.rightmost_roots` on the paper's loop (k = 600, tau = 0.25, 6 roots) against the
     same library call timed in a Rust loop in the same process and build
     (`delaystab._native._time_rightmost_roots`, no Python in the loop; or a number passed in
     with --rust-roots-us, e.g. from `cargo run --release --example peer_timing -- --skip-fig7`)
     — the binding overhead;
  2. against qpmr (tight region + Newton polish) and a numpy Chebyshev collocation + Newton at
     equal accuracy (relative residual <= 1e-12; the functions of roots_peers.py);
  3. `analyze_many` of 10^4 plants (the paper's class, seeded random parameters) against a
     Python loop of single `analyze` calls.

Run in a virtual environment with the package (`pip install ./python`) and qpmr (bench/requirements.txt):
`python bench/python_peers.py`. Prints JSON; also records the machine load (os.getloadavg) at
the start and the end.
"""

import argparse
import json
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
import roots_peers as rp  # noqa: E402

import delaystab as ds  # noqa: E402

PAPER = "0.0646/((s-1.1772)*(s^2+10.51*s+29.26))*exp(-0.25*s)"


def best_of(fn, repeat, inner):
    fn()
    best = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(inner):
            r = fn()
        dt = (time.perf_counter() - t0) / inner
        best = dt if best is None else min(best, dt)
    return best, r


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--inner", type=int, default=50)
    ap.add_argument("--plants", type=int, default=10_000)
    ap.add_argument("--rust-roots-us", type=float, default=None)
    ap.add_argument(
        "--roots-only", action="store_true", help="only part 1, the binding overhead"
    )
    args = ap.parse_args()

    load_start = os.getloadavg()
    p = ds.Plant(PAPER)
    # Python and Rust rounds interleaved (best of each), so a load change hits both sides.
    # Besides wall time, the thread's CPU time (time.thread_time) of each round: the Rust loop
    # runs in this same thread with the GIL released, so both sides are measured alike, and
    # CPU time does not count the time the thread waits for a core on a loaded machine.
    t_ds, rust_best, cpu_py, cpu_rust = None, None, None, None
    for _ in range(args.repeat):
        c0 = time.thread_time()
        t, r = best_of(lambda: ds.rightmost_roots(p, 600.0, 6), 1, args.inner)
        c1 = time.thread_time()
        tr = ds._native._time_rightmost_roots(p, 600.0, 6, 1, args.inner)
        c2 = time.thread_time()
        # best_of runs inner + 1 calls (one warm-up); _time_rightmost_roots likewise.
        cp, cr = (c1 - c0) / (args.inner + 1), (c2 - c1) / (args.inner + 1)
        t_ds = t if t_ds is None else min(t_ds, t)
        rust_best = tr if rust_best is None else min(rust_best, tr)
        cpu_py = cp if cpu_py is None else min(cpu_py, cp)
        cpu_rust = cr if cpu_rust is None else min(cpu_rust, cr)
    ours = np.array(r.roots)
    ref = rp.pick_rightmost(ours)
    res = rp.residual(ours)

    rust_us = args.rust_roots_us
    rust_source = "--rust-roots-us"
    if rust_us is None:
        rust_us = rust_best * 1e6
        rust_source = "in-process Rust loop (_native._time_rightmost_roots)"
    roots_part = {
        "python_us": t_ds * 1e6,
        "rust_us": rust_us,
        "rust_source": rust_source,
        "binding_overhead_us": t_ds * 1e6 - rust_us,
        "python_thread_cpu_us": cpu_py * 1e6,
        "rust_thread_cpu_us": cpu_rust * 1e6,
        "binding_overhead_thread_cpu_us": (cpu_py - cpu_rust) * 1e6,
        "max_residual": float(np.max(res)),
    }
    if args.roots_only:
        out = {"load_average_start_end": [load_start, os.getloadavg()]}
        json.dump({**out, "rightmost_roots": roots_part}, sys.stdout, indent=2)
        sys.stdout.write("\n")
        return

    A0, A1 = rp.state_space()
    cheb_n = None
    for n in (6, 8, 10, 12, 14, 16, 20, 24, 32):
        rr = rp.cheb_roots(n, A0, A1)
        if len(rr) == rp.COUNT and np.allclose(rr, ref, atol=1e-9, rtol=0):
            cheb_n = n
            break
    t_cheb, _ = best_of(lambda: rp.cheb_roots(cheb_n, A0, A1), args.repeat, max(1, args.inner // 5))
    tight = (
        float(np.min(ref.real)) - 1.0,
        float(np.max(ref.real)) + 1.0,
        0.0,
        float(np.max(ref.imag)) + 1.0,
    )
    try:
        t_qpmr, rq = best_of(lambda: rp.qpmr_roots(tight), args.repeat, max(1, args.inner // 10))
        qpmr_ok = bool(len(rq) == len(ref) and np.allclose(rq, ref, atol=1e-9, rtol=0))
    except Exception as exc:  # report, do not hide
        t_qpmr, qpmr_ok = None, f"{type(exc).__name__}: {exc}"

    rng = np.random.default_rng(1)
    plants = [
        ds.Plant.third_order(
            0.0646 * rng.uniform(0.8, 1.2),
            1.1772 * rng.uniform(0.8, 1.2),
            rng.uniform(0.2, 1.5),
            5.4 * rng.uniform(0.8, 1.2),
            0.25 * rng.uniform(0.5, 1.5),
        )
        for _ in range(args.plants)
    ]
    t0, c0 = time.perf_counter(), time.process_time()
    many = ds.analyze_many(plants, errors="return")
    t_many, c_many = time.perf_counter() - t0, time.process_time() - c0
    t0, c0 = time.perf_counter(), time.process_time()
    single = []
    for q in plants:
        try:
            single.append(ds.analyze(q))
        except Exception as exc:  # noqa: BLE001 - the same failures as analyze_many
            single.append(exc)
    t_loop, c_loop = time.perf_counter() - t0, time.process_time() - c0
    same = all(
        (isinstance(a, ds.Analysis) and isinstance(b, ds.Analysis) and a.to_dict() == b.to_dict())
        or (isinstance(a, Exception) and isinstance(b, Exception) and str(a) == str(b))
        for a, b in zip(many, single)
    )

    out = {
        "load_average_start_end": [load_start, os.getloadavg()],
        "rightmost_roots": roots_part,
        "numpy_chebyshev": {"nodes": cheb_n, "us": t_cheb * 1e6, "ratio": t_cheb / t_ds},
        "qpmr_tight_region": {
            "us": None if t_qpmr is None else t_qpmr * 1e6,
            "same_roots": qpmr_ok,
            "ratio": None if t_qpmr is None else t_qpmr / t_ds,
        },
        "analyze_many": {
            "plants": args.plants,
            "batch_s": t_many,
            "python_loop_s": t_loop,
            "batch_cpu_s": c_many,
            "python_loop_cpu_s": c_loop,
            "ratio": t_loop / t_many,
            "identical_results": same,
            "threads": os.cpu_count(),
        },
    }
    json.dump(out, sys.stdout, indent=2)
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
