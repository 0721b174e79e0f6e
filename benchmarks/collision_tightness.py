"""How tight the conservative collision model is: dlsik's distances against coal's mesh distances.

Usage: ``python benchmarks/collision_tightness.py [--quick] [--configs N] [--arm NAME]``

For each arm with collision meshes (the Panda and UR5 URDFs of example-robot-data, the iiwa14 of
rtb-data; :mod:`dlsik.bench.mesh_arms`) at random configurations (seeded), with a ball of
random centre and radius per configuration (radius 2 to 15 cm, centre within 0.8 m of the
base, above the floor), the gap ``d_mesh - d_dlsik`` [mm] per pair: coal's distance between
the URDF's own collision meshes (BVH models, exact triangle distances) minus dlsik's. Printed
per arm, for the self pairs and for the link-ball pairs apart, then both together: the median,
the 90th percentile, the largest gap, the number of pairs (only pairs apart in coal: a crossing
pair has no gap to measure), and the count of pairs where dlsik lies ABOVE the mesh distance
(the guarantee says 0). Also the shapes per arm and the time the fit took.

Targets (issue 17): median <= 10 mm and 90th percentile <= 30 mm per arm (obstacle and self
pairs together). Like with like: each arm's self pairs are those its SRDF leaves, an SRDF by
MoveIt's setup assistant's rules (the Panda's and the UR5's own; for the iiwa14, which ships
none, ``benchmarks/data/iiwa14.srdf`` from ``benchmarks/moveit_srdf.py``); the iiwa14 is also
measured on all its pairs, without an SRDF. Nothing here is timed against a peer: the load
average is printed only because the fit time depends on it.
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import numpy as np

import dlsik
from dlsik import geometry as g
from dlsik.bench.mesh_arms import MeshDistances, mesh_arm

# The Panda and the UR5 ship the SRDFs of their MoveIt configurations; the iiwa14 of rtb-data
# ships none, so it is measured twice: on all its pairs, and with the SRDF that MoveIt's setup
# assistant's rules give on its meshes (benchmarks/moveit_srdf.py wrote it), like the other two.
IIWA_SRDF = Path(__file__).resolve().parent / "data" / "iiwa14.srdf"


def _balls(count: int, seed: int) -> list[tuple[np.ndarray, float]]:
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(count):
        c = np.array([rng.uniform(-0.8, 0.8), rng.uniform(-0.8, 0.8), rng.uniform(0.0, 1.0)])
        out.append((c, float(rng.uniform(0.02, 0.15))))
    return out


def gaps(robot: dlsik.Robot, meshes: MeshDistances, count: int, seed: int = 7) -> dict[str, np.ndarray]:
    """{'self', 'obstacle'}: gaps [m] of the pairs apart in coal; 'above': dlsik above coal (count per kind)."""
    import coal

    n_self = len(robot.collision.self_pairs)
    out: dict[str, list[float]] = {"self": [], "obstacle": []}
    above = {"self": 0, "obstacle": 0}
    Q = robot.random_configurations(count, seed=seed)
    for q, (c, r) in zip(Q, _balls(count, seed + 1)):
        scene = dlsik.Scene({"ball": g.Sphere(c, r)})
        d = robot.distances(q, scene)
        ref = meshes.pairs(q, d.pairs, {"ball": (coal.Sphere(r), coal.Transform3s(np.eye(3), c))})
        for kind, sl in (("self", slice(0, n_self)), ("obstacle", slice(n_self, None))):
            x, y = d.distance[sl], ref[sl]
            known = np.isfinite(y)
            above[kind] += int(np.sum(x[known] > np.maximum(y[known], 0.0) + 1e-9))
            apart = known & (y > 0)
            out[kind].extend((y[apart] - x[apart]).tolist())
    res = {k: np.array(v) for k, v in out.items()}
    res["above"] = np.array([above["self"], above["obstacle"]])
    return res


def _line(label: str, x: np.ndarray) -> str:
    if x.size == 0:
        return f"    {label:<9} no pairs apart"
    return (f"    {label:<9} median {np.median(x) * 1e3:6.1f} mm | p90 {np.percentile(x, 90) * 1e3:6.1f} mm | "
            f"max {x.max() * 1e3:6.1f} mm | {x.size} pairs")


def run(name: str, count: int, srdf: Path | None = None) -> dict[str, float] | None:
    found = mesh_arm(name, srdf=srdf)
    if found is None:
        print(f"{name}: URDF or meshes not installed, skipped")
        return None
    if srdf is not None:
        name = f"{name} with {srdf.name}"
    robot, urdf, packages = found
    t0 = time.perf_counter()
    model = robot.collision
    fit = time.perf_counter() - t0
    meshes = MeshDistances(robot, urdf, packages)
    res = gaps(robot, meshes, count)
    both = np.concatenate([res["self"], res["obstacle"]])
    print(f"{name}: {model.shapes.kinds.shape[0]} shapes on {sum(1 for lc in model.links if lc.shapes)} links, "
          f"{len(model.self_pairs)} self pairs; fit {fit:.1f} s; {count} configurations")
    print(_line("self", res["self"]))
    print(_line("obstacle", res["obstacle"]))
    print(_line("all", both))
    print(f"    above the mesh distance: self {res['above'][0]}, obstacle {res['above'][1]} (must be 0)")
    return {"median": float(np.median(both)), "p90": float(np.percentile(both, 90))}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="40 configurations per arm")
    parser.add_argument("--configs", type=int, default=300, help="configurations per arm")
    parser.add_argument("--arm", choices=["panda", "ur5", "iiwa14"], help="one arm only")
    args = parser.parse_args()
    count = 40 if args.quick else args.configs
    print(f"dlsik {dlsik.__version__}; load average {os.getloadavg()}")
    worst = {}
    for name, srdf in (("panda", None), ("ur5", None), ("iiwa14", None), ("iiwa14", IIWA_SRDF)):
        if args.arm not in (None, name):
            continue
        if srdf is not None and not srdf.is_file():
            print(f"{name}: {srdf} missing (benchmarks/moveit_srdf.py writes it), skipped")
            continue
        r = run(name, count, srdf)
        if r is not None:
            worst[name if srdf is None else f"{name}+srdf"] = r

    def met(names: list[str]) -> str:
        ok = all(worst[n]["median"] <= 0.010 and worst[n]["p90"] <= 0.030 for n in names if n in worst)
        return "met" if ok else "NOT met"

    print(f"targets (median <= 10 mm, p90 <= 30 mm on every arm), each arm with an SRDF of MoveIt's rules "
          f"(panda, ur5, iiwa14+srdf): {met(['panda', 'ur5', 'iiwa14+srdf'])}; the iiwa14 on all its pairs "
          f"(no SRDF): {met(['iiwa14'])}; load average at the end {os.getloadavg()}")


if __name__ == "__main__":
    main()
