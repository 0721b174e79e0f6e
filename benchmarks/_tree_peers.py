"""The peers of ``benchmarks/trees.py`` that take several frame targets: pink and mink.

Both are differential-IK libraries (one QP step per call); position IK with them is their
step iterated to convergence, as their users write it:

- pink (pin-pink on Pinocchio): ``pink.solve_ik(conf, [FrameTask(left), FrameTask(right)],
  dt=1, solver="daqp", limits=[ConfigurationLimit])`` then ``conf.integrate_inplace(v, 1)``;
  the Pinocchio model of the URDF with every joint off the tree (a head, fingers, legs)
  locked at 0;
- mink (on MuJoCo): the same with ``mink.Configuration`` of the MuJoCo model compiled from
  the URDF with its meshes (visual and collision elements) stripped; the joints off the tree
  stay at 0 (no task moves them).

Each FrameTask has position cost 1 and orientation cost 1, gain 1, so one step with dt = 1
is a damped Gauss-Newton step on both hands. A solve starts from the configuration given (the
tree's mid configuration, as dlsik's default) and stops when both tips are within 1e-5 m and
1e-4 rad (dlsik's default tolerances, checked here with the peer's own FK), at the budget
(20 ms of wall clock), or restarts from a seeded random configuration within the limits after
``RESTART_EVERY`` steps without convergence (as the Newton-DLS loop of ``dlsik.bench.peers``)
or when the QP is infeasible (the peer's ``NoSolutionFound``).
"""

from __future__ import annotations

import time
import xml.etree.ElementTree as ET
from collections.abc import Callable
from pathlib import Path

import numpy as np

POS_TOL, ROT_TOL = 1e-5, 1e-4
RESTART_EVERY = 50
Solve = Callable[[list[np.ndarray], np.ndarray, float, int], tuple[bool, float]]
FK = Callable[[np.ndarray], list[np.ndarray]]


def _errors(T: np.ndarray, T_des: np.ndarray) -> tuple[float, float]:
    """Position [m] and rotation [rad] errors of pose T against T_des."""
    dp = float(np.linalg.norm(T_des[:3, 3] - T[:3, 3]))
    c = (np.trace(T_des[:3, :3] @ T[:3, :3].T) - 1.0) / 2.0
    return dp, float(np.arccos(np.clip(c, -1.0, 1.0)))


def _within(poses: list[np.ndarray], targets: list[np.ndarray]) -> bool:
    return all(p <= POS_TOL and r <= ROT_TOL for p, r in (_errors(T, Td) for T, Td in zip(poses, targets)))


def pink_solver(urdf: Path, joint_names: tuple[str, ...], tips: tuple[str, ...], lower: np.ndarray,
                upper: np.ndarray) -> tuple[Solve, FK]:
    """``solve(targets, q0, budget, seed) -> (success, elapsed)`` with pink, and the tips' FK
    ``fk(q) -> [T (4, 4)]`` (to check the model against dlsik's); q in dlsik's joint order."""
    import pink
    import pinocchio as pin
    from pink.exceptions import NoSolutionFound
    from pink.limits import ConfigurationLimit

    full = pin.buildModelFromUrdf(str(urdf))
    lock = [i for i in range(1, full.njoints) if full.names[i] not in joint_names]
    model = pin.buildReducedModel(full, lock, pin.neutral(full)) if lock else full
    data = model.createData()
    index = np.array([model.joints[model.getJointId(n)].idx_q for n in joint_names])
    limits = [ConfigurationLimit(model)]
    tasks = [pink.FrameTask(t, position_cost=1.0, orientation_cost=1.0) for t in tips]

    def to_pin(q: np.ndarray) -> np.ndarray:
        out = pin.neutral(model)
        out[index] = q
        return out

    def solve(targets: list[np.ndarray], q0: np.ndarray, budget: float, seed: int) -> tuple[bool, float]:
        t0 = time.perf_counter()
        rng = np.random.default_rng(seed)
        for task, T in zip(tasks, targets):
            task.set_target(pin.SE3(T[:3, :3].copy(), T[:3, 3].copy()))
        conf = pink.Configuration(model, data, to_pin(q0))
        steps = 0
        while True:
            poses = [conf.get_transform_frame_to_world(t).homogeneous for t in tips]
            if _within(poses, targets):
                return True, time.perf_counter() - t0
            if time.perf_counter() - t0 > budget:
                return False, time.perf_counter() - t0
            try:
                v = pink.solve_ik(conf, tasks, 1.0, solver="daqp", limits=limits, safety_break=False)
            except NoSolutionFound:  # an infeasible QP (at a limit): a restart
                steps = RESTART_EVERY - 1
            else:
                conf.integrate_inplace(v, 1.0)
            steps += 1
            if steps % RESTART_EVERY == 0:
                conf = pink.Configuration(model, data, to_pin(rng.uniform(lower, upper)))

    def fk(q: np.ndarray) -> list[np.ndarray]:
        conf = pink.Configuration(model, data, to_pin(q))
        return [conf.get_transform_frame_to_world(t).homogeneous.copy() for t in tips]

    return solve, fk


