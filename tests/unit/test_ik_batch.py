"""solve_ik_batch: equal to single solves with the same seed and budgets, checked by FK."""

from __future__ import annotations

import numpy as np
import pytest

import dlsik
from dlsik import solve_ik, solve_ik_batch
from dlsik.spatial import rotation_angle

POSITION_ONLY = np.array([1.0, 1.0, 1.0, 0.0, 0.0, 0.0])


def _targets(robot: dlsik.Robot, count: int, seed: int) -> np.ndarray:
    T = robot.fk(robot.random_configurations(count, seed=seed))
    T[-1, :3, 3] = (0.0, 0.0, -0.5) if robot.name == "panda" else T[-1, :3, 3]  # one failure for panda
    return T


@pytest.mark.parametrize("name", ["ur5", "panda", "irb2000"])
def test_batch_equals_single_solves(name: str) -> None:
    robot = dlsik.load_robot(name)
    targets = _targets(robot, 24, seed=21)
    kwargs = dict(seed=5, restarts=40, max_iterations=2_000)
    batch = solve_ik_batch(robot, targets, **kwargs)
    assert len(batch) == 24
    for b, target in enumerate(targets):
        single = solve_ik(robot, target, timeout=None, **kwargs)
        np.testing.assert_array_equal(batch.q[b], single.q)
        assert batch.success[b] == single.success
        assert batch.iterations[b] == single.iterations
        assert batch.restarts[b] == single.restarts
        assert batch.reason[b] == single.reason
        assert batch.position_error[b] == single.position_error
        assert batch.rotation_error[b] == single.rotation_error
        assert batch[b].q.tolist() == single.q.tolist()


def test_batch_answers_are_checked_by_fk_and_within_limits() -> None:
    robot = dlsik.load_robot("panda")
    targets = _targets(robot, 40, seed=22)
    res = solve_ik_batch(robot, targets)
    assert res.success[:-1].all() and not res.success[-1]
    assert res.reason[-1] == "max_restarts" or res.reason[-1] == "max_iterations"
    assert robot.within_limits(res.q).all()
    fk = robot.fk(res.q)
    for b in np.flatnonzero(res.success):
        assert np.linalg.norm(fk[b, :3, 3] - targets[b, :3, 3]) <= 1e-5
        assert rotation_angle(fk[b], targets[b]) <= 1e-4
    assert res.success_rate == pytest.approx(39 / 40)


def test_batch_start_per_target_and_position_only() -> None:
    robot = dlsik.load_robot("ur5")
    Q = robot.random_configurations(8, seed=23)
    targets = robot.fk(Q)
    res = solve_ik_batch(robot, targets, Q, weights=POSITION_ONLY)
    assert res.success.all() and (res.iterations == 1).all()
    np.testing.assert_array_equal(res.q, Q)


def test_batch_reports_unreachable_like_single_solves() -> None:
    robot = dlsik.load_robot("ur5")
    targets = np.repeat(np.eye(4)[None], 2, axis=0)
    targets[1, :3, 3] = (9.0, 0.0, 0.0)
    res = solve_ik_batch(robot, targets, restarts=3)
    assert res.reason[1] == "unreachable" and res.iterations[1] == 0
    assert res.reason[1] == solve_ik(robot, targets[1]).reason


def test_empty_batch() -> None:
    robot = dlsik.load_robot("ur5")
    res = solve_ik_batch(robot, np.zeros((0, 4, 4)))
    assert res.q.shape == (0, 6) and res.success.shape == (0,) and res.success_rate == 0.0
