"""Python against the command line on seeded random plants (the differential campaign's
"CLI against Python" check): the same plant, typed as the same expression, must give the same
JSON from ``to_dict()`` as from ``--json``, or the same refusal. The Rust harness
(tests/differential) checks the answers themselves against independent oracles; this checks
that the two front ends do not disagree about them."""

import json
import os
import subprocess

import numpy as np
import pytest

import delaystab as ds

SEED = 20240917
CASES = int(os.environ.get("DELAYSTAB_VERIFY_PY_CASES", "40"))


def _plant_expr(rng):
    """A random plant α·Π(zeros)/Π(poles)·e^(−τs) as the CLI parses it, and its gain scale."""
    n = int(rng.integers(1, 6))
    factors, deg, rho = [], 0, 0.1
    while deg < n:
        if n - deg >= 2 and rng.random() < 0.4:
            zeta = float(np.round(rng.choice([rng.uniform(-0.5, -0.02), rng.uniform(0.001, 0.1),
                                              rng.uniform(0.1, 0.95)]), 4))
            wn = float(np.round(10 ** rng.uniform(-0.5, 0.7), 4))
            b, c = 2 * zeta * wn, wn * wn
            factors.append(f"(s^2{'+' if b >= 0 else '-'}{abs(b):.6g}*s+{c:.6g})")
            deg, rho = deg + 2, max(rho, wn)
        else:
            p = float(np.round(10 ** rng.uniform(-1, 0.6), 4)) * (1 if rng.random() < 0.5 else -1)
            factors.append(f"(s{'-' if p > 0 else '+'}{abs(p):.6g})")
            deg, rho = deg + 1, max(rho, abs(p))
    m = int(rng.integers(0, n)) if rng.random() < 0.5 else 0
    zeros = [f"(s+{float(np.round(10 ** rng.uniform(-1, 0.6), 4)):.6g})" for _ in range(m)]
    alpha = float(np.round(10 ** rng.uniform(-1.5, 1.5), 4)) * (1 if rng.random() < 0.85 else -1)
    tau = float(np.round(10 ** rng.uniform(-3, 0.5) / rho, 4))
    num = "*".join([f"{alpha:.6g}"] + zeros)
    return f"{num}/({'*'.join(factors)})*exp(-{tau:.6g}*s)", rho ** (n - m) / abs(alpha)


def _cli(*args):
    exe = os.environ.get("DELAYSTAB_BIN")
    if not exe or not os.path.exists(exe):
        pytest.skip("DELAYSTAB_BIN not set (scripts/test sets it)")
    out = subprocess.run([exe, *args], capture_output=True, text=True)
    if out.returncode != 0:
        return ("refused", out.returncode)
    return json.loads(out.stdout)


def _py(f, *a):
    try:
        return f(*a).to_dict()
    except (ds.InputError, ds.NumericalError) as e:
        return ("refused", type(e).__name__)


def _same(py, cli):
    if isinstance(cli, tuple) or isinstance(py, tuple):
        # Both refuse (exit 2 ↔ InputError, exit 1 ↔ NumericalError), or neither does.
        assert isinstance(cli, tuple) and isinstance(py, tuple), (py, cli)
        assert (cli[1] == 2) == (py[1] == "InputError"), (py, cli)
        return
    assert py == cli


CASES_LIST = [_plant_expr(np.random.default_rng([SEED, i])) for i in range(CASES)]


@pytest.mark.parametrize("expr,scale", CASES_LIST, ids=[f"case{i}" for i in range(CASES)])
def test_python_and_cli_agree(expr, scale):
    p = ds.Plant(expr)
    a = _py(ds.analyze, p)
    _same(a, _cli("analyze", expr, "--json"))
    # A gain inside the set when there is one, else one on the plant's scale.
    k = scale
    if not isinstance(a, tuple):
        ivs = a["gain_set"]["intervals"] if "gain_set" in a else a.get("stabilizing_gains", [])
        if ivs:
            lo, hi = float(ivs[0]["lo"]), float(ivs[0]["hi"])
            k = 0.5 * (lo + hi) if np.isfinite(lo) and np.isfinite(hi) else (lo if np.isfinite(lo) else hi) + scale
    k = float(f"{k:.6g}")
    _same(_py(ds.margins, p, k), _cli("margins", expr, "--gain", repr(k), "--json"))
    _same(
        _py(ds.rightmost_roots, p, k),
        _cli("roots", expr, "--gain", repr(k), "--count", "6", "--json"),
    )
