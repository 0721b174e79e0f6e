"""What a stored map's folder must hold, checked field by field before anything is read.

A map's settings (its grid and orientation count) fix the layout of every array: shape,
chunks, dtype, fill value, codecs (``bytes`` then ``zstd``). :func:`array_specs` lists it;
:func:`check_array_meta` compares an array's ``zarr.json``, parsed by :func:`read_json` (a
strict parser: no NaN or Infinity, bounded size), with it; :func:`check_chunk_file` checks a
chunk file's size and the decompressed size its zstd frame announces before zarr allocates
the output (a crafted frame could ask for any size). So a crafted or damaged folder is
refused, or its blocks recomputed, without allocating more than its settings imply, and
without any codec but these two (nothing is unpickled).

:func:`json_safe` turns the non-finite floats of a value into ``None`` (``null`` in JSON):
what a map's attributes and ``summary.json`` write for an unbounded joint limit or reach.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from dlsik.reach.block import ARRAYS
from dlsik.reach.errors import MapAccessError, MapDamagedError
from dlsik.reach.metrics import QUANTILES

__all__ = ["DIGEST_BYTES", "FILL", "ArraySpec", "array_specs", "check_array_meta", "check_chunk_file",
           "chunk_file", "json_safe", "read_json", "trailing"]

FILL = {"float64": math.nan, "int32": -1, "bool": False, "uint8": 0}  # a voxel of a block not computed
DIGEST_BYTES = 32  # blake2b-256 of a block's arrays
_META_LIMIT = 4 * 2**20  # [bytes] largest zarr.json read
_ITEMSIZE = {"float64": 8, "int32": 4, "bool": 1, "uint8": 1}
_ZSTD_MAGIC = b"\x28\xb5\x2f\xfd"


@dataclass(frozen=True)
class ArraySpec:
    """An array of the map: ``shape``, ``chunks``, ``dtype`` and the names of its axes."""

    shape: tuple[int, ...]
    chunks: tuple[int, ...]
    dtype: str
    dims: tuple[str, ...] | None

    @property
    def chunk_bytes(self) -> int:
        return math.prod(self.chunks) * _ITEMSIZE[self.dtype]


def trailing(kind: str | None, orientations: int) -> tuple[int, ...]:
    """The axis after (x, y, z) of an array of :data:`ARRAYS`: none, the orientations or the quantiles."""
    return () if kind is None else ((orientations,) if kind == "orientation" else (len(QUANTILES),))


def array_specs(shape: tuple[int, int, int], block_shape: tuple[int, int, int],
                blocks_shape: tuple[int, int, int], orientations: int) -> dict[str, ArraySpec]:
    """Every array of a map of grid ``shape`` cut in blocks of ``block_shape``, by name."""
    specs = {}
    for name, (dt, kind) in ARRAYS.items():
        t = trailing(kind, orientations)
        dims = ("x", "y", "z") + (("o",) if kind == "orientation" else ("quantile",) if kind else ())
        specs[name] = ArraySpec(shape + t, block_shape + t, dt, dims)
    for axis, n in zip("xyz", shape, strict=True):
        specs[axis] = ArraySpec((n,), (n,), "float64", (axis,))
    specs["rotations"] = ArraySpec((orientations, 3, 3), (orientations, 3, 3), "float64", None)
    specs["done"] = ArraySpec(blocks_shape, (1, 1, 1), "bool", None)
    n = len(ARRAYS)
    specs["checksums"] = ArraySpec(blocks_shape + (n, DIGEST_BYTES), (1, 1, 1, n, DIGEST_BYTES), "uint8", None)
    return specs


def _refuse_constant(name: str) -> Any:
    raise ValueError(f"{name} is not JSON")


def read_json(path: Path, what: str) -> Any:
    """The JSON value of the file at ``path`` (strict: no NaN/Infinity; at most 4 MiB), or MapDamagedError."""
    try:
        size = path.stat().st_size
        if size > _META_LIMIT:
            raise MapDamagedError(f"{what}: expected at most {_META_LIMIT} bytes of JSON in {str(path)!r}, "
                                  f"got {size}")
        return json.loads(path.read_bytes().decode("utf-8"), parse_constant=_refuse_constant)
    except FileNotFoundError:
        raise MapDamagedError(f"{what}: expected the file {str(path)!r}, which is missing") from None
    except IsADirectoryError:
        raise MapDamagedError(f"{what}: expected a file at {str(path)!r}, got a directory") from None
    except OSError as exc:
        raise MapAccessError(f"{what}: cannot read {str(path)!r}: {exc.strerror or exc}") from exc
    except (UnicodeDecodeError, ValueError, RecursionError) as exc:
        raise MapDamagedError(f"{what}: expected JSON in {str(path)!r}, got {type(exc).__name__}: "
                              f"{str(exc)[:200]}") from None


def _codecs_ok(codecs: Any, dtype: str) -> bool:
    if not isinstance(codecs, list) or len(codecs) != 2:
        return False
    first, second = codecs
    endian_ok = dtype in ("bool", "uint8") or (isinstance(first, dict) and
                                              first.get("configuration") == {"endian": "little"})
    return (isinstance(first, dict) and first.get("name") == "bytes" and endian_ok
            and isinstance(second, dict) and second.get("name") == "zstd")


def _fill_ok(value: Any, dtype: str) -> bool:
    if dtype == "float64":
        return value == "NaN"
    if dtype == "bool":
        return value is False
    return type(value) is int and value == FILL[dtype]


def check_array_meta(folder: Path, name: str, spec: ArraySpec) -> None:
    """Raise MapDamagedError unless ``folder/name/zarr.json`` describes exactly ``spec``."""
    meta = read_json(folder / name / "zarr.json", f"map array {name!r}")
    if not isinstance(meta, dict):
        raise MapDamagedError(f"map array {name!r}: expected a JSON object in its zarr.json, got "
                              f"{type(meta).__name__}")
    want = {"zarr_format": 3, "node_type": "array", "shape": list(spec.shape), "data_type": spec.dtype,
            "chunk_grid": {"name": "regular", "configuration": {"chunk_shape": list(spec.chunks)}},
            "chunk_key_encoding": {"name": "default", "configuration": {"separator": "/"}}}
    for key, value in want.items():
        if meta.get(key) != value:
            raise MapDamagedError(f"map array {name!r}: expected {key} {value!r}, got {meta.get(key)!r}")
    checks = (("fill_value", _fill_ok(meta.get("fill_value"), spec.dtype)),
              ("codecs", _codecs_ok(meta.get("codecs"), spec.dtype)),
              ("storage_transformers", meta.get("storage_transformers", []) == []))
    for key, ok in checks:
        if not ok:
            raise MapDamagedError(f"map array {name!r}: unexpected {key} {str(meta.get(key))[:200]} "
                                  "(a dlsik map uses its dtype's fill value, bytes + zstd, no transformers)")


def chunk_file(folder: Path, name: str, index: tuple[int, ...]) -> Path:
    """The file of chunk ``index`` of array ``name`` (zarr v3, default key encoding)."""
    return folder.joinpath(name, "c", *map(str, index))


def _frame_content_size(head: bytes) -> int | None:
    """The decompressed size a zstd frame header announces, or None (absent or not zstd)."""
    if len(head) < 6 or head[:4] != _ZSTD_MAGIC:
        return None
    desc = head[4]
    fcs_flag, single, dict_flag = desc >> 6, (desc >> 5) & 1, desc & 3
    pos = 5 + (0 if single else 1) + (0, 1, 2, 4)[dict_flag]
    size = (1 if single else 0, 2, 4, 8)[fcs_flag]
    if size == 0 or len(head) < pos + size:
        return None
    value = int.from_bytes(head[pos:pos + size], "little")
    return value + 256 if size == 2 else value


def check_chunk_file(path: Path, nbytes: int) -> str | None:
    """Why the chunk file at ``path`` cannot hold ``nbytes`` of data, or None (fine, or absent: the fill)."""
    try:
        with open(path, "rb") as f:
            size = os.fstat(f.fileno()).st_size
            if size > nbytes + nbytes // 128 + 1024:  # above zstd's worst case for nbytes
                return f"{size} bytes on disk for {nbytes} bytes of data"
            head = f.read(18)
    except FileNotFoundError:
        return None
    except OSError as exc:
        return f"unreadable ({exc.strerror or exc})"
    announced = _frame_content_size(head)
    if announced != nbytes:
        return f"not a zstd frame of {nbytes} bytes (it announces {announced})"
    return None


def json_safe(value: Any) -> Any:
    """``value`` with every NaN or infinite float replaced by None (JSON ``null``), recursively."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_safe(v) for v in value]
    return value
