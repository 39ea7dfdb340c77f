"""delaystab.dask on a real dask.distributed LocalCluster (2 worker processes, 1 thread each):
for the same seed the sharded sweep equals the single-process sweep exactly (second route: the
library's own one-process sweep), and the row-sharded region equals the whole-grid region."""

from pathlib import Path

import pytest

import delaystab as ds
import delaystab.dask as dsd

distributed = pytest.importorskip("dask.distributed")

ROOT = Path(__file__).resolve().parents[2]
SCENARIO = ROOT / "examples" / "fig6_nominal.toml"
STATIC = """
[plant]
transfer = "1/(s-1)"
delay = 0.2
[controller]
type = "static"
gain = 2.0
[[input]]
kind = "reference"
at = 0.0
value = 1.0
[simulation]
t_end = 8.0
"""


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(
        n_workers=2, processes=True, threads_per_worker=1, dashboard_address=None
    )
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


def test_dask_sweep_equals_the_local_sweep(client):
    """Source: second route — `delaystab.sweep` in one process, same seed."""
    local = ds.sweep(str(SCENARIO), samples=37, spread=0.16, seed=7, simulate=False)
    for chunks in (None, 5):
        remote = dsd.sweep(SCENARIO, 37, 0.16, 7, client, simulate=False, chunks=chunks)
        assert remote.to_dict() == local.to_dict()
    assert isinstance(remote, ds.Sweep)


def test_dask_sweep_with_simulation_from_toml_text(client):
    """Source: second route, with the settling-time statistics (simulated samples)."""
    local = ds.sweep(STATIC, samples=12, spread=0.1, seed=3, simulate=True)
    remote = dsd.sweep(STATIC, 12, 0.1, 3, client, chunks=4)
    assert remote.to_dict() == local.to_dict()


def test_dask_region_equals_the_whole_grid(client):
    """Source: second route — `delaystab.region` on the whole grid in one process."""
    zeta, wn = (0.2, 1.5, 5), (1.5, 10.0, 7)
    local = ds.region(zeta, wn).to_dict()
    remote = dsd.region(zeta, wn, client, chunks=3).to_dict()
    for d in (local, remote):
        d.pop("seconds", None)
        d.pop("threads", None)
    assert remote == local


def test_dask_bad_inputs_fail_on_the_client(client):
    with pytest.raises(ds.InputError):
        dsd.sweep(SCENARIO, 10, 1.5, 1, client)  # spread must be in [0, 1)
    with pytest.raises(ds.InputError):
        dsd.sweep(ds.Loop.static(ds.Plant("1/(s-1)"), 2.0), 10, 0.1, 1, client)
    with pytest.raises(ds.InputError):
        dsd.region((0.2, 1.5, 0), (1.5, 10.0, 3), client)
    assert dsd.shards(5, 9) == [(0, 1), (1, 2), (2, 3), (3, 4), (4, 5)]
