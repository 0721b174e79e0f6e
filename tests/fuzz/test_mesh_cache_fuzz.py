"""Fuzz the mesh-fit cache's reader (dlsik.model._mesh_cache): whatever a record holds, reading
it never raises, and what it gives back (if anything) holds every point of the mesh's parts.

Deterministic in CI (``derandomize=True``, a fixed number of examples). ``DLSIK_FUZZ=long``
runs many more with fresh seeds.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from dlsik.model import _mesh_cache, _mesh_fit
from dlsik.model._mesh_pieces import _segment_distance

trimesh = pytest.importorskip("trimesh")

LONG = os.environ.get("DLSIK_FUZZ", "") == "long"
FUZZ = settings(max_examples=2000 if LONG else 40, derandomize=not LONG, deadline=None, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])


@pytest.fixture(scope="module")
def fitted(tmp_path_factory):  # type: ignore[no-untyped-def]
    """(mesh path, key, (V, F), the valid record) of an L of two boxes, fitted once."""
    folder = tmp_path_factory.mktemp("cache")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("DLSIK_CACHE_DIR", str(folder))
        mp.delenv("DLSIK_MESH_CACHE", raising=False)
        yield _fit(folder)


def _fit(folder: Path):  # type: ignore[no-untyped-def]
    a = trimesh.creation.box((0.3, 0.06, 0.06))
    b = trimesh.creation.box((0.06, 0.06, 0.2))
    b.apply_translation((0.12, 0.0, 0.13))
    path = folder / "part.stl"
    trimesh.util.concatenate([a, b]).export(path)
    _mesh_fit.fitted_mesh(str(path), (1.0, 1.0, 1.0), "fuzz")
    key = _mesh_cache.fit_key(str(path), (1.0, 1.0, 1.0))
    record = json.loads((_mesh_cache.cache_folder() / f"{key}.json").read_text())
    V, F, _ = _mesh_fit.load_mesh(str(path), (1.0, 1.0, 1.0), "fuzz")
    return str(path), key, (V, F), record


_numbers = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-10, 10), st.booleans(),
                     st.none(), st.text(max_size=3))


def _check(key: str, mesh, text: str) -> None:  # type: ignore[no-untyped-def]
    where = _mesh_cache.cache_folder() / f"{key}.json"
    where.write_text(text)
    got = _mesh_cache.load(key, *mesh)
    if got is not None:
        for cap, points in zip(*got):
            assert float(_segment_distance(points, cap).max()) <= 0.0


@FUZZ
@given(data=st.data())
def test_a_mutated_record_is_read_safely(fitted, data) -> None:  # type: ignore[no-untyped-def]
    _, key, mesh, record = fitted
    rec = json.loads(json.dumps(record))
    field = data.draw(st.sampled_from(["cuts", "capsules", "key", "version", "format"]))
    if field in ("cuts", "capsules") and rec[field]:
        row = data.draw(st.integers(0, len(rec[field]) - 1))
        col = data.draw(st.integers(0, 6))
        how = data.draw(st.sampled_from(["value", "scale", "drop", "extra"]))
        if how == "value":
            rec[field][row][col] = data.draw(_numbers)
        elif how == "scale":
            rec[field][row][col] *= data.draw(st.floats(0.0, 2.0))
        elif how == "drop":
            del rec[field][row]
        else:
            rec[field].append(list(rec[field][row]))
    else:
        rec[field] = data.draw(_numbers)
    _check(key, mesh, json.dumps(rec))


@FUZZ
@given(text=st.one_of(st.text(max_size=200), st.recursive(st.none() | st.floats() | st.text(max_size=4),
                                                          lambda c: st.lists(c, max_size=4) | st.dictionaries(
                                                              st.text(max_size=8), c, max_size=4)).map(json.dumps)))
def test_any_text_is_read_safely(fitted, text) -> None:  # type: ignore[no-untyped-def]
    _, key, mesh, _ = fitted
    _check(key, mesh, text)


def test_a_deeply_nested_record_is_no_crash(fitted) -> None:  # type: ignore[no-untyped-def]
    _, key, mesh, _ = fitted
    _check(key, mesh, "[" * 100000 + "]" * 100000)


def test_a_number_beyond_float64_is_no_crash(fitted) -> None:  # type: ignore[no-untyped-def]
    _, key, mesh, record = fitted
    rec = json.loads(json.dumps(record))
    rec["capsules"][0][0] = 10 ** 400
    _check(key, mesh, json.dumps(rec))
