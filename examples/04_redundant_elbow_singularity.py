"""A 7-joint arm keeps away from its singularity: the null space raises sigma_min while the tip tracks.

    python examples/04_redundant_elbow_singularity.py [--quick]

The KUKA iiwa14 (rtb-data URDF) tracks a reachable 9 cm line from a well-conditioned start,
then holds the end pose. The plain step (limits=None, no tasks) lets the redundant arm drift
into a singularity; with ``SingularityAvoidance`` (the gradient of sigma_min, in the null space
of the tip task) and a ``Posture`` below it, sigma_min stays up and the error stays small.
"""

from __future__ import annotations

import argparse
import importlib.util
import sys
from pathlib import Path

import numpy as np

import dlsik

# a start and a direction found by a seeded search for lines on which the plain step drifts
Q0 = np.array([-0.29291392842893815, 1.4430305922005169, 2.157362312867671, -1.4738227662677013,
               1.2718129865354193, 0.3997528262023433, 0.00619158451787261])
DIRECTION = np.array([-0.9645306457732514, 0.2439268083883948, 0.10089769825761992])


def _iiwa14() -> dlsik.Robot | None:
    spec = importlib.util.find_spec("rtbdata")
    if spec is None or not spec.submodule_search_locations:
        return None
    path = (Path(list(spec.submodule_search_locations)[0]) / "xacro" / "kuka_description" / "kuka_lbr_iiwa"
            / "urdf" / "lbr_iiwa_14_r820.urdf")
    return dlsik.Robot.from_urdf(path, tip="tool0", base="base_link")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="the line without the hold")
    args = parser.parse_args()
    robot = _iiwa14()
    if robot is None:
        print("rtb-data is not installed (pip install rtb-data): nothing to run")
        sys.exit(0)
    T0 = robot.fk(Q0)
    T1 = T0.copy()
    T1[:3, 3] += 0.09 * DIRECTION
    poses = [T0, T1] if args.quick else [T0, T1, T1]
    traj = dlsik.Trajectory.waypoints(np.stack(poses), [1.0] * (len(poses) - 1))
    runs = {
        "plain step": dlsik.track(robot, traj, Q0, limits=None),
        "limits + SingularityAvoidance + Posture": dlsik.track(
            robot, traj, Q0, tasks=[dlsik.tasks.SingularityAvoidance(), dlsik.tasks.Posture()]),
    }
    print(f"iiwa14, 9 cm line{'' if args.quick else ' + 1 s hold'}, start sigma_min {runs['plain step'].sigma_min[0]:.3f}")
    for name, rec in runs.items():
        print(f"  {name:42s} min sigma_min {rec.sigma_min.min():.4f}  max |e_p| "
              f"{rec.position_error_norm.max() * 1e3:.4f} mm  speed-limit samples {rec.speed_limits.samples.sum()}")


if __name__ == "__main__":
    main()
