"""Where a map's blocks go: memory (:class:`MemorySink`) or a Zarr group on disk (:class:`ZarrSink`).

A Zarr map ``map.zarr`` holds every array of :data:`dlsik.reach.block.ARRAYS` on axes
(x, y, z[, orientation | quantile]), chunked by the map's blocks, the voxel centres ``x``,
``y``, ``z``, the orientation set ``rotations`` (O, 3, 3), and ``done`` (one flag per block,
each its own chunk) written after the block's data. A restarted run skips the blocks marked
done and recomputes the others (a block cut off mid-write is rewritten whole, with the same
bytes). The attribute ``dlsik_reach`` records the robot, grid, orientation set, solver
settings and versions; its ``key`` must match for a run to resume: a map is never overwritten
by a run with different settings. Blocks write disjoint chunks, so workers may write at once.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from dlsik.errors import DlsikError, InputError
from dlsik.reach.block import ARRAYS, BlockResult
from dlsik.reach.grid import Grid
from dlsik.reach.metrics import QUANTILES

__all__ = ["FILL", "MapMismatchError", "MemorySink", "ZarrSink", "import_zarr"]

FILL = {"float64": np.nan, "int32": -1, "bool": False}  # values of a voxel whose block is not computed


class MapMismatchError(InputError):
    """An existing map was made with other settings (or is not a dlsik map)."""


def import_zarr() -> Any:
    """The zarr module, or a DlsikError saying which extra to install."""
    try:
        import zarr
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise DlsikError("writing a map needs zarr: pip install 'dlsik[distributed]'") from exc
    return zarr


def _trailing(kind: str | None, orientations: int) -> tuple[int, ...]:
    return () if kind is None else ((orientations,) if kind == "orientation" else (len(QUANTILES),))


class MemorySink:
    """A map held in numpy arrays; every block is pending."""

    def __init__(self, grid: Grid, orientations: int) -> None:
        self.arrays = {name: np.full(grid.shape + _trailing(kind, orientations), FILL[dt], dtype=dt)
                       for name, (dt, kind) in ARRAYS.items()}
        self.done = np.zeros(grid.blocks_shape, dtype=bool)

    def write(self, result: BlockResult) -> None:
        for name, arr in result.arrays.items():
            self.arrays[name][result.block.slices] = arr
        self.done[result.block.index] = True


class ZarrSink:
    """A map stored in the Zarr group at ``path`` (created, or opened to resume)."""

    def __init__(self, path: str | Path, grid: Grid, rotations: np.ndarray, attrs: dict[str, Any]) -> None:
        self.path = str(path)
        zarr = import_zarr()
        try:
            where = Path(self.path)
            if where.exists() and not (where.is_dir() and not any(where.iterdir())):  # an empty folder is new
                self.group = _open_existing(zarr, self.path)
                _check_key(self.path, dict(self.group.attrs), attrs["key"])
            else:
                self.group = _create(zarr, self.path, grid, rotations, attrs)
        except OSError as exc:
            raise InputError(f"out: expected a writable directory for {self.path!r}, got "
                             f"{type(exc).__name__}: {exc.strerror or exc}") from exc
        self.done = np.asarray(self.group["done"][...], dtype=bool)
        self._handles = array_handles(self.group)  # opened once: each lookup reads metadata

    def write(self, result: BlockResult) -> None:
        write_block(self._handles, result)
        self.done[result.block.index] = True

    def mark_complete(self) -> None:
        meta = dict(self.group.attrs["dlsik_reach"])
        meta["complete"] = True
        self.group.attrs["dlsik_reach"] = meta

    @property
    def arrays(self) -> dict[str, np.ndarray]:
        return {name: np.asarray(self.group[name][...]) for name in ARRAYS}


def _open_existing(zarr: Any, path: str) -> Any:
    try:
        return zarr.open_group(path, mode="r+")
    except zarr.errors.GroupNotFoundError:
        raise MapMismatchError(f"out: expected a dlsik map or a new directory, got {path!r}, which holds "
                               "other data; choose another directory") from None


def array_handles(group: Any) -> dict[str, Any]:
    """The group's data arrays and ``done``, by name."""
    return {name: group[name] for name in (*ARRAYS, "done")}


def write_block(handles: dict[str, Any], result: BlockResult) -> None:
    """Write a block's arrays, then its done flag (so a flag always means whole data)."""
    for name, arr in result.arrays.items():
        handles[name][result.block.slices] = arr
    handles["done"][result.block.index] = True


def open_for_block(path: str) -> dict[str, Any]:
    """Handles of the map at ``path`` for writing blocks (on a worker)."""
    return array_handles(import_zarr().open_group(path, mode="r+"))


def _create(zarr: Any, path: str, grid: Grid, rotations: np.ndarray, attrs: dict[str, Any]) -> Any:
    group = zarr.open_group(path, mode="a")
    O = rotations.shape[0]
    for name, (dt, kind) in ARRAYS.items():
        trailing = _trailing(kind, O)
        group.create_array(name, shape=grid.shape + trailing, chunks=grid.block_shape + trailing, dtype=dt,
                           fill_value=FILL[dt], dimension_names=("x", "y", "z") + (("o",) if kind == "orientation"
                           else ("quantile",) if kind else ()))
    for name, values in (("x", grid.x), ("y", grid.y), ("z", grid.z)):
        group.create_array(name, shape=values.shape, dtype="float64", dimension_names=(name,))[...] = values
    group.create_array("rotations", shape=rotations.shape, dtype="float64")[...] = rotations
    group.create_array("done", shape=grid.blocks_shape, chunks=(1, 1, 1), dtype="bool", fill_value=False)
    group.attrs["dlsik_reach"] = attrs
    return group


def _check_key(path: str, found: dict[str, Any], key: dict[str, Any]) -> None:
    meta = found.get("dlsik_reach")
    if not isinstance(meta, dict) or "key" not in meta:
        raise MapMismatchError(f"out: expected a dlsik map or a new directory, got {path!r}, which holds "
                               "other data; choose another directory")
    old = json.loads(json.dumps(meta["key"]))
    new = json.loads(json.dumps(key))
    if old != new:
        diffs = _differences(old, new)
        raise MapMismatchError(f"out: the map at {path!r} was made with other settings ({'; '.join(diffs)}); "
                               "it is never overwritten: use another directory or delete it")


def _differences(old: dict[str, Any], new: dict[str, Any], prefix: str = "") -> list[str]:
    out = []
    for k in sorted(set(old) | set(new)):
        a, b = old.get(k), new.get(k)
        if isinstance(a, dict) and isinstance(b, dict):
            out += _differences(a, b, f"{prefix}{k}.")
        elif a != b:
            out.append(f"{prefix}{k}: stored {a!r}, asked {b!r}")
    return out
