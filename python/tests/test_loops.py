"""Closed loops from Python: simulation against scipy's solve_ivp by the method of steps,
robustness against the closed-form delay margin, sweeps against the nominal spectrum, the
region against a second method (the exact gain set on both sides of the limit)."""

import json
import math
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import delaystab as ds

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"


def method_of_steps(k, tau, t_end, grid):
    """x' = x + u, y(t) = x(t − τ), u = 1 − k·y(t): the loop 1/(s − 1)e^(−τs) under u = r − k·y
    with r = 1 from t = 0 and zero history, integrated interval by interval with scipy DOP853
    (each interval reads the previous one's dense output). Written here, independently."""
    pieces = []  # (t0, t1, dense solution)

    def x_at(t):
        if t <= 0.0:
            return 0.0
        j = min(int(t / tau), len(pieces) - 1)  # piece j covers [jτ, (j + 1)τ]
        t0, t1, sol = pieces[j]
        assert t0 - 1e-9 <= t <= t1 + 1e-9, (t, t0, t1)
        return float(sol(t)[0])

    n = int(math.ceil(t_end / tau - 1e-12))
    x0 = 0.0
    for j in range(n):
        t0, t1 = j * tau, min((j + 1) * tau, t_end)
        sol = solve_ivp(
            lambda t, x: [x[0] + 1.0 - k * x_at(t - tau)],
            (t0, t1),
            [x0],
            method="DOP853",
            rtol=1e-12,
            atol=1e-14,
            dense_output=True,
        ).sol
        pieces.append((t0, t1, sol))
        x0 = float(sol(t1)[0])
    return np.array([x_at(t - tau) for t in grid])


def test_simulation_matches_scipy_method_of_steps():
    """Source: second algorithm (scipy DOP853, method of steps, above)."""
    k, tau = 2.0, 0.3
    lp = ds.Loop.static(ds.Plant(f"1/(s-1)*exp(-{tau}*s)"), k).with_step(0.0, 1.0)
    run = ds.simulate(lp.with_horizon(6.0, 0.05))
    ref = method_of_steps(k, tau, 6.0, run.t)
    assert np.max(np.abs(run.y - ref)) < 1e-7
    assert run.t[0] == 0.0 and abs(run.t[-1] - 6.0) < 1e-12
    assert np.all(np.isnan(run.y_hat))  # no predictor
    df = run.to_pandas()
    assert list(df.columns) == ["r", "y", "u", "d", "y_hat", "e_y"] and len(df) == len(run.t)


def test_delay_margin_of_a_static_loop_is_the_closed_form():
    """Source: closed form for 1/(s − 1) under u = −k·y: the loop loses stability at
    τ = arccos(1/k)/√(k² − 1), ω = √(k² − 1)."""
    k = 2.0
    r = ds.robust(ds.Loop.static(ds.Plant("1/(s-1)"), k).with_horizon(1.0), points=101)
    hi = r.stable_sets["delay"]["intervals"][0]["hi"]
    assert abs(hi - math.acos(1 / k) / math.sqrt(k * k - 1)) < 1e-10


def test_zero_spread_sweep_is_the_nominal_spectrum():
    """Source: second method — `rightmost_roots` of the nominal static loop."""
    p = ds.Plant("2/((s-1)*(s+3))*exp(-0.1*s)")
    lp = ds.Loop.static(p, 3.0).with_horizon(5.0)
    s = ds.sweep(lp, samples=6, spread=0.0, seed=3, simulate=False)
    sigma = ds.rightmost_roots(p, 3.0, count=1).spectral_abscissa
    assert s.fraction_stable == 1.0
    assert abs(s.nominal_spectral_abscissa - sigma) < 1e-9
    again = ds.sweep(lp, samples=6, spread=0.1, seed=3, simulate=False, threads=1)
    assert again == ds.sweep(lp, samples=6, spread=0.1, seed=3, simulate=False, threads=2)


def test_region_limit_agrees_with_the_exact_gain_set():
    """Source: second method — the D-subdivision gain set of the plant just inside and just
    outside the region's limit a·τ = θ."""
    g = ds.region((0.3, 0.3, 1), (3.0, 3.0, 1))
    theta = g.points[0]["theta_exact"]
    a, zeta, wn = 1.0, 0.3, 3.0
    inside = ds.analyze(ds.Plant.third_order(1.0, a, zeta, wn * a, 0.98 * theta / a))
    outside = ds.analyze(ds.Plant.third_order(1.0, a, zeta, wn * a, 1.02 * theta / a))
    assert inside.stabilizable and not outside.stabilizable


