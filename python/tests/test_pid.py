"""`pid_region` and `tune` from Python, against independent computations: the Chebyshev
collocation of test_core (written with numpy, independently of delaystab) on the PID loop's
characteristic quasi-polynomial, an Ms evaluated here with numpy on a frequency grid, closed-form
final values, and the command line's JSON for the same call."""

import json
import os
import subprocess

import numpy as np
import pytest

import delaystab as ds
from test_core import collocation_roots

PAPER = "0.0646/((s-1.1772)*(s^2+10.51*s+29.26))*exp(-0.25*s)"


def lo_hi(iv):
    """An interval as (lo, hi), from [lo, hi] or {"lo", "hi"} (docs/json.md)."""
    return (iv["lo"], iv["hi"]) if isinstance(iv, dict) else (iv[0], iv[1])


def pid_roots(plant, kp, ki, kd):
    """Rightmost roots of s·D(s) + (kd·s² + kp·s + ki)·N(s)·e^(−τs): the unfiltered PID alone
    on N/D·e^(−τs) (retarded for relative degree ≥ 2, or kd = 0)."""
    num = np.polymul([kd, kp, ki], plant.num)
    num = np.trim_zeros(num, "f")
    den = np.polymul(plant.den, [1.0, 0.0])
    return collocation_roots(num, den, 1.0, plant.delay, n=48)


def rhp_count(roots):
    return int(np.sum(roots.real > 1e-9))


def gains_at(s, x, y):
    """(kp, ki, kd) of the plane point (x, y)."""
    (name, v), = s.fixed.items()
    if s.plane == ["ki", "kd"]:
        return v, x, y
    return x, y, v


