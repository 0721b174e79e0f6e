"""Closed-loop tracking of a trajectory: the only place in dlsik that integrates q."""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from typing import Any

import numpy as np

from dlsik._typing import ArrayLike, FloatArray
from dlsik.clik._frame_weights import frame_inverse
from dlsik.clik.recording import Recording, limit_report, rotation_angles
from dlsik.clik.result import decode_raw
from dlsik.clik.step import Clik, Inverse
from dlsik.errors import InputError, UnknownNameError
from dlsik.spatial import OrientationError
from dlsik.validation import check_array

__all__ = ["check_run_size", "track"]


def _scale_to_limits(dq: FloatArray, q: FloatArray, dt: float, vmax: FloatArray,
                     lower: FloatArray, upper: FloatArray) -> tuple[FloatArray, float]:
    """dq scaled uniformly to |dq_i| <= vmax_i, then joints that would pass a position limit stopped on it."""
    ratio = float(np.max(np.abs(dq) / vmax))
    scale = 1.0 if ratio <= 1.0 else 1.0 / ratio
    # the clip only removes the rounding of the uniform scaling
    out = np.clip(dq * scale, -vmax, vmax)
    q_next = q + dt * out
    over = q_next > upper
    under = q_next < lower
    if over.any() or under.any():
        out = out.copy()
        # a joint inside its range stops on the limit; one already beyond it may not move further out
        out[over] = np.where(q[over] <= upper[over], (upper[over] - q[over]) / dt, 0.0)
        out[under] = np.where(q[under] >= lower[under], (lower[under] - q[under]) / dt, 0.0)
    return out, scale


# bytes per sample and joint, and per sample, of the arrays a run allocates (q, dq, J, masks, poses, ...)
_BYTES_PER_JOINT = 8 * 10 + 2
_BYTES_PER_SAMPLE = 8 * 64


