"""A reach map (:mod:`dlsik.reach`) as viewer scene data: the reached voxels as coloured points.

Each voxel with reachability > 0 is drawn as one point at its centre [m] (the map's base
frame, the frame of ``robot.fk``), with two colours: by reachability in [0, 1] and by the
median sigma_min, both through the same five-stop ramp (dark purple at 0 to yellow at 1);
sigma_min is scaled by the largest median sigma_min among the drawn voxels, and a voxel whose
median is NaN (reached, yet no solution recorded it) is grey. At most ``MAX_VOXELS`` points
are drawn: above that, evenly spaced ones of the reached voxels in their flat (C) order,
so the same map always gives the same points.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from dlsik._typing import FloatArray
from dlsik.errors import InputError
from dlsik.model import Robot

__all__ = ["MAX_VOXELS", "NAN_GREY", "RAMP", "check_map_robot", "load_map", "ramp", "reach_scene"]

MAX_VOXELS = 20_000
"""At most this many reached voxels are drawn (evenly thinned in flat voxel order above it)."""

RAMP = np.array([[0.267, 0.005, 0.329], [0.231, 0.322, 0.546], [0.128, 0.567, 0.551],
                 [0.369, 0.789, 0.383], [0.993, 0.906, 0.144]])
"""The colour ramp (RGB in [0, 1]) at 0, 1/4, 1/2, 3/4, 1 (viridis' stops), linear between."""

NAN_GREY = (0.6, 0.6, 0.6)
"""The colour of a drawn voxel whose median sigma_min is NaN."""


def ramp(t: FloatArray) -> FloatArray:
    """RGB (N, 3) of values t (N,) in [0, 1] (clipped) on :data:`RAMP`; NaN gives :data:`NAN_GREY`."""
    t = np.asarray(t, dtype=np.float64)
    stops = np.linspace(0.0, 1.0, RAMP.shape[0])
    finite = np.isfinite(t)
    tc = np.clip(np.where(finite, t, 0.0), 0.0, 1.0)
    rgb = np.stack([np.interp(tc, stops, RAMP[:, c]) for c in range(3)], axis=-1)
    rgb[~finite] = NAN_GREY
    return rgb


def load_map(reach: Any) -> Any:
    """``reach`` itself when it is a :class:`dlsik.reach.ReachMap`, else the map stored at that path."""
    from dlsik.reach import ReachMap, load

    if isinstance(reach, ReachMap):
        return reach
    if isinstance(reach, (str, Path)):
        return load(reach)
    raise InputError("reach: expected a dlsik.reach.ReachMap or the path of a map.zarr, "
                     f"got {type(reach).__name__}")


def check_map_robot(robot: Robot, m: Any) -> None:
    """Raise :class:`InputError` unless the map ``m`` was computed on a robot of this name and joints."""
    meta = m.attrs.get("robot", {}) if isinstance(m.attrs, dict) else {}
    name, joints = meta.get("name"), meta.get("joint_names")
    if name is None or joints is None:
        raise InputError("reach: the map does not record the robot it was computed on (attrs['robot'] "
                         "with 'name' and 'joint_names'); cannot check it against robot "
                         f"{robot.name!r}")
    if name != robot.name:
        raise InputError(f"reach: the map was computed on robot {name!r}, not on {robot.name!r}; "
                         f"view it with the robot it was computed on")
    if tuple(joints) != tuple(robot.joint_names):
        raise InputError(f"reach: the map of {name!r} has joints {', '.join(joints)}, but robot "
                         f"{robot.name!r} has {', '.join(robot.joint_names)}")


def _drawn(reachability: np.ndarray, cap: int) -> np.ndarray:
    """Flat indices of the drawn voxels: reached ones, evenly thinned to at most ``cap``."""
    flat = np.flatnonzero(np.nan_to_num(reachability.ravel(), nan=0.0) > 0.0)
    if flat.size <= cap:
        return flat
    return flat[np.unique(np.linspace(0, flat.size - 1, cap).round().astype(np.int64))]


def reach_scene(m: Any, *, max_voxels: int = MAX_VOXELS) -> dict[str, Any]:
    """The page data of map ``m``: centres, values and both colourings of its drawn voxels.

    Keys: ``positions`` (V * 3,) [m], ``reachability`` (V,), ``sigma_min`` (V,) (None for NaN),
    ``colour_reach`` and ``colour_sigma`` (V * 3,) RGB, ``sigma_max`` the scale of the sigma_min
    colours, ``size`` the voxel edge [m], ``reached`` (voxels with reachability > 0),
    ``shown`` (= V), ``cap``, ``complete``.
    """
    if isinstance(max_voxels, bool) or not isinstance(max_voxels, (int, np.integer)) or max_voxels < 1:
        raise InputError(f"max_voxels: expected a positive integer, got {max_voxels!r}")
    reach = np.asarray(m.reachability, dtype=np.float64)
    idx = _drawn(reach, int(max_voxels))
    i, j, k = np.unravel_index(idx, reach.shape)
    pos = np.stack([m.x[i], m.y[j], m.z[k]], axis=1)
    r = reach.ravel()[idx]
    s = np.asarray(m.sigma_min, dtype=np.float64).ravel()[idx]
    finite = np.isfinite(s)
    smax = float(s[finite].max()) if finite.any() else 0.0
    colour_sigma = ramp(s / smax if smax > 0 else np.where(finite, 0.0, np.nan))
    return {
        "positions": np.round(pos, 5).ravel().tolist(),
        "reachability": np.round(r, 4).tolist(),
        "sigma_min": [float(f"{v:.6g}") if np.isfinite(v) else None for v in s.tolist()],
        "colour_reach": np.round(ramp(r), 4).ravel().tolist(),
        "colour_sigma": np.round(colour_sigma, 4).ravel().tolist(),
        "sigma_max": smax,
        "size": float(m.settings.resolution),
        "reached": int(np.count_nonzero(np.nan_to_num(reach, nan=0.0) > 0.0)),
        "shown": int(idx.size),
        "cap": int(max_voxels),
        "complete": bool(m.complete),
    }
