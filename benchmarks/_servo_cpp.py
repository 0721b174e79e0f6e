"""The servo cycle of placo and EmbodiK, run inside ``.venv-peers-cpp`` by benchmarks/servo.py.

Input (JSON on stdin): ``peer`` ("placo" or "embodik"), ``urdf`` (the kinematics-only copy the
other peers read), ``tip``, ``joints`` (names in dlsik's order), ``q0``, ``poses`` (N, 4, 4: the
target of each step), ``dt``, ``repeats``. Output (one JSON line): the peer's version, the
per-step times [s] of every repeat and the q (N, n) of the last repeat (q[k] is the
configuration the step k started from, as for the other peers).

One step, timed: hand over q and the target, update the peer's kinematics, solve, integrate.

- placo: ``KinematicsSolver`` with a soft ``FrameTask`` (position and orientation weight 1) and a
  soft ``JointsTask`` towards q0 (weight 1e-3), joint and velocity limits enabled (the URDF's),
  the floating base masked; ``solve(True)`` applies the step to the robot's state.
- EmbodiK: ``KinematicsSolver`` with a frame task (priority 0, weight 1/dt: the task velocity is
  weight x error, so the target is reached in one step, as the peers' gain 1) and a posture task
  (priority 1) towards q0, position and velocity limits enabled; ``solve_velocity_dq(q)``, then
  q += dt dq.

No dlsik and no timing of anything but the step; the errors are computed by the caller.
"""

from __future__ import annotations

import importlib.metadata as md
import json
import sys
import time

import numpy as np


def _placo(a: dict, poses: np.ndarray, q0: np.ndarray):  # type: ignore[no-untyped-def]
    import placo

    robot = placo.RobotWrapper(a["urdf"], placo.Flags.ignore_collisions)
    names = a["joints"]
    solver = placo.KinematicsSolver(robot)
    solver.mask_fbase(True)
    solver.enable_joint_limits(True)
    solver.enable_velocity_limits(True)
    solver.dt = a["dt"]
    frame = solver.add_frame_task(a["tip"], poses[0])
    frame.configure("frame", "soft", 1.0, 1.0)
    posture = solver.add_joints_task()
    posture.set_joints({n: float(v) for n, v in zip(names, q0, strict=True)})
    posture.configure("posture", "soft", 1e-3)
    offsets = [robot.get_joint_offset(n) for n in names]

    def run():  # type: ignore[no-untyped-def]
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
            frame.T_world_frame = poses[min(k + 1, N - 1)]
            solver.solve(True)
            full = state.q
            q = full[offsets]
            dt[k] = clock() - t
        return Q, dt

    return run


def _embodik(a: dict, poses: np.ndarray, q0: np.ndarray):  # type: ignore[no-untyped-def]
    import embodik

    model = embodik.RobotModel(a["urdf"], list(a["joints"]), False)
    solver = embodik.KinematicsSolver(model)
    solver.dt = a["dt"]
    solver.enable_position_limits(True)
    solver.enable_velocity_limits(True)
    frame = solver.add_frame_task("frame", a["tip"])
    frame.priority = 0
    frame.weight = 1.0 / a["dt"]
    posture = solver.add_posture_task("posture")
    posture.priority = 1
    posture.set_target_configuration(q0.copy())
    DT = a["dt"]

    def run():  # type: ignore[no-untyped-def]
        N = poses.shape[0]
        Q = np.empty((N, q0.size))
        dt = np.empty(N)
        q = q0.copy()
        clock = time.perf_counter
        for k in range(N):
            Q[k] = q
            t = clock()
            T = poses[min(k + 1, N - 1)]
            frame.set_target_pose(np.ascontiguousarray(T[:3, 3]), np.asfortranarray(T[:3, :3]))
            dq = solver.solve_velocity_dq(q)
            q = q + DT * dq
            dt[k] = clock() - t
        return Q, dt

    return run


def main() -> None:
    a = json.load(sys.stdin)
    poses = np.array(a["poses"], dtype=float)
    q0 = np.array(a["q0"], dtype=float)
    make = {"placo": _placo, "embodik": _embodik}[a["peer"]]
    run = make(a, poses, q0)
    run()  # warm-up (first allocations)
    times, Q = [], None
    for _ in range(int(a["repeats"])):
        Q, dt = run()
        times.append(dt.tolist())
    print(json.dumps({"version": md.version(a["peer"]), "pin": md.version("pin"), "times": times,
                      "q": Q.tolist()}))


if __name__ == "__main__":
    main()
