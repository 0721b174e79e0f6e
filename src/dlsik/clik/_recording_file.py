"""Reading a recording file (``.npz``) that may come from anyone: checked before it is read.

Order of the checks (each failure an :class:`~dlsik.errors.InputError` that names the file
and the field):

1. the archive and every member's ``.npy`` header (:class:`~dlsik.clik._arrayfile.NpzArchive`:
   sizes against the file's size, plain numbers only, nothing unpickled);
2. the JSON header ``__meta__`` (a short text member): an object, strict JSON (no NaN), of
   the known format version, with only the known keys;
3. the arrays' names, dtypes and shapes (:func:`~dlsik.clik._recording_check.check_layout`)
   and the scalars (``dt``, ``gain``, names, totals), still without reading any array;
4. the memory the arrays will take as float64 against ``max_bytes``;
5. then the arrays are read, converted to float64 (int64 counts, bool masks), and their values
   checked (:func:`~dlsik.clik._recording_check.check_values`).
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from dlsik.clik._arrayfile import NpzArchive
from dlsik.clik._recording_check import LAYOUT, OPTIONAL, check_layout, check_scalars, check_values
from dlsik.errors import InputError

__all__ = ["FORMAT", "MAX_META_BYTES", "MAX_RECORDING_BYTES", "read_recording"]

FORMAT = 1
"""The version of the recording format that :meth:`Recording.save` writes and ``load`` reads."""

MAX_RECORDING_BYTES = 4 * 2**30
"""The largest recording :meth:`Recording.load` reads by default [bytes in memory]."""

MAX_META_BYTES = 2**20
"""The largest JSON header read [bytes of text]."""

_SCALARS = ("dt", "gain", "orientation_mode", "robot_name", "joint_names", "position_limits", "speed_limits",
            "collision_pairs", "frames", "obstacle_names")
_DTYPES = {"f": np.float64, "i": np.int64, "b": np.bool_}


def _refuse_constant(name: str) -> Any:
    raise ValueError(f"{name} is not JSON")


def _meta(npz: NpzArchive, where: str) -> dict[str, Any]:
    """The JSON header, checked: a dict of the known format with known keys."""
    header = npz.headers.get("__meta__")
    if header is None:
        raise InputError(f"{where} is not a dlsik recording (no __meta__ header)")
    if header.shape != () or header.dtype.kind != "U" or header.nbytes > 4 * MAX_META_BYTES:
        raise InputError(f"{where}: __meta__: expected one JSON text of at most {MAX_META_BYTES} bytes, "
                         f"got shape {header.shape} of {header.dtype}")
    text = str(npz.read("__meta__"))
    try:
        meta = json.loads(text, parse_constant=_refuse_constant)
    except (ValueError, RecursionError) as exc:
        raise InputError(f"{where}: __meta__: not a JSON header ({' '.join(str(exc).split())[:200]})") from None
    if not isinstance(meta, dict):
        raise InputError(f"{where}: __meta__: expected a JSON object, got a {type(meta).__name__}")
    if meta.get("format") != FORMAT:
        raise InputError(f"{where} has recording format {meta.get('format')!r:.100}, expected {FORMAT}")
    known = {"format", *_SCALARS, *(name for name in LAYOUT if "." not in name)}
    unknown = sorted(set(meta) - known)
    if unknown:
        raise InputError(f"{where}: __meta__: unknown keys {', '.join(repr(k)[:100] for k in unknown[:5])}; "
                         f"expected {', '.join(sorted(known))}")
    for name in LAYOUT:
        if name in meta and not (name in OPTIONAL and meta[name] is None):
            raise InputError(f"{where}: __meta__: {name} must be an array of its own, not a header value")
    return meta


def _scalars(meta: dict[str, Any], where: str) -> dict[str, Any]:
    """The header's scalars as check_scalars takes them (limit reports by their totals)."""
    values = {name: meta.get(name) for name in _SCALARS if name in meta}
    for report in ("position_limits", "speed_limits"):
        entry = meta.get(report)
        if not isinstance(entry, dict) or set(entry) != {"total"}:
            raise InputError(f"{where}: {report}: expected {{\"total\": N}} in the header, got {entry!r:.100}")
        values[report] = entry["total"]
    return values


def read_recording(path: Path, max_bytes: int) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """The checked arrays and header values of the recording file at ``path`` (see the module).

    Returns:
        ``(arrays, meta)``: arrays by field (limit reports as ``NAME.samples`` and
        ``NAME.max_excess``), converted to float64 / int64 / bool; header values by field
        (``dt`` a float, ``gain`` a list of two floats, limit reports as ``{"total": N}``).
    """
    if isinstance(max_bytes, bool) or not isinstance(max_bytes, (int, np.integer)) or max_bytes < 0:
        raise InputError(f"max_bytes: expected a number of bytes >= 0, got {max_bytes!r}")
    where = f"path: {str(path)!r}"
    with NpzArchive(path, "path") as npz:
        meta = _meta(npz, where)
        headers = {key: (h.shape, h.dtype) for key, h in npz.headers.items() if key != "__meta__"}
        sizes = check_layout(headers, where)
        check_scalars(_scalars(meta, where), sizes, where)
        need = sum(math.prod(shape) * np.dtype(_DTYPES[LAYOUT[key][1]]).itemsize for key, (shape, _) in headers.items())
        if need > max_bytes:
            raise InputError(f"{where}: the recording would take {need / 2**30:.2f} GiB in memory, more than "
                             f"max_bytes = {max_bytes / 2**30:.2f} GiB; pass a larger max_bytes to read it")
        arrays = {key: np.ascontiguousarray(npz.read(key), dtype=_DTYPES[LAYOUT[key][1]]) for key in headers}
    check_values(arrays, sizes, where)
    meta["dt"] = float(meta["dt"])
    meta["gain"] = [float(g) for g in meta["gain"]]
    return arrays, meta
