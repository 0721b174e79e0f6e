"""Where a map's blocks go: memory (:class:`MemorySink`) or a Zarr group on disk (:class:`ZarrSink`).

A Zarr map ``map.zarr`` holds every array of :data:`dlsik.reach.block.ARRAYS` on axes
(x, y, z[, orientation | quantile]), chunked by the map's blocks, the voxel centres ``x``,
``y``, ``z``, the orientation set ``rotations`` (O, 3, 3), ``checksums`` and ``done`` (per
block, each its own chunk) written in that order after the block's data. The attribute
``dlsik_reach`` records the robot, grid, orientation set, solver settings and versions; its
``key`` must match for a run to resume: a map is never overwritten by a run with different
settings. Blocks write disjoint chunks, so workers may write at once.

Crash safety: a map is built in a hidden sibling folder and renamed into place, so a folder
at the map's path is always a whole map; one process at a time writes it (the lock of
:mod:`dlsik.reach._lock`); a resume checks the layout field by field
(:mod:`dlsik.reach.layout`) and every block against its checksums
(:mod:`dlsik.reach.integrity`), and recomputes the blocks found damaged.
"""

from __future__ import annotations

import json
import logging
import os
import secrets
import shutil
from pathlib import Path
from typing import Any

import numpy as np

from dlsik.errors import DlsikError
from dlsik.reach import integrity
from dlsik.reach._lock import WriterLock
from dlsik.reach.block import ARRAYS, BlockResult
from dlsik.reach.errors import MapAccessError, MapDamagedError, MapMismatchError
from dlsik.reach.grid import Grid
from dlsik.reach.layout import FILL, ArraySpec, array_specs, check_array_meta, read_json, trailing

__all__ = ["FILL", "MapMismatchError", "MemorySink", "ZarrSink", "import_zarr", "open_for_block", "open_handles",
           "write_block"]

log = logging.getLogger("dlsik.reach")
_COORDS = ("x", "y", "z", "rotations")


def import_zarr() -> Any:
    """The zarr module, or a DlsikError saying which extra to install."""
    try:
        import zarr
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise DlsikError("writing a map needs zarr: pip install 'dlsik[distributed]'") from exc
    return zarr


class MemorySink:
    """A map held in numpy arrays; every block is pending."""

    def __init__(self, grid: Grid, orientations: int) -> None:
        self.arrays = {name: np.full(grid.shape + trailing(kind, orientations), FILL[dt], dtype=dt)
                       for name, (dt, kind) in ARRAYS.items()}
        self.done = np.zeros(grid.blocks_shape, dtype=bool)
        self.repaired: list[str] = []

    def write(self, result: BlockResult) -> None:
        for name, arr in result.arrays.items():
            self.arrays[name][result.block.slices] = arr
        self.done[result.block.index] = True

    def close(self) -> None:
        """Nothing to let go of."""


