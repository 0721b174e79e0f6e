"""Weighted DLS puts the unavoidable error where you choose (Chiaverini, Egeland & Kanestrom 1991).

    python examples/03_weighted_dls.py [--quick]

At the wrist singularity some tool motion is lost. Unweighted DLS spreads the error over
position and orientation; de-weighting orientation (weight 0.1) keeps the tool point on the
path and lets the orientation take the error.
"""

from __future__ import annotations

import argparse
import math

import dlsik
from dlsik.experiments.scenarios import build_scenario


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="a shorter path")
    args = parser.parse_args()
    robot = dlsik.load_robot("irb2000")
    sc = build_scenario("wrist", robot, duration=2.0 if args.quick else 4.0, hold=0.2)
    band = dlsik.damping.SigmaBand(eps=0.04, lam_max=0.04)
    for label, weights in (("unweighted", None), ("orientation weight 0.1", [1, 1, 1, 0.1, 0.1, 0.1])):
        inverse = dlsik.DampedInverse(band, dlsik.singular.InverseIteration(count=2), weights=weights)
        rec = dlsik.track(robot, sc.trajectory, sc.q0, inverse=inverse, gain=(100.0, 100.0), dt=1e-3, limits=None)
        print(f"{label:24s} peak |e_p| {1e3 * rec.position_error_norm.max():7.3f} mm, "
              f"peak orientation error {math.degrees(rec.rotation_error.max()):6.3f} deg")


if __name__ == "__main__":
    main()
