"""Clik in a servo loop: q comes from the (simulated) robot every cycle, dq goes to its drives.

    python examples/02_servo_loop.py [--quick]

The simulated drives saturate each joint at its speed limit and add a small delay-free
disturbance; the loop keeps the tool on a moving target and reports the tracking error.
"""

from __future__ import annotations

import argparse

import numpy as np

import dlsik


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer cycles")
    args = parser.parse_args()
    robot = dlsik.load_robot("irb2000")
    q = robot.configuration("home").copy()
    T0 = robot.fk(q)
    T1 = T0.copy()
    T1[:3, 3] += (0.1, 0.2, -0.1)
    traj = dlsik.Trajectory.line(T0, T1, duration=1.0 if args.quick else 3.0, timing="trapezoidal")
    dt = 1e-3
    clik = dlsik.Clik(robot, gain=(100.0, 100.0), dt=dt)  # band DLS on the two-value estimate
    rng = np.random.default_rng(0)
    worst = 0.0
    for t in traj.times(dt):
        step = clik.step(q, traj.pose(t), traj.twist(t))
        dq = np.clip(step.dq, -robot.velocity_limits, robot.velocity_limits)  # the drives saturate
        q = q + dt * dq + rng.normal(scale=1e-6, size=robot.dof)  # and are not perfect
        worst = max(worst, float(np.linalg.norm(step.position_error)))
    print(f"cycles {len(traj.times(dt))}, worst |e_p| {1e3 * worst:.4f} mm, "
          f"final |e_p| {1e3 * np.linalg.norm(traj.pose(traj.duration)[:3, 3] - robot.fk(q)[:3, 3]):.4f} mm")


if __name__ == "__main__":
    main()
