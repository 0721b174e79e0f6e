"""Crash-safe maps with real processes: a run killed (SIGKILL) at any moment of its creation leaves no
folder a later run refuses; two processes racing for one map never both write it; a writer's lock
dies with it."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

import dlsik
from dlsik import reach
from dlsik.reach._lock import WriterLock

SMALL = {"resolution": 0.3, "orientations": 6, "attempts": 3, "chunk": 3}
READY_S = 180.0  # [s] a child's imports under load
EXIT_BUSY = 5
CHILD = f"""
import os, sys, time
import dlsik
from dlsik import reach
robot = dlsik.load_robot("ur5")
out, go = sys.argv[1], sys.argv[2]
print("ready", flush=True)
while go and not os.path.exists(go):
    time.sleep(0.0005)
try:
    reach.compute(robot, **{SMALL!r}, out=out)
except reach.MapBusyError as exc:
    print("busy:", exc, flush=True)
    sys.exit({EXIT_BUSY})
print("done", flush=True)
"""
HOLDER = """
import sys, time
from dlsik.reach._lock import WriterLock
lock = WriterLock(sys.argv[1])
print("locked", flush=True)
time.sleep(600)
"""


@pytest.fixture(scope="module")
def reference() -> reach.ReachMap:
    return reach.compute(dlsik.load_robot("ur5"), **SMALL)


def _start(code: str, *args: str) -> subprocess.Popen[str]:
    return subprocess.Popen([sys.executable, "-c", code, *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, env=os.environ.copy())


def _wait_line(proc: subprocess.Popen[str], want: str) -> None:
    t0 = time.monotonic()
    assert proc.stdout is not None
    line = proc.stdout.readline()
    assert line.strip() == want, f"child said {line!r}: {proc.stderr.read() if proc.stderr else ''}"
    assert time.monotonic() - t0 < READY_S


def _leftovers(out: Path) -> list[str]:
    return sorted(p.name for p in out.parent.iterdir() if p.name.startswith(f".{out.name}.creating-"))


def _wait_for_creation(proc: subprocess.Popen[str], folder: Path) -> None:
    """Return as soon as the child puts anything into ``folder`` (the start of the map's creation)."""
    deadline = time.monotonic() + READY_S
    while not any(folder.iterdir()):
        assert proc.poll() is None and time.monotonic() < deadline, "the child never started the map"
        time.sleep(0.0002)


@pytest.mark.parametrize("delay", [0.0, 0.002, 0.005, 0.01, 0.02, 0.04, 0.08])
def test_a_run_killed_while_creating_the_map_resumes(reference: reach.ReachMap, tmp_path: Path, delay: float) -> None:
    out = tmp_path / "map.zarr"
    proc = _start(CHILD, str(out), "")
    _wait_line(proc, "ready")
    _wait_for_creation(proc, tmp_path)
    time.sleep(delay)
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=30)
    if out.exists():  # whole or not at all: a folder at the map's path is a map, perhaps partial
        assert reach.load(out).shape == reference.shape
    m = reach.compute(dlsik.load_robot("ur5"), **SMALL, out=out)
    assert m.complete and m.equals(reference)
    assert _leftovers(out) == [] and not (tmp_path / "map.zarr.lock").exists()


@pytest.mark.parametrize("round_", [0, 1])
def test_two_processes_racing_for_one_map(reference: reach.ReachMap, tmp_path: Path, round_: int) -> None:
    out, go = tmp_path / "map.zarr", tmp_path / "go"
    procs = [_start(CHILD, str(out), str(go)) for _ in range(2)]
    for p in procs:
        _wait_line(p, "ready")
    go.touch()
    results = [(p.wait(timeout=300), p.stdout.read() if p.stdout else "", p.stderr.read() if p.stderr else "")
               for p in procs]
    codes = sorted(code for code, _, _ in results)
    assert codes in ([0, 0], [0, EXIT_BUSY]), results
    for code, stdout, _ in results:
        if code == EXIT_BUSY:  # the winner may not have written its name into the lock yet
            assert ("being written by another live process (pid" in stdout
                    or "being written by another live process (a process that has not yet written its name" in stdout)
    again = reach.compute(dlsik.load_robot("ur5"), **SMALL, out=out)
    assert again.stats is not None and again.stats.blocks == 0 and again.equals(reference)


def test_a_live_writer_is_refused_and_its_lock_dies_with_it(reference: reach.ReachMap, tmp_path: Path) -> None:
    out = tmp_path / "map.zarr"
    holder = _start(HOLDER, str(out))
    try:
        _wait_line(holder, "locked")
        with pytest.raises(reach.MapBusyError, match=rf"being written by another live process \(pid {holder.pid} on "
                                                     r"host '.*', since .*; lock '.*map.zarr.lock'\)"):
            reach.compute(dlsik.load_robot("ur5"), **SMALL, out=out)
    finally:
        holder.send_signal(signal.SIGKILL)
        holder.wait(timeout=30)
    assert (tmp_path / "map.zarr.lock").exists()  # left by the killed holder: stale, taken below
    assert reach.compute(dlsik.load_robot("ur5"), **SMALL, out=out).equals(reference)


def test_two_writers_in_one_process_are_refused(tmp_path: Path) -> None:
    first = WriterLock(tmp_path / "map.zarr")
    try:
        with pytest.raises(reach.MapBusyError, match=rf"pid {os.getpid()} on host"):
            WriterLock(tmp_path / "map.zarr")
    finally:
        first.release()
    WriterLock(tmp_path / "map.zarr").release()
    assert not (tmp_path / "map.zarr.lock").exists()
