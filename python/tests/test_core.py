"""The core analyses from Python, each against an independent computation: python-control
where there is no delay, a Chebyshev collocation written here with numpy for roots with delay,
closed forms, and the command line's JSON for the same call."""

import json
import os
import subprocess

import control
import numpy as np
import pytest

import delaystab as ds

PAPER = "0.0646/((s-1.1772)*(s^2+10.51*s+29.26))*exp(-0.25*s)"


def collocation_roots(num, den, k, tau, n=40):
    """Rightmost roots of den(s) + k·num(s)·e^(−τs) by a Breda–Maset–Vermiglio Chebyshev
    collocation of the infinitesimal generator (written here, independently of delaystab),
    polished by Newton on the quasi-polynomial with numpy.polyval."""
    num = np.atleast_1d(np.asarray(num, float))
    den = np.asarray(den, float) / den[0]
    num = num / np.asarray(den, float)[0]
    d = len(den) - 1
    # Controllable companion form of N/D: x' = A x + b u, y = c x; u = −k y(t − τ).
    a = np.zeros((d, d))
    a[:-1, 1:] = np.eye(d - 1)
    a[-1, :] = -den[::-1][:-1]
    b = np.zeros(d)
    b[-1] = 1.0
    c = np.zeros(d)
    c[: len(num)] = num[::-1]
    a1 = -k * np.outer(b, c)
    # Chebyshev points θ_j = τ(x_j − 1)/2 on [−τ, 0], x_j = cos(jπ/n), j = 0..n (θ_0 = 0).
    x = np.cos(np.pi * np.arange(n + 1) / n)
    cw = np.ones(n + 1)
    cw[0] = cw[-1] = 2.0
    cw *= (-1.0) ** np.arange(n + 1)
    dx = x[:, None] - x[None, :]
    dm = np.outer(cw, 1.0 / cw) / (dx + np.eye(n + 1))
    dm -= np.diag(dm.sum(axis=1))
    dm *= 2.0 / tau  # d/dθ
    m = np.zeros(((n + 1) * d, (n + 1) * d))
    m[:d, :d] = a  # row θ = 0: the equation
    m[:d, n * d :] = a1  # x(t − τ) at θ_n = −τ
    for i in range(1, n + 1):
        for j in range(n + 1):
            m[i * d : (i + 1) * d, j * d : (j + 1) * d] = dm[i, j] * np.eye(d)
    ev = np.linalg.eigvals(m)

    def q(s):
        return np.polyval(den, s) + k * np.polyval(num, s) * np.exp(-tau * s)

    def dq(s):
        return (
            np.polyval(np.polyder(den), s)
            + k * (np.polyval(np.polyder(num), s) - tau * np.polyval(num, s)) * np.exp(-tau * s)
            if len(num) > 1
            else np.polyval(np.polyder(den), s) - k * tau * num[0] * np.exp(-tau * s)
        )

    roots = []
    for s in ev[np.argsort(-ev.real)][: 4 * d + 8]:
        for _ in range(50):
            step = q(s) / dq(s)
            s = s - step
            if abs(step) < 1e-15 * (1 + abs(s)):
                break
        if abs(q(s)) < 1e-9 * (1 + abs(np.polyval(den, s))) and not any(
            abs(s - r) < 1e-8 for r in roots
        ):
            roots.append(s)
    roots = np.array(roots)
    return roots[np.argsort(-roots.real)]


def test_rightmost_roots_match_an_independent_collocation():
    """Source: second algorithm (numpy collocation above)."""
    p = ds.Plant(PAPER)
    r = ds.rightmost_roots(p, gain=600, count=6)
    assert r.roots.dtype == np.complex128 and r.residuals.shape == (len(r.roots),)
    ref = collocation_roots(p.num, p.den, 600.0, 0.25)
    for z in r.roots:
        assert np.min(np.abs(ref - z)) < 1e-9 * (1 + abs(z)), (z, ref[:8])
    assert abs(r.spectral_abscissa - ref[0].real) < 1e-10
    assert np.all(r.residuals < 1e-12)


