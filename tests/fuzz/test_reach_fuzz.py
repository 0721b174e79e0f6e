"""Fuzz stored maps: crafted or damaged map folders and killed runs.

Whatever is done to a map's files (random bytes, truncated, emptied or deleted chunks, bytes
flipped, metadata and attributes replaced by other JSON values or by garbage), ``load`` either
raises from the DlsikError tree or returns a map whose every voxel is the reference's or the
fill value of a block not computed; a resumed ``compute`` either raises from the DlsikError
tree or finishes the reference map bit for bit. Nothing is unpickled, nothing allocates more
than the settings imply (no MemoryError). A run killed at a random moment always resumes to
the reference map.

Deterministic in CI (``derandomize=True``, a few examples). ``DLSIK_FUZZ=long`` (``make
fuzz``) runs many more with fresh random seeds.
"""

from __future__ import annotations

import json
import os
import pickle
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any
from unittest import mock

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import dlsik
from dlsik import DlsikError, reach
from dlsik.reach.block import ARRAYS
from dlsik.reach.layout import FILL

LONG = os.environ.get("DLSIK_FUZZ", "") == "long"
FUZZ = settings(max_examples=400 if LONG else 25, derandomize=not LONG, deadline=None, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
KILLS = settings(max_examples=30 if LONG else 3, derandomize=not LONG, deadline=None, database=None,
                 suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
SMALL = {"resolution": 0.3, "orientations": 4, "attempts": 2, "chunk": 3}
CHILD = f"""
import sys
import dlsik
from dlsik import reach
robot = dlsik.load_robot("ur5")
print("ready", flush=True)
reach.compute(robot, **{SMALL!r}, out=sys.argv[1])
"""

JSON = st.recursive(
    st.one_of(st.none(), st.booleans(), st.integers(-2**70, 2**70), st.floats(allow_nan=False, allow_infinity=False),
              st.text(max_size=12), st.sampled_from(["NaN", "float64", "bool", "int32", "object", "numcodecs.pickle"])),
    lambda inner: st.one_of(st.lists(inner, max_size=4), st.dictionaries(st.text(max_size=8), inner, max_size=4)),
    max_leaves=8)


@pytest.fixture(scope="module")
def ur5() -> dlsik.Robot:
    return dlsik.load_robot("ur5")


class Stored:
    """The reference map on disk, in memory, and its files (a short repr for hypothesis' reports)."""

    def __init__(self, out: Path, ref: reach.ReachMap) -> None:
        self.out, self.ref = out, ref
        self.files = sorted(str(p.relative_to(out)) for p in out.rglob("*") if p.is_file())

    def __repr__(self) -> str:
        return f"Stored({str(self.out)!r})"


@pytest.fixture(scope="module")
def stored(ur5: dlsik.Robot, tmp_path_factory: pytest.TempPathFactory) -> Stored:
    out = tmp_path_factory.mktemp("fuzz_ref") / "map.zarr"
    return Stored(out, reach.compute(ur5, **SMALL, out=out))


@contextmanager
def _no_unpickling(everywhere: bool) -> Iterator[None]:
    """Fail if the map's codecs unpickle anything; ``everywhere``: if anything unpickles at all (numba's
    cache of compiled kernels does, legitimately, so a resume is checked at the codec only)."""
    import numcodecs.pickles

    def refuse(*args: Any, **kwargs: Any) -> Any:
        raise AssertionError("a map was unpickled")

    with mock.patch.object(numcodecs.pickles.Pickle, "decode", refuse):
        if not everywhere:
            yield
            return
        with mock.patch.object(pickle, "loads", refuse), mock.patch.object(pickle, "load", refuse), \
                mock.patch.object(pickle, "Unpickler", refuse):
            yield


def _set_path(value: Any, path: list[Any], new: Any) -> Any:
    """``value`` with the item at ``path`` (keys or indices, as far as they go) replaced by ``new``."""
    if not path or not isinstance(value, (dict, list)) or not value:
        return new
    key = path[0]
    if isinstance(value, dict):
        k = sorted(value)[key % len(value)] if isinstance(key, int) else key
        return {**value, k: _set_path(value.get(k), path[1:], new)}
    i = key % len(value) if isinstance(key, int) else 0
    return [*value[:i], _set_path(value[i], path[1:], new), *value[i + 1:]]


@st.composite
def damage(draw: st.DrawFn, files: list[str]) -> list[tuple[str, str, Any]]:
    """One to three edits of a map's files: (file, kind, argument)."""
    edits = []
    for _ in range(draw(st.integers(1, 3))):
        name = draw(st.sampled_from(files))
        if name.endswith("zarr.json"):
            kind = draw(st.sampled_from(["json", "json", "bytes", "truncate", "delete"]))
        else:
            kind = draw(st.sampled_from(["bytes", "truncate", "empty", "delete", "flip", "append"]))
        if kind == "json":
            arg: Any = (draw(st.lists(st.one_of(st.integers(0, 20), st.sampled_from(
                ["attributes", "dlsik_reach", "key", "settings", "grid", "shape", "codecs", "fill_value",
                 "data_type", "chunk_grid", "orientations", "chunk", "format", "zarr_format", "node_type",
                 "chunk_key_encoding"])), max_size=5)), draw(JSON))
        elif kind == "bytes":
            arg = draw(st.binary(max_size=300))
        else:
            arg = draw(st.floats(0.0, 1.0))
        edits.append((name, kind, arg))
    return edits


def _apply(folder: Path, edits: list[tuple[str, str, Any]]) -> None:
    for name, kind, arg in edits:
        p = folder / name
        if not p.exists():
            continue
        data = p.read_bytes()
        if kind == "json":
            try:
                value = json.loads(data)
            except ValueError:
                value = None
            p.write_text(json.dumps(_set_path(value, arg[0], arg[1])))
        elif kind == "bytes":
            p.write_bytes(arg)
        elif kind == "truncate":
            p.write_bytes(data[: int(len(data) * arg)])
        elif kind == "empty":
            p.write_bytes(b"")
        elif kind == "delete":
            p.unlink()
        elif kind == "flip" and data:
            i = min(int(len(data) * arg), len(data) - 1)
            p.write_bytes(data[:i] + bytes([data[i] ^ 0x5A]) + data[i + 1:])
        elif kind == "append":
            p.write_bytes(data + bytes(range(int(255 * arg))))


def _voxels_are_the_reference_or_fill(m: reach.ReachMap, ref: reach.ReachMap) -> None:
    assert m.shape == ref.shape and set(m.arrays) == set(ARRAYS)
    for name, (dt, _) in ARRAYS.items():
        got, want = m.arrays[name], ref.arrays[name]
        assert got.dtype == want.dtype and got.shape == want.shape
        same = (got == want) | (np.isnan(got) & np.isnan(want)) if dt == "float64" else got == want
        fill = np.isnan(got) if dt == "float64" else got == FILL[dt]
        assert np.all(same | fill), name
    if m.complete:
        assert m.equals(ref)


def _copy(src: Path) -> tuple[Path, str]:
    tmp = tempfile.mkdtemp(prefix="dlsik_reach_fuzz_")
    shutil.copytree(src, Path(tmp) / "map.zarr")
    return Path(tmp) / "map.zarr", tmp


@FUZZ
@given(data=st.data())
def test_load_of_a_crafted_map_is_the_map_or_a_clean_error(stored: Stored,
                                                           data: st.DataObject) -> None:
    src, ref, files = stored.out, stored.ref, stored.files
    folder, tmp = _copy(src)
    try:
        _apply(folder, data.draw(damage(files)))
        with _no_unpickling(everywhere=True):
            try:
                m = reach.load(folder)
            except DlsikError:
                return
        _voxels_are_the_reference_or_fill(m, ref)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


@FUZZ
@given(data=st.data())
def test_resume_of_a_crafted_map_finishes_it_or_refuses(ur5: dlsik.Robot,
                                                        stored: Stored,
                                                        data: st.DataObject) -> None:
    src, ref, files = stored.out, stored.ref, stored.files
    folder, tmp = _copy(src)
    try:
        _apply(folder, data.draw(damage(files)))
        with _no_unpickling(everywhere=False):
            try:
                m = reach.compute(ur5, **SMALL, out=folder)
            except DlsikError:
                return
        assert m.complete and m.equals(ref)
        assert reach.load(folder).equals(ref)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


@KILLS
@given(delay=st.floats(0.0, 1.5))
def test_a_run_killed_at_any_moment_resumes_to_the_reference(ur5: dlsik.Robot,
                                                             stored: Stored,
                                                             delay: float) -> None:
    tmp = Path(tempfile.mkdtemp(prefix="dlsik_reach_kill_"))
    try:
        out = tmp / "map.zarr"
        proc = subprocess.Popen([sys.executable, "-c", CHILD, str(out)], stdout=subprocess.PIPE, text=True)
        assert proc.stdout is not None and proc.stdout.readline().strip() == "ready"
        time.sleep(delay)
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=30)
        m = reach.compute(ur5, **SMALL, out=out)
        assert m.complete and m.equals(stored.ref)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
