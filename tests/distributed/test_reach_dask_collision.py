"""Collision-free maps on a real Dask cluster (2 worker processes on loopback): the same bytes as
the embedded engine, in memory and stored in Zarr."""

from __future__ import annotations

import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from distributed import Client, LocalCluster

import dlsik
from dlsik import reach
from dlsik.geometry import Plane, Scene

STARTUP_S = 90.0
CLOSE_S = 30.0
SMALL = {"resolution": 0.25, "task": "position", "attempts": 4, "chunk": 3}


@pytest.fixture(scope="module")
def client() -> Iterator[Client]:
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                           dashboard_address=":0", env={"NUMBA_NUM_THREADS": "1"}, death_timeout=STARTUP_S)
    c = Client(cluster, timeout=STARTUP_S)
    try:
        c.wait_for_workers(2, timeout=STARTUP_S)
        yield c
    finally:
        t1 = time.monotonic()
        c.close(timeout=CLOSE_S)
        cluster.close(timeout=CLOSE_S)
        assert time.monotonic() - t1 < CLOSE_S + 5.0, "the cluster did not stop in time"


@pytest.fixture(scope="module")
def ur5() -> dlsik.Robot:
    return dlsik.load_robot("ur5")


@pytest.fixture(scope="module")
def table() -> dlsik.Collision:
    return dlsik.Collision(Scene({"table": Plane([0.0, 0.0, -0.03], [0.0, 0.0, 1.0])}), min_distance=0.01)


def _same(a: reach.ReachMap, b: reach.ReachMap) -> bool:
    return all(np.array_equal(getattr(a, k), getattr(b, k), equal_nan=True)
               for k in ("reachability", "solutions", "sigma_min", "manipulability", "margin"))


def test_a_collision_free_map_on_dask_is_bit_identical(client: Client, ur5: dlsik.Robot, table: dlsik.Collision,
                                                       tmp_path: Path) -> None:
    local = reach.compute(ur5, collision=table, **SMALL)
    assert 0 < int((local.solutions > 0).sum()) < int((reach.compute(ur5, **SMALL).solutions > 0).sum())
    assert _same(reach.compute(ur5, collision=table, client=client, **SMALL), local)
    stored = reach.compute(ur5, collision=table, client=client, out=tmp_path / "map.zarr", **SMALL)
    assert _same(stored, local) and reach.load(tmp_path / "map.zarr").attrs["collision"]["enabled"] is True