def _memory_bytes() -> float:
    try:
        return float(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (ValueError, OSError, AttributeError):
        return 2.0**36


def check_run_size(duration: Any, dt: float, n: int) -> None:
    """Raise InputError when duration / dt samples cannot be counted or would not fit in memory."""
    if duration is None:
        return
    samples = float(duration) / dt
    if not math.isfinite(samples) or samples > 2.0**62:
        raise InputError(f"dt: expected a sample time giving a countable number of samples, got dt = {dt:g} s "
                         f"for a {float(duration):g} s trajectory ({samples:g} samples)")
    need = (samples + 1.0) * (_BYTES_PER_JOINT * n + _BYTES_PER_SAMPLE)
    have = _memory_bytes()
    if need > have:
        raise InputError(f"trajectory: a run of {samples + 1:.4g} samples (duration {float(duration):g} s, "
                         f"dt {dt:g} s) needs about {need / 2**30:.4g} GiB for its arrays; this machine has "
                         f"{have / 2**30:.4g} GiB. Use a larger dt or a shorter trajectory")


def track(
    robot: Any,
    trajectory: Any,
    q0: ArrayLike,
    *,
    inverse: Inverse | None = None,
    gain: Any = (100.0, 100.0),
    dt: float = 1e-3,
    orientation_error: OrientationError = "quaternion",
    enforce_limits: bool = False,
    progress: Callable[[int], None] | None = None,
    limits: Any = "robot",
    tasks: Any = (),
    collision: Any = None,
    weights: ArrayLike | None = None,
    priority: Any = None,
    scene_motion: Callable[[float, Any], None] | None = None,
) -> Recording:
    """Track ``trajectory`` from ``q0`` with CLIK, dq = J#(q)(v_d + K e), q_{k+1} = q_k + dt dq_k.

    Args:
        robot: the :class:`dlsik.Robot`.
        trajectory: a :class:`dlsik.Trajectory` (anything with ``times(dt)`` and ``sample(t)``);
            on a tree, ``{tip: trajectory}`` for the tips to track (the run lasts as long as the
            longest; a shorter one holds its end pose), the others free (docs/trees.md).
        q0: initial joint positions (n,).
        inverse: the inverse J# (``solve(J, v)``); default band damping on the two-value
            on-line estimate. It is reset before the run.
        gain: ``(k_p, k_o)`` [1/s] or None for the open loop (dt * k < 2 is required).
        dt: sample time [s].
        orientation_error: ``"quaternion"`` or ``"angle-axis"``.
        enforce_limits: (for ``limits=None``) scale dq uniformly so every |dq_i| stays within the
            speed limit, then stop joints on their position limits. Either way the run reports
            how often and how far the limits were passed (``Recording.position_limits``,
            ``speed_limits``).
        progress: called with the number of samples done every 256 samples (for a progress bar).
        limits: ``"robot"`` (default: the robot's position and velocity limits, enforced in every
            step by SNS), a :class:`dlsik.JointLimits`, or None (the plain step of the paper).
        tasks: lower-priority tasks (:mod:`dlsik.tasks`), highest first (docs/servo.md).
        collision: a :class:`dlsik.Collision` (self-collision and obstacles as hard constraints,
            docs/collision.md), or None. The recording then carries the smallest distance per
            sample and the pairs whose constraints were held.
        weights: task weights (6,) of the frame task, as in :class:`dlsik.Clik`; None: the full
            pose, or the position alone on an arm of fewer than 6 joints (with a notice).
        priority: the tips' levels on a tree (see :class:`dlsik.Clik`); None: every tip of
            ``trajectory`` in the main task.
        scene_motion: obstacles that move during the run: called as ``scene_motion(t_k, scene)``
            before the step of each sample k, with ``collision.scene``, which it may move or
            update (``scene.move``, ``scene.update``). Needs ``collision`` with a scene. The
            recording keeps the obstacles as they stood at each sample (``obstacle_rows``).
    Returns:
        A :class:`Recording` of the N samples of ``trajectory.times(dt)``.
    """
    if isinstance(trajectory, dict) and priority is None:
        tips = getattr(robot, "tips", ())
        unknown = [k for k in trajectory if k not in tips]
        if unknown or not trajectory:
            raise UnknownNameError(f"trajectory: {unknown[0]!r} is not a tip of {robot.name}; tips: {', '.join(tips)}"
                                   if unknown else f"trajectory: expected {{tip: trajectory}} for some of the tips "
                                   f"{', '.join(tips)}, got an empty dict")
        priority = [[t for t in tips if t in trajectory]]
    inverse = frame_inverse(inverse, weights, robot, collision, "track")
    clik = Clik(robot, inverse=inverse, gain=gain, dt=dt, orientation_error=orientation_error, limits=limits,
                tasks=tasks, collision=collision, priority=priority)
    if not isinstance(enforce_limits, bool):
        raise InputError(f"enforce_limits: expected True or False, got {enforce_limits!r}")
    scene = getattr(collision, "scene", None)
    if scene_motion is not None and (not callable(scene_motion) or scene is None):
        raise InputError("scene_motion: expected a callable (t, scene) and a collision= with a scene, got "
                         + (f"{type(scene_motion).__name__}" if not callable(scene_motion) else "no scene to move"))
    if progress is not None and not callable(progress):
        raise InputError(f"progress: expected a callable taking the number of samples done, or None, "
                         f"got {type(progress).__name__}")
    n = robot.dof
    q = check_array(q0, "q0", [(n,)]).copy()
    if clik._frames is not None:
        times, poses, twists, targets = _tree_samples(clik, trajectory)
    else:
        _check_trajectory(trajectory, "trajectory")
        check_run_size(getattr(trajectory, "duration", None), clik.dt, n)
        times = trajectory.times(clik.dt)
        poses, twists = trajectory.sample(times)
        targets = None
    N = times.shape[0]
    ne = 6 if clik._servo is None else clik._servo.ne
    Q = np.empty((N, n))
    DQ = np.empty((N, n))
    E = np.empty((N, ne))
    est = np.empty(N)
    lam2 = np.empty(N)
    scale = np.ones(N)
    servo = clik._servo is not None
    raw = np.zeros((N, 3 * n + ne + 4 + 3 * clik._servo.L)) if servo else None
    sv = clik._servo
    packed = sv.collision if servo else None
    dmin = np.full(N, np.inf) if packed is not None else None
    active = np.zeros((N, packed.G), dtype=bool) if packed is not None else None
    M = 0 if scene is None else len(scene)
    ob_kinds = np.zeros((N, M), dtype=np.int64) if scene is not None else None
    ob_rows = np.zeros((N, M, 16)) if scene is not None else None
    est_vals: list[Any] = []
    vmax, lower, upper = robot.velocity_limits, robot.lower, robot.upper
    clik.reset()
    step = clik.step
    dt = clik.dt
    tp, tv = (poses, twists) if targets is None else targets
    for k in range(N):
        if scene is not None:
            if scene_motion is not None:
                scene_motion(float(times[k]), scene)
            ob_kinds[k], ob_rows[k] = scene.kinds, scene.rows
        s = step(q, tp[k], tv[k])
        dq = s.dq
        res = s.solve
        if servo:
            raw[k] = s.raw
            if packed is not None:
                dmin[k] = s.min_distance
                if s.held is not None:
                    active[k] = sv.active_groups()
        if enforce_limits:
            dq, scale[k] = _scale_to_limits(dq, q, dt, vmax, lower, upper)
        Q[k] = q
        DQ[k] = dq
        E[k] = s.error
        lam2[k] = res.lam2
        est_vals.append(getattr(res, "sigma_est", None))
        est[k] = res.sigma_min_est
        q = q + dt * dq
        if progress is not None and (k + 1) % 256 == 0:
            progress(k + 1)
    if progress is not None:
        progress(N)
    if servo:
        per = decode_raw(raw, n, ne)
        task_scale, saturated, conflict = per["task_scale"].copy(), per["saturated"], per["limit_conflict"]
        lam2_levels, level_scale = per["lam2_levels"].copy(), per["level_scale"].copy()
    else:
        task_scale, level_scale = np.ones(N), np.ones((N, 1))
        saturated, conflict = np.zeros((N, n), dtype=bool), np.zeros((N, n), dtype=bool)
        lam2_levels = lam2[:, None].copy()
    frames, frame_error, frame_rot = (), None, None
    if clik._frames is not None:
        frames, tree = clik.frames, clik._frames.plan.robot
        T_all = np.stack([tree.fk(Q, frame=f) for f in frames], axis=1)
        frame_error = E.reshape(N, -1, 6).copy()
        k = targets[0].shape[1]
        des = [targets[0][:, i] if i < k else np.broadcast_to(clik._frames.T[i], (N, 4, 4))
               for i in range(len(frames))]  # a Frame task's own target (captured at the start, if None)
        frame_rot = np.stack([rotation_angles(T_all[:, i], des[i]) for i in range(len(frames))], axis=1)
        J = np.concatenate([tree.jacobian(Q, frame=f) for f in clik._frames.plan.main], axis=1)
        T = T_all[:, 0]
    else:
        T, J = robot.fk_jacobian(Q)
    svals = np.linalg.svd(J, compute_uv=False)
    sigma_est = est[:, None] if est_vals[0] is None else np.asarray(est_vals, dtype=np.float64).reshape(N, -1)
    lim = clik.limits
    if lim is not None:  # the limits enforced are the ones reported
        vmax, lower, upper = lim.velocity, lim.lower, lim.upper
    pos_excess = np.maximum(lower - Q, Q - upper)
    return Recording(
        t=times, q=Q, dq=DQ, position_error=E[:, :3].copy(), orientation_error=E[:, 3:6].copy(),
        rotation_error=rotation_angles(T, poses), singular_values=svals, sigma_min_est=est,
        sigma_est=sigma_est, lam2=lam2, speed_scale=scale,
        position_limits=limit_report(pos_excess), speed_limits=limit_report(np.abs(DQ) - vmax),
        dt=clik.dt, gain=clik.gain, velocity_limits=np.asarray(vmax, dtype=np.float64),
        orientation_mode=orientation_error, robot_name=robot.name, joint_names=tuple(robot.joint_names),
        pose_des=poses, task_scale=task_scale, saturated=saturated, lam2_levels=lam2_levels,
        level_scale=level_scale, limit_conflict=conflict, min_distance=dmin,
        collision_pairs=() if packed is None else packed.names, collision_active=active,
        frames=frames, frame_error=frame_error, frame_rotation_error=frame_rot,
        obstacle_names=() if scene is None else scene.names, obstacle_kinds=ob_kinds, obstacle_rows=ob_rows,
    )


def _check_trajectory(trajectory: Any, what: str) -> None:
    if not (callable(getattr(trajectory, "times", None)) and callable(getattr(trajectory, "sample", None))):
        raise InputError(f"{what}: expected a dlsik.Trajectory, got {type(trajectory).__name__}")


def _tree_samples(clik: Clik, trajectory: Any) -> tuple[FloatArray, FloatArray, FloatArray, Any]:
    """A tree run's times (N,), the first frame's desired poses (N, 4, 4) and twists (N, 6), and
    every tasked tip's stacked targets ((N, k, 4, 4), (N, k, 6)) in the step's order."""
    frames = clik._frames
    tips = frames.plan.tipped
    if not isinstance(trajectory, dict):
        if len(tips) != 1:
            raise InputError(f"trajectory: expected {{tip: trajectory}} for the tips {', '.join(tips)}, got "
                             f"{type(trajectory).__name__}")
        trajectory = {tips[0]: trajectory}
    unknown = [k for k in trajectory if k not in tips]
    missing = [t for t in tips if t not in trajectory]
    if unknown or missing:
        raise UnknownNameError(f"trajectory: expected trajectories for the tasked tips {', '.join(tips)}, got "
                               f"{', '.join(map(repr, trajectory))}")
    for t in tips:
        _check_trajectory(trajectory[t], f"trajectory[{t!r}]")
        check_run_size(getattr(trajectory[t], "duration", None), clik.dt, clik._robot.dof)
    longest = max(tips, key=lambda t: trajectory[t].times(clik.dt).shape[0])
    times = trajectory[longest].times(clik.dt)
    samples = [trajectory[t].sample(times) for t in tips]
    P = np.ascontiguousarray(np.stack([p for p, _ in samples], axis=1))
    V = np.ascontiguousarray(np.stack([v for _, v in samples], axis=1))
    return times, P[:, 0].copy(), V[:, 0].copy(), (P, V)
