"""One table of inputs through the three front ends: the command line (``delaystab … --json``),
the Python package and the designer's HTTP API (``delaystab designer``, loopback). For each
valid input all three must give the same numbers; for each invalid one all three must refuse it
as an input error (CLI exit 2 with nothing on stdout, a ``ParseError``/``InputError`` in Python,
HTTP 400 from the designer) — never an answer from one and a refusal from another.

Source: the library is the one engine behind the three; these are not numeric oracles but a
consistency check between front ends (the numbers themselves are tested against closed forms
and independent algorithms elsewhere).
"""

from __future__ import annotations

import json
import math
import os
import re
import subprocess
import urllib.error
import urllib.request

import pytest

import delaystab as ds

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BIN = os.environ.get("DELAYSTAB_BIN") or os.path.join(ROOT, "target", "release", "delaystab")

PAPER = "0.0646/((s-1.1772)*(s^2+10.51*s+29.26))*exp(-0.25*s)"
FIRST = "2/(3*s-1)*exp(-0.8*s)"
ISSUE = "(s+0.5)/((s-1)*(s+2)*(s+3))*exp(-0.3*s)"
LIGHT = "4/((s-0.2)*(s^2+0.6*s+4))*exp(-0.1*s)"
STABLE3 = "1/(s+1)^3*exp(-0.5*s)"
SMALL_DELAY = "0.0646/((s-1.1772)*(s^2+10.51*s+29.26))*exp(-0.0001*s)"

REFUSED = "refused"


