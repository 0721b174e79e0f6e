"""Maps on a real Dask cluster: 2 worker processes on loopback, started and stopped here.

The cluster starts once for the module, within STARTUP_S, and must close within CLOSE_S.
"""

from __future__ import annotations

import os
import signal
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
import zarr
from distributed import Client, LocalCluster

import dlsik
from dlsik import reach

STARTUP_S = 90.0
CLOSE_S = 30.0
SMALL = {"resolution": 0.3, "orientations": 6, "attempts": 3, "chunk": 3}


@pytest.fixture(scope="module")
def client() -> Iterator[Client]:
    t0 = time.monotonic()
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                           dashboard_address=":0", env={"NUMBA_NUM_THREADS": "1"}, death_timeout=STARTUP_S)
    c = Client(cluster, timeout=STARTUP_S)
    try:
        c.wait_for_workers(2, timeout=STARTUP_S)
        assert time.monotonic() - t0 < STARTUP_S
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
def reference(ur5: dlsik.Robot) -> reach.ReachMap:
    return reach.compute(ur5, **SMALL)


def test_workers_are_separate_processes_on_loopback(client: Client) -> None:
    workers = client.scheduler_info()["workers"]
    assert len(workers) == 2 and all(a.startswith("tcp://127.0.0.1:") for a in workers)
    pids = set(client.run(os.getpid).values())
    assert len(pids) == 2 and os.getpid() not in pids


def test_dask_map_in_memory_is_bit_identical(client: Client, ur5: dlsik.Robot, reference: reach.ReachMap) -> None:
    m = reach.compute(ur5, **SMALL, client=client)
    assert m.complete and m.equals(reference)


def test_dask_map_on_disk_is_bit_identical(client: Client, ur5: dlsik.Robot, reference: reach.ReachMap,
                                           tmp_path: Path) -> None:
    m = reach.compute(ur5, **{**SMALL, "chunk": 4}, client=client, out=tmp_path / "map.zarr")
    assert m.complete and m.equals(reference) and reach.load(tmp_path / "map.zarr").equals(reference)


def test_cli_on_a_running_scheduler(client: Client, reference: reach.ReachMap, tmp_path: Path) -> None:
    from click.testing import CliRunner

    from dlsik.cli import main

    args = ["reach", "ur5", "--resolution", "0.3", "--orientations", "6", "--attempts", "3", "--chunk", "3",
            "--scheduler", client.scheduler.address, "--out", str(tmp_path), "--no-progress", "--no-figures"]
    res = CliRunner().invoke(main, args)
    assert res.exit_code == 0, res.output
    assert reach.load(tmp_path / "map.zarr").equals(reference)


@pytest.mark.slow  # starts and stops a cluster of its own: CI runs it
def test_cli_starts_and_stops_its_own_local_cluster(reference: reach.ReachMap, tmp_path: Path) -> None:
    from click.testing import CliRunner

    from dlsik.cli import main

    args = ["reach", "ur5", "--resolution", "0.3", "--orientations", "6", "--attempts", "3", "--chunk", "3",
            "--workers", "2", "--out", str(tmp_path), "--no-progress", "--no-figures"]
    t0 = time.monotonic()
    res = CliRunner().invoke(main, args)
    assert res.exit_code == 0, res.output
    assert reach.load(tmp_path / "map.zarr").equals(reference)
    assert time.monotonic() - t0 < STARTUP_S + CLOSE_S


@pytest.mark.slow  # waits for a killed worker's blocks to be redone: CI runs it
def test_a_worker_killed_mid_run_and_the_map_still_completes(client: Client, ur5: dlsik.Robot, tmp_path: Path) -> None:
    settings = {**SMALL, "resolution": 0.12, "orientations": 4, "chunk": 4}  # 125 blocks of ~0.03 s
    want = reach.compute(ur5, **settings)
    out = tmp_path / "map.zarr"
    pids = sorted(client.run(os.getpid).values())
    result: dict[str, object] = {}

    def run() -> None:
        try:
            result["map"] = reach.compute(ur5, **settings, client=client, out=out)
        except BaseException as exc:  # noqa: BLE001 - reported below
            result["error"] = exc

    thread = threading.Thread(target=run)
    thread.start()
    deadline = time.monotonic() + 60.0
    done = 0
    while time.monotonic() < deadline and done < 10:
        time.sleep(0.05)
        try:
            done = int(np.sum(zarr.open_group(str(out), mode="r")["done"][...]))
        except Exception:  # noqa: BLE001, S112 - not created yet, or a flag being written: poll again
            continue
    os.kill(pids[0], signal.SIGKILL)
    thread.join(timeout=180.0)
    assert not thread.is_alive(), "the map did not finish after a worker was killed"
    assert "error" not in result, result.get("error")
    m = result["map"]
    assert isinstance(m, reach.ReachMap) and m.complete and m.equals(want)
    blocks = int(np.prod([-(-n // 4) for n in want.shape]))
    assert 10 <= done < blocks, f"the kill did not land mid-run ({done} of {blocks} blocks done)"


def test_a_tree_map_on_the_cluster_has_the_local_bytes(client: Client) -> None:
    """A map of one tip of a tree (the other held) travels to the workers and gives the same bytes."""
    path = Path(__file__).resolve().parents[1] / "data" / "dual_panda.urdf"
    tree = dlsik.Robot.from_urdf(path, tip=("left_panda_hand_tcp", "right_panda_hand_tcp"))
    small = {"resolution": 0.25, "bounds": np.array([[0.25, 1.75], [0.25, 1.0], [0.5, 1.0]]), "task": "position",
             "attempts": 2, "chunk": 2, "hold": "right_panda_hand_tcp"}
    local = reach.compute(tree, **small)
    remote = reach.compute(tree, **small, client=client)
    for name in ("reached", "sigma_min", "manipulability", "margin"):
        np.testing.assert_array_equal(getattr(remote, name), getattr(local, name))
    assert remote.attrs["tree"] == local.attrs["tree"]
