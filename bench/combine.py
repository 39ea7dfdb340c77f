#!/usr/bin/env python3
"""Combine the peers' and our JSON into bench/results/peers.json and print a Markdown table.

Usage: combine.py JITCDDE.json ROOTS.json OURS.json PROCESS.json [REGION.json] > table.md

Ratios are peer time / our time at equal error:
  * Fig. 7 (delay mismatch): for each of our runs (max |y - y_ref| against the method-of-steps
    reference), jitcdde's time at that same error is interpolated log-log on its
    work-precision ladder (extrapolated from the two nearest points if our error lies outside
    the ladder, and flagged). Ours is timed twice: the whole `delaystab simulate` process
    (PROCESS.json, hyperfine) and the integration alone (OURS.json, library call). Also at the
    issue's target errors 1e-8 and 1e-10, both sides interpolated log-log.
  * Rightmost roots: every side reaches the same accuracy (relative residual <= 1e-12 on the
    same 6 roots), so the ratio is the plain time ratio.
"""

import json
import math
import os
import sys


def loglog_time_at(err, ladder):
    """Time of the peer at error `err`, log-log interpolation on (err, time) points."""
    pts = sorted((r["max_err_y"], r["wall_s"]) for r in ladder if r.get("max_err_y"))
    pts = [(math.log(e), math.log(t)) for e, t in pts if e > 0]
    le = math.log(err)
    inside = pts[0][0] <= le <= pts[-1][0]
    # nearest segment (or end segment for extrapolation)
    best = None
    for (e0, t0), (e1, t1) in zip(pts, pts[1:]):
        if e0 <= le <= e1 and e1 > e0:
            best = (e0, t0, e1, t1)
            break
    if best is None:
        best = (*pts[0], *pts[1]) if le < pts[0][0] else (*pts[-2], *pts[-1])
    e0, t0, e1, t1 = best
    lt = t0 + (t1 - t0) * (le - e0) / (e1 - e0) if e1 != e0 else t0
    return math.exp(lt), not inside


def loglog_at(err, pts):
    """Value at error `err` by log-log interpolation on (error, value) pairs."""
    return loglog_time_at(err, [{"max_err_y": e, "wall_s": v} for e, v in pts])


def fmt_t(s):
    if s is None:
        return "—"
    if s < 1e-3:
        return f"{s * 1e6:.0f} µs"
    if s < 1:
        return f"{s * 1e3:.2f} ms"
    return f"{s:.2f} s"