def test_poles_and_margins_without_delay_match_python_control():
    """Source: python-control's `poles` and `margin` on the same delay-free loop."""
    g = control.tf([2.0], [1.0, 6.0, 11.0, 6.0])  # 2/((s+1)(s+2)(s+3))
    p = ds.Plant.from_control(g)
    assert np.allclose(np.sort_complex(p.poles()), np.sort_complex(control.poles(g)), atol=1e-12)
    k = 5.0
    gm, pm, wcg, wcp = control.margin(k * g)
    m = ds.margins(p, k)
    assert m.stable
    assert abs(m.gain_margin["factors"]["hi"] - gm) < 1e-9 * gm
    assert abs(m.phase_margins[0]["phase_margin_deg"] - pm) < 1e-7
    assert abs(m.phase_margins[0]["omega"] - wcp) < 1e-7


def test_delay_margin_is_phase_margin_over_crossover():
    """Source: closed form τ_max = PM/ω_c for the delay-free loop (python-control's PM)."""
    g = control.tf([2.0], [1.0, 6.0, 11.0, 6.0])
    k = 5.0
    _, pm, _, wcp = control.margin(k * g)
    m = ds.margins(ds.Plant.from_control(g), k)
    assert abs(m.delay_margin["delay"] - np.deg2rad(pm) / wcp) < 1e-7


def test_first_order_gain_set_closed_form():
    """Source: closed form for α/(s − a)e^(−τs), α = 1 (paper eq. (5), Lemma 1): on s = jω,
    k cos ωτ = a and k sin ωτ = ω, so the set is a < k < √(ω² + a²) with ω = a·tan(ωτ),
    ωτ ∈ (0, π/2) — solved here by bisection, independently of delaystab."""
    a, tau = 1.0, 0.5
    lo_w, hi_w = 1e-9, np.pi / (2 * tau) - 1e-12
    f = lambda w: w - a * np.tan(w * tau)  # noqa: E731
    for _ in range(200):
        mid = 0.5 * (lo_w + hi_w)
        if np.sign(f(mid)) == np.sign(f(lo_w)):
            lo_w = mid
        else:
            hi_w = mid
    w = 0.5 * (lo_w + hi_w)
    k_hi = np.hypot(w, a)
    g = ds.stabilizing_gains(ds.Plant.first_order(1.0, a, tau))
    (lo, hi), = g.intervals
    assert abs(lo - a) < 1e-12 and abs(hi - k_hi) < 1e-9
    assert g.contains(1.5) and not g.contains(0.9) and not g.contains(k_hi + 0.01)


def test_constructors_agree():
    e = ds.Plant("2*(s+3)/((s-1)*(s^2+2*s+5))*exp(-0.1*s)")
    c = ds.Plant.from_coeffs([2.0, 6.0], [1.0, 1.0, 3.0, -5.0], delay=0.1)
    z = ds.Plant.from_zpk([-3.0], [1.0, -1 + 2j, -1 - 2j], 2.0, delay=0.1)
    for p in (c, z):
        assert np.allclose(p.num, e.num, rtol=1e-14) and np.allclose(p.den, e.den, rtol=1e-14)
        assert p.delay == 0.1
    t = ds.Plant.third_order(0.0646, 1.1772, 0.97, 5.4, 0.25)
    assert abs(t.unstable_poles() - 1) == 0
    assert ds.Plant(str(e)) == e
    back = e.to_control()
    assert np.allclose(back.num_array[0, 0], e.num) and np.allclose(back.den_array[0, 0], e.den)


def test_frequency_response_includes_the_delay():
    """Source: closed form G(jω)e^(−jωτ) for 1/(s − 1)."""
    p = ds.Plant("1/(s-1)*exp(-0.5*s)")
    w = np.array([0.0, 1.0, 3.0])
    expect = 1.0 / (1j * w - 1.0) * np.exp(-0.5j * w)
    assert np.allclose(p.freq_response(w), expect, rtol=1e-14, atol=0)