def test_scenario_forms_agree_and_errors_are_typed():
    path = EXAMPLES / "fig6_delay12.toml"
    a = ds.simulate(str(path))
    b = ds.simulate(path.read_text())
    c = ds.simulate(ds.Loop.from_file(str(path)))
    assert np.array_equal(a.y, b.y) and np.array_equal(a.y, c.y)
    with pytest.raises(ds.InputError) as e:
        ds.Loop.from_toml('[plant]\ntransfer = "1/(s-1)"\ndelay = -1\n')
    assert isinstance(e.value, ValueError) and e.value.name
    with pytest.raises(ds.InputError):
        ds.Loop.predictor(ds.Plant("1/(s-1)"), 2.0, [-1.0], reference_gain="half")
    with pytest.raises(ds.InputError):
        ds.simulate(42)


def test_simulate_to_dict_equals_the_cli_json():
    exe = os.environ.get("DELAYSTAB_BIN")
    if not exe or not os.path.exists(exe):
        pytest.skip("DELAYSTAB_BIN not set (scripts/test sets it)")
    path = str(EXAMPLES / "fig6_delay12.toml")
    cli = json.loads(
        subprocess.run([exe, "simulate", path, "--json"], capture_output=True, text=True,
                       check=True).stdout
    )
    assert ds.simulate(path).to_dict() == cli


def test_reproduce_writes_the_report(tmp_path):
    s = ds.reproduce(tmp_path / "out")
    assert (tmp_path / "out" / "index.html").exists()
    assert (tmp_path / "out" / "summary.json").exists()
    assert s.to_dict() == json.loads((tmp_path / "out" / "summary.json").read_text())


PID_FILTERED = """
[plant]
transfer = "(s+0.5)/((s-1)*(s+2)*(s+3))"
delay = 0.3
[controller]
type = "pid"
[controller.pid]
kp = 12.0
ki = 7.0
kd = 1.0
filter = 10.0
[[input]]
kind = "reference"
at = 0.0
value = 1.0
[simulation]
t_end = 40.0
"""


def test_sweep_counts_every_sample_stable_unstable_or_undecided():
    """Accounting invariant: stable + unstable + undecided = samples, fractions over all
    samples, and every undecided sample counted under a reason."""
    s = ds.sweep(PID_FILTERED, samples=24, spread=0.16, seed=1, simulate=False)
    n = s.samples
    assert s.stable + s.unstable + s.undecided == n
    assert s.fraction_stable == s.stable / n
    assert s.fraction_undecided == s.undecided / n
    assert sum(r["count"] for r in s.undecided_reasons) == s.undecided
    for r in s.undecided_reasons:
        assert r["reason"] and r["indices"] and all(0 <= i < n for i in r["indices"])


def test_settling_against_the_exact_equilibrium():
    """Integral action: the equilibrium is exactly the reference. Settled iff y is in the 2 %
    band around it from the last entry to t_end; the settling time agrees with a sample-level
    recount (last sample outside the band, to one output step); on a horizon ending before
    that entry nothing is earned (null)."""
    run = ds.simulate(PID_FILTERED)
    ev = run.events[0]
    assert ev["final_value_basis"] == "equilibrium"
    assert abs(ev["final_value"] - 1.0) < 1e-12
    out = np.nonzero(np.abs(run.y - 1.0) > 0.02)[0][-1]
    dt = run.t[1] - run.t[0]
    assert run.t[out] <= run.settling_time <= run.t[out] + dt + 1e-12
    short = ds.simulate(PID_FILTERED.replace("t_end = 40.0", "t_end = 10.0"))
    assert short.settled is False
    assert short.settling_time is None and short.steady_state_error is None


def test_region_far_off_the_table_and_its_accounting():
    """Source: closed form — for 2ζw > 1 the exact set is [0, 1 − 2ζ/w) (Routh at θ = 0 and
    Lemma 2's interlacing bound); w = 10⁵ with ζ = 10⁻⁴ failed with a NumericalError before."""
    g = ds.region((1e-4, 1e-4, 1), (1e5, 1e5, 1))
    assert g.undecided_count == 0 and g.summary["undecided"] == 0
    assert abs(g.points[0]["theta_exact"] - (1.0 - 2e-4 / 1e5)) < 1e-12
    with pytest.raises(ds.InputError, match="MAX_THETA_BOUNDARIES"):
        ds.region((0.0, 0.0, 1), (1e6, 1e6, 1))
