#!/usr/bin/env python3
"""Combine the peers' and our JSON into bench/results/peers.json and print a Markdown table.

Usage: combine.py JITCDDE.json ROOTS.json OURS.json [REGION.json] > table.md

Ratios are peer time / our time at equal error:
  * Fig. 7: for each of our runs (max |y - y_ref|), jitcdde's time at that same error is
    interpolated log-log on its work-precision ladder (extrapolated from the two nearest points
    if our error lies outside the ladder, and flagged).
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
    region = json.load(open(sys.argv[4])) if len(sys.argv) > 4 and os.path.exists(sys.argv[4]) else None

    fig7_rows = []
    for r in ours["fig7"]["runs"]:
        err = r.get("max_err_y")
        row = {"rtol": r["rtol"], "atol": r["atol"], "ours_s": r["wall_s"], "ours_err_y": err,
               "ours_steps": r["steps"], "ours_steps_per_s": r["steps_per_s"], "via": r.get("via")}
        if err:
            tj, extrap = loglog_time_at(err, jit["runs"])
            row.update({"jitcdde_s_at_equal_err": tj, "ratio": tj / r["wall_s"], "extrapolated": extrap})
        fig7_rows.append(row)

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
        "fig7_ratios": fig7_rows, "roots_ratios": roots_rows,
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
    p.append("**Fig. 7 scenario** (t ∈ [0, 100], output grid 0.01; error = max |y − y_ref| against "
             f"jitcdde at rtol {jit['reference']['rtol']:g}, atol {jit['reference']['atol']:g}; "
             f"jitcdde's one-time C compile {jit['compile_s']:.2f} s not included):\n")
    p.append("| rtol / atol | ours: time | steps | steps/s | error y | jitcdde time at equal error | ratio |")
    p.append("|---|---|---|---|---|---|---|")
    for r in fig7_rows:
        ratio = f"{r['ratio']:.0f}×" + (" (extrap.)" if r.get("extrapolated") else "") if r.get("ratio") else "—"
        err = f"{r['ours_err_y']:.1e}" if r["ours_err_y"] else "—"
        p.append(f"| {r['rtol']:g} / {r['atol']:g} | {fmt_t(r['ours_s'])} | {r['ours_steps']} | "
                 f"{r['ours_steps_per_s']:.3g} | {err} | {fmt_t(r.get('jitcdde_s_at_equal_err'))} | {ratio} |")
    p.append("")
    p.append("jitcdde work–precision ladder (same script, same run):\n")
    p.append("| rtol / atol | time | steps | steps/s | error y |")
    p.append("|---|---|---|---|---|")
    for r in jit["runs"]:
        p.append(f"| {r['rtol']:g} / {r['atol']:g} | {fmt_t(r['wall_s'])} | {r['steps']} | "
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