def main():
    jit = json.load(open(sys.argv[1]))
    roots = json.load(open(sys.argv[2]))
    ours = json.load(open(sys.argv[3]))
    proc = json.load(open(sys.argv[4]))
    region = json.load(open(sys.argv[5])) if len(sys.argv) > 5 and os.path.exists(sys.argv[5]) else None

    fig7_rows = []
    by_tol = {(r["rtol"], r["atol"]): r for r in ours["fig7"]["runs"]}
    for p in proc["runs"]:
        r = by_tol.get((p["rtol"], p["atol"]), {})
        err = p["max_err_y"]
        tj, extrap = loglog_time_at(err, jit["runs"])
        tjc, _ = loglog_at(err, [(x["max_err_y"], x["cpu_s"]) for x in jit["runs"]])
        row = {"jitcdde_cpu_s_at_equal_err": tjc,
               "ratio_process_cpu": tjc / p["process_csv"]["cpu_mean_s"],
               "ratio_process_json_cpu": tjc / p["process_json"]["cpu_mean_s"],
               "process_json_cpu_s": p["process_json"]["cpu_mean_s"],"rtol": p["rtol"], "atol": p["atol"], "ours_err_y": err, "ours_steps": p["steps"],
               "process_csv_s": p["process_csv"]["min_s"], "process_json_s": p["process_json"]["min_s"],
               "process_csv_cpu_s": p["process_csv"]["cpu_mean_s"],
               "integration_s": r.get("wall_s"), "direct_s": r.get("direct_wall_s"),
               "jitcdde_s_at_equal_err": tj, "extrapolated": extrap,
               "ratio_process": tj / p["process_csv"]["min_s"],
               "ratio_process_json": tj / p["process_json"]["min_s"],
               "ratio_integration": tj / r["wall_s"] if r.get("wall_s") else None}
        fig7_rows.append(row)
    targets = []
    for e in (1e-8, 1e-10):
        tj, _ = loglog_time_at(e, jit["runs"])
        pts = lambda key: [(x["ours_err_y"], x[key]) for x in fig7_rows if x.get(key)]
        t_csv, _ = loglog_at(e, pts("process_csv_s"))
        t_json, _ = loglog_at(e, pts("process_json_s"))
        t_int, _ = loglog_at(e, pts("integration_s"))
        tjc, _ = loglog_at(e, [(x["max_err_y"], x["cpu_s"]) for x in jit["runs"]])
        c_csv, _ = loglog_at(e, pts("process_csv_cpu_s"))
        c_json, _ = loglog_at(e, pts("process_json_cpu_s"))
        targets.append({"error": e, "jitcdde_s": tj, "process_csv_s": t_csv, "process_json_s": t_json,
                        "integration_s": t_int, "ratio_process": tj / t_csv,
                        "ratio_process_json": tj / t_json, "ratio_integration": tj / t_int,
                        "jitcdde_cpu_s": tjc, "process_csv_cpu_s": c_csv, "process_json_cpu_s": c_json,
                        "ratio_process_cpu": tjc / c_csv, "ratio_process_json_cpu": tjc / c_json})

    rt = ours["roots"]
    cheb = roots.get("numpy_chebyshev") or {}
    qp = roots.get("qpmr", {})
    roots_rows = []
    for name, peer in (("qpmr, tight region (+ Newton polish)", qp.get("tight_region", {})),
                       ("qpmr, its heuristic region (+ Newton polish)", qp.get("heuristic_region", {})),
                       (f"numpy Chebyshev collocation N={cheb.get('nodes')} (+ Newton)", cheb)):
        t = peer.get("time_s")
        roots_rows.append({"peer": name, "peer_s": t, "ok": peer.get("matches_reference"),
                           "peer_max_residual": peer.get("max_residual"),
                           "ratio": (t / rt["time_s"]) if t else None})
    ours_match = None
    if rt.get("roots") and roots.get("reference_roots"):
        ref = [complex(*z) for z in roots["reference_roots"]]
        got = [complex(*z) for z in rt["roots"]]
        if len(got) == len(ref):
            ours_match = max(abs(a - b) for a, b in zip(got, ref))

    combined = {
        "jitcdde": jit, "roots_peers": roots, "ours": ours, "region": region,
        "process": proc, "fig7_ratios": fig7_rows, "fig7_targets": targets, "roots_ratios": roots_rows,
        "ours_roots_max_dist_to_reference": ours_match,
    }
    out_dir = os.path.dirname(os.path.abspath(sys.argv[1]))
    with open(os.path.join(out_dir, "peers.json"), "w") as fh:
        json.dump(combined, fh, indent=2)

    v = roots["versions"]
    p = []
    p.append(f"Peers: jitcdde {jit['version']}, qpmr {v['qpmr']}, numpy {v['numpy']}, "
             f"Python {v['python']}; ours: delaystab {ours['version']} (release). "
             f"Machine: {os.cpu_count()} cores.\n")
    ref = jit["reference"]
    p.append("**Fig. 7 with the 12 % delay mismatch** (`bench/fig7_mismatch.toml`: τ = 0.28, τ̂ = 0.25, "
             "outer PID 108/0.3/0.8, d = −2 at 50 and again at 100; t ∈ [0, 150], 15 001 rows; error = "
             "max |y − y_ref| against the method-of-steps reference `fig7_reference.py`; jitcdde's own "
             f"rtol {ref['own_tightest']['rtol']:g} run is {ref['own_tightest']['max_err_y']:.1e} from it; "
             f"jitcdde's one-time C compile {jit['compile_s']:.2f} s not included). Ours: the whole "
             "`delaystab simulate F --csv OUT` process (hyperfine min; in brackets `--json`, no table "
             "printed), and the integration alone (`closed_loop::simulate`, best of repeated calls; in "
             "brackets a lean hand-written `DdeSystem` of the same loop):\n")
    p.append("| rtol / atol | steps | error y | ours: process (--json) | ours: integration (lean) | "
             "jitcdde at equal error | ratio process (--json) | ratio integration |")
    p.append("|---|---|---|---|---|---|---|---|")
    for r in fig7_rows:
        x = " (extrap.)" if r.get("extrapolated") else ""
        ri = f"{r['ratio_integration']:.0f}×" if r.get("ratio_integration") else "—"
        p.append(f"| {r['rtol']:g} / {r['atol']:g} | {r['ours_steps']} | {r['ours_err_y']:.1e} | "
                 f"{fmt_t(r['process_csv_s'])} ({fmt_t(r['process_json_s'])}) | "
                 f"{fmt_t(r['integration_s'])} ({fmt_t(r['direct_s'])}) | "
                 f"{fmt_t(r['jitcdde_s_at_equal_err'])}{x} | {r['ratio_process']:.1f}× "
                 f"({r['ratio_process_json']:.1f}×) | {ri} |")
    p.append("")
    p.append("At the issue's target errors (both sides interpolated log-log on their ladders; wall "
             "time = best of, CPU = user + system, hyperfine mean / jitcdde best of 5):\n")
    p.append("| error y | clock | jitcdde | ours: process --csv | ratio | process --json | ratio | integration | ratio |")
    p.append("|---|---|---|---|---|---|---|---|---|")
    for t in targets:
        p.append(f"| {t['error']:g} | wall | {fmt_t(t['jitcdde_s'])} | {fmt_t(t['process_csv_s'])} | "
                 f"{t['ratio_process']:.1f}× | {fmt_t(t['process_json_s'])} | {t['ratio_process_json']:.1f}× | "
                 f"{fmt_t(t['integration_s'])} | {t['ratio_integration']:.1f}× |")
        p.append(f"| {t['error']:g} | CPU | {fmt_t(t['jitcdde_cpu_s'])} | {fmt_t(t['process_csv_cpu_s'])} | "
                 f"{t['ratio_process_cpu']:.1f}× | {fmt_t(t['process_json_cpu_s'])} | "
                 f"{t['ratio_process_json_cpu']:.1f}× | — | — |")
    p.append("")
    p.append("jitcdde work–precision ladder (same script, same run):\n")
    p.append("| rtol / atol | wall (best of 5) | CPU | sampling | steps | steps/s | error y |")
    p.append("|---|---|---|---|---|---|---|")
    for r in jit["runs"]:
        p.append(f"| {r['rtol']:g} / {r['atol']:g} | {fmt_t(r['wall_s'])} | {fmt_t(r['cpu_s'])} | "
                 f"{r['sampling']} | {r['steps']} | "
                 f"{r['steps_per_s']:.3g} | {r['max_err_y']:.1e} |")
    p.append("")
    p.append(f"**Rightmost roots** of D(s) + k N(s) e^(−τs), k = 600, τ = 0.25, the 6 rightmost roots "
             f"to relative residual ≤ 1e-12. Ours: {fmt_t(rt['time_s'])} (N = {rt['nodes']}, max residual "
             f"{rt['max_residual']:.1e}" + (f", max distance to the peers' reference {ours_match:.1e}" if ours_match is not None else "") + "):\n")
    p.append("| peer | peer time | peer max residual | same roots | ratio (peer / ours) |")
    p.append("|---|---|---|---|---|")
    for r in roots_rows:
        res = f"{r['peer_max_residual']:.1e}" if r["peer_max_residual"] is not None else "—"
        ratio = f"{r['ratio']:.0f}×" if r["ratio"] else "—"
        p.append(f"| {r['peer']} | {fmt_t(r['peer_s'])} | {res} | {r['ok']} | {ratio} |")
    p.append("")
    if region:
        p.append(f"**Region sweep**: {region['points']} plants in {region['wall_s']:.2f} s = "
                 f"{region['points'] / region['wall_s']:.0f} plants/s, "
                 f"{region['points'] / region['wall_s'] / region['cores']:.0f} plants/s/core "
                 f"(`{region['command']}`).")
    else:
        p.append("**Region sweep**: not timed (`delaystab region` does not exist yet).")
    print("\n".join(p))


if __name__ == "__main__":
    main()
