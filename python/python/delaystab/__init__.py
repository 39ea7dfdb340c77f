"""delaystab: exact analysis, stabilisation and simulation of unstable plants with time delay.

The plant is ``G(s)·e^(−τs)`` with G strictly proper. Where python-control approximates the
delay (Padé), delaystab computes exactly: the stabilising gain set by D-subdivision confirmed
by the spectral method, the rightmost characteristic roots to machine precision, margins with
the delay.

>>> import delaystab as ds
>>> p = ds.Plant("0.0646/((s-1.1772)*(s^2+10.51*s+29.26))*exp(-0.25*s)")
>>> a = ds.analyze(p)
>>> iv = a.stabilizing_gains[0]          # intervals are {"lo", "hi"}, as in the CLI's JSON
>>> a.stabilizable, round(iv["lo"], 2), round(iv["hi"], 2)
(True, 533.2, 926.7)
>>> r = ds.rightmost_roots(p, gain=600)
>>> round(r.spectral_abscissa, 4)
-0.3429

Every result object has attributes, a readable ``repr`` and ``.to_dict()``, which equals the
command line's ``--json`` output for the same call. Errors are typed: :class:`ParseError`
(with ``.position``), :class:`InputError` (with ``.name``), :class:`NumericalError`.
"""

from __future__ import annotations

import copy
import json
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from . import _native
from ._native import InputError, InternalError, NumericalError, ParseError, Plant

__all__ = [
    "Plant",
    "ParseError",
    "InputError",
    "NumericalError",
    "InternalError",
    "Analysis",
    "GainSet",
    "Roots",
    "Margins",
    "Design",
    "CstrReport",
    "analyze",
    "analyze_many",
    "stabilizing_gains",
    "rightmost_roots",
    "rightmost_roots_many",
    "margins",
    "design",
    "cstr",
    "from_control",
    "to_control",
]

__version__ = "0.1.0"


def _end(x: Any) -> float:
    """An interval end of the JSON (a number or ``"inf"``/``"-inf"``) as a float."""
    return float(x)


def _interval_text(iv: Dict[str, Any]) -> str:
    lo, hi = _end(iv["lo"]), _end(iv["hi"])
    return f"{lo:.6g} < k < {hi:.6g}"


class Result:
    """A result: the library's value as attributes; ``to_dict()`` is the CLI's JSON."""

    __slots__ = ("_data",)

    def __init__(self, data: Dict[str, Any]):
        object.__setattr__(self, "_data", data)

    def to_dict(self) -> Dict[str, Any]:
        """A deep copy of the result as plain dicts, lists, floats and None."""
        return copy.deepcopy(self._data)

    def __getattr__(self, name: str) -> Any:
        if name.startswith("_"):  # an unset slot (a copy made without __init__): no recursion
            raise AttributeError(name)
        try:
            return self._data[name]
        except KeyError:
            raise AttributeError(
                f"{type(self).__name__} has no attribute {name!r}; "
                f"fields: {', '.join(self._data)}"
            ) from None

    def __dir__(self) -> List[str]:
        return sorted(set(super().__dir__()) | set(self._data))

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError(f"{type(self).__name__} is read-only")

    def __eq__(self, other: object) -> bool:
        return type(self) is type(other) and self._data == other._data  # type: ignore[attr-defined]

    def __repr__(self) -> str:
        keys = ", ".join(list(self._data)[:6])
        return f"{type(self).__name__}({keys}{', …' if len(self._data) > 6 else ''})"


class Analysis(Result):
    """`analyze`: plant summary, the paper's conditions, the exact gain set, the best gain."""

    __slots__ = ()

    def __repr__(self) -> str:
        gains = "; ".join(_interval_text(iv) for iv in self._data["stabilizing_gains"]) or "none"
        best = self._data.get("best_gain")
        best_t = (
            f", best k = {best['k']:.6g} (σ = {best['spectral_abscissa']:.4g})" if best else ""
        )
        return f"Analysis(stabilizable={self._data['stabilizable']}, gains: {gains}{best_t})"


class GainSet(Result):
    """`stabilizing_gains`: the exact stabilising set and how it was decided."""

    __slots__ = ()

    @property
    def intervals(self) -> List[Tuple[float, float]]:
        """The stabilising open intervals as ``(lo, hi)`` floats, an unbounded end as
        ``±inf`` (``to_dict()["intervals"]`` keeps the JSON's ``{"lo", "hi"}``)."""
        return [(_end(iv["lo"]), _end(iv["hi"])) for iv in self._data["intervals"]]

    def contains(self, k: float) -> bool:
        """True when the static gain k stabilises the loop (open interval ends)."""
        return any(lo < k < hi for lo, hi in self.intervals)

    def __repr__(self) -> str:
        ivs = "; ".join(_interval_text(iv) for iv in self._data["intervals"]) or "empty"
        return f"GainSet({ivs}, confirmed={self._data.get('confirmed')})"


