"""The paper end to end from Python, with matplotlib figures.

Márquez-Martínez et al., "Stabilization of third-order systems with possible complex conjugate
poles and time delay" (docs/ERRATA.md lists what delaystab corrects):

1. the plant of Section 4 (the CSTR's transfer function) and its parameters a, ζ, ω_n;
2. Lemma 1 (first order) and Lemma 2 / Corollary 1 (third order): the delay bound and the
   stabilising gain set, against the exact set over a range of delays;
3. the rightmost characteristic roots of the static loop at k = 600;
4. the predictor–controller of Fig. 2 (F placing −1, −3, −5);
5. Fig. 6: nominal and 12 % delay mismatch step responses;
6. the exact PID stabilising set at kp = 700 and a tuned PI.

Run: ``python examples/python/paper.py OUT_DIR``. Writes OUT_DIR/*.png and OUT_DIR/summary.json
(the numbers quoted below, for the test in python/tests/test_example.py).
"""

from __future__ import annotations

import json
import math
import os
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import delaystab as ds  # noqa: E402

EXAMPLES = Path(__file__).resolve().parents[1]
PAPER = "0.0646/((s-1.1772)*(s^2+10.51*s+29.26))*exp(-0.25*s)"


def lo_hi(iv):
    """An interval as (lo, hi) floats, whatever its JSON shape ([lo, hi] or {"lo", "hi"};
    unbounded ends as null or "inf")."""
    lo, hi = (iv["lo"], iv["hi"]) if isinstance(iv, dict) else (iv[0], iv[1])

    def f(v, inf):
        if v is None or (isinstance(v, str) and v.endswith("inf")):
            return inf
        return float(v)

    return f(lo, -math.inf), f(hi, math.inf)


def plant_section(out: Path, summary: dict) -> ds.Plant:
    p = ds.Plant(PAPER)
    a = max(z.real for z in p.poles())
    stable_pair = [z for z in p.poles() if z.real < 0]
    wn = abs(stable_pair[0])
    zeta = -stable_pair[0].real / wn
    summary["plant"] = {"a": a, "zeta": zeta, "wn": wn, "delay": p.delay}
    print(f"1. plant {p!r}: a = {a:.4f}, ζ = {zeta:.4f}, ω_n = {wn:.4f}, τ = {p.delay}")
    return p


def lemma_section(p: ds.Plant, out: Path, summary: dict) -> None:
    an = ds.analyze(p)
    cond = an.paper_condition
    (k1, k2) = lo_hi(cond["gain_interval"])
    (lo, hi) = lo_hi(an.stabilizing_gains[0])
    summary["lemma2"] = {"tau_bound": cond["tau_bound"], "corollary1": [k1, k2], "exact": [lo, hi]}
    print(f"2. Lemma 2: τ* = {cond['tau_bound']:.4f}; Corollary 1: {k1:.2f} < k < {k2:.2f}; "
          f"exact: {lo:.2f} < k < {hi:.2f}")

    # The exact gain set against the delay, for the paper's plant (Lemma 2) and for the
    # first-order part α/(s − a)·e^(−τs) (Lemma 1, bound 1/a).
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    alpha = 0.0646 / 29.26  # the first-order plant with the same DC gain and unstable pole
    for ax, (name, make, bound) in zip(axes, [
        ("Lemma 2: third order (paper, Section 4)", lambda t: p.with_delay(t), cond["tau_bound"]),
        ("Lemma 1: first order α/(s − a)", lambda t: ds.Plant.first_order(alpha, a_of(p), t),
         1.0 / a_of(p)),
    ]):
        taus = np.linspace(0.0, bound * 1.05, 43)[1:]
        band = []
        for t in taus:
            ivs = ds.stabilizing_gains(make(t)).intervals
            band.append(lo_hi(ivs[0]) if ivs else (np.nan, np.nan))
        band = np.array(band)
        finite_hi = np.where(np.isfinite(band[:, 1]), band[:, 1], np.nan)
        ax.fill_between(taus, band[:, 0], finite_hi, alpha=0.35, label="exact stabilising k")
        ax.axvline(bound, color="k", ls="--", label=f"paper bound τ* = {bound:.4f}")
        ax.set(xlabel="delay τ", ylabel="gain k", title=name, yscale="log")
        ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "lemmas_gain_sets.png", dpi=110)
    plt.close(fig)


