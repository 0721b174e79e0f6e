"""The servo cycle with collision avoidance of placo and EmbodiK, run inside ``.venv-peers-cpp`` by
benchmarks/collision.py (as benchmarks/_servo_cpp.py does for benchmarks/servo.py).

Input (JSON on stdin): ``peer``, ``urdf`` (the chain with dlsik's collision shapes written as
``<collision>`` elements and the obstacles as links fixed to the base link, see
benchmarks/collision.py), ``capsules`` (per geometry name whose URDF cylinder stands for a
capsule: [radius, length]), ``pairs`` (geometry name pairs to check), ``tip``, ``joints``,
``q0``, ``poses`` (N, 4, 4), ``dt``, ``repeats``, ``min_distance``, ``influence``. Output (one
JSON line): versions, the per-step times [s] of every repeat, the q (N, n) of the last repeat.

- placo: the servo benchmark's ``KinematicsSolver`` (soft frame task, soft posture task, joint
  and velocity limits) plus ``add_avoid_self_collisions_constraint`` as a hard constraint
  (margin ``min_distance``, trigger ``influence``) on exactly the given pairs; each cylinder
  that stands for a capsule is replaced by coal's Capsule before the solver starts.
- EmbodiK: the servo benchmark's solver plus ``configure_collision_constraint(min_distance,
  include_pairs=pairs, max_constraints=5)``; its URDF writes a capsule as a cylinder and two
  balls (their union is the capsule), as its model cannot be edited from Python.
"""

from __future__ import annotations

import importlib.metadata as md
import json
import sys
import time

import numpy as np


def _placo(a: dict, poses: np.ndarray, q0: np.ndarray):  # type: ignore[no-untyped-def]
    import coal
    import pinocchio as pin
    import placo

    robot = placo.RobotWrapper(a["urdf"])
    geom = robot.collision_model
    for name, (radius, length) in a["capsules"].items():  # coal.Capsule(radius, lz), lz the whole length
        geom.geometryObjects[geom.getGeometryId(name)].geometry = coal.Capsule(radius, length)
    geom.removeAllCollisionPairs()
    for x, y in a["pairs"]:
        geom.addCollisionPair(pin.CollisionPair(geom.getGeometryId(x), geom.getGeometryId(y)))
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
    avoid = solver.add_avoid_self_collisions_constraint()
    avoid.self_collisions_margin = a["min_distance"]
    avoid.self_collisions_trigger = a["influence"]
    avoid.configure("collisions", "hard")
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

    return run, len(robot.distances())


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
    solver.configure_collision_constraint(a["min_distance"], include_pairs=[tuple(p) for p in a["pairs"]],
                                          max_constraints=5)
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

    return run, len(a["pairs"])


def main() -> None:
    a = json.load(sys.stdin)
    poses = np.array(a["poses"], dtype=float)
    q0 = np.array(a["q0"], dtype=float)
    make = {"placo": _placo, "embodik": _embodik}[a["peer"]]
    run, pairs = make(a, poses, q0)
    run()  # warm-up (first allocations)
    times, Q = [], None
    for _ in range(int(a["repeats"])):
        Q, dt = run()
        times.append(dt.tolist())
    print(json.dumps({"version": md.version(a["peer"]), "pin": md.version("pin"), "times": times,
                      "q": Q.tolist(), "pairs": pairs}))


if __name__ == "__main__":
    main()
