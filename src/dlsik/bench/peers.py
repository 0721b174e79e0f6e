"""The solvers compared by the IK benchmark, behind one call: ``solve(T, q0) -> q or None``.

- ``dlsik``: :func:`dlsik.solve_ik` with its defaults (timeout 5 ms; weights (1, 1, 1, 0, 0, 0)
  for position-only goals).
- ``rtb ik_LM``: roboticstoolbox's C++ Levenberg-Marquardt with its default restarts
  (ilimit 30, slimit 100) and joint limits on; ``tol=1e-12`` because its ``tol`` bounds
  1/2 e^T e (docs/benchmarks.md, quirks); a mask for position-only goals.
- ``TRAC-IK``: pytracik, Speed mode, timeout 5 ms, epsilon 1e-5 (see TRACIK_EPSILON); the target quaternion is
  computed before the clock starts (pytracik's own conversion uses an eigen-decomposition
  in Python). No position-only goals.
- ``pin Newton-DLS``: damped Newton on Pinocchio + NumPy, dq = J^T (J J^T + lam^2 I)^-1 e with
  e = [p_d - p; log3(R_d R^T)] in the world frame, clamped to the limits, a random restart
  every 50 iterations, until 5 ms have passed.

A peer whose package is not installed is reported as missing, not run.
"""

from __future__ import annotations

import importlib.metadata as md
import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from dlsik.bench.arms import Arm
from dlsik.ik import solve_ik
from dlsik.model import Robot
from dlsik.spatial import quat_from_matrix

__all__ = ["Solver", "make_solvers", "TIMEOUT", "version_of"]

TIMEOUT = 5e-3  # [s] per solve, the TRAC-IK protocol
# TRAC-IK's epsilon (the protocol's 1e-5) bounds each twist component, so |dp| can reach
# 1.7e-5 m and a few of its answers fail the independent 1e-5 m check; 5e-6 avoids that but
# makes it slower and, on this machine, less successful within 5 ms.
TRACIK_EPSILON = 1e-5


def _same(T: np.ndarray) -> Any:
    return T


@dataclass
class Solver:
    """A named solver: ``solve(prepare(T), q0 (n,))`` returns q (n,) or None (its own failure).

    ``prepare`` converts the target (4, 4) to the solver's input before the clock starts.
    """

    name: str
    solve: Callable[[Any, np.ndarray], np.ndarray | None]
    prepare: Callable[[np.ndarray], Any] = _same


def version_of(dist: str) -> str:
    try:
        return md.version(dist)
    except md.PackageNotFoundError:
        return "not installed"


def _dlsik(robot: Robot, arm: Arm) -> Solver:
    weights = arm.dlsik_weights(robot.dof)  # None: dlsik's default weights

    def solve(T: np.ndarray, q0: np.ndarray) -> np.ndarray | None:
        res = solve_ik(robot, T, q0, timeout=TIMEOUT, weights=weights)
        return res.q if res.success else None

    return Solver("dlsik", solve)


def _rtb(robot: Robot, urdf: Path, arm: Arm) -> Solver | None:
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            import roboticstoolbox as rtb

            model = rtb.Robot.URDF(str(urdf.resolve()))
    except Exception:  # noqa: BLE001 - a missing or broken peer is reported, not fatal
        return None
    mask = np.array(arm.weights)
    tip = arm.tip

    def solve(T: np.ndarray, q0: np.ndarray) -> np.ndarray | None:
        sol = model.ik_LM(T, end=tip, q0=q0, tol=1e-12, mask=mask, joint_limits=True)
        return np.asarray(sol.q, dtype=float) if sol.success else None

    return Solver("rtb ik_LM", solve)


def _tracik(robot: Robot, urdf: Path, arm: Arm) -> Solver | None:
    if arm.position_only:
        return None
    try:
        import pytracik

        handle = pytracik.TRAC_IK(arm.base, arm.tip, urdf.read_text(), TIMEOUT, TRACIK_EPSILON,
                                  pytracik.SolveType.Speed)
    except Exception:  # noqa: BLE001
        return None

    def prepare(T: np.ndarray) -> tuple[float, ...]:
        w, x, y, z = quat_from_matrix(T)
        return (float(T[0, 3]), float(T[1, 3]), float(T[2, 3]), float(x), float(y), float(z), float(w))

    def solve(goal: tuple[float, ...], q0: np.ndarray) -> np.ndarray | None:
        r = pytracik.ik(handle, q0, *goal)
        return np.asarray(r[1:], dtype=float) if r[0] >= 0 else None

    return Solver("TRAC-IK", solve, prepare)


def pin_chain_model(urdf: Path, joint_names: tuple[str, ...]) -> Any:
    """Pinocchio model of ``urdf`` with every joint off the chain (fingers, ...) locked at 0."""
    import pinocchio as pin

    full = pin.buildModelFromUrdf(str(urdf))
    lock = [i for i in range(1, full.njoints) if full.names[i] not in joint_names]
    model = pin.buildReducedModel(full, lock, pin.neutral(full)) if lock else full
    if tuple(model.names[1:]) != tuple(joint_names):
        raise RuntimeError(f"Pinocchio chain {list(model.names[1:])} differs from dlsik's {list(joint_names)}")
    return model


def _pin_dls(robot: Robot, urdf: Path, arm: Arm, seed: int = 0) -> Solver | None:
    try:
        import pinocchio as pin
    except ImportError:
        return None
    model = pin_chain_model(urdf, robot.joint_names)
    data = model.createData()
    fid = model.getFrameId(arm.tip, pin.BODY)
    lo, hi = model.lowerPositionLimit.copy(), model.upperPositionLimit.copy()
    rows = slice(0, 3) if arm.position_only else slice(0, 6)
    m = 3 if arm.position_only else 6
    lam2 = 1e-6 * np.eye(m)
    rng = np.random.default_rng(seed)
    world = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED

    def solve(T: np.ndarray, q0: np.ndarray) -> np.ndarray | None:
        t0 = time.perf_counter()
        q = q0.copy()
        R_d, p_d = T[:3, :3], T[:3, 3]
        it = 0
        while time.perf_counter() - t0 < TIMEOUT:
            pin.computeJointJacobians(model, data, q)
            pin.updateFramePlacement(model, data, fid)
            M = data.oMf[fid]
            e = np.concatenate([p_d - M.translation, pin.log3(R_d @ M.rotation.T)])[rows]
            if np.linalg.norm(e[:3]) <= 1e-5 and (m == 3 or np.linalg.norm(e[3:]) <= 1e-4):
                return q
            J = pin.getFrameJacobian(model, data, fid, world)[rows]
            q = np.clip(q + J.T @ np.linalg.solve(J @ J.T + lam2, e), lo, hi)
            it += 1
            if it % 50 == 0:
                q = rng.uniform(lo, hi)
        return None

    return Solver("pin Newton-DLS", solve)


def make_solvers(robot: Robot, urdf: Path, arm: Arm) -> tuple[list[Solver], list[str]]:
    """The solvers that could be set up for ``arm``, and the names of those that could not."""
    solvers = [_dlsik(robot, arm)]
    missing = []
    for name, make in (("rtb ik_LM", _rtb), ("TRAC-IK", _tracik), ("pin Newton-DLS", _pin_dls)):
        s = make(robot, urdf, arm)
        if s is None:
            missing.append(name + (" (no position-only goals)" if name == "TRAC-IK" and arm.position_only else ""))
        else:
            solvers.append(s)
    return solvers, missing
