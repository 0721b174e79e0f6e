"""The servo cycle with collision avoidance of placo and EmbodiK, run inside ``.venv-peers-cpp`` by
benchmarks/collision.py (as benchmarks/_servo_cpp.py does for benchmarks/servo.py).

Input (JSON on stdin): that of ``benchmarks/_cpp_common.py`` with ``urdf`` the chain with
dlsik's collision shapes written as ``<collision>`` elements and the obstacles as links fixed
to the base link (see benchmarks/collision.py), plus ``capsules`` (per geometry name whose
URDF cylinder stands for a capsule: [radius, length]), ``pairs`` (geometry name pairs to
check), ``min_distance``, ``influence``. Output: that of ``_cpp_common.serve`` plus ``pairs``
(the number of pairs the peer checks).

- placo: the servo benchmark's ``KinematicsSolver`` (soft frame task, soft posture task, joint
  and velocity limits) plus ``add_avoid_self_collisions_constraint`` as a hard constraint
  (margin ``min_distance``, trigger ``influence``) on exactly the given pairs; each cylinder
  that stands for a capsule is replaced by coal's Capsule before the solver starts.
- EmbodiK: the servo benchmark's solver plus ``configure_collision_constraint(min_distance,
  include_pairs=pairs, max_constraints=5)``; its URDF writes a capsule as a cylinder and two
  balls (their union is the capsule), as its model cannot be edited from Python.
"""

from __future__ import annotations

import numpy as np
from _cpp_common import embodik_run, embodik_tasks, placo_run, placo_tasks, serve


def _placo(a: dict, poses: np.ndarray, q0: np.ndarray):  # type: ignore[no-untyped-def]
    import coal
    import pinocchio as pin
    import placo

    robot = placo.RobotWrapper(a["urdf"])
    geom = robot.collision_model
    for name, (radius, length) in a["capsules"].items():  # coal.Capsule(radius, lz), lz the whole length
        geom.geometryObjects[geom.getGeometryId(name)].geometry = coal.Capsule(radius, length)
    geom.removeAllCollisionPairs()
    for x, y in a["pairs"]:
        geom.addCollisionPair(pin.CollisionPair(geom.getGeometryId(x), geom.getGeometryId(y)))
    solver, frames = placo_tasks(robot, a, poses, q0)
    avoid = solver.add_avoid_self_collisions_constraint()
    avoid.self_collisions_margin = a["min_distance"]
    avoid.self_collisions_trigger = a["influence"]
    avoid.configure("collisions", "hard")
    return placo_run(robot, solver, frames, a, poses, q0), {"pairs": len(robot.distances())}


def _embodik(a: dict, poses: np.ndarray, q0: np.ndarray):  # type: ignore[no-untyped-def]
    _, solver, frames, index = embodik_tasks(a, q0)
    solver.configure_collision_constraint(a["min_distance"], include_pairs=[tuple(p) for p in a["pairs"]],
                                          max_constraints=5)
    return embodik_run(solver, frames, index, a, poses, q0), {"pairs": len(a["pairs"])}


if __name__ == "__main__":
    serve({"placo": _placo, "embodik": _embodik})
