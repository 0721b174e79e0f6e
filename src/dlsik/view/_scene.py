"""What the viewer page draws, as plain JSON-able data computed once in Python.

A *scene* is one run: the robot's joint frames at every shown sample, the desired and actual
tip paths, the signals of the linked panels and the tip ellipsoid. The page computes nothing
kinematic: what it shows is what dlsik computed.

Per sample k (the shown samples are the recording's, thinned to at most ``max_frames``):

- ``frames[k]``: the frames ``robot.frames(q_k)`` (n + k, 4, 4: the joints, then the k tips), flattened column-major
  (three.js ``Matrix4.fromArray`` order), preceded by the base pose;
- ``ellipsoid[k]``: the translational velocity ellipsoid ``{J_v dq : |dq| <= 1}`` with
  J_v = U S V^T the linear rows (3, n) of the geometric Jacobian: axes U[:, i] * s_i [m/s per
  rad/s], as a column-major (3, 3) matrix that maps the unit sphere onto the ellipsoid;
- ``sigma_min``, ``sigma_min_est``, ``lam2``: the exact and estimated smallest singular value
  of the full (6, n) Jacobian and the damping lambda^2 of the inverse;
- ``speed_ratio[k]``: |dq_i| / qd_max_i (n,), above 1 where a speed limit was exceeded, and
  ``speed_scale[k]`` the factor applied to dq to respect the limits (1 when not enforced);
- ``position_error`` |e_p| [m] and ``rotation_error`` theta [rad].
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from dlsik._typing import FloatArray
from dlsik.errors import DlsikError
from dlsik.model import Robot

__all__ = ["DEFAULT_EPS_BAND", "MAX_FRAMES", "ik_scene", "pose_scene", "recording_scene", "robot_scene"]

DEFAULT_EPS_BAND = 0.04
"""The band eps of the default :class:`dlsik.damping.SigmaBand` schedule."""

MAX_FRAMES = 1000
"""At most this many samples of a recording are shown (evenly thinned, last sample kept)."""


def _finite_list(a: FloatArray, digits: int = 6) -> list[Any]:
    """``a`` as nested lists with ``digits`` significant digits; non-finite values become None."""
    a = np.asarray(a, dtype=np.float64)
    flat = [float(f"{v:.{digits}g}") if math.isfinite(v) else None for v in a.ravel().tolist()]
    return np.array(flat, dtype=object).reshape(a.shape).tolist()


def _rounded_list(a: FloatArray, decimals: int = 6) -> list[Any]:
    """Finite ``a`` (poses [m], rotation entries) as nested lists rounded to ``decimals``."""
    return np.round(np.asarray(a, dtype=np.float64), decimals).tolist()


def _column_major(T: FloatArray) -> FloatArray:
    """(..., 4, 4) transforms flattened column-major to (..., 16)."""
    return np.swapaxes(T, -1, -2).reshape(*T.shape[:-2], 16)


def frame_layout(robot: Robot) -> dict[str, list[int]]:
    """How the drawn frames connect: frame 0 is the base, 1 .. n the joints' child frames, then
    the k tips (:meth:`dlsik.Robot.frames`). ``parents[f - 1]`` is the frame that frame f hangs
    from (a link is drawn between them) and ``tip_frames`` the tips' frame indices. A chain:
    f - 1, and the last frame; a tree: each joint's parent joint (the base for -1), and each
    tip's joint."""
    n, k = robot.dof, len(robot.tips)
    if k == 1 or not hasattr(robot, "parents"):
        return {"parents": list(range(n + 1)), "tip_frames": [n + 1]}
    P = robot.tree  # type: ignore[attr-defined]
    parents = [p + 1 for p in robot.parents]  # type: ignore[attr-defined]
    parents += [int(P[n + robot.body_index(t), 3, 1]) + 1 for t in robot.tips]  # type: ignore[attr-defined]
    return {"parents": parents, "tip_frames": list(range(n + 1, n + 1 + k))}


def _frames(robot: Robot, q: FloatArray) -> FloatArray:
    """Base pose and joint frames (K, n + k + 1, 16) for configurations q (K, n), k tips."""
    out = np.empty((q.shape[0], robot.dof + len(robot.tips) + 1, 16))
    base = _column_major(robot.base)
    for k in range(q.shape[0]):
        out[k, 0] = base
        out[k, 1:] = _column_major(robot.frames(q[k]))
    return out


