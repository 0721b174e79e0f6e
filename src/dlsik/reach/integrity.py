"""The checksums of a stored map's blocks, and what a resume or a load trusts.

Per block and per array of :data:`dlsik.reach.block.ARRAYS`, the map stores in ``checksums``
(blocks (3) + (arrays, 32), uint8, one chunk per block) the BLAKE2b-256 digest of the array's
name, the block index and the block's values (C order, the array's dtype): written after
the block's data, before its ``done`` flag. A block is trusted when its flag is set, every
chunk file of it passes :func:`dlsik.reach.layout.check_chunk_file` and every digest of the
values read back matches; any other block (a chunk missing, truncated, empty, random or
altered, a flag or checksum damaged) is damaged: :func:`verify` names it and why, and a run
recomputes it after :func:`clear_blocks` removed its chunk files.
"""

from __future__ import annotations

import hashlib
import shutil
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from dlsik.reach.block import ARRAYS, BlockResult
from dlsik.reach.grid import Block
from dlsik.reach.layout import DIGEST_BYTES, FILL, ArraySpec, check_chunk_file, chunk_file

__all__ = ["block_digests", "clear_blocks", "digest", "read_checked", "read_single", "verify"]

NAMES = tuple(ARRAYS)


def digest(name: str, index: tuple[int, int, int], values: np.ndarray) -> bytes:
    """BLAKE2b-256 of ``name``, the block ``index`` and ``values`` in the array's stored dtype."""
    h = hashlib.blake2b(digest_size=DIGEST_BYTES)
    h.update(name.encode("ascii") + b"\0" + np.asarray(index, dtype="<i8").tobytes())
    h.update(np.ascontiguousarray(values, dtype=ARRAYS[name][0]).tobytes())
    return h.digest()


def block_digests(result: BlockResult) -> np.ndarray:
    """The checksums (arrays, 32) of a computed block, in the order of :data:`ARRAYS`."""
    rows = [np.frombuffer(digest(n, result.block.index, result.arrays[n]), dtype=np.uint8) for n in NAMES]
    return np.stack(rows)


def _chunk_index(block: Block, spec: ArraySpec) -> tuple[int, ...]:
    return block.index + (0,) * (len(spec.shape) - 3)


def read_checked(folder: Path, handle: Any, name: str, spec: ArraySpec, blocks: Sequence[Block],
                 wanted: Sequence[Block], fill: Any) -> tuple[np.ndarray, dict[tuple[int, int, int], str]]:
    """The array ``name`` in the ``wanted`` blocks (``fill`` elsewhere) and those whose chunk cannot be read (why).

    Every chunk file (of all ``blocks``) is checked before zarr decodes any: the array is read
    at once only when all passed, else (or when that read fails) block by block, ``wanted``
    only, skipping the bad chunks.
    """
    bad = {b.index: why for b in blocks
           if (why := check_chunk_file(chunk_file(folder, name, _chunk_index(b, spec)), spec.chunk_bytes))}
    if not bad:
        try:
            return np.asarray(handle[...]), {}
        except Exception:  # noqa: BLE001 - a chunk that decodes to garbage: find it below
            pass
    keep = {b.index for b in wanted}
    bad = {i: why for i, why in bad.items() if i in keep}
    out = np.full(spec.shape, fill, dtype=spec.dtype)
    for b in wanted:
        if b.index in bad:
            continue
        where = _where(b, name)
        try:
            out[where] = handle[where]
        except Exception as exc:  # noqa: BLE001 - any decoding failure makes the block damaged
            bad[b.index] = f"unreadable ({type(exc).__name__}: {str(exc)[:80]})"
    return out, bad


def _where(block: Block, name: str) -> tuple[Any, ...]:
    if name in ("done", "checksums"):
        return tuple(slice(i, i + 1) for i in block.index)
    return block.slices


def read_single(folder: Path, handle: Any, name: str, spec: ArraySpec) -> tuple[np.ndarray | None, str | None]:
    """An array stored in one chunk (``x``, ``rotations``, ...), or (None, why it cannot be read)."""
    why = check_chunk_file(chunk_file(folder, name, (0,) * len(spec.shape)), spec.chunk_bytes)
    if why is not None:
        return None, f"chunk {why}"
    try:
        return np.asarray(handle[...]), None
    except Exception as exc:  # noqa: BLE001 - any decoding failure
        return None, f"unreadable ({type(exc).__name__}: {str(exc)[:80]})"


def verify(folder: Path, handles: dict[str, Any], specs: dict[str, ArraySpec], blocks: Sequence[Block],
           *, keep: bool = False) -> tuple[np.ndarray, dict[tuple[int, int, int], str], dict[str, np.ndarray]]:
    """Which blocks are done and sound: (done flags, damaged blocks -> why, the arrays if ``keep``).

    Reads one array at a time (at most one whole array in memory, unless ``keep``); the kept
    arrays hold the fill values (NaN, -1, False) in every block not done.
    """
    done, bad_done = read_checked(folder, handles["done"], "done", specs["done"], blocks, blocks, False)
    done = done.astype(bool)
    damaged = {i: f"done flag {why}" for i, why in bad_done.items()}
    sums, bad_sums = read_checked(folder, handles["checksums"], "checksums", specs["checksums"], blocks, blocks, 0)
    damaged.update({i: f"checksum {why}" for i, why in bad_sums.items() if done[i]})
    kept: dict[str, np.ndarray] = {}
    for k, name in enumerate(NAMES):
        live = [b for b in blocks if done[b.index] and b.index not in damaged]
        values, bad = read_checked(folder, handles[name], name, specs[name], blocks, live, _fill(name))
        damaged.update({i: f"{name} chunk {why}" for i, why in bad.items()})
        for b in live:
            if b.index not in damaged and digest(name, b.index, values[b.slices]) != bytes(sums[b.index][k]):
                damaged[b.index] = f"{name}: checksum mismatch"
        if keep:
            kept[name] = values
    for i in damaged:
        done[i] = False
    for name, values in kept.items():  # a block not done holds nothing trustworthy: it reads as not computed
        for b in blocks:
            if not done[b.index]:
                values[b.slices] = _fill(name)
    return done, damaged, kept


def _fill(name: str) -> Any:
    return FILL[ARRAYS[name][0]]


def clear_blocks(folder: Path, specs: dict[str, ArraySpec], blocks: Iterable[Block]) -> None:
    """Remove every chunk file of ``blocks`` (flag and checksum first), so that each reads as not computed."""
    for b in blocks:
        for name in ("done", "checksums", *NAMES):
            path = chunk_file(folder, name, _chunk_index(b, specs[name]))
            if path.is_dir() and not path.is_symlink():
                shutil.rmtree(path)
            else:
                path.unlink(missing_ok=True)
