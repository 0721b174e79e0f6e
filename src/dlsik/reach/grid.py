"""The voxel grid of a map and its blocks (the unit of work and of storage).

Voxel centres along each axis are ``c_i = (lo + hi) / 2 + (i - (n - 1) / 2) h``, i = 0 .. n-1,
with ``n = ceil((hi - lo) / h)`` (at least 1) for the resolution h [m]: the grid is centred on
the bounds, so an arm whose bounds are symmetric about its base gets a voxel on each axis
of symmetry when n is odd. A degenerate axis (lo == hi) has the single centre lo.

Voxel (i, j, k) has the flat index ``(i * ny + j) * nz + k``; orientation o of that voxel
is target ``flat * O + o``. Every seed derives from these indices, never from a block.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from dlsik._typing import FloatArray
from dlsik.errors import InputError
from dlsik.validation import check_array

__all__ = ["BYTES_PER_ORIENTATION", "BYTES_PER_TARGET", "Block", "Grid", "bytes_per_voxel", "default_bounds",
           "make_grid", "memory_needed"]

BYTES_PER_TARGET = 48  # [bytes] a block's working memory per target: the solve's 3 measures (float64) and
# flag, a sorted copy of one measure, the band test's float copy and masks (measured: 39)
BYTES_PER_ORIENTATION = 600  # [bytes] building the orientation set (measured peak: 530; 72 kept)


@dataclass(frozen=True)
class Block:
    """A block of voxels: its index in the block grid and its voxel slices (start, stop) per axis."""

    index: tuple[int, int, int]
    start: tuple[int, int, int]
    stop: tuple[int, int, int]

    @property
    def shape(self) -> tuple[int, int, int]:
        return (self.stop[0] - self.start[0], self.stop[1] - self.start[1], self.stop[2] - self.start[2])

    @property
    def slices(self) -> tuple[slice, slice, slice]:
        return tuple(slice(a, b) for a, b in zip(self.start, self.stop, strict=True))  # type: ignore[return-value]


@dataclass(frozen=True)
class Grid:
    """Voxel centres ``x`` (nx,), ``y`` (ny,), ``z`` (nz,) [m] in the base frame, cut in blocks of ``chunk``;
    ``bounds`` (3, 2) [m] the box they were laid over."""

    x: FloatArray
    y: FloatArray
    z: FloatArray
    chunk: int
    bounds: FloatArray

    @property
    def shape(self) -> tuple[int, int, int]:
        return (self.x.size, self.y.size, self.z.size)

    @property
    def size(self) -> int:
        return self.x.size * self.y.size * self.z.size

    @property
    def block_shape(self) -> tuple[int, int, int]:
        """Voxels per block along each axis (the store's chunk shape)."""
        return tuple(min(self.chunk, n) for n in self.shape)  # type: ignore[return-value]

    @property
    def blocks_shape(self) -> tuple[int, int, int]:
        """Number of blocks along each axis."""
        return tuple(math.ceil(n / c) for n, c in zip(self.shape, self.block_shape, strict=True))  # type: ignore

    def blocks(self) -> Iterator[Block]:
        """Every block, in C order of the block index."""
        cs = self.block_shape
        for idx in itertools.product(*(range(b) for b in self.blocks_shape)):
            start = tuple(i * c for i, c in zip(idx, cs, strict=True))
            stop = tuple(min(s + c, n) for s, c, n in zip(start, cs, self.shape, strict=True))
            yield Block(idx, start, stop)  # type: ignore[arg-type]

    def centres(self, block: Block) -> FloatArray:
        """Voxel centres (V, 3) of ``block``, in C order of (i, j, k)."""
        xs, ys, zs = (a[s] for a, s in zip((self.x, self.y, self.z), block.slices, strict=True))
        X, Y, Z = np.meshgrid(xs, ys, zs, indexing="ij")
        return np.stack([X.ravel(), Y.ravel(), Z.ravel()], axis=1)

    def flat_indices(self, block: Block) -> np.ndarray:
        """Global flat voxel indices (V,) of ``block``, in the order of :meth:`centres`."""
        I, J, K = np.meshgrid(*(np.arange(a, b) for a, b in zip(block.start, block.stop, strict=True)), indexing="ij")
        ny, nz = self.shape[1], self.shape[2]
        return ((I.ravel() * ny + J.ravel()) * nz + K.ravel()).astype(np.uint64)


def bytes_per_voxel(orientations: int) -> int:
    """Bytes a voxel takes in a map: 3 medians and 3 x 5 quantiles (float64), 2 counts (int32), O flags."""
    return 8 * (1 + 3 + 3 * 5) + 4 * 2 + orientations


def default_bounds(origin: FloatArray, reach: float) -> FloatArray:
    """The cube (3, 2) [m] around the ball of radius ``reach`` centred at ``origin`` (the arm's reach)."""
    return np.stack([origin - reach, origin + reach], axis=1)


def _axis(lo: float, hi: float, h: float) -> FloatArray:
    n = max(1, math.ceil((hi - lo) / h - 1e-9))
    if hi == lo:
        return np.array([lo])
    return 0.5 * (lo + hi) + (np.arange(n) - 0.5 * (n - 1)) * h


def memory_needed(counts: Sequence[float], chunk: int, orientations: int, blocks_in_flight: int) -> dict[str, float]:
    """Bytes a map of ``counts`` voxels per axis takes at its peak, by part (each a float: no overflow).

    ``map``: every array (:func:`bytes_per_voxel`); ``orientation set``: building the
    (O, 3, 3) rotations; ``blocks``: the working memory of ``blocks_in_flight`` blocks of
    ``chunk``^3 voxels (fewer along a short axis), :data:`BYTES_PER_TARGET` per target.
    """
    voxels = float(counts[0]) * float(counts[1]) * float(counts[2])
    block = math.prod(min(float(chunk), float(n)) for n in counts)
    return {"map": voxels * bytes_per_voxel(orientations),
            "orientation set": float(orientations) * BYTES_PER_ORIENTATION,
            "blocks": min(float(blocks_in_flight), voxels / block) * block * orientations * BYTES_PER_TARGET}


def make_grid(bounds: Any, resolution: float, chunk: int, *, plane: float | None, orientations: int,
              origin: FloatArray, reach: float, memory_limit: int, blocks_in_flight: int = 1) -> Grid:
    """The grid over ``bounds`` ((3, 2) [[x0, x1], [y0, y1], [z0, z1]] [m], or None: the arm's reach).

    Raises:
        InputError: bounds malformed or not meeting the reach ball; a grid whose map would
            need more than ``memory_limit`` bytes at its peak (the map, the orientation set and
            ``blocks_in_flight`` blocks' working memory: :func:`memory_needed`; the message gives
            each part).
    """
    if bounds is None:
        b = default_bounds(origin, reach) if math.isfinite(reach) else None
        if b is None:
            raise InputError("bounds: expected explicit bounds (3, 2) [m] for an arm of unbounded reach, got None")
    else:
        b = check_array(bounds, "bounds", [(3, 2)]).copy()
        if np.any(b[:, 1] < b[:, 0]):
            raise InputError(f"bounds: expected lower <= upper on every axis, got {b.tolist()}")
    if plane is not None:
        b[2] = (plane, plane)
    # the nearest point of the box to the ball's centre must lie within the reach
    gap = float(np.linalg.norm(np.clip(origin, b[:, 0], b[:, 1]) - origin))
    if gap > reach:
        raise InputError(f"bounds: expected a box that meets the arm's reach (a ball of radius {reach:.4g} m "
                         f"about {np.round(origin, 4).tolist()}), got {b.tolist()} ({gap:.4g} m from it)")
    _check_size(b, resolution, chunk, orientations, memory_limit, blocks_in_flight)
    x, y, z = (_axis(float(lo), float(hi), resolution) for lo, hi in b)
    return Grid(x, y, z, chunk, b)


def _check_size(b: FloatArray, h: float, chunk: int, orientations: int, memory_limit: int,
                blocks_in_flight: int) -> None:
    counts: Sequence[float] = [max(1.0, float(np.ceil((hi - lo) / h - 1e-9))) for lo, hi in b]
    parts = memory_needed(counts, chunk, orientations, blocks_in_flight)
    need = sum(parts.values())
    if need > memory_limit:
        detail = ", ".join(f"{k} {v / 2**30:.3g}" for k, v in parts.items())
        raise InputError(
            f"resolution: expected a grid within the memory limit of {memory_limit / 2**30:.3g} GiB, got "
            f"resolution={h} m: {counts[0]:.4g} x {counts[1]:.4g} x {counts[2]:.4g} voxels x {orientations} "
            f"orientations would need {need / 2**30:.3g} GiB ({detail} GiB; raise memory_limit, coarsen the "
            "resolution or take fewer orientations)")