class ZarrSink:
    """A map stored in the Zarr group at ``path`` (created, or opened to resume), written by this process only.

    ``repaired``: what the opening found damaged and will recompute (one line each).
    """

    def __init__(self, path: str | Path, grid: Grid, rotations: np.ndarray, attrs: dict[str, Any]) -> None:
        zarr = import_zarr()
        self.folder = Path(path).absolute()
        self.path = str(path)
        self.specs = array_specs(grid.shape, grid.block_shape, grid.blocks_shape, rotations.shape[0])
        self.repaired: list[str] = []
        try:
            self.folder.parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise _access(self.folder, exc) from exc
        self._lock = WriterLock(self.folder)
        try:
            self._open(zarr, grid, rotations, attrs)
        except BaseException:
            self._lock.release()
            raise

    def _open(self, zarr: Any, grid: Grid, rotations: np.ndarray, attrs: dict[str, Any]) -> None:
        blocks = list(grid.blocks())
        try:
            fresh = _is_new(self.folder) and _create(zarr, self.folder, grid, rotations, attrs, self.specs)
            if not fresh:
                _check_existing(self.folder, attrs["key"], self.specs)
            self._handles = open_handles(zarr, self.folder, "r+", (*ARRAYS, *_COORDS, "checksums", "done"))
            if fresh:
                self.done = np.zeros(grid.blocks_shape, dtype=bool)
                return
            for debris in self.folder.glob(".zarr.json.*"):  # a replacement cut off by a kill (we hold the lock)
                debris.unlink()
            self.repaired = _repair_coordinates(self.folder, self._handles, self.specs, grid, rotations)
            done, damaged, _ = integrity.verify(self.folder, self._handles, self.specs, blocks)
            self.repaired += [f"block {i}: {why}" for i, why in sorted(damaged.items())]
            integrity.clear_blocks(self.folder, self.specs, [b for b in blocks if not done[b.index]])
        except DlsikError:
            raise
        except OSError as exc:
            raise _access(self.folder, exc) from exc
        self.done = done
        if self.repaired:
            log.warning("%s: recomputing what is damaged: %s", self.path, "; ".join(self.repaired))

    def write(self, result: BlockResult) -> None:
        write_block(self._handles, result)
        self.done[result.block.index] = True

    def mark_complete(self) -> None:
        """Set ``complete`` in the group's attributes (the file replaced at once, never half written)."""
        meta = read_json(self.folder / "zarr.json", "map")
        meta["attributes"]["dlsik_reach"]["complete"] = True
        _write_json(self.folder / "zarr.json", meta)

    def close(self) -> None:
        """Let another process write the map."""
        self._lock.release()

    @property
    def arrays(self) -> dict[str, np.ndarray]:
        return {name: np.asarray(self._handles[name][...]) for name in ARRAYS}


def _access(folder: Path, exc: OSError) -> MapAccessError:
    return MapAccessError(f"out: expected a writable directory for {str(folder)!r}, got "
                          f"{type(exc).__name__}: {exc.strerror or exc}"
                          + (f" ({exc.filename!r})" if exc.filename else ""))


def _is_new(folder: Path) -> bool:
    """True when ``folder`` does not exist or is an empty directory (both become a new map)."""
    try:
        return not any(folder.iterdir())
    except FileNotFoundError:
        return True
    except NotADirectoryError:
        raise MapMismatchError(f"out: expected a dlsik map or a new directory, got {str(folder)!r}, which is a "
                               "file; choose another directory") from None


def open_handles(zarr: Any, folder: Path, mode: str, names: tuple[str, ...]) -> dict[str, Any]:
    """The arrays ``names`` of the map at ``folder`` (its layout already checked), or MapDamagedError."""
    try:
        group = zarr.open_group(str(folder), mode=mode)
        return {name: group[name] for name in names}
    except OSError:
        raise
    except Exception as exc:  # noqa: BLE001 - whatever zarr makes of a layout it cannot open
        raise MapDamagedError(f"map: zarr cannot open the map at {str(folder)!r} ({type(exc).__name__}: "
                              f"{str(exc)[:200]})") from None


def array_handles(group: Any) -> dict[str, Any]:
    """The group's data arrays, ``checksums`` and ``done``, by name (what a block writes)."""
    return {name: group[name] for name in (*ARRAYS, "checksums", "done")}


def write_block(handles: dict[str, Any], result: BlockResult) -> None:
    """Write a block's arrays, then its checksums, then its done flag (a flag means whole, checked data)."""
    for name, arr in result.arrays.items():
        handles[name][result.block.slices] = arr
    handles["checksums"][result.block.index] = integrity.block_digests(result)
    handles["done"][result.block.index] = True


def open_for_block(path: str) -> dict[str, Any]:
    """Handles of the map at ``path`` for writing blocks (on a worker)."""
    return array_handles(import_zarr().open_group(path, mode="r+"))


def _write_json(path: Path, value: Any) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}-{secrets.token_hex(4)}")
    tmp.write_text(json.dumps(value, indent=2, allow_nan=False), encoding="utf-8")
    os.replace(tmp, path)


