"""Sweeps that outgrow one machine, on a Dask cluster (``pip install 'delaystab[dask]'``).

The Monte Carlo sweep is cut into shards of sample indices; each sample is seeded by its index
(as in :func:`delaystab.sweep`), each shard's statistics are computed on a worker by the
library (``sweep_shard``), and the partial statistics are merged — so for a seed the result is
**identical** to the single-process :func:`delaystab.sweep`. The region sweep is cut into rows
of the (ζ, ω_n/a) grid and joined in row order. Scheduling is Dask's (``client.map``); nothing
here schedules.

Point it at a real scheduler with ``Client("tcp://scheduler:8786")`` (every worker needs
``delaystab`` installed, the same version); a local test uses
``Client(LocalCluster(n_workers=2, processes=True, threads_per_worker=1))``::

    from dask.distributed import Client, LocalCluster
    client = Client(LocalCluster(n_workers=2, threads_per_worker=1))
    delaystab.dask.sweep("examples/fig6_nominal.toml", 10_000, 0.16, 1, client)

(python/tests/test_dask.py runs exactly this on a LocalCluster.)
"""

from __future__ import annotations

import os
from typing import Any, List, Optional, Sequence, Tuple

from .. import InputError, Region, Sweep, _native

__all__ = ["sweep", "region", "shards"]


def shards(n: int, parts: int) -> List[Tuple[int, int]]:
    """``[start, end)`` ranges covering ``0..n`` in ``parts`` nearly equal pieces (none empty).

    >>> shards(10, 3)
    [(0, 4), (4, 7), (7, 10)]
    """
    if n < 1 or parts < 1:
        raise InputError("shards needs n ≥ 1 and parts ≥ 1")
    parts = min(parts, n)
    q, r = divmod(n, parts)
    out, start = [], 0
    for i in range(parts):
        end = start + q + (1 if i < r else 0)
        out.append((start, end))
        start = end
    return out


def _scenario_text(scenario: Any) -> str:
    """The scenario as TOML text, which the workers rebuild the loop from (a path is read
    here, on the client: the workers need not see the file)."""
    if isinstance(scenario, os.PathLike) or (
        isinstance(scenario, str) and "\n" not in scenario and scenario.endswith(".toml")
    ):
        with open(os.fspath(scenario), encoding="utf-8") as f:
            return f.read()
    if isinstance(scenario, str):
        return scenario
    raise InputError(
        "delaystab.dask.sweep needs the scenario as a TOML path or TOML text (a Loop built in "
        f"code cannot be shipped to the workers), got {type(scenario).__name__}"
    )


def _n_parts(client: Any, chunks: Optional[int]) -> int:
    if chunks is not None:
        return int(chunks)
    try:
        workers = sum(w.get("nthreads", 1) for w in client.scheduler_info()["workers"].values())
    except Exception:  # noqa: BLE001 - a client without scheduler info: a fixed split
        workers = 1
    return max(1, 4 * workers)


# Worker-side tasks: module-level functions so Dask pickles them by reference.
def _sweep_task(text: str, samples: int, spread: float, seed: int, simulate: bool,
                start: int, end: int) -> str:
    lp = _native.Loop.from_toml(text)
    return _native.sweep_shard(lp, samples, spread, seed, simulate, start, end)


def _region_task(zeta: Tuple[float, float, int], wn: Tuple[float, float, int],
                 start: int, end: int) -> str:
    return _native.region_rows(zeta, wn, start, end)


def sweep(scenario: Any, samples: int, spread: float, seed: int, client: Any, *,
          simulate: bool = True, chunks: Optional[int] = None) -> Sweep:
    """Monte Carlo over relative spreads of the plant's parameters on a Dask cluster; equal to
    ``delaystab.sweep(scenario, samples, spread, seed, simulate)`` for the same arguments.

    ``scenario`` is a TOML path or TOML text; ``client`` a ``dask.distributed.Client``;
    ``chunks`` the number of shards (default: 4 per worker thread)."""
    text = _scenario_text(scenario)
    samples, spread, seed = int(samples), float(spread), int(seed)
    # Validate on the client first: a bad input fails here, not on a worker.
    _native.sweep_shard(_native.Loop.from_toml(text), samples, spread, seed, False, 0, 0)
    ranges = shards(samples, _n_parts(client, chunks))
    futures = client.map(
        _sweep_task,
        [text] * len(ranges), [samples] * len(ranges), [spread] * len(ranges),
        [seed] * len(ranges), [bool(simulate)] * len(ranges),
        [a for a, _ in ranges], [b for _, b in ranges],
        pure=False,
    )
    parts = client.gather(futures)
    merged = parts[0]
    for p in parts[1:]:
        merged = _native.sweep_merge(merged, p)
    return Sweep(_native.sweep_finish(merged))


def region(zeta: Sequence[float], wn_over_a: Sequence[float], client: Any, *,
           chunks: Optional[int] = None) -> Region:
    """The exact stabilisability region over a (ζ, ω_n/a) grid given as ``(lo, hi, n)``, rows
    of ω_n/a computed on a Dask cluster and joined in order; equal to
    ``delaystab.region(zeta, wn_over_a)`` (apart from the timing fields)."""
    z = (float(zeta[0]), float(zeta[1]), int(zeta[2]))
    w = (float(wn_over_a[0]), float(wn_over_a[1]), int(wn_over_a[2]))
    _native.region_rows(z, w, 0, 0)  # validate on the client
    ranges = shards(w[2], _n_parts(client, chunks))
    futures = client.map(
        _region_task,
        [z] * len(ranges), [w] * len(ranges),
        [a for a, _ in ranges], [b for _, b in ranges],
        pure=False,
    )
    return Region(_native.region_concat(client.gather(futures)))