def _ellipsoids(robot: Robot, q: FloatArray) -> FloatArray:
    """Translational velocity ellipsoids (K, 9): column-major U diag(s) of J_v(q_k) (3, n)."""
    J = robot.jacobian(q)[:, :3, :]
    U, s, _ = np.linalg.svd(J, full_matrices=True)
    k = min(3, s.shape[1])
    axes = np.zeros((q.shape[0], 3, 3))
    axes[:, :, :k] = U[:, :, :k] * s[:, None, :k]
    return np.swapaxes(axes, 1, 2).reshape(q.shape[0], 9)


def _reach(robot: Robot) -> float:
    """A length [m] for the size of drawn things: the sum of the joint frames' spacings at home,
    along the longest path from the base to a tip (the chain, or a tree's longest branch)."""
    q = robot.configurations.get("home", robot.mid_configuration())
    F = robot.frames(np.asarray(q, dtype=np.float64))
    p = np.vstack([robot.base[:3, 3], F[:, :3, 3]])
    if len(robot.tips) == 1:
        return max(float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum()), 0.1)
    layout = frame_layout(robot)
    parents = [-1, *layout["parents"]]
    longest = 0.0
    for f in layout["tip_frames"]:
        length = 0.0
        while parents[f] >= 0:
            length += float(np.linalg.norm(p[f] - p[parents[f]]))
            f = parents[f]
        longest = max(longest, length)
    return max(longest, 0.1)


def robot_scene(robot: Robot, visuals: list[dict[str, Any]] | None = None) -> dict[str, Any]:
    """The robot part of a scene: names, size, and the link visuals (meshes) if it has any."""
    return {
        "name": robot.name,
        "dof": robot.dof,
        "joint_names": list(robot.joint_names),
        "reach": _reach(robot),
        "visuals": visuals or [],
        "tips": list(robot.tips),
        **frame_layout(robot),
    }


def _signals(rec: Any, idx: np.ndarray, tip: FloatArray) -> dict[str, Any]:
    target = None if rec.pose_des is None else _rounded_list(rec.pose_des[idx, :3, 3])
    return {
        "t": _finite_list(rec.t[idx], 7),
        "tip": _rounded_list(tip),
        "target": target,
        "sigma_min": _finite_list(rec.sigma_min[idx]),
        "sigma_min_est": _finite_list(rec.sigma_min_est[idx]),
        "lam2": _finite_list(rec.lam2[idx]),
        "speed_ratio": _finite_list(rec.joint_speed_ratio[idx], 4),
        "speed_scale": _finite_list(rec.speed_scale[idx], 4),
        "position_error": _finite_list(rec.position_error_norm[idx]),
        "rotation_error": _finite_list(rec.rotation_error[idx]),
    }


def thinned(count: int, max_frames: int = MAX_FRAMES) -> np.ndarray:
    """Indices of at most ``max_frames`` evenly spaced samples of ``count``, first and last kept."""
    if count <= max_frames:
        return np.arange(count)
    return np.unique(np.linspace(0, count - 1, max_frames).round().astype(np.int64))


def _collision(robot: Robot, q: FloatArray, pairs: Any, active: Any, obstacles: Any,
               min_distance: Any = None) -> dict[str, Any] | None:
    """The closest-point segments per sample (:mod:`dlsik.view._collision`), or None."""
    from dlsik.view._collision import collision_segments

    if not pairs:
        return None
    out = collision_segments(robot, q, tuple(tuple(p) for p in pairs), active, obstacles)
    out["min_distance"] = None if min_distance is None else _finite_list(min_distance)
    return out


def _pose_pairs(robot: Robot, obstacles: Any) -> tuple[tuple[str, str], ...]:
    """The robot's checked pairs (self-collision, and each moving link against each obstacle: the
    base's own shapes against obstacles are left out, as in the collision check), or () without a model."""
    try:
        pairs = robot.distances(robot.mid_configuration(), obstacles).pairs
        model = robot.collision
    except DlsikError:
        return ()
    return tuple(p for p in pairs if obstacles is None or p[1] not in obstacles or model.link(p[0]).body > 0)


def _recorded_obstacles(rec: Any, idx: np.ndarray) -> list[Any] | None:
    """The scenes a recording carries for its shown samples ``idx``: one when the obstacles
    never moved, one per shown sample otherwise; None for a recording without obstacles."""
    if getattr(rec, "obstacle_rows", None) is None:
        return None
    if not rec.scenes_change():
        return [rec.scene_at(int(idx[0]))]
    return [rec.scene_at(int(i)) for i in idx]


