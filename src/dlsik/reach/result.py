"""The named result of a map, :class:`ReachMap`, and :func:`load` of a stored one."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from dlsik._typing import FloatArray
from dlsik.errors import InputError
from dlsik.reach.errors import MapDamagedError
from dlsik.reach.settings import DEFAULT_MEMORY_LIMIT, ReachSettings, make_settings
from dlsik.validation import check_array, check_int

__all__ = ["ReachMap", "RunStats", "load"]


@dataclass(frozen=True)
class RunStats:
    """What a run cost: ``blocks`` computed and ``skipped`` (already stored), ``targets`` solved,
    ``seconds`` of wall clock, ``block_seconds`` summed over the blocks where they ran;
    ``repaired``: what a resume found damaged and recomputed, one line each."""

    blocks: int
    skipped: int
    targets: int
    seconds: float
    block_seconds: float
    repaired: tuple[str, ...] = ()

    @property
    def throughput(self) -> float:
        """Targets solved per second of wall clock [1/s] (0 when nothing ran)."""
        return self.targets / self.seconds if self.seconds > 0 and self.targets else 0.0


@dataclass(frozen=True)
class ReachMap:
    """A reachability and singularity map on the voxel centres ``x`` (nx,), ``y``, ``z`` [m].

    Per voxel, arrays of shape (nx, ny, nz): ``reachability`` (fraction of the O orientations
    reached, [0, 1]), ``solutions`` (how many), ``in_band`` (how many of them have
    sigma_min < eps), the medians ``sigma_min``, ``manipulability``, ``margin`` (NaN where no
    solution) and their quantiles ``*_quantiles`` (nx, ny, nz, 5) at (0, 1/4, 1/2, 3/4, 1);
    ``reached`` (nx, ny, nz, O) per orientation of ``rotations`` (O, 3, 3). See
    :mod:`dlsik.reach.metrics` for the measures. Blocks not computed (``complete`` False)
    hold NaN, -1 and False. ``attrs``: robot, grid, orientation set, solver, versions.
    """

    x: FloatArray
    y: FloatArray
    z: FloatArray
    rotations: FloatArray
    arrays: dict[str, np.ndarray] = field(repr=False)
    settings: ReachSettings
    attrs: dict[str, Any] = field(repr=False)
    complete: bool
    stats: RunStats | None = None

    def _array(self, name: str) -> np.ndarray:
        return self.arrays[name]

    reachability = property(lambda self: self._array("reachability"), doc="(nx, ny, nz) fraction reached [0, 1]")
    solutions = property(lambda self: self._array("solutions"), doc="(nx, ny, nz) orientations reached (int32)")
    in_band = property(lambda self: self._array("in_band"), doc="(nx, ny, nz) solutions with sigma_min < eps")
    sigma_min = property(lambda self: self._array("sigma_min"), doc="(nx, ny, nz) median sigma_min, NaN if none")
    manipulability = property(lambda self: self._array("manipulability"), doc="(nx, ny, nz) median manipulability")
    margin = property(lambda self: self._array("margin"), doc="(nx, ny, nz) median joint-limit margin [0, 0.5]")
    sigma_min_quantiles = property(lambda self: self._array("sigma_min_quantiles"), doc="(nx, ny, nz, 5)")
    manipulability_quantiles = property(lambda self: self._array("manipulability_quantiles"), doc="(nx, ny, nz, 5)")
    margin_quantiles = property(lambda self: self._array("margin_quantiles"), doc="(nx, ny, nz, 5)")
    reached = property(lambda self: self._array("reached"), doc="(nx, ny, nz, O) bool per orientation")

    @property
    def shape(self) -> tuple[int, int, int]:
        return (self.x.size, self.y.size, self.z.size)

    def equals(self, other: ReachMap) -> bool:
        """Bit-identical arrays, grid and orientation set (NaN equal to NaN)."""
        same = all(np.array_equal(getattr(self, a), getattr(other, a)) for a in ("x", "y", "z", "rotations"))
        return same and self.arrays.keys() == other.arrays.keys() and all(
            np.array_equal(v, other.arrays[k], equal_nan=v.dtype.kind == "f") for k, v in self.arrays.items())


def load(path: str | Path, *, memory_limit: int = DEFAULT_MEMORY_LIMIT) -> ReachMap:
    """The map stored at ``path`` (a ``map.zarr`` directory written by :func:`dlsik.reach.compute`).

    A map may come from anyone: its attributes and the metadata of every array are checked
    field by field against what its settings imply, its size against ``memory_limit``
    [bytes] and each chunk file's size before anything is allocated; every computed block
    is checked against its checksums.

    Raises:
        InputError: not a map folder, not a dlsik map, or a map over ``memory_limit``;
        MapDamagedError: a damaged or crafted map (naming what), including damaged blocks
            (a run of ``compute`` with the same settings and ``out`` recomputes them).
    """
    from dlsik.reach.compute import FORMAT
    from dlsik.reach.integrity import read_single, verify
    from dlsik.reach.layout import array_specs, check_array_meta, read_json
    from dlsik.reach.store import import_zarr, open_handles

    zarr = import_zarr()
    memory_limit = check_int(memory_limit, "memory_limit", low=1)
    folder = Path(path)
    if not (folder / "zarr.json").is_file():
        raise InputError(f"path: expected a map.zarr directory, got {str(path)!r}, which has no zarr.json")
    group_meta = read_json(folder / "zarr.json", "map")
    meta = _dlsik_attrs(group_meta, str(path))
    if group_meta.get("zarr_format") != 3 or group_meta.get("node_type") != "group":
        raise MapDamagedError(f"path: expected a zarr (v3) group in {str(path)!r}, got zarr_format "
                              f"{group_meta.get('zarr_format')!r}, node_type {group_meta.get('node_type')!r}")
    key = meta["key"]
    if key.get("format") != FORMAT:
        raise MapDamagedError(f"path: expected a map of format {FORMAT}, got format {key.get('format')!r} in "
                              f"{str(path)!r} (maps of format 1 carry no checksums: compute it again)")
    settings, grid = _grid_of(key, str(path), memory_limit)
    specs = array_specs(grid.shape, grid.block_shape, grid.blocks_shape, settings.orientations)
    for name, spec in specs.items():
        check_array_meta(folder, name, spec)
    handles = open_handles(zarr, folder, "r", tuple(specs))
    coords = {}
    for name in ("x", "y", "z", "rotations"):
        values, why = read_single(folder, handles[name], name, specs[name])
        if values is None or not np.all(np.isfinite(values)):
            raise MapDamagedError(f"path: the map at {str(path)!r} has a damaged {name!r} ({why or 'not finite'})")
        coords[name] = values
    done, damaged, arrays = verify(folder, handles, specs, list(grid.blocks()), keep=True)
    if damaged:
        listed = "; ".join(f"block {i}: {why}" for i, why in sorted(damaged.items())[:5])
        raise MapDamagedError(f"path: the map at {str(path)!r} has {len(damaged)} damaged block(s) ({listed}"
                              f"{'; ...' if len(damaged) > 5 else ''}); a run of compute with the same settings "
                              "and out recomputes them")
    return ReachMap(coords["x"], coords["y"], coords["z"], coords["rotations"], arrays, settings, meta,
                    bool(done.all()))


def _dlsik_attrs(meta: Any, path: str) -> dict[str, Any]:
    attrs = meta.get("attributes") if isinstance(meta, dict) else None
    info = attrs.get("dlsik_reach") if isinstance(attrs, dict) else None
    if not isinstance(info, dict) or not isinstance(info.get("key"), dict):
        raise InputError(f"path: expected a dlsik map, got {path!r} without its 'dlsik_reach' attributes")
    return info


def _grid_of(key: dict[str, Any], path: str, memory_limit: int) -> tuple[ReachSettings, Any]:
    """The settings and grid a map's key records, each field checked; its size within ``memory_limit``."""
    from dlsik.reach.grid import Grid, bytes_per_voxel

    stored, grid = key.get("settings"), key.get("grid")
    try:
        fields = set(ReachSettings.__dataclass_fields__)
        if not isinstance(stored, dict) or set(stored) not in (fields, fields - {"collision"}):
            raise InputError(f"expected the fields {sorted(fields - {'collision'})} (and 'collision' for a map "
                             "with collision)")
        settings = make_settings(**stored)
        shape = grid["shape"] if isinstance(grid, dict) else None
        if not (isinstance(shape, list) and len(shape) == 3 and all(type(n) is int and n >= 1 for n in shape)):
            raise InputError(f"grid.shape: expected 3 integers >= 1, got {str(shape)[:80]}")
        bounds = check_array(grid.get("bounds"), "grid.bounds", [(3, 2)])
    except (InputError, TypeError, AttributeError) as exc:
        raise MapDamagedError(f"path: the settings stored in the map at {path!r} are damaged ({exc})") from None
    need = math.prod(shape) * bytes_per_voxel(settings.orientations)
    if need > memory_limit:
        raise InputError(f"memory_limit: expected a map within {memory_limit / 2**30:.3g} GiB, got {path!r} of "
                         f"{' x '.join(map(str, shape))} voxels x {settings.orientations} orientations, "
                         f"{need / 2**30:.3g} GiB (raise memory_limit)")
    axes = [np.zeros(n) for n in shape]  # placeholders for the block layout; the stored centres replace them
    return settings, Grid(*axes, settings.chunk, bounds)
