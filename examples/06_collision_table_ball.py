"""A Panda reaching over a table past a moving ball, with collision avoidance as a hard constraint.

    python examples/06_collision_table_ball.py [--quick] [--save run.npz]

The tool follows a line down towards a table (a box in front of the robot); a ball rolls across the line while the
arm passes. ``dlsik.Collision`` keeps every pair of the arm's capsules, the table and the ball
at least ``min_distance`` apart: where the ball blocks the way the tool waits (the main task is
scaled along its own direction, never bent), and the feedback catches up once the ball has
passed. The run reports the smallest distance, the samples that came within the tolerance of
``min_distance`` (none is the guarantee), the pairs that were held and the tracking error.
The guarantee is for obstacles at rest: a moving one is seen where it stands at each sample,
so it gains on the arm by its own motion over one sample (0.1 mm here, at 1 ms samples).
``--save`` writes the recording, obstacles included, for ``dlsik view panda --recording``.
"""

from __future__ import annotations

import argparse

import numpy as np

import dlsik
from dlsik.geometry import Box, Sphere

MIN_DISTANCE = 0.01  # [m]
TOLERANCE = 1e-5  # [m], the guarantee's tolerance


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="(the run is short already: 3001 samples)")
    parser.add_argument("--save", metavar="PATH", help="write the recording (.npz) here")
    args = parser.parse_args()
    robot = dlsik.load_robot("panda")
    q0 = robot.configuration("home")
    T0 = robot.fk(q0)
    T1 = T0.copy()
    T1[:3, 3] += (0.15, 0.3, -0.3)
    line = dlsik.Trajectory.line(T0, T1, duration=3.0, timing="trapezoidal")
    table = np.eye(4)
    table[:3, 3] = (0.65, 0.0, float(T1[2, 3]) - 0.1 - 0.05)  # its top 10 cm below the line's lower end
    radius = 0.06
    middle = 0.5 * (T0[:3, 3] + T1[:3, 3])
    scene = dlsik.Scene({"table": Box(table, (0.7, 1.2, 0.1)),
                         "ball": Sphere(middle + (0.15, 0.0, 0.0), radius)})

    def roll(t: float, scene: dlsik.Scene) -> None:  # across the line at 0.1 m/s, its middle at t = 1.5 s
        pose = np.eye(4)
        pose[0, 3] = -0.1 * t
        scene.move("ball", pose)

    collision = dlsik.Collision(scene, min_distance=MIN_DISTANCE, influence=0.1)
    rec = dlsik.track(robot, line, q0, collision=collision, scene_motion=roll, tasks=[dlsik.tasks.Posture()])
    d = rec.min_distance
    close = int(np.count_nonzero(d < MIN_DISTANCE - TOLERANCE))
    held = sorted({rec.collision_pairs[g] for g in np.flatnonzero(rec.collision_active.any(axis=0))})
    final = float(np.linalg.norm(T1[:3, 3] - robot.fk(rec.q[-1])[:3, 3]))
    print(f"samples {len(rec)}, smallest distance {1e3 * d.min():.2f} mm (min_distance {1e3 * MIN_DISTANCE:.0f} mm), "
          f"samples closer than min_distance - {TOLERANCE:g} m: {close}")
    print(f"pairs held: {', '.join(f'{a}-{b}' for a, b in held) or 'none'}")
    print(f"worst |e_p| {1e3 * rec.position_error_norm.max():.2f} mm, at the end of the line {1e3 * final:.3f} mm")
    if args.save:
        print(f"recording: {rec.save(args.save)} (dlsik view panda --recording {args.save})")
    if close:
        raise SystemExit(1)


if __name__ == "__main__":
    main()
