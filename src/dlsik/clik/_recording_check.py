"""What a :class:`~dlsik.clik.recording.Recording` must hold, checked on save and on load.

A recording is N samples of an n-joint run. Its arrays' shapes are written with the symbols
of :data:`LAYOUT`: ``N`` (samples), ``n`` (joints), ``s`` (singular values), ``k`` (estimated
singular values), ``L`` (priority levels), ``G`` (collision pairs), ``F`` (the frame tasks of a
tree's run), ``M`` (the obstacles of a collision run's scene); each symbol takes one value across the fields, so
``q`` (N, n) and ``t`` (N,) agree on N. The same table checks the headers of a file before
its arrays are read (:func:`check_layout`) and a recording about to be saved; the scalars are
checked by :func:`check_scalars`. Messages name the field, what was expected and what came.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from dlsik.errors import InputError, NonFiniteError, ShapeError
from dlsik.geometry._layout import KIND_NAMES

__all__ = ["LAYOUT", "OPTIONAL", "check_layout", "check_scalars", "check_values"]

LAYOUT: dict[str, tuple[tuple[str | int, ...], str]] = {
    "t": (("N",), "f"),
    "q": (("N", "n"), "f"),
    "dq": (("N", "n"), "f"),
    "position_error": (("N", 3), "f"),
    "orientation_error": (("N", 3), "f"),
    "rotation_error": (("N",), "f"),
    "singular_values": (("N", "s"), "f"),
    "sigma_min_est": (("N",), "f"),
    "sigma_est": (("N", "k"), "f"),
    "lam2": (("N",), "f"),
    "speed_scale": (("N",), "f"),
    "position_limits.samples": (("n",), "i"),
    "position_limits.max_excess": (("n",), "f"),
    "speed_limits.samples": (("n",), "i"),
    "speed_limits.max_excess": (("n",), "f"),
    "velocity_limits": (("n",), "f"),
    "pose_des": (("N", 4, 4), "f"),
    "task_scale": (("N",), "f"),
    "saturated": (("N", "n"), "b"),
    "lam2_levels": (("N", "L"), "f"),
    "level_scale": (("N", "L"), "f"),
    "limit_conflict": (("N", "n"), "b"),
    "min_distance": (("N",), "f"),
    "collision_active": (("N", "G"), "b"),
    "frame_error": (("N", "F", 6), "f"),
    "frame_rotation_error": (("N", "F"), "f"),
    "obstacle_kinds": (("N", "M"), "i"),
    "obstacle_rows": (("N", "M", 16), "f"),
}
"""Each array of a recording: its shape (symbols and fixed sizes) and kind (f: real, i: integer, b: bool)."""

OPTIONAL = frozenset({"pose_des", "task_scale", "saturated", "lam2_levels", "level_scale", "limit_conflict",
                      "min_distance", "collision_active", "frame_error", "frame_rotation_error",
                      "obstacle_kinds", "obstacle_rows"})
"""Arrays a recording may leave out (recordings written before they were recorded)."""

_KIND_NAMES = {"f": "real numbers", "i": "integers", "b": "booleans"}
_ACCEPTED = {"f": "fiu", "i": "iu", "b": "b"}  # integers are exact in float64 up to 2^53: taken as reals
_AT_LEAST_ONE = ("n", "s", "k", "L")
_ORIENTATION_MODES = ("quaternion", "angle-axis")


def _expected(dims: tuple[str | int, ...], sizes: Mapping[str, int], first: Mapping[str, str]) -> str:
    """``(N, n)``, followed by the sizes already fixed by other fields: ``with N = 7 as in t``."""
    text = "(" + ", ".join(map(str, dims)) + ("," if len(dims) == 1 else "") + ")"
    known = [f"{d} = {sizes[d]} as in {first[d]}" for d in dict.fromkeys(dims) if isinstance(d, str) and d in sizes]
    return text + (" with " + ", ".join(known) if known else "")


def check_layout(arrays: Mapping[str, tuple[tuple[int, ...], np.dtype]], where: str) -> dict[str, int]:
    """Check the names, dtypes and shapes of a recording's arrays; the sizes of its symbols.

    Args:
        arrays: field name (``position_limits.samples`` for a limit report's parts) ->
            (shape, dtype), from the arrays themselves or from a file's headers.
        where: what to call the recording in messages.
    Returns:
        The size of each symbol: ``{"N": ..., "n": ..., ...}``.
    Raises:
        InputError: an unknown or missing field, a dtype of another kind (complex, text),
            a dimension below 1 where one is needed.
        ShapeError: shapes that disagree with each other or with :data:`LAYOUT`.
    """
    unknown = sorted(set(arrays) - set(LAYOUT))
    if unknown:
        raise InputError(f"{where}: unknown arrays {', '.join(map(repr, unknown))}; a recording holds "
                         f"{', '.join(LAYOUT)}")
    missing = [name for name in LAYOUT if name not in OPTIONAL and name not in arrays]
    if missing:
        raise InputError(f"{where}: lacks the arrays {', '.join(missing)} of a recording")
    sizes: dict[str, int] = {}
    first: dict[str, str] = {}
    for name, (dims, kind) in LAYOUT.items():
        if name not in arrays:
            continue
        shape, dtype = arrays[name]
        if dtype.kind not in _ACCEPTED[kind]:
            raise InputError(f"{where}: {name}: expected {_KIND_NAMES[kind]}, got dtype {dtype}")
        fits = len(shape) == len(dims) and all(
            s == (d if isinstance(d, int) else sizes.get(d, s)) for d, s in zip(dims, shape))
        if not fits:
            raise ShapeError(f"{where}: {name}: expected shape {_expected(dims, sizes, first)}, got {tuple(shape)}")
        for d, s in zip(dims, shape):
            if isinstance(d, str) and d not in sizes:
                sizes[d], first[d] = int(s), name
    for d in _AT_LEAST_ONE:
        if sizes.get(d, 1) < 1:
            raise ShapeError(f"{where}: {first[d]}: expected at least one column ({d} >= 1), got {arrays[first[d]][0]}")
    return sizes


def _number(value: Any) -> float | None:
    """``value`` as a float when it is a real number (not a bool, not text), else None."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        return None
    return float(value)


def check_scalars(values: Mapping[str, Any], sizes: Mapping[str, int], where: str) -> None:
    """Check a recording's scalars: ``dt``, ``gain``, the names, the mode and the limit reports' totals.

    ``values`` maps field names to values (a recording's attributes, or what a file's header
    holds: lists for tuples, ``{"total": N}`` or N for a limit report); ``sizes`` is what
    :func:`check_layout` returned.
    """
    dt = _number(values.get("dt"))
    if dt is None or not (math.isfinite(dt) and dt > 0.0):
        raise InputError(f"{where}: dt: expected a positive finite sample time [s], got {values.get('dt')!r}")
    gain = values.get("gain")
    pair = list(gain) if isinstance(gain, (list, tuple)) else None
    numbers = [_number(g) for g in pair] if pair is not None else []
    if pair is None or len(pair) != 2 or any(g is None or not (math.isfinite(g) and g >= 0.0) for g in numbers):
        raise InputError(f"{where}: gain: expected two finite numbers >= 0 (k_p, k_o) [1/s], got {gain!r}")
    mode = values.get("orientation_mode", "quaternion")
    if mode not in _ORIENTATION_MODES:
        raise InputError(f"{where}: orientation_mode: expected one of {', '.join(_ORIENTATION_MODES)}, got {mode!r}")
    name = values.get("robot_name", "")
    if not isinstance(name, str):
        raise InputError(f"{where}: robot_name: expected text, got {type(name).__name__}")
    joints = values.get("joint_names", ())
    if not isinstance(joints, (list, tuple)) or not all(isinstance(j, str) for j in joints):
        raise InputError(f"{where}: joint_names: expected a list of names, got {joints!r:.200}")
    if joints and len(joints) != sizes["n"]:
        raise ShapeError(f"{where}: joint_names: expected {sizes['n']} names (one per column of q), got {len(joints)}")
    pairs = values.get("collision_pairs", ())
    if not isinstance(pairs, (list, tuple)) or not all(
            isinstance(p, (list, tuple)) and len(p) == 2 and all(isinstance(x, str) for x in p) for p in pairs):
        raise InputError(f"{where}: collision_pairs: expected a list of (name, name) pairs, got {pairs!r:.200}")
    if "G" in sizes and len(pairs) != sizes["G"]:
        raise ShapeError(f"{where}: collision_pairs: expected {sizes['G']} pairs (one per column of collision_active), "
                         f"got {len(pairs)}")
    frames = values.get("frames", ())
    if not isinstance(frames, (list, tuple)) or not all(isinstance(f, str) for f in frames):
        raise InputError(f"{where}: frames: expected a list of frame names, got {frames!r:.200}")
    if len(frames) != sizes.get("F", 0):
        raise ShapeError(f"{where}: frames: expected {sizes.get('F', 0)} names (one per frame of frame_error), "
                         f"got {len(frames)}")
    obstacles = values.get("obstacle_names", ())
    if not isinstance(obstacles, (list, tuple)) or not all(isinstance(o, str) and o for o in obstacles):
        raise InputError(f"{where}: obstacle_names: expected a list of obstacle names, got {obstacles!r:.200}")
    if len(obstacles) != sizes.get("M", 0):
        raise ShapeError(f"{where}: obstacle_names: expected {sizes.get('M', 0)} names (one per column of "
                         f"obstacle_kinds), got {len(obstacles)}")
    for report in ("position_limits", "speed_limits"):
        total = values.get(report)
        total = total.get("total") if isinstance(total, dict) else total
        if isinstance(total, bool) or not isinstance(total, (int, np.integer)) or int(total) != sizes["N"]:
            raise InputError(f"{where}: {report}: expected a total of {sizes['N']} samples (the length of t), "
                             f"got {total!r}")


def check_values(arrays: Mapping[str, np.ndarray], sizes: Mapping[str, int], where: str) -> None:
    """Check what the values of a recording's arrays must be: finite times, limit counts within 0..N,
    speed limits > 0 (infinite: none). The samples may hold NaN (a run that diverged is recorded as it was)."""
    t = arrays["t"]
    if not np.all(np.isfinite(t)):
        raise NonFiniteError(f"{where}: t: expected finite times [s], got NaN or inf at sample "
                             f"{int(np.argmax(~np.isfinite(t)))}")
    for report in ("position_limits", "speed_limits"):
        samples = arrays[f"{report}.samples"]
        if np.any(samples < 0) or np.any(samples > sizes["N"]):
            raise InputError(f"{where}: {report}.samples: expected counts in 0..{sizes['N']}, got {samples.tolist()}")
    if ("obstacle_kinds" in arrays) != ("obstacle_rows" in arrays):
        raise InputError(f"{where}: obstacle_kinds and obstacle_rows: expected both or neither")
    if "obstacle_kinds" in arrays:
        kinds, rows = arrays["obstacle_kinds"], arrays["obstacle_rows"]
        if kinds.size and (kinds.min() < 0 or kinds.max() >= len(KIND_NAMES)):
            raise InputError(f"{where}: obstacle_kinds: expected shape codes 0..{len(KIND_NAMES) - 1} "
                             f"({', '.join(KIND_NAMES)}), got {sorted(set(kinds.ravel().tolist()))[:8]}")
        if not np.all(np.isfinite(rows)):
            raise NonFiniteError(f"{where}: obstacle_rows: expected finite shapes [m], got NaN or inf")
    vmax = arrays["velocity_limits"]
    if not np.all(vmax > 0.0):  # also refuses NaN
        raise InputError(f"{where}: velocity_limits: expected speeds > 0 [rad/s] (inf: no limit), got {vmax.tolist()}")