def _create(zarr: Any, folder: Path, grid: Grid, rotations: np.ndarray, attrs: dict[str, Any],
            specs: dict[str, ArraySpec]) -> bool:
    """Build the map in a hidden sibling folder and rename it to ``folder``; False if another made it first."""
    from zarr.codecs import ZstdCodec

    for stale in folder.parent.glob(f".{folder.name}.creating-*"):  # left by a killed creator (we hold the lock)
        shutil.rmtree(stale, ignore_errors=True)
    tmp = folder.with_name(f".{folder.name}.creating-{os.getpid()}-{secrets.token_hex(4)}")
    try:
        group = zarr.open_group(str(tmp), mode="w-")
        for name, spec in specs.items():
            group.create_array(name, shape=spec.shape, chunks=spec.chunks, dtype=spec.dtype,
                               fill_value=FILL[spec.dtype], compressors=ZstdCodec(level=0, checksum=False),
                               dimension_names=spec.dims)
        values = {"x": grid.x, "y": grid.y, "z": grid.z, "rotations": rotations}
        for name in _COORDS:
            group[name][...] = values[name]
        group.attrs["dlsik_reach"] = attrs
        try:
            os.rename(tmp, folder)  # atomic; replaces an empty directory
        except OSError as exc:
            if _is_new(folder):
                raise
            log.info("%s: created meanwhile by another process (%s); opening it", folder, exc.strerror)
            return False
        return True
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def _check_existing(folder: Path, key: dict[str, Any], specs: dict[str, ArraySpec]) -> None:
    """Refuse a folder that is not a map of these settings, or whose layout is damaged (field by field)."""
    if not (folder / "zarr.json").is_file():
        raise _other_data(folder)
    meta = read_json(folder / "zarr.json", "map")
    found = meta.get("attributes") if isinstance(meta, dict) else None
    info = found.get("dlsik_reach") if isinstance(found, dict) else None
    if not isinstance(info, dict) or not isinstance(info.get("key"), dict) or meta.get("node_type") != "group":
        raise _other_data(folder)
    if meta.get("zarr_format") != 3:
        raise MapDamagedError(f"map: expected zarr_format 3 in {str(folder / 'zarr.json')!r}, got "
                              f"{_short(meta.get('zarr_format'))}")
    _check_key(str(folder), info["key"], key)
    for name, spec in specs.items():
        check_array_meta(folder, name, spec)


def _other_data(folder: Path) -> MapMismatchError:
    return MapMismatchError(f"out: expected a dlsik map or a new directory, got {str(folder)!r}, which holds "
                            "other data; choose another directory")


def _repair_coordinates(folder: Path, handles: dict[str, Any], specs: dict[str, ArraySpec], grid: Grid,
                        rotations: np.ndarray) -> list[str]:
    """Rewrite ``x``, ``y``, ``z`` or ``rotations`` when they are not those of the settings (bit for bit)."""
    want = {"x": grid.x, "y": grid.y, "z": grid.z, "rotations": rotations}
    fixed = []
    for name in _COORDS:
        got, why = integrity.read_single(folder, handles[name], name, specs[name])
        if got is None or not np.array_equal(got, want[name]):
            handles[name][...] = want[name]
            fixed.append(f"{name}: {why or 'values differ from the settings'}")
    return fixed


def _check_key(path: str, old: Any, key: dict[str, Any]) -> None:
    new = json.loads(json.dumps(key))
    if old != new:
        diffs = _differences(old, new)
        raise MapMismatchError(f"out: the map at {path!r} was made with other settings ({'; '.join(diffs)}); "
                               "it is never overwritten: use another directory or delete it")


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


def _differences(old: dict[str, Any], new: dict[str, Any], prefix: str = "") -> list[str]:
    out = []
    for k in sorted(set(old) | set(new)):
        a, b = old.get(k), new.get(k)
        if isinstance(a, dict) and isinstance(b, dict):
            out += _differences(a, b, f"{prefix}{k}.")
        elif a != b:
            out.append(f"{prefix}{k}: stored {_short(a)}, asked {b!r}")
    return out