def mujoco_model(urdf: Path):  # type: ignore[no-untyped-def]
    """The MuJoCo model of a URDF with its visual and collision elements stripped (no meshes read)."""
    import mujoco

    root = ET.parse(urdf).getroot()
    for link in root.iter("link"):
        for tag in ("visual", "collision"):
            for e in link.findall(tag):
                link.remove(e)
    ext = ET.SubElement(root, "mujoco")
    ET.SubElement(ext, "compiler", boundmass="0.01", boundinertia="0.0001", fusestatic="false",
                  discardvisual="true", autolimits="true")
    return mujoco.MjModel.from_xml_string(ET.tostring(root, encoding="unicode"))


def mink_solver(urdf: Path, joint_names: tuple[str, ...], tips: tuple[str, ...], lower: np.ndarray,
                upper: np.ndarray) -> tuple[Solve, FK]:
    """``solve(targets, q0, budget, seed) -> (success, elapsed)`` with mink, and the tips' FK
    (as :func:`pink_solver`); q in dlsik's joint order."""
    import mink
    from mink.exceptions import NoSolutionFound

    model = mujoco_model(urdf)
    index = np.array([model.joint(n).qposadr[0] for n in joint_names])
    limits = [mink.ConfigurationLimit(model)]
    tasks = [mink.FrameTask(t, "body", position_cost=1.0, orientation_cost=1.0) for t in tips]

    def to_mj(q: np.ndarray) -> np.ndarray:
        out = np.zeros(model.nq)
        out[index] = q
        return out

    def solve(targets: list[np.ndarray], q0: np.ndarray, budget: float, seed: int) -> tuple[bool, float]:
        t0 = time.perf_counter()
        rng = np.random.default_rng(seed)
        for task, T in zip(tasks, targets):
            task.set_target(mink.SE3.from_matrix(T))
        conf = mink.Configuration(model, to_mj(q0))
        steps = 0
        while True:
            poses = [conf.get_transform_frame_to_world(t, "body").as_matrix() for t in tips]
            if _within(poses, targets):
                return True, time.perf_counter() - t0
            if time.perf_counter() - t0 > budget:
                return False, time.perf_counter() - t0
            try:
                v = mink.solve_ik(conf, tasks, 1.0, solver="daqp", limits=limits)
            except NoSolutionFound:  # an infeasible QP (at a limit): a restart
                steps = RESTART_EVERY - 1
            else:
                conf.integrate_inplace(v, 1.0)
            steps += 1
            if steps % RESTART_EVERY == 0:
                conf.update(to_mj(rng.uniform(lower, upper)))

    def fk(q: np.ndarray) -> list[np.ndarray]:
        conf = mink.Configuration(model, to_mj(q))
        return [conf.get_transform_frame_to_world(t, "body").as_matrix().copy() for t in tips]

    return solve, fk