def check_regions(plant, s):
    """Every region's RHP count equals the collocation's at its sample; every stable region is
    stable by collocation at points between its sample and its vertices."""
    assert s.regions, "no regions"
    for r in s.regions:
        kp, ki, kd = gains_at(s, *r["sample"])
        roots = pid_roots(plant, kp, ki, kd)
        assert rhp_count(roots) == r["rhp_roots"], (r["sample"], roots[:4])
        if r["stable"]:
            assert abs(roots[0].real - r["spectral_abscissa"]) < 1e-7 * (1 + abs(roots[0]))
            b = r["boundary"]
            for v in b[:: max(1, len(b) // 12)]:  # at most about 12 of the vertices
                pt = 0.5 * (np.asarray(v) + np.asarray(r["sample"]))
                if s.region_at(*pt) != r:
                    continue  # a curved region is not star-shaped about its sample
                kp, ki, kd = gains_at(s, *pt)
                assert pid_roots(plant, kp, ki, kd)[0].real < 0, pt


def test_pid_region_ki_kd_plane_of_the_paper_plant_matches_collocation():
    """Source: second algorithm (numpy collocation of test_core) on every region."""
    p = ds.Plant(PAPER)
    s = ds.pid_region(p, kp=700.0)
    assert s.plane == ["ki", "kd"] and s.fixed == {"kp": 700.0}
    assert s.stabilizable
    check_regions(p, s)


def test_pid_region_vertices_lie_on_the_imaginary_axis_crossings():
    """Source: collocation. At fixed kp the unfiltered boundaries are straight lines (Silva,
    Datta & Bhattacharyya 2005, ch. 7), so a vertex of a stable polygon inside the window is a
    point where a root sits on the imaginary axis: spectral abscissa 0."""
    p = ds.Plant(PAPER)
    s = ds.pid_region(p, kp=700.0)
    (xlo, xhi), (ylo, yhi) = lo_hi(s.window["x"]), lo_hi(s.window["y"])
    checked = 0
    for r in s.stable_regions:
        for x, y in r["boundary"]:
            span = max(xhi - xlo, yhi - ylo)
            if min(x - xlo, xhi - x, y - ylo, yhi - y) < 1e-9 * span:
                continue  # clipped by the window
            sa = pid_roots(p, 700.0, x, y)[0].real
            assert abs(sa) < 1e-6, (x, y, sa)
            checked += 1
    assert checked >= 1


def test_pi_region_kp_ki_plane_of_a_first_order_plant_matches_collocation():
    """Source: collocation; and the closed form at ki → 0⁺: the s = 0 root of
    s(s − 1) + (kp·s + ki)e^(−0.2s) moves to −ki/(kp − 1), so a small ki > 0 stabilises exactly
    the static gains 1 < kp < √(ω² + 1) (ω = tan 0.2ω) — checked at kp = 2."""
    p = ds.Plant.first_order(1.0, 1.0, 0.2)
    s = ds.pid_region(p, kd=0.0)
    assert s.plane == ["kp", "ki"] and s.fixed == {"kd": 0.0}
    check_regions(p, s)
    assert s.contains(2.0, 1e-3) and not s.contains(0.9, 1e-3)
    w = 5.0  # ω: 0.2ω = arctan ω, by bisection on (0, 5π/2)
    lo_w, hi_w = 1e-6, 2.5 * np.pi - 1e-9
    for _ in range(200):
        w = 0.5 * (lo_w + hi_w)
        lo_w, hi_w = (w, hi_w) if 0.2 * w < np.arctan(w) else (lo_w, w)
    k2 = np.hypot(1.0, w)
    lo, hi = lo_hi(s.kp_range)
    assert lo <= 1.0 + 1e-4 and hi >= k2 - 1e-4, (lo, hi, k2)


def test_region_at_and_contains_agree_with_collocation_on_a_grid():
    """Source: collocation at 25 grid points of the window."""
    p = ds.Plant.first_order(1.0, 1.0, 0.2)
    s = ds.pid_region(p, kd=0.0)
    (xlo, xhi), (ylo, yhi) = lo_hi(s.window["x"]), lo_hi(s.window["y"])
    for x in np.linspace(xlo, xhi, 7)[1:-1]:
        for y in np.linspace(ylo, yhi, 7)[1:-1]:
            sa = pid_roots(p, x, y, 0.0)[0].real
            if abs(sa) < 1e-3:
                continue  # too close to a boundary to call
            assert s.contains(x, y) == (sa < 0), (x, y, sa)


def double_root_centre(num, den, k, tau, s):
    """The root of q′(s) = D′ + k(N′ − τN)e^(−τs) near s (real): the centre of a nearly double
    root of q = D + kNe^(−τs), a simple root of q′, found by Newton with q″ (numpy.polyval)."""
    num = np.atleast_1d(np.asarray(num, float))
    den = np.asarray(den, float)
    n1 = np.polyder(num) if len(num) > 1 else np.zeros(1)
    n2 = np.polyder(n1) if len(n1) > 1 else np.zeros(1)
    d1, d2 = np.polyder(den), np.polyder(den, 2)

    def dq(s):
        e = np.exp(-tau * s)
        return np.polyval(d1, s) + k * (np.polyval(n1, s) - tau * np.polyval(num, s)) * e

    def d2q(s):
        e = np.exp(-tau * s)
        return np.polyval(d2, s) + k * (
            np.polyval(n2, s) - 2 * tau * np.polyval(n1, s) + tau**2 * np.polyval(num, s)
        ) * e

    for _ in range(60):
        step = dq(s) / d2q(s)
        s -= step
        if abs(step) < 1e-16 * (1 + abs(s)):
            break
    return s


def test_tune_p_is_the_best_static_gain_by_collocation():
    """Source: collocation minimised over a grid of the exact gain set (a second optimiser)."""
    p = ds.Plant(PAPER)
    t = ds.tune(p, "p", "abscissa", step=False)
    k = t.controller["k"]
    roots = collocation_roots(p.num, p.den, k, p.delay)
    # At the minimum of the abscissa two roots nearly coalesce (a V-shaped minimum), and Newton
    # on q finds a double root only to about √ε. The pair's centre is a simple root of q′, which
    # Newton on q′ finds to rounding: that is the oracle's value of the abscissa there.
    ref = roots[0].real
    if abs(roots[0] - roots[1]) < 1e-3:
        ref = double_root_centre(p.num, p.den, k, p.delay, roots[0].real)
    assert abs(ref - t.spectral_abscissa) < 1e-6
    (iv,) = ds.stabilizing_gains(p).intervals
    lo, hi = lo_hi(iv)
    grid = np.linspace(lo, hi, 41)[1:-1]
    best = min(collocation_roots(p.num, p.den, g, p.delay)[0].real for g in grid)
    assert t.spectral_abscissa <= best + 1e-9


def test_tune_p_step_settles_at_the_closed_form_final_value():
    """Source: closed form y(∞) = kG(0)/(1 + kG(0)) of u = k(r − y) on a stable loop."""
    p = ds.Plant(PAPER)
    t = ds.tune(p, "p", "abscissa")
    k, g0 = t.controller["k"], p(0.0).real
    y_inf = k * g0 / (1 + k * g0)
    # final_value is the loop's equilibrium (not y(t_end)): the closed form to rounding.
    assert abs(t.step["final_value"] - y_inf) < 1e-12 * abs(y_inf)
    assert t.step["t_end"] * t.spectral_abscissa < -5


def test_tune_pi_ki_ms_respects_ms_and_reaches_unit_final_value():
    """Source: Ms = max |1/(1 + C(jω)G(jω)e^(−jωτ))| on a dense grid, written here with numpy;
    closed-form final value 1 of a stable loop with integral action; collocation abscissa."""
    p = ds.Plant.first_order(1.0, 1.0, 0.2)
    t = ds.tune(p, "pi", "ki-ms", ms=1.8)
    kp, ki, kd = (t.controller[k] for k in ("kp", "ki", "kd"))
    assert kd == 0.0 and t.value == ki
    w = np.concatenate([np.linspace(1e-4, 50.0, 200001), np.geomspace(50.0, 1e4, 2000)])
    c = kp + ki / (1j * w)
    ms_grid = np.max(np.abs(1.0 / (1.0 + c * p.freq_response(w))))
    assert ms_grid <= t.margins['ms']['value'] * (1 + 1e-9) and abs(ms_grid - t.margins['ms']['value']) < 1e-4 * t.margins['ms']['value']
    assert t.margins['ms']['value'] <= 1.8 + 1e-9
    assert abs(pid_roots(p, kp, ki, 0.0)[0].real - t.spectral_abscissa) < 1e-8
    assert t.t.shape == t.y.shape == t.u.shape and len(t.t) > 10
    # Integral action: the equilibrium is exactly the reference, whatever y(t_end) is.
    assert abs(t.y[-1] - 1.0) < 0.02 and abs(t.step["final_value"] - 1.0) < 1e-12
    assert t.step["settled"] == (t.step["settling_time"] is not None)


def test_tune_predictor_places_its_poles_left_of_the_static_optimum():
    """Source: eq. (15) of the paper: the nominal spectrum is eig(A − BF) ∪ roots of
    D + kN e^(−τs); the latter by collocation."""
    p = ds.Plant(PAPER)
    t = ds.tune(p, "predictor", "abscissa", step=False)
    k, poles = t.controller["k"], t.controller["poles"]
    sa = collocation_roots(p.num, p.den, k, p.delay)[0].real
    assert len(poles) == p.order
    assert abs(max(max(poles), sa) - t.spectral_abscissa) < 1e-8


def test_pid_exceptions():
    p = ds.Plant(PAPER)
    with pytest.raises(ds.InputError) as e:
        ds.pid_region(p, kp=1.0, kd=1.0)
    assert e.value.name == "kp/kd"
    with pytest.raises(ds.InputError):
        ds.pid_region(p)
    with pytest.raises(ds.InputError) as e:
        ds.pid_region(p, kp=700.0, range=((1.0, 0.0), (0.0, 1.0)))
    assert e.value.name == "range"  # the keyword argument, not a library name
    with pytest.raises(ds.InputError) as e:
        ds.pid_region(p, kp=700.0, structure="sideways")
    assert e.value.name == "structure"
    with pytest.raises(ds.InputError) as e:
        ds.pid_region(p, kp=700.0, structure="around_predictor")
    assert e.value.name == "gain"
    with pytest.raises(ds.InputError):  # neutral: relative degree 1, unfiltered kd
        ds.pid_region(ds.Plant.first_order(1.0, 1.0, 0.2), kp=2.0)
    with pytest.raises(ds.InputError) as e:
        ds.tune(p, "pd", "abscissa")
    assert e.value.name == "controller"
    with pytest.raises(ds.InputError) as e:
        ds.tune(p, "p", "ki-ms")
    assert e.value.name == "objective"
    with pytest.raises(ds.InputError) as e:
        ds.tune(p, "pi", "ki-ms", ms=0.5)
    assert e.value.name == "ms"


def test_pid_reprs_read_well():
    s = ds.pid_region(ds.Plant.first_order(1.0, 1.0, 0.2), kd=0.0)
    assert repr(s).startswith("PidRegion((kp, ki) plane at kd = 0, ") and "stable" in repr(s)
    t = ds.tune(ds.Plant(PAPER), "p", "abscissa", step=False)
    assert repr(t).startswith("Tuning(k=") and "spectral_abscissa=" in repr(t)


def _cli(*args):
    exe = os.environ.get("DELAYSTAB_BIN")
    if not exe or not os.path.exists(exe):
        pytest.skip("DELAYSTAB_BIN not set (scripts/test sets it)")
    out = subprocess.run([exe, *args], capture_output=True, text=True, check=True)
    return json.loads(out.stdout)


def test_pid_to_dict_equals_the_cli_json():
    p = ds.Plant(PAPER)
    assert ds.pid_region(p, kp=700.0).to_dict() == _cli("pid-region", PAPER, "--kp", "700", "--json")
    fo = ds.Plant.first_order(1.0, 1.0, 0.2)
    assert ds.pid_region(fo, kd=0.0, range=((0.5, 5.0), (-1.0, 4.0))).to_dict() == _cli(
        "pid-region", "--first-order", "1,1,0.2", "--kd", "0", "--range", "0.5:5,-1:4", "--json"
    )
    assert ds.tune(p, "p", "abscissa").to_dict() == _cli(
        "tune", PAPER, "--controller", "p", "--objective", "abscissa", "--json"
    )
    assert ds.tune(fo, "pi", "ki-ms", ms=1.8).to_dict() == _cli(
        "tune", "--first-order", "1,1,0.2", "--controller", "pi", "--objective", "ki-ms",
        "--ms", "1.8", "--json",
    )


def test_bad_range_names_the_keyword_not_the_flag():
    """A library parameter is named by the keyword argument that sets it: the same empty PID
    window is `--range` on the command line and `range` here."""
    plant = ds.Plant(PAPER)
    with pytest.raises(ds.InputError) as e:
        ds.pid_region(plant, kp=2.0, range=((1.0, 0.0), (0.0, 1.0)))
    assert e.value.name == "range", str(e.value)
    assert "`range`" in str(e.value) and "--" not in str(e.value), str(e.value)
    bin_ = os.environ.get("DELAYSTAB_BIN")
    if bin_:
        r = subprocess.run(
            [bin_, "pid-region", PAPER, "--kp", "2", "--range", "1:0,0:1"],
            capture_output=True, text=True,
        )
        assert r.returncode == 2 and "`--range" in r.stderr, r.stderr