def a_of(p: ds.Plant) -> float:
    return max(z.real for z in p.poles())


def roots_section(p: ds.Plant, out: Path, summary: dict) -> None:
    r = ds.rightmost_roots(p, gain=600.0, count=12)
    summary["roots_k600"] = {"spectral_abscissa": r.spectral_abscissa,
                             "max_residual": float(np.max(r.residuals))}
    print(f"3. rightmost roots at k = 600: σ = {r.spectral_abscissa:.4f}, "
          f"max residual {np.max(r.residuals):.1e}")
    fig, ax = plt.subplots(figsize=(5, 4))
    ax.plot(r.roots.real, r.roots.imag, "x", ms=8)
    ax.axvline(0.0, color="k", lw=0.8)
    ax.set(xlabel="Re s", ylabel="Im s", title="Rightmost roots, D(s) + 600·N(s)e^(−0.25s)")
    fig.tight_layout()
    fig.savefig(out / "rightmost_roots.png", dpi=110)
    plt.close(fig)


def design_section(p: ds.Plant, out: Path, summary: dict) -> None:
    d = ds.design(p, 600.0, [-1.0, -3.0, -5.0]).to_dict()
    f = d.get("feedback_gain", d.get("F"))
    summary["design"] = {"F": f, "reference_gain": d["reference_gain"],
                         "predictor_stable": d["predictor_stable"]}
    print(f"4. predictor–controller: F = {np.round(f, 4).tolist()} (controllable form), "
          f"N̄ = {d['reference_gain']:.4f}, nominal scheme stable: {d['predictor_stable']}")


def fig6_section(out: Path, summary: dict) -> None:
    fig, ax = plt.subplots(figsize=(6, 4))
    runs = {}
    for name, label, style in [("fig6_nominal", "τ = τ̂ = 0.25", "-"),
                               ("fig6_delay12", "τ = 0.28 (12 % mismatch)", "--")]:
        run = ds.simulate(EXAMPLES / f"{name}.toml")
        runs[name] = {"stable": run.stable, "y_final": float(run.y[-1]),
                      "y_max": float(np.max(run.y))}
        ax.plot(run.t, run.y, style, label=label)
    ax.plot(run.t, run.r, ":", color="gray", label="reference")
    ax.set(xlabel="t [h]", ylabel="y", title="Fig. 6: predictor–controller, k = 600")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "fig6.png", dpi=110)
    plt.close(fig)
    summary["fig6"] = runs
    print("5. Fig. 6: " + "; ".join(f"{k}: stable {v['stable']}, y(15) = {v['y_final']:.4f}"
                                    for k, v in runs.items()))


def pid_section(p: ds.Plant, out: Path, summary: dict) -> None:
    s = ds.pid_region(p, kp=700.0)
    t = ds.tune(p, "pi", "abscissa")
    summary["pid"] = {"stable_regions": len(s.stable_regions),
                      "kp_range": list(lo_hi(s.kp_range)),
                      "pi": t.controller, "pi_spectral_abscissa": t.spectral_abscissa}
    print(f"6. {s!r}\n   tuned PI: {t!r}")
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(10, 4))
    for r in s.regions:
        poly = np.array(r["boundary"] + r["boundary"][:1])
        if r["stable"]:
            ax.fill(poly[:, 0], poly[:, 1], alpha=0.4, color="tab:green")
        ax.plot(poly[:, 0], poly[:, 1], color="k", lw=0.6)
    ax.set(xlabel="ki", ylabel="kd", title="Exact PID stabilising set, kp = 700")
    bx.plot(t.t, t.y, label="y")
    bx.set(xlabel="t [h]", ylabel="y", title="Tuned PI (minimum spectral abscissa), unit step")
    fig.tight_layout()
    fig.savefig(out / "pid_region.png", dpi=110)
    plt.close(fig)


def main(out_dir: str) -> dict:
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    summary: dict = {}
    p = plant_section(out, summary)
    lemma_section(p, out, summary)
    roots_section(p, out, summary)
    design_section(p, out, summary)
    fig6_section(out, summary)
    pid_section(p, out, summary)
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    print(f"wrote {len(list(out.glob('*.png')))} figures and summary.json to {out}")
    return summary


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.getcwd(), "paper-out"))
