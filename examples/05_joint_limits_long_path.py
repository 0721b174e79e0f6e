"""Hard joint limits on a long path: the servo step never passes a position or speed limit.

    python examples/05_joint_limits_long_path.py [--quick]

The Panda follows a long loop of waypoints, some beyond what its joints allow at the commanded
speed. With the default ``limits`` (the robot's own, enforced by saturation in the null space)
the task is scaled along its own direction where it cannot be met, and the run reports how
often; the plain step (``limits=None``) passes the limits on the same path.
"""

from __future__ import annotations

import argparse

import numpy as np

import dlsik


def _loop(T0: np.ndarray, laps: int) -> dlsik.Trajectory:
    offsets = [(0.0, 0.0, 0.0), (0.12, 0.3, -0.05), (0.05, -0.3, 0.1), (-0.1, -0.05, -0.15), (0.0, 0.0, 0.0)]
    poses = []
    for _ in range(laps):
        for d in offsets[:-1]:
            T = T0.copy()
            T[:3, 3] += d
            poses.append(T)
    poses.append(T0)
    return dlsik.Trajectory.waypoints(np.stack(poses), [0.8] * (len(poses) - 1))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="one lap instead of ten")
    args = parser.parse_args()
    robot = dlsik.load_robot("panda")
    q0 = np.array([0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8])
    traj = _loop(robot.fk(q0), 1 if args.quick else 10)
    runs = {
        "plain step (limits=None)": dlsik.track(robot, traj, q0, limits=None),
        "servo step (limits on, JointLimitDistance)": dlsik.track(
            robot, traj, q0, tasks=[dlsik.tasks.JointLimitDistance(gain=5.0)]),
    }
    print(f"Panda, {traj.duration:g} s loop, {len(runs['plain step (limits=None)'])} samples")
    for name, rec in runs.items():
        print(f"  {name:44s} position-limit samples {rec.position_limits.samples.sum():5d}  "
              f"speed-limit samples {rec.speed_limits.samples.sum():5d}  min task scale {rec.task_scale.min():.3f}  "
              f"saturated samples {int(rec.saturated.any(axis=1).sum())}  max |e_p| "
              f"{rec.position_error_norm.max() * 1e3:.2f} mm")


if __name__ == "__main__":
    main()