def recording_scene(robot: Robot, rec: Any, *, name: str, eps_band: float,
                    max_frames: int = MAX_FRAMES, obstacles: Any = None) -> dict[str, Any]:
    """A run: the recording ``rec`` (already checked against ``robot``) as scene data.

    A recording made with collision avoidance (``rec.collision_pairs``) also gives, per shown
    sample, its smallest distance and the closest-point segments of its held pairs
    (``rec.collision_active``); ``obstacles`` (a Scene) places the pairs with obstacles. A
    recording that carries its scene (``rec.obstacle_rows``) uses that instead, and the run
    gives its obstacles (``collision.obstacles``: per shown sample, or one list when they never moved).
    """
    idx = thinned(len(rec), max_frames)
    q = np.ascontiguousarray(rec.q[idx], dtype=np.float64)
    frames = _frames(robot, q)
    tip = frames[:, robot.dof + 1, 12:15]
    pairs = getattr(rec, "collision_pairs", ())
    active = getattr(rec, "collision_active", None)
    dmin = getattr(rec, "min_distance", None)
    own = _recorded_obstacles(rec, idx)
    collision = _collision(robot, q, pairs, None if active is None else np.asarray(active)[idx],
                           obstacles if own is None else own, None if dmin is None else np.asarray(dmin)[idx])
    if collision is not None and own is not None:
        from dlsik.view._collision import obstacle_part

        collision["obstacles"] = [obstacle_part(scene) for scene in own]  # one entry: the same at every sample
    return {
        "collision": collision,
        "name": name,
        "kind": "recording",
        "eps_band": float(eps_band),
        "frames": _rounded_list(frames, 5),
        "ellipsoid": _finite_list(_ellipsoids(robot, q), 5),
        "signals": _signals(rec, idx, tip),
        "targets": [],
    }


def pose_scene(robot: Robot, q: FloatArray, *, name: str, eps_band: float,
               targets: FloatArray | None = None, success: np.ndarray | None = None,
               target_tips: tuple[str, ...] | None = None, obstacles: Any = None) -> dict[str, Any]:
    """One or more configurations q (K, n), stepped through with the slider, and target poses.

    ``targets`` (B, 4, 4) are drawn as frames, green where ``success`` (B,) is True and red
    where it is False (grey when it is None). For a tree, ``targets`` may be (B, k', 4, 4):
    each solution's targets of the ``target_tips`` (k' names), every one coloured by that
    solution's success and named by its tip.
    """
    q = np.ascontiguousarray(q, dtype=np.float64)
    sv = np.linalg.svd(robot.jacobian(q), compute_uv=False)
    frames = _frames(robot, q)
    drawn = []
    if targets is not None:
        for b in range(targets.shape[0]):
            ok = None if success is None else bool(success[b])
            if targets.ndim == 4:  # a tree: each solution's target of every targeted tip
                drawn.extend({"pose": _rounded_list(_column_major(targets[b, t])), "success": ok, "tip": tip}
                             for t, tip in enumerate(target_tips or ()))
            else:
                drawn.append({"pose": _rounded_list(_column_major(targets[b])), "success": ok})
    return {
        "collision": _collision(robot, q, _pose_pairs(robot, obstacles), None, obstacles),
        "name": name,
        "kind": "poses",
        "eps_band": float(eps_band),
        "frames": _rounded_list(frames, 5),
        "ellipsoid": _finite_list(_ellipsoids(robot, q), 5),
        "signals": {"t": list(range(q.shape[0])), "tip": _rounded_list(frames[:, robot.dof + 1, 12:15]),
                    "target": None, "sigma_min": _finite_list(sv[:, -1]),
                    **_tip_paths(robot, frames)},
        "targets": drawn,
    }


def _tip_paths(robot: Robot, frames: FloatArray) -> dict[str, Any]:
    """A tree's tip paths ``{"tips": [path of each tip (K, 3)]}``; nothing for a chain."""
    if len(robot.tips) == 1:
        return {}
    return {"tips": [_rounded_list(frames[:, robot.dof + 1 + t, 12:15]) for t in range(len(robot.tips))]}


def ik_scene(robot: Robot, ik: Any, targets: FloatArray | None, *, name: str, eps_band: float,
             obstacles: Any = None) -> dict[str, Any]:
    """An :class:`dlsik.IKResult` or :class:`dlsik.BatchIKResult` with its target pose(s)."""
    q = np.atleast_2d(np.asarray(ik.q, dtype=np.float64))
    success = np.atleast_1d(np.asarray(ik.success, dtype=bool))
    tips = getattr(ik, "tips", None) if len(robot.tips) > 1 else None
    return pose_scene(robot, q, name=name, eps_band=eps_band, targets=targets, success=success, target_tips=tips,
                      obstacles=obstacles)