class Roots(Result):
    """`rightmost_roots`: ``roots`` (numpy complex), ``residuals``, ``spectral_abscissa``.

    Built from the native values of the call; the dict behind ``to_dict()`` and the other
    fields (``nodes``, ``conditioning``, the roots' multiplicities) is parsed from the CLI's
    JSON text only when first asked for, so a call costs no dict.
    """

    __slots__ = ("roots", "residuals", "spectral_abscissa", "_value", "_dict")

    def __init__(
        self, value: Any, roots: np.ndarray, residuals: np.ndarray, spectral_abscissa: float
    ):
        object.__setattr__(self, "_value", value)
        object.__setattr__(self, "_dict", None)
        object.__setattr__(self, "roots", roots)
        object.__setattr__(self, "residuals", residuals)
        object.__setattr__(self, "spectral_abscissa", spectral_abscissa)

    @property
    def _data(self) -> Dict[str, Any]:  # type: ignore[override]
        d = self._dict
        if d is None:
            d = json.loads(self._value.to_json())
            object.__setattr__(self, "_dict", d)
        return d

    def __repr__(self) -> str:
        return (
            f"Roots(spectral_abscissa={self.spectral_abscissa:.6g}, "
            f"n={len(self.roots)}, max residual={float(np.max(self.residuals)):.1e})"
        )


class Margins(Result):
    """`margins`: gain, phase and delay margins of the static loop (with the delay)."""

    __slots__ = ()


class Design(Result):
    """`design`: the predictor–controller's realisation, F, N̄ and its spectrum."""

    __slots__ = ()


class CstrReport(Result):
    """`cstr`: steady states of the nonlinear reactor, the linearisation, the paper's values."""

    __slots__ = ()


def analyze(plant: Plant) -> Analysis:
    """Can a static gain stabilise ``plant``, which gains, and the best one.

    >>> a = analyze(Plant.first_order(1.0, 1.0, 0.5))
    >>> a.stabilizable
    True
    """
    return Analysis(_native.analyze(plant))


def analyze_many(plants: Sequence[Plant], *, errors: str = "raise") -> List[Any]:
    """``analyze`` for many plants, in parallel on all cores (same results for any thread
    count). ``errors="raise"`` raises the first failure; ``errors="return"`` puts the
    exception object in its place."""
    out = []
    for r in _native.analyze_many(list(plants)):
        if isinstance(r, BaseException):
            if errors == "raise":
                raise r
            out.append(r)
        else:
            out.append(Analysis(r))
    return out


def stabilizing_gains(plant: Plant) -> GainSet:
    """The exact set of static gains k that stabilise ``u = r − k·y`` (any sign).

    >>> g = stabilizing_gains(Plant.first_order(1.0, 1.0, 0.5))
    >>> g.contains(1.5), g.contains(0.5)
    (True, False)
    """
    return GainSet(_native.stabilizing_gains(plant))


def rightmost_roots(
    plant: Plant, gain: float, count: int = 6, nodes: Optional[int] = None
) -> Roots:
    """The ``count`` rightmost characteristic roots of ``D(s) + k·N(s)·e^(−τs)``, Newton-refined
    and certified complete by the argument principle."""
    return Roots(*_native.rightmost_roots(plant, float(gain), int(count), nodes))


def rightmost_roots_many(
    plants: Sequence[Plant], gains: Sequence[float], count: int = 6, *, errors: str = "raise"
) -> List[Any]:
    """``rightmost_roots`` for many (plant, gain) pairs in parallel. Each item is a
    ``(roots, residuals, spectral_abscissa)`` tuple (or the exception, ``errors="return"``)."""
    out = []
    for r in _native.rightmost_roots_many(list(plants), [float(k) for k in gains], int(count)):
        if isinstance(r, BaseException) and errors == "raise":
            raise r
        out.append(r)
    return out


def margins(plant: Plant, gain: float) -> Margins:
    """Gain, phase and delay margins of the static loop at gain k, with the exact delay."""
    return Margins(_native.margins(plant, float(gain)))


def design(
    plant: Plant, gain: float, poles: Sequence[complex], realization: str = "controllable"
) -> Design:
    """Design the predictor–controller of the paper's Fig. 2: F places ``poles``."""
    return Design(_native.design(plant, float(gain), list(poles), realization))


