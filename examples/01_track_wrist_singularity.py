"""Track a path through the IRb2000's wrist singularity: pseudoinverse against band-damped DLS.

    python examples/01_track_wrist_singularity.py [--quick]

The path turns the tool about axis 5 so that q5 passes through 0, 0.01 rad off the singular
orientation. Following it exactly needs q4 and q6 to turn by about pi in a fraction of a second;
band damping instead lets q5 pass through 0, with a small error that the feedback removes.
"""

from __future__ import annotations

import argparse

import numpy as np

import dlsik
from dlsik.experiments.scenarios import build_scenario


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="a shorter path")
    args = parser.parse_args()
    robot = dlsik.load_robot("irb2000")
    sc = build_scenario("wrist", robot, duration=2.0 if args.quick else 4.0, hold=0.3 if args.quick else 1.0)
    methods = {
        "pseudoinverse": dlsik.DampedInverse(dlsik.damping.Constant(0.0), dlsik.singular.ExactSVD()),
        "band DLS (on-line s_min)": dlsik.DampedInverse(dlsik.damping.SigmaBand(eps=0.04, lam_max=0.04),
                                                        dlsik.singular.InverseIteration(count=2)),
    }
    print(f"{'method':26s} {'peak |dq_i|/limit':>18s} {'peak |e_p| mm':>14s} {'final |e_p| m':>14s} {'q5 range deg':>16s}")
    for label, inverse in methods.items():
        rec = dlsik.track(robot, sc.trajectory, sc.q0, inverse=inverse, gain=(100.0, 100.0), dt=1e-3, limits=None)
        q5 = np.degrees(rec.q[:, 4])
        print(f"{label:26s} {rec.joint_speed_ratio.max():18.2f} {1e3 * rec.position_error_norm.max():14.3f} "
              f"{rec.position_error_norm[-1]:14.1e} {q5.min():7.1f} {q5.max():7.1f}")


if __name__ == "__main__":
    main()
