"""Collision avoidance in the servo step: its cost against the same step without it, and what it keeps.

Usage: ``python benchmarks/collision.py [--quick]``

The built-in Panda and UR5 (their capsule models, fitted to example-robot-data's meshes) track a
line that passes a ball, above a table plane at the base, with self-collision on, limits (the robot's
position and velocity limits) and a posture task, dt = 1 ms:

- ``Clik(robot, tasks=[Posture()])``: the step without collision avoidance;
- ``Clik(robot, tasks=[Posture()], collision=Collision(scene))``: the same step with every pair
  within 10 cm as a damper row (min_distance 1 cm).

With ``--urdf`` the same arms come from their URDFs with meshes (example-robot-data), whose collision
model is fitted to the meshes (several capsules per mesh, flat ends: docs/collision.md), so the
step carries more shape pairs than with the built-ins' one capsule per link.

Printed per arm: the median time per step of each, their ratio (issue target: <= 3x), the
smallest distance the robot's own model gives over the run's samples, the samples below
min_distance - 1e-5 m (target: 0), the tracking error on the part of the line before the
obstacle, and joint-limit violations. The peers' collision constraints (mink's
CollisionAvoidanceLimit, pink's barriers, placo, EmbodiK) on the same shapes are not part of
this benchmark yet.
"""

from __future__ import annotations

import argparse
import os
import platform
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

import dlsik  # noqa: E402
from dlsik.geometry import Plane, Sphere  # noqa: E402

DT = 1e-3
MIN_DISTANCE = 0.01
TOL = 1e-5
ARMS = {  # start, line, the table's height in the base frame (clear of the moving links at the start)
    "panda": (np.array([0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8]), np.array([0.3, 0.0, 0.0]), 0.0),
    "ur5": (np.array([0.0, -1.2, 1.5, -1.9, -1.57, 0.0]), np.array([0.0, 0.3, 0.0]), -0.1),
}


def _scene(robot: dlsik.Robot, q0: np.ndarray, line: np.ndarray, table: float) -> dlsik.Scene:
    """A 5 cm ball half way along the line, a table plane at height ``table`` (the base's own
    shapes against it are left out: no joint moves them)."""
    p = robot.fk(q0)[:3, 3]
    return dlsik.Scene({"ball": Sphere(p + 0.5 * line + np.array([0.0, 0.0, 0.02]), 0.05),
                        "table": Plane([0.0, 0.0, table], [0.0, 0.0, 1.0])})


def _run(clik: dlsik.Clik, q0: np.ndarray, line: np.ndarray, duration: float) -> tuple[np.ndarray, np.ndarray, float]:
    robot = clik.robot
    T0 = robot.fk(q0)
    T1 = T0.copy()
    T1[:3, 3] += line
    traj = dlsik.Trajectory.line(T0, T1, duration=duration)
    times = traj.times(DT)
    poses, twists = traj.sample(times)
    q = q0.copy()
    Q = np.empty((times.size, q0.size))
    ts = np.empty(times.size)
    step = clik.step
    for k in range(times.size):
        t = time.perf_counter()
        s = step(q, poses[k], twists[k])
        ts[k] = time.perf_counter() - t
        Q[k] = q
        q = q + DT * s.dq
    return Q, poses, float(np.median(ts[50:]))


def _robot(name: str, urdf: bool) -> dlsik.Robot | None:
    if not urdf:
        return dlsik.load_robot(name)
    from dlsik.bench.mesh_arms import mesh_arm

    found = mesh_arm(name)
    return None if found is None else found[0]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="one repeat of a 1 s line")
    ap.add_argument("--urdf", action="store_true", help="the arms' URDFs with meshes (the fitted model)")
    args = ap.parse_args()
    duration, repeats = (1.0, 1) if args.quick else (2.0, 5)
    print(f"machine: {platform.machine()} {os.cpu_count()} cpus, load {os.getloadavg()}; "
          f"python {platform.python_version()}, numpy {np.__version__}, dlsik {dlsik.__version__}")
    for name, (q0, line, table) in ARMS.items():
        robot = _robot(name, args.urdf)
        if robot is None:
            print(f"{name}: URDF or meshes not installed, skipped")
            continue
        scene = _scene(robot, q0, line, table)
        col = dlsik.Collision(scene, min_distance=MIN_DISTANCE, influence=0.1)
        plain_t, guarded_t = [], []
        for _ in range(repeats):
            _, _, tp = _run(dlsik.Clik(robot, tasks=[dlsik.tasks.Posture()]), q0, line, duration)
            Q, poses, tg = _run(dlsik.Clik(robot, tasks=[dlsik.tasks.Posture()], collision=col), q0, line, duration)
            plain_t.append(tp)
            guarded_t.append(tg)
        d = robot.distances(Q, scene)
        moving = [i for i, (a, b) in enumerate(d.pairs) if not (b in scene and robot.collision.link(a).body == 0)]
        dist = d.distance[:, moving].min(axis=1)
        T = robot.fk(Q)
        free = np.arange(len(Q)) < len(Q) // 4  # the first quarter of the line: far from the ball
        err = np.linalg.norm(T[free, :3, 3] - poses[free, :3, 3], axis=1).max()
        outside = np.maximum(robot.lower - Q, Q - robot.upper).max()
        tp, tg = float(np.median(plain_t)) * 1e6, float(np.median(guarded_t)) * 1e6
        S = robot.collision.shapes.kinds.shape[0]
        print(f"{name}{' (URDF)' if args.urdf else ''}, {S} shapes: step {tp:.2f} us, with collision {tg:.2f} us ({len(d.pairs)} pairs): ratio {tg / tp:.2f}; "
              f"min distance {dist.min() * 1e3:.3f} mm, samples below {MIN_DISTANCE - TOL:g} m: "
              f"{int((dist < MIN_DISTANCE - TOL).sum())}; largest excess over the joint limits "
              f"{max(outside, 0.0):.1e} rad; largest tracking error on the free part {err * 1e3:.3f} mm")
    print(f"load at the end {os.getloadavg()}")


if __name__ == "__main__":
    main()
