"""The cache of mesh fits on disk: a second read gives the same shapes without fitting, and a
record that is stale, damaged or foreign is never believed (the mesh is fitted again)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from dlsik.model import _mesh_cache, _mesh_fit, _mesh_pieces

trimesh = pytest.importorskip("trimesh")


@pytest.fixture
def mesh_path(tmp_path, monkeypatch):
    """An L of two boxes (two parts at least) in a fresh cache folder."""
    monkeypatch.setenv("DLSIK_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.delenv("DLSIK_MESH_CACHE", raising=False)
    a = trimesh.creation.box((0.3, 0.06, 0.06))
    b = trimesh.creation.box((0.06, 0.06, 0.2))
    b.apply_translation((0.12, 0.0, 0.13))
    path = tmp_path / "part.stl"
    trimesh.util.concatenate([a, b]).export(path)
    return str(path)


def _no_fit(*args, **kwargs):  # type: ignore[no-untyped-def]
    raise AssertionError("the mesh was fitted again")


def _record(path: str) -> "object":
    key = _mesh_cache.fit_key(path, (1.0, 1.0, 1.0))
    return _mesh_cache.cache_folder() / f"{key}.json"


def _same(x, y) -> bool:  # type: ignore[no-untyped-def]
    return len(x) == len(y) and all(
        np.array_equal(p[0], q[0]) and np.array_equal(p[1], q[1]) and p[2] == q[2] and p[3] == q[3] and p[4] == q[4]
        for p, q in zip(x, y))


def test_a_second_read_takes_the_record_and_gives_the_same_shapes(mesh_path, monkeypatch) -> None:
    first = _mesh_fit.fitted_mesh(mesh_path, (1.0, 1.0, 1.0), "test")
    assert len(first) >= 2 and _record(mesh_path).is_file()
    monkeypatch.setattr(_mesh_pieces, "fit_pieces", _no_fit)
    assert _same(_mesh_fit.fitted_mesh(mesh_path, (1.0, 1.0, 1.0), "test"), first)


@pytest.mark.parametrize("damage", ["shrink", "garbage", "foreign key", "drop a cut"])
def test_a_bad_record_is_fitted_again(mesh_path, damage) -> None:
    first = _mesh_fit.fitted_mesh(mesh_path, (1.0, 1.0, 1.0), "test")
    where = _record(mesh_path)
    rec = json.loads(where.read_text())
    if damage == "shrink":  # a capsule that no longer holds its part
        rec["capsules"][0][6] *= 0.5
    elif damage == "foreign key":
        rec["key"] = "0" * 64
    elif damage == "drop a cut":
        rec["cuts"] = rec["cuts"][:-1]
    where.write_text("{not json" if damage == "garbage" else json.dumps(rec))
    assert _mesh_cache.load(rec["key"] if damage != "foreign key" else where.stem, *_mesh_fit.load_mesh(
        mesh_path, (1.0, 1.0, 1.0), "test")[:2]) is None
    assert _same(_mesh_fit.fitted_mesh(mesh_path, (1.0, 1.0, 1.0), "test"), first)
    assert json.loads(where.read_text())["capsules"] == json.loads(json.dumps(
        [[*map(float, a), *map(float, b), float(r)] for a, b, r, _, _ in first]))


def test_the_key_follows_the_mesh_the_scale_and_the_fit_parameters(mesh_path, monkeypatch, tmp_path) -> None:
    key = _mesh_cache.fit_key(mesh_path, (1.0, 1.0, 1.0))
    assert _mesh_cache.fit_key(mesh_path, (1.0, 1.0, 2.0)) != key
    gain = _mesh_pieces.MIN_GAIN
    monkeypatch.setattr(_mesh_pieces, "MIN_GAIN", gain * 2)
    assert _mesh_cache.fit_key(mesh_path, (1.0, 1.0, 1.0)) != key
    monkeypatch.setattr(_mesh_pieces, "MIN_GAIN", gain)
    assert _mesh_cache.fit_key(mesh_path, (1.0, 1.0, 1.0)) == key
    other = tmp_path / "other.stl"
    trimesh.creation.box((0.3, 0.06, 0.07)).export(other)
    assert _mesh_cache.fit_key(str(other), (1.0, 1.0, 1.0)) != key


def test_the_cache_can_be_turned_off(mesh_path, monkeypatch) -> None:
    monkeypatch.setenv("DLSIK_MESH_CACHE", "0")
    _mesh_fit.fitted_mesh(mesh_path, (1.0, 1.0, 1.0), "test")
    assert _mesh_cache.cache_folder() is None
    monkeypatch.delenv("DLSIK_MESH_CACHE")
    assert not _record(mesh_path).exists()


def test_a_folder_that_cannot_be_written_is_no_error(mesh_path, monkeypatch, tmp_path) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("a file where the cache folder would be")
    monkeypatch.setenv("DLSIK_CACHE_DIR", str(blocker))
    assert len(_mesh_fit.fitted_mesh(mesh_path, (1.0, 1.0, 1.0), "test")) >= 2
