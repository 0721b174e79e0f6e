"""Write an SRDF for an arm of dlsik.bench.mesh_arms by the rules of MoveIt's setup assistant.

Usage: ``python benchmarks/moveit_srdf.py ARM OUT.srdf [--samples N]``

For an arm that ships no SRDF (the iiwa14 of rtb-data), so that it is measured as the Panda and
the UR5 are, with the SRDFs their MoveIt configurations were generated with: over N seeded
random configurations within the limits (MoveIt's default sampling density, 10,000), coal's
distance between the URDF's own collision meshes of every two links with meshes. A pair is
disabled as ``Adjacent`` (one joint apart), ``Default`` (in contact at the zero configuration),
``Always`` (in contact at every sample) or ``Never`` (in contact at none). The smallest
distance per pair is written as a comment.
"""

from __future__ import annotations

import argparse
import itertools
from pathlib import Path

import numpy as np

from dlsik.bench.mesh_arms import MeshDistances, mesh_arm


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("arm")
    parser.add_argument("out", type=Path)
    parser.add_argument("--samples", type=int, default=10000)
    args = parser.parse_args()
    found = mesh_arm(args.arm)
    if found is None:
        raise SystemExit(f"{args.arm}: URDF or meshes not installed")
    robot, urdf, packages = found
    meshes = MeshDistances(robot, urdf, packages)
    body = {lc.link: lc.body for lc in robot.collision.links}
    links = [link for link in meshes.by_link if link in body]
    pairs = list(itertools.combinations(links, 2))
    zero = meshes.pairs(np.zeros(robot.dof), pairs)
    D = np.array([meshes.pairs(q, pairs) for q in robot.random_configurations(args.samples, seed=11)])
    note = f"{args.arm}: MoveIt setup assistant's rules on coal's mesh distances, {args.samples} seeded samples"
    lines = ['<?xml version="1.0"?>', f"<!-- {note} (benchmarks/moveit_srdf.py) -->", f'<robot name="{args.arm}">']
    for k, (a, b) in enumerate(pairs):
        if abs(body[a] - body[b]) == 1:
            reason = "Adjacent"
        elif zero[k] <= 0:
            reason = "Default"
        elif np.all(D[:, k] <= 0):
            reason = "Always"
        elif np.all(D[:, k] > 0):
            reason = "Never"
        else:
            print(f"kept {a} - {b}: in contact at {np.mean(D[:, k] <= 0) * 100:.2f} % of the samples")
            continue
        lines.append(f'  <disable_collisions link1="{a}" link2="{b}" reason="{reason}"/>  '
                     f"<!-- smallest mesh distance {D[:, k].min() * 1e3:.1f} mm -->")
    lines.append("</robot>")
    args.out.write_text("\n".join(lines) + "\n")
    print(f"wrote {args.out}: {len(lines) - 4} pairs disabled of {len(pairs)}")


if __name__ == "__main__":
    main()
