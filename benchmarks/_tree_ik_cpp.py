"""Position IK with several frame targets by placo, run inside ``.venv-peers-cpp`` by
benchmarks/trees.py (as ``benchmarks/_tree_peers.py`` does pink and mink in-process).

placo is a differential-IK library (one QP step per ``solve``); position IK with it is its step
iterated to convergence, as its users write it: ``KinematicsSolver`` with one soft
``FrameTask`` per tip (position and orientation weight 1), joint limits enabled, the floating
base and every joint off the tree masked; ``solve(True)`` applies the step to the robot's state,
then ``update_kinematics()``. The protocol is that of ``_tree_peers.py``: start from ``q0``,
stop when every tip is within ``pos_tol`` [m] and ``rot_tol`` [rad] (placo's own FK), at the
budget [s of wall clock], or restart from a seeded random configuration within [lower, upper]
after ``restart_every`` steps without convergence or when the QP fails.

Input (JSON on stdin): ``urdf``, ``tips``, ``joints`` (dlsik's order), ``lower``, ``upper``,
``q0``, ``targets`` (B, k, 4, 4), ``seeds`` (B,), ``budget``, ``pos_tol``, ``rot_tol``,
``restart_every``. Output (one JSON line): ``version``, ``pin``, ``success`` (B,), ``elapsed``
(B,) [s], and ``fk`` (k, 4, 4): the tips' poses at ``q0`` (to check the model against dlsik's).
"""

from __future__ import annotations

import importlib.metadata as md
import json
import sys
import time

import numpy as np
from _cpp_common import tips


def _errors(T: np.ndarray, T_des: np.ndarray) -> tuple[float, float]:
    """Position [m] and rotation [rad] errors of pose T against T_des."""
    dp = float(np.linalg.norm(T_des[:3, 3] - T[:3, 3]))
    c = (np.trace(T_des[:3, :3] @ T[:3, :3].T) - 1.0) / 2.0
    return dp, float(np.arccos(np.clip(c, -1.0, 1.0)))


def main() -> None:
    import placo

    a = json.load(sys.stdin)
    names = tips(a)
    robot = placo.RobotWrapper(a["urdf"], placo.Flags.ignore_collisions)
    solver = placo.KinematicsSolver(robot)
    solver.mask_fbase(True)
    solver.enable_joint_limits(True)
    for joint in robot.joint_names():
        if joint not in a["joints"]:
            solver.mask_dof(joint)
    targets = np.array(a["targets"], dtype=float)
    frames = []
    for i, tip in enumerate(names):
        frame = solver.add_frame_task(tip, targets[0, i])
        frame.configure(f"frame_{tip}", "soft", 1.0, 1.0)
        frames.append(frame)
    offsets = np.array([robot.get_joint_offset(n) for n in a["joints"]])
    lower, upper = np.array(a["lower"]), np.array(a["upper"])
    q0 = np.array(a["q0"], dtype=float)
    pos_tol, rot_tol, budget, every = a["pos_tol"], a["rot_tol"], a["budget"], int(a["restart_every"])

    def place(q: np.ndarray) -> None:
        full = robot.state.q.copy()
        full[offsets] = q
        robot.state.q = full
        robot.update_kinematics()

    def within(T_des: np.ndarray) -> bool:
        for i, tip in enumerate(names):
            p, r = _errors(robot.get_T_world_frame(tip), T_des[i])
            if p > pos_tol or r > rot_tol:
                return False
        return True

    def solve(T_des: np.ndarray, seed: int) -> tuple[bool, float]:
        t0 = time.perf_counter()
        rng = np.random.default_rng(seed)
        for i, frame in enumerate(frames):
            frame.T_world_frame = T_des[i]
        place(q0)
        steps = 0
        while True:
            if within(T_des):
                return True, time.perf_counter() - t0
            if time.perf_counter() - t0 > budget:
                return False, time.perf_counter() - t0
            try:
                solver.solve(True)
                robot.update_kinematics()
            except RuntimeError:  # the QP failed (infeasible at a limit): a restart
                steps = every - 1
            steps += 1
            if steps % every == 0:
                place(rng.uniform(lower, upper))

    place(q0)
    fk = [robot.get_T_world_frame(t).tolist() for t in names]
    solve(targets[0], 0)  # warm-up (first allocations)
    ok, elapsed = [], []
    for T_des, seed in zip(targets, a["seeds"], strict=True):
        s, t = solve(T_des, int(seed))
        ok.append(s)
        elapsed.append(t)
    print(json.dumps({"version": md.version("placo"), "pin": md.version("pin"), "success": ok, "elapsed": elapsed,
                      "fk": fk}))


if __name__ == "__main__":
    main()
