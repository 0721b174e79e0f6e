"""robot.distances: cost per configuration, against one pinocchio.computeDistances on the meshes,
and how tight the conservative capsules are.

Usage: ``python benchmarks/distances.py [--quick]``

For each arm (the Panda, UR5 and iiwa14 URDFs with their meshes, and the built-in Panda and
UR5), with its full self-collision pair list and a scene of one ball and a table plane:

- ``call``: one Python call ``robot.distances(q, scene)`` [us];
- ``kernel``: the compiled kernel behind the call (``group_minima``: the per-pair minima, with
  the bounding-sphere pre-test) alone, called in a compiled loop [us];
- ``batch``: ``robot.distances(Q, scene)`` for Q (B, n), per configuration [us] and pairs/s;
- ``pinocchio``: one ``pinocchio.computeDistances`` over the same pairs on the URDF's collision
  meshes and the ball (coal BVH models) [us], and the ratio kernel / pinocchio;
- ``gap``: dlsik's distance below coal's mesh distance over random configurations, median and
  90th percentile [mm] (pairs apart in coal only), and the count of pairs where dlsik is above
  (the guarantee says 0).

Targets (issue 17): kernel <= 2 us per configuration on a 7-joint arm; batch >= 5e6 pairs/s on
2 cores; gap median <= 10 mm and 90th percentile <= 30 mm. Each time is the minimum over
repeats of a mean over a loop; the load average is printed: on shared cores the figures of a
loaded machine are not figures to publish.
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import numba as nb
import numpy as np

import dlsik
from dlsik import geometry as g
from dlsik.bench.mesh_arms import MeshDistances, mesh_arm
from dlsik.model import _collision_kernels as CK
from dlsik.model.collision import packed_pairs

BALL = ([0.45, 0.2, 0.45], 0.05)


@nb.njit(cache=True)
def _kernel_loop(F, jtype, Q, ci, cf, sk, sr, st, repeats):  # type: ignore[no-untyped-def]
    acc = 0.0
    for _ in range(repeats):
        for b in range(Q.shape[0]):
            CK.group_minima(F, jtype, Q[b], ci, cf, sk, sr, st)
            acc += st[-1]
    return acc


def _best(fn, repeats: int) -> float:
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        count = fn()
        best = min(best, (time.perf_counter() - t0) / count)
    return best


def _scene() -> dlsik.Scene:
    return dlsik.Scene({"ball": g.Sphere(*BALL), "table": g.Plane([0, 0, -0.01], [0, 0, 1])})


def _pinocchio(meshes: MeshDistances, pairs: list[tuple[str, str]]):
    """A computeDistances call over the same pairs (the table plane left out: a BVH against a
    half-space is not what pinocchio users time), with the ball as a geometry object."""
    import coal
    import pinocchio as pin

    geom = meshes.geom.copy()
    ball = pin.GeometryObject("ball", 0, 0, pin.SE3(np.eye(3), np.array(BALL[0])), coal.Sphere(BALL[1]))
    ball_id = geom.addGeometryObject(ball)
    by_link = dict(meshes.by_link)
    by_link["ball"] = [ball_id]
    for a, b in pairs:
        if b == "table":
            continue
        for i in by_link.get(a, []):
            for j in by_link.get(b, []):
                geom.addCollisionPair(pin.CollisionPair(i, j))
    gdata = pin.GeometryData(geom)
    model, data = meshes.model, meshes.data

    def call(q: np.ndarray) -> None:
        qp = pin.neutral(model)
        qp[meshes.index] = q
        pin.computeDistances(model, data, geom, gdata, qp)

    return call, len(geom.collisionPairs)


def _gaps(robot: dlsik.Robot, meshes: MeshDistances, count: int, base: np.ndarray) -> tuple[float, float, int, int]:
    import coal

    scene = dlsik.Scene({"ball": g.Sphere(*BALL)})
    world = base[:3, :3] @ np.array(BALL[0])
    obstacle = {"ball": (coal.Sphere(BALL[1]), coal.Transform3s(np.eye(3), world))}
    gaps, above = [], 0
    for q in robot.random_configurations(count, seed=7):
        d = robot.distances(q, scene)
        ref = meshes.pairs(q, d.pairs, obstacle)
        apart = np.isfinite(ref) & (ref > 0)
        above += int(np.sum(d.distance[np.isfinite(ref)] > np.maximum(ref[np.isfinite(ref)], 0) + 1e-9))
        gaps.extend(ref[apart] - d.distance[apart])
    gaps = np.array(gaps)
    return float(np.median(gaps)), float(np.percentile(gaps, 90)), above, gaps.size


def run(name: str, builtin: bool, quick: bool, no_gaps: bool = False) -> None:
    found = mesh_arm(name)
    if found is None:
        print(f"{name}: URDF or meshes not installed, skipped")
        return
    urdf_robot, urdf, packages = found
    robot = dlsik.load_robot(name) if builtin else urdf_robot
    label = f"{name} ({'built-in' if builtin else 'URDF'}, {robot.dof} joints)"
    t0 = time.perf_counter()
    model = robot.collision
    fit = time.perf_counter() - t0
    scene = _scene()
    q = robot.random_configurations(1, seed=1)[0]
    d = robot.distances(q, scene)
    packed = packed_pairs(robot, scene)
    P = packed.table.pairs.shape[0]
    sk, sr = scene.arrays()
    Q = robot.random_configurations(200 if quick else 2000, seed=2)
    repeats = 3 if quick else 7
    st = packed.new_work()
    args = (robot._F, robot._jtype, Q, packed.ci, packed.cf, sk, sr, st)
    _kernel_loop(*args, 1)
    kernel = _best(lambda: (_kernel_loop(*args, 1), len(Q))[1], repeats)
    call = _best(lambda: (sum(1 for x in Q[:500] if robot.distances(x, scene) is not None)), repeats)
    B = robot.random_configurations(5000 if quick else 100000, seed=3)
    robot.distances(B[:10], scene)
    batch = _best(lambda: (robot.distances(B, scene), len(B))[1], repeats)
    meshes = MeshDistances(urdf_robot, urdf, packages)
    pin_call, pin_pairs = _pinocchio(meshes, list(d.pairs))
    pin_time = _best(lambda: (sum(1 for x in Q[:50] if pin_call(x) is None)), repeats)
    base = np.diag([-1.0, -1.0, 1.0, 1.0]) if (builtin and name == "ur5") else np.eye(4)
    med, p90, above, n = (np.nan, np.nan, -1, 0) if no_gaps else _gaps(robot, meshes, 20 if quick else 200, base)
    print(f"{label}: {len(d.pairs)} pairs ({len(model.self_pairs)} self), {P} shape pairs; fit {fit:.1f} s")
    print(f"  call {call * 1e6:.2f} us | kernel {kernel * 1e6:.2f} us | batch {batch * 1e6:.3f} us/config "
          f"= {P / batch / 1e6:.1f} M shape pairs/s, {len(d.pairs) / batch / 1e6:.1f} M named pairs/s | pinocchio {pin_time * 1e6:.0f} us ({pin_pairs} mesh pairs): "
          f"kernel/pinocchio {kernel / pin_time:.4f}")
    print(f"  gap below the meshes: median {med * 1e3:.1f} mm, 90th percentile {p90 * 1e3:.1f} mm over {n} pairs; "
          f"above the mesh distance: {above}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer configurations and repeats")
    parser.add_argument("--arm", choices=["panda", "iiwa14", "ur5"], help="one arm only")
    parser.add_argument("--no-gaps", action="store_true", help="times only (the gaps: benchmarks/collision_tightness.py)")
    args = parser.parse_args()
    print(f"dlsik {dlsik.__version__}, numba {nb.__version__}, numpy {np.__version__}, {platform.machine()}, "
          f"{os.cpu_count()} cpus, {nb.get_num_threads()} threads; load average {os.getloadavg()}")
    arms = (("panda", False), ("iiwa14", False), ("ur5", False), ("panda", True), ("ur5", True))
    for name, builtin in arms if args.arm is None else [a for a in arms if a[0] == args.arm]:
        run(name, builtin, args.quick, args.no_gaps)
    print(f"load average at the end {os.getloadavg()}")


if __name__ == "__main__":
    main()