def test_exceptions_carry_their_fields():
    with pytest.raises(ds.ParseError) as e:
        ds.Plant("1/(s-")
    assert e.value.position == 5 and isinstance(e.value, ValueError)
    with pytest.raises(ds.InputError) as e:
        ds.Plant.from_coeffs([1.0, 2.0], [1.0, 1.0], delay=0.1)  # biproper
    assert isinstance(e.value, ValueError)
    with pytest.raises(ds.InputError) as e:
        ds.Plant.from_coeffs([1.0], [1.0, 1.0], delay=-1.0)
    assert e.value.name == "delay"
    with pytest.raises(ds.InputError):
        ds.Plant.from_zpk([], [1 + 1j], 1.0)  # a complex pole without its conjugate
    with pytest.raises(ds.InputError):
        ds.Plant.from_coeffs([np.nan], [1.0, 1.0])
    assert issubclass(ds.NumericalError, ArithmeticError)


def _cli(*args):
    exe = os.environ.get("DELAYSTAB_BIN")
    if not exe or not os.path.exists(exe):
        pytest.skip("DELAYSTAB_BIN not set (scripts/test sets it)")
    out = subprocess.run([exe, *args], capture_output=True, text=True, check=True)
    return json.loads(out.stdout)


def test_to_dict_equals_the_cli_json():
    p = ds.Plant(PAPER)
    assert ds.analyze(p).to_dict() == _cli("analyze", PAPER, "--json")
    assert ds.margins(p, 600).to_dict() == _cli("margins", PAPER, "--gain", "600", "--json")
    assert ds.rightmost_roots(p, 600).to_dict() == _cli(
        "roots", PAPER, "--gain", "600", "--count", "6", "--json"
    )


def test_batch_forms_equal_single_calls_whatever_the_threads():
    plants = [ds.Plant.third_order(0.0646, 1.1772, z, 5.4, 0.25) for z in (0.3, 0.6, 0.97, 1.4)]
    many = ds.analyze_many(plants)
    assert [m.to_dict() for m in many] == [ds.analyze(p).to_dict() for p in plants]
    roots = ds.rightmost_roots_many(plants, [600.0] * 4)
    for (s, res, sa), p in zip(roots, plants):
        single = ds.rightmost_roots(p, 600.0)
        assert np.array_equal(s, single.roots) and sa == single.spectral_abscissa
    code = (
        "import delaystab as ds, json;"
        "ps=[ds.Plant.third_order(0.0646,1.1772,z,5.4,0.25) for z in (0.3,0.6,0.97,1.4)];"
        "print(json.dumps([a.to_dict() for a in ds.analyze_many(ps)]))"
    )
    env = dict(os.environ, RAYON_NUM_THREADS="1")
    one = subprocess.run(["python", "-c", code], env=env, capture_output=True, text=True, check=True)
    assert json.loads(one.stdout) == [m.to_dict() for m in many]
    errs = ds.analyze_many([plants[0], ds.Plant("1/(s-1)")], errors="return")
    assert isinstance(errs[0], ds.Analysis)


def test_repr_reads_well():
    a = ds.analyze(ds.Plant(PAPER))
    assert "533.202 < k < 926.697" in repr(a)
    assert repr(ds.Plant("1/(s-1)*exp(-0.5*s)")).startswith("Plant(")


def test_plant_is_callable_on_scalars_lists_and_arrays():
    """Source: closed form 1/(s + 2)·e^(−s) at s = j and s = 1."""
    p = ds.Plant("1/(s+2)*exp(-1*s)")
    expect = np.array([1 / (1j + 2) * np.exp(-1j), 1 / 3 * np.exp(-1)])
    assert np.allclose(p([1j, 1.0]), expect, rtol=1e-15, atol=0)
    assert np.allclose(p(np.array([1j, 1.0])), expect, rtol=1e-15, atol=0)
    assert abs(p(1j) - expect[0]) < 1e-15