def cstr(overrides: Optional[Dict[str, float]] = None, state: int = 0) -> CstrReport:
    """The nonlinear CSTR of Section 4 (Table 1 parameters, overridable by name)."""
    return CstrReport(_native.cstr(overrides, int(state)))


def _control():
    try:
        import control  # type: ignore
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError(
            "python-control is needed for this: pip install 'delaystab[control]'"
        ) from e
    return control


def from_control(tf: Any, delay: float = 0.0) -> Plant:
    """A :class:`Plant` from a SISO python-control ``TransferFunction`` and a delay."""
    control = _control()
    if not isinstance(tf, control.TransferFunction):
        raise InputError(f"expected a python-control TransferFunction, got {type(tf).__name__}")
    if tf.ninputs != 1 or tf.noutputs != 1:
        raise InputError(f"expected a SISO transfer function, got {tf.noutputs}×{tf.ninputs}")
    if not tf.isctime():
        raise InputError("expected a continuous-time transfer function (dt = 0)")
    num = np.asarray(tf.num_array[0, 0] if hasattr(tf, "num_array") else tf.num[0][0], float)
    den = np.asarray(tf.den_array[0, 0] if hasattr(tf, "den_array") else tf.den[0][0], float)
    return Plant.from_coeffs(num, den, delay=float(delay))


def to_control(plant: Plant) -> Any:
    """The delay-free part G(s) as a python-control ``TransferFunction`` (the delay is
    ``plant.delay``; python-control has no exact delay)."""
    control = _control()
    return control.tf(np.asarray(plant.num), np.asarray(plant.den))


# python-control interop as methods of the plant: `Plant.from_control(tf, delay=…)`,
# `plant.to_control()`.
Plant.from_control = staticmethod(from_control)  # type: ignore[attr-defined]
Plant.to_control = to_control  # type: ignore[attr-defined]


# ---------------------------------------------------------------- closed loops
from ._native import Loop  # noqa: E402

__all__ += [
    "Loop",
    "Simulation",
    "Robustness",
    "Sweep",
    "Region",
    "simulate",
    "robust",
    "sweep",
    "region",
    "reproduce",
]


def _as_loop(scenario: Any) -> "Loop":
    """A Loop from a Loop, a path to a TOML file, or TOML text."""
    import os

    if isinstance(scenario, Loop):
        return scenario
    if isinstance(scenario, os.PathLike) or (
        isinstance(scenario, str) and "\n" not in scenario and scenario.endswith(".toml")
    ):
        return Loop.from_file(os.fspath(scenario))
    if isinstance(scenario, str):
        return Loop.from_toml(scenario)
    raise InputError(
        f"expected a Loop, a scenario path or TOML text, got {type(scenario).__name__}"
    )


class Simulation(Result):
    """`simulate`: numpy arrays ``t, r, y, u, d, y_hat, e_y`` and the run's report (the CLI's
    ``simulate --json`` as ``to_dict()``)."""

    __slots__ = ("t", "r", "y", "u", "d", "y_hat", "e_y")

    def __init__(self, data: Dict[str, Any], cols: Dict[str, np.ndarray]):
        super().__init__(data)
        for k in self.__slots__:
            object.__setattr__(self, k, cols[k])

    def to_pandas(self):
        """The signals as a pandas DataFrame indexed by t (needs pandas)."""
        try:
            import pandas as pd  # type: ignore
        except ImportError as e:  # pragma: no cover
            raise ImportError("pandas is needed: pip install 'delaystab[pandas]'") from e
        return pd.DataFrame(
            {k: getattr(self, k) for k in ("r", "y", "u", "d", "y_hat", "e_y")},
            index=pd.Index(self.t, name="t"),
        )

    def __repr__(self) -> str:
        d = self._data
        return (
            f"Simulation(stable={d.get('stable')}, spectral_abscissa="
            f"{d.get('spectral_abscissa', float('nan')):.6g}, rows={len(self.t)})"
        )


class Robustness(Result):
    """`robust`: exact stable sets of the true delay, pole and gain mismatch."""

    __slots__ = ()


class Sweep(Result):
    """`sweep`: Monte Carlo over parameter spreads (seeded, thread-count independent).
    ``stable + unstable + undecided == samples``; ``undecided_reasons`` lists each kind of
    failure with its ``count``, lowest ``indices`` and an ``example`` message."""

    __slots__ = ()

    def __repr__(self) -> str:
        d = self._data
        return (
            f"Sweep(samples={d.get('samples')}, stable={d.get('stable')}, "
            f"unstable={d.get('unstable')}, undecided={d.get('undecided')})"
        )


