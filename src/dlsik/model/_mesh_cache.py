"""A cache of mesh fits on disk, so that loading a URDF with meshes does not fit them again.

A fit (:func:`dlsik.model._mesh_pieces.fit_pieces`) takes seconds per mesh; its result is a few
numbers: the cuts that made the parts and one capsule per part. A record holds them, under a
key that is the SHA-256 of the mesh file's bytes, the scale, the fit's parameters
(:func:`dlsik.model._mesh_pieces.fit_parameters`), :data:`FIT_VERSION` and the versions of
trimesh and scipy (which read, cut and measure the mesh). A record is JSON (never code), written
whole or not at all (a temporary file renamed over the record).

A record is never trusted: on a hit the parts are cut again from the mesh just read
(:func:`dlsik.model._mesh_pieces.cut_parts`), and each cached capsule must contain every point
of its part (the fit's own guarantee, checked again), else the mesh is fitted anew. The flat
ends and margins are computed from the parts as after a fit. So a stale, damaged or foreign
record costs at most a fit, never a wrong shape.

Where: ``DLSIK_CACHE_DIR`` if set, else ``$XDG_CACHE_HOME/dlsik`` (``~/.cache/dlsik``; on
Windows ``%LOCALAPPDATA%/dlsik``), in the folder ``mesh-fits``. ``DLSIK_MESH_CACHE=0`` turns the
cache off. A folder that cannot be written is no error: the fit is then not kept.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import tempfile
from pathlib import Path

import numpy as np

from dlsik._typing import FloatArray, IntArray

__all__ = ["FIT_VERSION", "cache_folder", "fit_key", "load", "store"]

FIT_VERSION = 2  # raise when the fitting method changes what it returns (2: probes to 30 cm, the far-field gap)
FORMAT = "dlsik-mesh-fit"
MAX_RECORD = 1 << 20  # [bytes] a record is a few kB; anything larger is not one

Capsule3 = tuple[FloatArray, FloatArray, float]


def cache_folder() -> Path | None:
    """The folder of the records (None: the cache is off)."""
    if os.environ.get("DLSIK_MESH_CACHE", "1").strip().lower() in ("0", "off", "false", "no"):
        return None
    root = os.environ.get("DLSIK_CACHE_DIR", "")
    if root:
        return Path(root) / "mesh-fits"
    base = os.environ.get("XDG_CACHE_HOME", "") or (os.environ.get("LOCALAPPDATA", "") if os.name == "nt" else "")
    return (Path(base) if base else Path.home() / ".cache") / "dlsik" / "mesh-fits"


def fit_key(path: str, scale: tuple[float, ...]) -> str | None:
    """The record's key of the mesh file ``path`` at ``scale`` (None if the file cannot be read)."""
    import scipy
    import trimesh

    from dlsik.model._mesh_pieces import fit_parameters

    try:
        data = Path(path).read_bytes()
    except OSError:
        return None
    head = json.dumps({"format": FORMAT, "version": FIT_VERSION, "scale": [float(s) for s in scale],
                       "parameters": fit_parameters(), "trimesh": trimesh.__version__, "scipy": scipy.__version__},
                      sort_keys=True)
    return hashlib.sha256(head.encode() + b"\0" + data).hexdigest()


def _record_path(key: str) -> Path | None:
    folder = cache_folder()
    return None if folder is None else folder / f"{key}.json"


def _floats(values: object, count: int) -> list[float] | None:
    if not isinstance(values, list) or len(values) != count:
        return None
    out = []
    for v in values:
        if not isinstance(v, (int, float)) or isinstance(v, bool):
            return None
        try:
            f = float(v)
        except OverflowError:  # an integer beyond float64
            return None
        if not math.isfinite(f):
            return None
        out.append(f)
    return out


def _parse(text: str, key: str) -> tuple[list[tuple[int, FloatArray, FloatArray]], list[Capsule3]] | None:
    """(cuts, capsules) of a record's text, or None when it is not a well-formed record of ``key``."""
    try:
        rec = json.loads(text)
    except (ValueError, RecursionError):  # not JSON, or nested beyond the parser's depth
        return None
    if not isinstance(rec, dict) or rec.get("format") != FORMAT or rec.get("version") != FIT_VERSION \
            or rec.get("key") != key or not isinstance(rec.get("cuts"), list) or not isinstance(rec.get("capsules"), list):
        return None
    cuts = []
    for c in rec["cuts"]:
        v = _floats(c, 7)
        if v is None or v[0] != int(v[0]) or abs(math.hypot(*v[1:4]) - 1.0) > 1e-9:
            return None
        cuts.append((int(v[0]), np.array(v[1:4]), np.array(v[4:7])))
    caps = []
    for c in rec["capsules"]:
        v = _floats(c, 7)
        if v is None or v[6] < 0.0:
            return None
        caps.append((np.array(v[0:3]), np.array(v[3:6]), v[6]))
    if len(caps) != len(cuts) + 1:
        return None
    return cuts, caps


def load(key: str, V: FloatArray, F: IntArray) -> tuple[list[Capsule3], list[FloatArray]] | None:
    """(capsules, each one's part points) of the record ``key`` for the surface (V, F), checked
    as the module says; None on a miss or a record that fails a check."""
    from dlsik.model._mesh_pieces import _segment_distance, cut_parts

    where = _record_path(key)
    if where is None:
        return None
    try:
        if where.stat().st_size > MAX_RECORD:
            return None
        text = where.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError):
        return None
    parsed = _parse(text, key)
    if parsed is None:
        return None
    cuts, caps = parsed
    if F.shape[0] == 0 and cuts:
        return None
    parts = cut_parts(V, F, cuts) if cuts else [(V, F)]
    if parts is None or len(parts) != len(caps):
        return None
    for cap, (points, _) in zip(caps, parts):
        if points.shape[0] == 0 or not float(_segment_distance(points, cap).max()) <= 0.0:
            return None
    return caps, [p[0] for p in parts]


def store(key: str, cuts: list[tuple[int, FloatArray, FloatArray]], caps: list[Capsule3]) -> None:
    """Write the record ``key`` (quietly nothing when the folder cannot be written)."""
    where = _record_path(key)
    if where is None:
        return
    rec = {"format": FORMAT, "version": FIT_VERSION, "key": key,
           "cuts": [[float(i), *map(float, u), *map(float, p)] for i, u, p in cuts],
           "capsules": [[*map(float, a), *map(float, b), float(r)] for a, b, r in caps]}
    try:
        where.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=".fit-", suffix=".tmp", dir=where.parent)
        try:
            with os.fdopen(fd, "w", encoding="utf-8") as out:
                json.dump(rec, out)
            os.replace(tmp, where)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
    except OSError:
        return
