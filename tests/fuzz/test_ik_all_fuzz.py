"""Fuzz solve_ik_all: reachable and unreachable targets and odd options give a list of verified
solutions (on the pose, inside the limits, distinct), an empty list, or an error of the
dlsik.errors tree naming the argument; never an unverified answer, NaN or a bare exception.

Deterministic in CI (``derandomize=True``, few examples); ``DLSIK_FUZZ=long`` runs many more
with fresh random seeds (as tests/fuzz/test_numeric_fuzz.py).
"""

from __future__ import annotations

import math
import os
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import dlsik
from dlsik import DlsikError
from dlsik.spatial import matrix_from_quat, rotation_angle

LONG = os.environ.get("DLSIK_FUZZ", "") == "long"
FUZZ = settings(
    max_examples=1000 if LONG else 25,
    derandomize=not LONG,
    deadline=None,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
ARMS = ("irb2000", "puma560", "ur5", "panda")
_ROBOTS: dict[str, dlsik.Robot] = {}


def _robot(name: str) -> dlsik.Robot:
    if name not in _ROBOTS:
        _ROBOTS[name] = dlsik.load_robot(name)
    return _ROBOTS[name]


def _wrapped(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.linalg.norm(np.remainder(a - b + math.pi, 2 * math.pi) - math.pi))


def _verified(robot: dlsik.Robot, T: np.ndarray, sols: Any, position_only: bool = False,
              distinct_tol: float = 1e-3, max_solutions: int = 16) -> None:
    assert isinstance(sols, list) and len(sols) <= max_solutions
    for s in sols:
        assert s.success and np.all(np.isfinite(s.q)) and robot.within_limits(s.q)
        F = robot.fk(s.q)
        assert np.linalg.norm(F[:3, 3] - T[:3, 3]) <= 1e-5
        assert math.isfinite(s.position_error) and math.isfinite(s.rotation_error)
        if not position_only:
            assert rotation_angle(F, T) <= 1e-4
    for i, a in enumerate(sols):
        assert all(_wrapped(a.q, b.q) >= distinct_tol for b in sols[:i])


@FUZZ
@given(st.sampled_from(ARMS), st.integers(0, 2**31 - 1), st.booleans())
def test_reachable_targets_give_verified_solutions(name: str, seed: int, with_q0: bool) -> None:
    """FK of a configuration inside the limits: at least one solution, each verified."""
    robot = _robot(name)
    q = robot.random_configurations(1, seed=seed)[0]
    T = robot.fk(q)
    sols = dlsik.solve_ik_all(robot, T, q0=q if with_q0 else None, max_solutions=8, seed=seed % 1000)
    assert sols, (name, q)
    _verified(robot, T, sols, max_solutions=8)


@FUZZ
@given(st.sampled_from(ARMS), st.lists(st.floats(-5.0, 5.0), min_size=3, max_size=3),
       st.lists(st.floats(-1.0, 1.0), min_size=4, max_size=4), st.booleans())
def test_random_targets_reachable_or_not(name: str, p: list[float], quat: list[float], position_only: bool) -> None:
    """Any position (often beyond reach) and orientation: verified solutions or an empty list."""
    robot = _robot(name)
    T = np.eye(4)
    if np.linalg.norm(quat) > 1e-3:
        T[:3, :3] = matrix_from_quat(np.array(quat) / np.linalg.norm(quat))
    T[:3, 3] = p
    target = T[:3, 3].copy() if position_only else T
    sols = dlsik.solve_ik_all(robot, target, max_solutions=4, starts=64)
    _verified(robot, T, sols, position_only=position_only, max_solutions=4)
    F, _ = robot.chain
    reach = float(np.linalg.norm(F[1:, :3, 3], axis=1).sum())
    if np.linalg.norm(T[:3, 3] - F[0, :3, 3]) > reach:
        assert sols == []


ODD = st.one_of(st.integers(-3, 40), st.floats(allow_nan=True, allow_infinity=True), st.none(),
                st.sampled_from(["8", True, 1e300, -0.0]))


@FUZZ
@given(ODD, ODD, ODD, st.sampled_from(["auto", "pieper", "restarts", "x", None]))
def test_odd_options_raise_from_the_tree_or_give_verified_solutions(max_solutions: Any, starts: Any,
                                                                    distinct_tol: Any, method: Any) -> None:
    robot = _robot("puma560")
    T = robot.fk(np.array([0.2, 0.4, -0.9, 0.3, 0.6, 0.1]))
    kwargs = {"max_solutions": max_solutions, "starts": starts, "distinct_tol": distinct_tol, "method": method}
    kwargs = {k: v for k, v in kwargs.items() if v is not None}
    try:
        sols = dlsik.solve_ik_all(robot, T, **kwargs)
    except DlsikError as err:
        assert isinstance(err, ValueError)
        assert any(k in str(err) for k in kwargs), str(err)
        return
    _verified(robot, T, sols, distinct_tol=float(kwargs.get("distinct_tol", 1e-3)),
              max_solutions=int(kwargs.get("max_solutions", 16)))


@pytest.mark.parametrize("bad", [np.full((4, 4), np.nan), np.array([np.inf, 0.0, 0.0]), np.zeros(6), "T"])
def test_malformed_targets_raise_naming_the_target(bad: Any) -> None:
    with pytest.raises(DlsikError, match="target"):
        dlsik.solve_ik_all(_robot("ur5"), bad)
