"""What the scripts run inside ``.venv-peers-cpp`` share: the servo setup of placo and EmbodiK with
one frame task per tip, their timed step loops and the JSON in and out.

Used by ``benchmarks/_servo_cpp.py`` (one tip: benchmarks/servo.py; several tips of a tree:
benchmarks/tree_servo.py) and ``benchmarks/_collision_cpp.py`` (the same plus a collision
constraint: benchmarks/collision.py). Like them it never imports dlsik (not installed there).

Input (JSON on stdin), common to all: ``peer`` ("placo" or "embodik"), ``urdf``, ``tip`` (one
frame) or ``tips`` (a list of frames), ``joints`` (names in dlsik's order), ``q0``, ``poses``
((N, 4, 4) for one tip, (N, k, 4, 4) for k tips: the targets of each step), ``dt``,
``repeats``. Output (one JSON line): the peer's and Pinocchio's versions, the per-step times
[s] of every repeat and the q (N, n) of the last repeat, in dlsik's joint order (q[k] is the
configuration step k started from, as for the in-process peers), plus what the script adds.

One step, timed: hand over q and the targets, update the peer's kinematics, solve, integrate.

- placo: ``KinematicsSolver`` with one soft ``FrameTask`` per tip (position and orientation
  weight 1) and a soft ``JointsTask`` towards q0 (weight 1e-3), joint and velocity limits
  enabled (the URDF's), the floating base masked; ``solve(True)`` applies the step to the
  robot's state.
- EmbodiK: ``KinematicsSolver`` with one frame task per tip (all at priority 0, weight 1/dt:
  the task velocity is weight x error, so the target is reached in one step, as the other
  peers' gain 1) and a posture task (priority 1) towards q0, position and velocity limits
  enabled; ``solve_velocity_dq(q)``, then q += dt dq (q in the model's joint order, mapped to
  and from dlsik's by name).
"""

from __future__ import annotations

import importlib.metadata as md
import json
import sys
import time
from collections.abc import Callable
from typing import Any

import numpy as np

__all__ = ["embodik_run", "embodik_tasks", "placo_run", "placo_tasks", "serve", "tips"]

Run = Callable[[], tuple[np.ndarray, np.ndarray]]


def tips(a: dict) -> list[str]:
    """The frames of the input: ``tips``, or the one ``tip``."""
    return list(a["tips"]) if "tips" in a else [a["tip"]]


def placo_tasks(robot: Any, a: dict, poses: np.ndarray, q0: np.ndarray):  # type: ignore[no-untyped-def]
    """placo's solver on ``robot`` (a ``placo.RobotWrapper``): the frame tasks of :func:`tips` at
    their first targets, the posture task, the limits. Returns (solver, frame tasks)."""
    import placo

    solver = placo.KinematicsSolver(robot)
    solver.mask_fbase(True)
    solver.enable_joint_limits(True)
    solver.enable_velocity_limits(True)
    solver.dt = a["dt"]
    frames = []
    for i, tip in enumerate(tips(a)):
        frame = solver.add_frame_task(tip, poses[0, i])
        frame.configure(f"frame_{tip}", "soft", 1.0, 1.0)
        frames.append(frame)
    posture = solver.add_joints_task()
    posture.set_joints({n: float(v) for n, v in zip(a["joints"], q0, strict=True)})
    posture.configure("posture", "soft", 1e-3)
    return solver, frames


def placo_run(robot: Any, solver: Any, frames: list, a: dict, poses: np.ndarray, q0: np.ndarray) -> Run:
    """The timed step loop of placo over ``poses`` (N, k, 4, 4): (Q (N, n), step times (N,))."""
    offsets = [robot.get_joint_offset(n) for n in a["joints"]]

    def run() -> tuple[np.ndarray, np.ndarray]:
        N = poses.shape[0]
        Q = np.empty((N, q0.size))
        dt = np.empty(N)
        q = q0.copy()
        state = robot.state
        full = state.q.copy()
        clock = time.perf_counter
        for k in range(N):
            Q[k] = q
            t = clock()
            full[offsets] = q
            state.q = full
            robot.update_kinematics()
            nxt = poses[min(k + 1, N - 1)]
            for i, frame in enumerate(frames):
                frame.T_world_frame = nxt[i]
            solver.solve(True)
            full = state.q
            q = full[offsets]
            dt[k] = clock() - t
        return Q, dt

    return run


def embodik_tasks(a: dict, q0: np.ndarray):  # type: ignore[no-untyped-def]
    """EmbodiK's model (the URDF reduced to ``joints``) and solver: the frame tasks of
    :func:`tips`, the posture task, the limits. Returns (model, solver, frame tasks, index) with
    ``index`` such that q_model[index] = q (dlsik's order)."""
    import embodik

    model = embodik.RobotModel(a["urdf"], list(a["joints"]), False)
    index = np.array([model.get_joint_config_index(n) for n in a["joints"]])
    solver = embodik.KinematicsSolver(model)
    solver.dt = a["dt"]
    solver.enable_position_limits(True)
    solver.enable_velocity_limits(True)
    frames = []
    for tip in tips(a):
        frame = solver.add_frame_task(f"frame_{tip}", tip)
        frame.priority = 0
        frame.weight = 1.0 / a["dt"]
        frames.append(frame)
    posture = solver.add_posture_task("posture")
    posture.priority = 1
    qm = np.empty(q0.size)
    qm[index] = q0
    posture.set_target_configuration(qm)
    return model, solver, frames, index


def embodik_run(solver: Any, frames: list, index: np.ndarray, a: dict, poses: np.ndarray, q0: np.ndarray) -> Run:
    """The timed step loop of EmbodiK over ``poses`` (N, k, 4, 4): (Q (N, n), step times (N,))."""
    DT = a["dt"]

    def run() -> tuple[np.ndarray, np.ndarray]:
        N = poses.shape[0]
        Q = np.empty((N, q0.size))
        dt = np.empty(N)
        qm = np.empty(q0.size)
        qm[index] = q0
        clock = time.perf_counter
        for k in range(N):
            Q[k] = qm[index]  # outside the timed part
            t = clock()
            nxt = poses[min(k + 1, N - 1)]
            for i, frame in enumerate(frames):
                frame.set_target_pose(np.ascontiguousarray(nxt[i, :3, 3]), np.asfortranarray(nxt[i, :3, :3]))
            dq = solver.solve_velocity_dq(qm)
            qm = qm + DT * dq
            dt[k] = clock() - t
        return Q, dt

    return run


def serve(makers: dict[str, Callable[[dict, np.ndarray, np.ndarray], tuple[Run, dict]]]) -> None:
    """Read the input, build the run of ``makers[peer](a, poses (N, k, 4, 4), q0) -> (run,
    extra output)``, run it once untimed (first allocations), then ``repeats`` times; print the
    JSON line."""
    a = json.load(sys.stdin)
    poses = np.array(a["poses"], dtype=float)
    if poses.ndim == 3:  # one tip
        poses = poses[:, None]
    q0 = np.array(a["q0"], dtype=float)
    run, extra = makers[a["peer"]](a, poses, q0)
    run()  # warm-up (first allocations)
    times, Q = [], None
    for _ in range(int(a["repeats"])):
        Q, dt = run()
        times.append(dt.tolist())
    print(json.dumps({"version": md.version(a["peer"]), "pin": md.version("pin"), "times": times,
                      "q": Q.tolist(), **extra}))