class Region(Result):
    """`region`: the exact stabilisability limit of the paper's class against Lemma 2.
    ``points`` holds the decided points; ``undecided`` lists each point whose limit could not
    be computed (``zeta``, ``w``, ``index`` in the grid, ``reason``, ``error``), counted in
    ``summary["undecided"]`` (``summary["points"]`` counts both)."""

    __slots__ = ()

    @property
    def undecided_count(self) -> int:
        """The number of undecided points (0 when every limit was computed)."""
        return len(self._data.get("undecided", []))

    def __repr__(self) -> str:
        s = self._data.get("summary", {})
        return f"Region(points={s.get('points')}, undecided={s.get('undecided')})"


def simulate(scenario: Any) -> Simulation:
    """Simulate a closed loop given as a :class:`Loop`, a scenario path or TOML text.

    >>> p = Plant("1/(s-1)*exp(-0.2*s)")
    >>> run = simulate(Loop.static(p, 2.0).with_step(0.0, 1.0).with_horizon(10.0, 0.1))
    >>> run.stable, round(float(run.y[-1]), 3)   # y/r → G(0)/(1 + k·G(0)) = −1/(1 − 2) = 1
    (True, 1.0)
    """
    data, cols = _native.simulate(_as_loop(scenario))
    return Simulation(data, cols)


def robust(scenario: Any, tau_max: Optional[float] = None, points: int = 401,
           factor_range=(0.05, 3.0)) -> Robustness:
    """Exact stable sets of the true delay, unstable pole and gain for a loop's design."""
    return Robustness(_native.robust(_as_loop(scenario), tau_max, int(points), tuple(factor_range)))


def sweep(scenario: Any, samples: int = 1000, spread: float = 0.16, seed: int = 1,
          simulate: bool = True, threads: Optional[int] = None) -> Sweep:
    """Monte Carlo over relative spreads of the plant's parameters (one process)."""
    return Sweep(_native.sweep(_as_loop(scenario), int(samples), float(spread), int(seed),
                               bool(simulate), threads))


def region(zeta=(0.0, 1.5, 61), wn_over_a=(1.0, 10.0, 4)) -> Region:
    """The exact stabilisability region over a (ζ, ω_n/a) grid given as (lo, hi, n)."""
    return Region(_native.region(tuple(zeta), tuple(wn_over_a)))


def reproduce(out_dir: str = "reproduce-out") -> Result:
    """Regenerate every number and figure of the paper into ``out_dir``."""
    import os

    return Result(_native.reproduce(os.fspath(out_dir)))


# ---------------------------------------------------------------- PID sets and tuning
__all__ += ["PidRegion", "Tuning", "pid_region", "tune"]


class PidRegion(Result):
    """`pid_region`: the regions of the D-subdivision of a PID plane, each with its number of
    right-half-plane roots (``regions[i]["rhp_roots"]``), its polygon (``"boundary"``, in the
    plane's coordinates ``plane = [x, y]``) and, for count 0, the spectral check at
    ``"sample"``; ``kp_range`` is the exact range of kp for which some (ki, kd) stabilises."""

    __slots__ = ("_set",)

    def __init__(self, data: Dict[str, Any], native_set: Any):
        super().__init__(data)
        object.__setattr__(self, "_set", native_set)

    @property
    def stable_regions(self) -> List[Dict[str, Any]]:
        """The regions with no right-half-plane root, confirmed by the spectral method."""
        return [r for r in self._data["regions"] if r["stable"]]

    @property
    def stabilizable(self) -> bool:
        """True when some region of the window is stable."""
        return bool(self.stable_regions)

    def region_at(self, x: float, y: float) -> Optional[Dict[str, Any]]:
        """The region containing the plane point ``(x, y)`` (None outside the window)."""
        i = self._set.region_at(float(x), float(y))
        return None if i is None else self._data["regions"][i]

    def contains(self, x: float, y: float) -> bool:
        """True when ``(x, y)`` lies in a stable region."""
        r = self.region_at(x, y)
        return bool(r is not None and r["stable"])

    def __repr__(self) -> str:
        d = self._data
        (name, v), = d["fixed"].items()
        kr = d.get("kp_range")
        kr_t = "" if kr is None else ", kp range " + _interval_text(
            {"lo": _lo_hi(kr)[0], "hi": _lo_hi(kr)[1]}
        ).replace(" k ", " kp ")
        return (
            f"PidRegion(({d['plane'][0]}, {d['plane'][1]}) plane at {name} = {v:.6g}, "
            f"{len(d['regions'])} regions, {len(self.stable_regions)} stable{kr_t})"
        )


