"""The named result of a map, :class:`ReachMap`, and :func:`load` of a stored one."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from dlsik._typing import FloatArray
from dlsik.errors import InputError
from dlsik.reach.block import ARRAYS
from dlsik.reach.settings import ReachSettings

__all__ = ["ReachMap", "RunStats", "load"]


@dataclass(frozen=True)
class RunStats:
    """What a run cost: ``blocks`` computed and ``skipped`` (already stored), ``targets`` solved,
    ``seconds`` of wall clock, ``block_seconds`` summed over the blocks where they ran."""

    blocks: int
    skipped: int
    targets: int
    seconds: float
    block_seconds: float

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


def load(path: str | Path) -> ReachMap:
    """The map stored at ``path`` (a ``map.zarr`` directory written by :func:`dlsik.reach.compute`)."""
    from dlsik.reach.store import import_zarr

    zarr = import_zarr()
    try:
        group = zarr.open_group(str(path), mode="r")
    except (FileNotFoundError, OSError, ValueError) as exc:
        raise InputError(f"path: expected a map.zarr directory, got {str(path)!r} ({exc})") from exc
    meta = dict(group.attrs.get("dlsik_reach", {}))
    if "key" not in meta:
        raise InputError(f"path: expected a dlsik map, got {str(path)!r} without its 'dlsik_reach' attributes")
    settings = ReachSettings(**meta["key"]["settings"])
    arrays = {name: np.asarray(group[name][...]) for name in ARRAYS}
    done = np.asarray(group["done"][...])
    return ReachMap(np.asarray(group["x"][...]), np.asarray(group["y"][...]), np.asarray(group["z"][...]),
                    np.asarray(group["rotations"][...]), arrays, settings, meta, bool(done.all()))