@pytest.fixture(scope="module")
def designer():
    proc = subprocess.Popen(
        [BIN, "designer", "--no-open", "--port", "0"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        line = proc.stdout.readline()
        m = re.search(r"(http://127\.0\.0\.1:\d+/)", line)
        assert m, f"designer did not start: {line!r}"
        yield m.group(1)
    finally:
        proc.terminate()
        proc.wait(timeout=10)


def post(url: str, path: str, body: dict):
    req = urllib.request.Request(
        url + path,
        data=json.dumps(body).encode(),
        headers={"Content-Type": "application/json"},
        method="POST",
    )
    try:
        with urllib.request.urlopen(req, timeout=120) as r:
            return r.status, json.loads(r.read())
    except urllib.error.HTTPError as e:
        return e.code, e.read().decode(errors="replace")


def cli(*args: str):
    p = subprocess.run([BIN, *args], capture_output=True, text=True, timeout=300)
    return p.returncode, p.stdout, p.stderr


def expr_input(text: str) -> dict:
    return {"form": "expression", "text": text}


# --- the front ends, one function each per question; each returns a value or REFUSED -------


def sets_cli(plant: str):
    rc, out, err = cli("analyze", plant, "--json")
    if rc == 2:
        assert out == "", "a refusal prints nothing on stdout"
        return REFUSED
    assert rc == 0, err
    return [(iv["lo"], iv["hi"]) for iv in json.loads(out)["stabilizing_gains"]]


def sets_py(plant: str):
    try:
        g = ds.stabilizing_gains(ds.Plant(plant))
    except (ds.ParseError, ds.InputError):
        return REFUSED
    return [(iv["lo"], iv["hi"]) for iv in g.to_dict()["intervals"]]


def sets_designer(url: str, plant: str):
    status, body = post(url, "api/plant", expr_input(plant))
    if status == 400:
        return REFUSED
    assert status == 200, body
    return [(iv["lo"], iv["hi"]) for iv in body["stabilizing_gains"]]


def static_cli(plant: str, k: float):
    rc, out, err = cli("roots", plant, "--gain", repr(k), "--json")
    if rc == 2:
        assert out == ""
        return REFUSED
    assert rc == 0, err
    return json.loads(out)["spectral_abscissa"]


def static_py(plant: str, k: float):
    try:
        return ds.rightmost_roots(ds.Plant(plant), gain=k).spectral_abscissa
    except (ds.ParseError, ds.InputError):
        return REFUSED


def evaluate_designer(url: str, plant: str, controller: dict):
    status, body = post(url, "api/evaluate", {"plant": expr_input(plant), "controller": controller})
    if status == 400:
        return REFUSED
    assert status == 200, body
    assert not body["undecided"], body["undecided"]
    return body["verdict"]["spectral_abscissa"]


def pid_cli(plant: str, kp: float, ki: float, kd: float):
    rc, out, err = cli(
        "roots", plant, "--kp", repr(kp), "--ki", repr(ki), "--kd", repr(kd), "--json"
    )
    if rc == 2:
        assert out == ""
        return REFUSED
    assert rc == 0, err
    return json.loads(out)["spectral_abscissa"]


def pid_py(plant: str, kp: float, ki: float, kd: float):
    try:
        lp = ds.Loop.pid(ds.Plant(plant), kp, ki, kd).with_horizon(0.5 * 1.0)
        return ds.simulate(lp).spectral_abscissa
    except (ds.ParseError, ds.InputError):
        return REFUSED


def same(a, b) -> bool:
    if a == REFUSED or b == REFUSED:
        return a == b
    if isinstance(a, list):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    if isinstance(a, tuple):
        return all(same(x, y) for x, y in zip(a, b))
    if isinstance(a, str) or isinstance(b, str):  # "inf" / "-inf" ends in JSON
        return str(a) == str(b)
    if a is None or b is None:
        return a is b
    return math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-12)


PLANTS = [
    PAPER,
    FIRST,
    ISSUE,
    LIGHT,
    STABLE3,
    SMALL_DELAY,
    "exp(-0.4*s)/(s-1)",
    "1/(s*(s+1))*exp(-0.2*s)",
    # invalid: each a different reason
    "",
    "s/(s+1)",
    "(s^2+1)/(s+1)",
    "1/(s-1)*exp(0.3*s)",
    "1/(s-",
    "abc/(s+1)",
    "1/(s-1)*exp(-s^2)",
    "0/(s+1)",
    "1/0",
]


@pytest.mark.parametrize("plant", PLANTS)
def test_stabilizing_set_is_the_same_everywhere(designer, plant):
    a, b, c = sets_cli(plant), sets_py(plant), sets_designer(designer, plant)
    assert same(a, b) and same(a, c), f"{plant!r}: CLI {a}, Python {b}, designer {c}"


STATIC = [
    (PAPER, 600.0),
    (PAPER, 100.0),
    (PAPER, -5.0),
    (FIRST, 1.0),
    (FIRST, 3.0),
    ("exp(-0.4*s)/(s-1)", 1.5),
    (LIGHT, 0.1),
    (SMALL_DELAY, 700.0),
    # invalid
    (PAPER, 1e300),
    ("s/(s+1)", 1.0),
]


@pytest.mark.parametrize("plant,k", STATIC)
def test_static_loop_is_the_same_everywhere(designer, plant, k):
    a = static_cli(plant, k)
    b = static_py(plant, k)
    c = evaluate_designer(designer, plant, {"kind": "static", "gain": k})
    assert same(a, b) and same(a, c), f"{plant!r}, k = {k}: CLI {a}, Python {b}, designer {c}"


PID = [
    (PAPER, 700.0, 10.0, 5.0),
    (PAPER, 69.0, 0.3973, 0.4),
    (PAPER, 600.0, 0.0, 0.0),
    (ISSUE, 12.0, 7.0, 1.0),
    (STABLE3, 0.5, 0.2, 0.0),
    # invalid: a derivative without filter on relative degree 1 (a neutral loop); huge gains
    (FIRST, 1.0, 0.1, 0.2),
    (PAPER, 1e300, 0.0, 0.0),
    (PAPER, 700.0, 1e300, 0.0),
]


@pytest.mark.parametrize("plant,kp,ki,kd", PID)
def test_pid_loop_is_the_same_everywhere(designer, plant, kp, ki, kd):
    a = pid_cli(plant, kp, ki, kd)
    b = pid_py(plant, kp, ki, kd)
    c = evaluate_designer(designer, plant, {"kind": "pid", "pid": {"kp": kp, "ki": ki, "kd": kd}})
    assert same(a, b) and same(a, c), (
        f"{plant!r}, PID ({kp}, {ki}, {kd}): CLI {a}, Python {b}, designer {c}"
    )


def test_the_table_is_large_enough():
    assert len(PLANTS) + len(STATIC) + len(PID) >= 30
    assert sum(1 for p in PLANTS if sets_py(p) == REFUSED) >= 8