def _lo_hi(iv: Any) -> Tuple[float, float]:
    """An interval of the JSON (``{"lo", "hi"}``, ends numbers or ``"inf"``/``"-inf"``; or a
    ``(lo, hi)`` pair) as two floats."""
    if isinstance(iv, dict):
        return _end(iv["lo"]), _end(iv["hi"])
    return _end(iv[0]), _end(iv[1])


class Tuning(Result):
    """`tune`: the tuned ``controller`` (``{"k"}``, ``{"kp", "ki", "kd"}`` or ``{"k",
    "poles"}``), the objective's ``value`` and the certificate (``spectral_abscissa``, exact
    ``ms``, ``margins``, ``step``); the step response as numpy arrays ``t, y, u``."""

    __slots__ = ("t", "y", "u")

    def __init__(self, data: Dict[str, Any], step: Dict[str, np.ndarray]):
        super().__init__(data)
        for k in self.__slots__:
            object.__setattr__(self, k, step[k])

    def __repr__(self) -> str:
        d = self._data
        c = ", ".join(
            f"{k}={v:.6g}" if isinstance(v, float) else f"{k}={v}"
            for k, v in d["controller"].items()
        )
        return (
            f"Tuning({c}; {d['objective']} = {d['value']:.6g}, "
            f"spectral_abscissa={d['spectral_abscissa']:.6g}, Ms={(d['margins'].get('ms') or {}).get('value', float('nan')):.4g})"
        )


def pid_region(
    plant: Plant,
    kp: Optional[float] = None,
    kd: Optional[float] = None,
    *,
    structure: str = "alone",
    gain: Optional[float] = None,
    poles: Optional[Sequence[complex]] = None,
    model_delay: Optional[float] = None,
    reference_gain: str = "none",
    filter: Optional[float] = None,
    range: Optional[Sequence[Sequence[float]]] = None,
    kp_range: bool = True,
) -> PidRegion:
    """The exact PID stabilising set of ``C(s) = kp + ki/s + kd·s`` on ``plant``: the (ki, kd)
    plane at fixed ``kp``, or the (kp, ki) plane at fixed ``kd`` (give exactly one).

    ``structure="around_predictor"`` puts the PID around the predictor–controller of gain
    ``gain`` and poles ``poles`` (model delay ``model_delay``, default the plant's);
    ``filter=N`` filters the derivative, ``kd·s/(1 + s·kd/(N·kp))``; ``range=((xlo, xhi),
    (ylo, yhi))`` fixes the window. ``to_dict()`` is ``delaystab pid-region --json``.

    >>> p = Plant.first_order(1.0, 1.0, 0.2)           # 1/(s − 1)·e^(−0.2s), PI control
    >>> s = pid_region(p, kd=0.0)
    >>> s.stabilizable, s.contains(2.0, 0.5), s.contains(0.5, 0.5)
    (True, True, False)
    """
    data, native_set = _native.pid_region(
        plant,
        None if kp is None else float(kp),
        None if kd is None else float(kd),
        structure,
        None if gain is None else float(gain),
        None if poles is None else list(poles),
        None if model_delay is None else float(model_delay),
        reference_gain,
        None if filter is None else float(filter),
        None if range is None else tuple(tuple(float(v) for v in r) for r in range),
        bool(kp_range),
    )
    return PidRegion(data, native_set)


def tune(
    plant: Plant,
    controller: str,
    objective: str,
    *,
    ms: float = 1.4,
    structure: str = "alone",
    gain: Optional[float] = None,
    poles: Optional[Sequence[complex]] = None,
    model_delay: Optional[float] = None,
    reference_gain: str = "none",
    filter: Optional[float] = None,
    step: bool = True,
) -> Tuning:
    """Tune ``controller`` (``"p"``, ``"pi"``, ``"pid"``, ``"predictor"``) for ``objective``
    (``"abscissa"``, ``"ki-ms"`` with ``Ms ≤ ms``, ``"delay-margin"``) over its exact
    stabilising set, with a certificate. The loop arguments are those of :func:`pid_region`.
    ``to_dict()`` is ``delaystab tune --json``.

    >>> t = tune(Plant.first_order(1.0, 1.0, 0.2), "pi", "abscissa", step=False)
    >>> t.spectral_abscissa < 0, sorted(t.controller)
    (True, ['kd', 'ki', 'kp'])
    """
    data, cols = _native.tune(
        plant,
        controller,
        objective,
        float(ms),
        structure,
        None if gain is None else float(gain),
        None if poles is None else list(poles),
        None if model_delay is None else float(model_delay),
        reference_gain,
        None if filter is None else float(filter),
        bool(step),
    )
    return Tuning(data, cols)
