"""The worked example examples/python/paper.py runs end to end, writes its figures, and its
numbers agree with the paper (Márquez-Martínez et al.) where the paper prints them, with the
corrections of docs/ERRATA.md."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "examples" / "python" / "paper.py"
FIGURES = ["lemmas_gain_sets.png", "rightmost_roots.png", "fig6.png", "pid_region.png"]


@pytest.fixture(scope="module")
def summary(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper")
    env = dict(os.environ, MPLBACKEND="Agg")
    run = subprocess.run(
        [sys.executable, str(SCRIPT), str(out)], capture_output=True, text=True, env=env
    )
    assert run.returncode == 0, run.stderr
    for name in FIGURES:
        f = out / name
        assert f.exists() and f.stat().st_size > 5000, name
        assert f.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", name
    return json.loads((out / "summary.json").read_text())


def test_plant_parameters(summary):
    """Source: paper, Section 4 — a = 1.1772, ζ = 0.97, ω_n = 5.4 (printed rounded)."""
    p = summary["plant"]
    assert abs(p["a"] - 1.1772) < 1e-10
    assert abs(p["zeta"] - 0.97) < 5e-3 and abs(p["wn"] - 5.4) < 5e-2
    assert p["delay"] == 0.25


def test_lemma2_bound_and_corollary1_interval(summary):
    """Source: paper, Section 4 — τ* = 0.49 and 531.915 < k < 925.926, with ERRATA 2: the
    printed values are the reciprocals of |G| at the real-axis crossings rounded to three
    digits, so they agree with the exact 533.20 / 926.70 to 0.25 %; the exact D-subdivision set
    equals Corollary 1's interval."""
    l2 = summary["lemma2"]
    assert abs(l2["tau_bound"] - 0.49) < 5e-4
    k1, k2 = l2["corollary1"]
    assert abs(k1 - 531.915) / 531.915 < 2.5e-3 and abs(k2 - 925.926) / 925.926 < 1e-3
    lo, hi = l2["exact"]
    assert abs(lo - k1) < 1e-6 * k1 and abs(hi - k2) < 1e-6 * k2


def test_design_and_fig6(summary):
    """Source: paper, Fig. 6 — the predictor–controller with k = 600 and F placing −1, −3, −5
    is stable nominally and with 12 % error in the delay, and tracks the unit step; closed form:
    the delay does not change the DC gain (e^(−τ·0) = 1), so with N̄ scaled for unit DC gain
    y → 1 in both cases (at t = 15 the mismatched loop is still ringing, hence 5 %)."""
    assert summary["design"]["predictor_stable"] is True
    assert summary["roots_k600"]["spectral_abscissa"] < 0
    nominal, mismatch = summary["fig6"]["fig6_nominal"], summary["fig6"]["fig6_delay12"]
    assert nominal["stable"] is True and mismatch["stable"] is True
    assert abs(nominal["y_final"] - 1.0) < 0.01, nominal
    assert abs(mismatch["y_final"] - 1.0) < 0.05, mismatch
    assert mismatch["y_max"] > nominal["y_max"]  # the dashed line of Fig. 6 overshoots more


def test_pid_section(summary):
    """Source: the example's own PID set is stabilizable at kp = 700 (which lies inside its
    kp range) and the tuned PI is stable — the independent checks of both are in test_pid.py."""
    pid = summary["pid"]
    lo, hi = pid["kp_range"]
    assert pid["stable_regions"] >= 1 and lo < 700.0 < hi
    assert pid["pi_spectral_abscissa"] < 0
