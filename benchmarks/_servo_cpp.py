"""The servo cycle of placo and EmbodiK, run inside ``.venv-peers-cpp`` by benchmarks/servo.py (one
tip) and benchmarks/tree_servo.py (the hands of a tree: ``tips`` and poses (N, k, 4, 4)).

Input, output and the set-up of each peer: ``benchmarks/_cpp_common.py`` (frame tasks, posture
task, joint and velocity limits, the timed step loop). placo reads the URDF without collision
models. No dlsik and no timing of anything but the step; the errors are computed by the caller.
"""

from __future__ import annotations

import numpy as np
from _cpp_common import embodik_run, embodik_tasks, placo_run, placo_tasks, serve


def _placo(a: dict, poses: np.ndarray, q0: np.ndarray):  # type: ignore[no-untyped-def]
    import placo

    robot = placo.RobotWrapper(a["urdf"], placo.Flags.ignore_collisions)
    solver, frames = placo_tasks(robot, a, poses, q0)
    return placo_run(robot, solver, frames, a, poses, q0), {}


def _embodik(a: dict, poses: np.ndarray, q0: np.ndarray):  # type: ignore[no-untyped-def]
    _, solver, frames, index = embodik_tasks(a, q0)
    return embodik_run(solver, frames, index, a, poses, q0), {}


if __name__ == "__main__":
    serve({"placo": _placo, "embodik": _embodik})
