"""Collision-free position IK (solve_ik / solve_ik_batch with collision=): a converged answer in
collision is dropped and the restarts go on; the answer's distance is reported."""

from __future__ import annotations

import numpy as np
import pytest

import dlsik
from dlsik.errors import InputError
from dlsik.geometry import Sphere

Q_A = np.array([0.3, 0.4, -0.2, -1.8, 0.1, 2.0, 0.5])


@pytest.fixture(scope="module")
def setup() -> tuple[dlsik.Robot, np.ndarray, dlsik.Scene]:
    robot = dlsik.load_robot("panda")
    T = robot.fk(Q_A)
    # a ball on the elbow (joint 4) of Q_A: the answer nearest Q_A collides with it
    elbow = robot.fk(Q_A, frame="panda_joint4")[:3, 3]
    scene = dlsik.Scene({"ball": Sphere(elbow, 0.06)})
    return robot, T, scene


def test_the_answer_next_to_the_start_collides_without_the_check(setup) -> None:
    robot, T, scene = setup
    plain = dlsik.solve_ik(robot, T, Q_A, timeout=None)
    assert plain.success and plain.min_distance is None
    d = robot.distances(plain.q, scene)
    assert min(v for v, (a, b) in zip(d.distance, d.pairs) if b == "ball") < 0.0  # the premise


def test_with_the_check_the_answer_is_free_and_reaches_the_target(setup) -> None:
    robot, T, scene = setup
    col = dlsik.Collision(scene, min_distance=0.01)
    r = dlsik.solve_ik(robot, T, Q_A, timeout=None, collision=col)
    assert r.success and r.reason == "converged"
    assert r.min_distance >= 0.01
    d = robot.distances(r.q, scene)
    assert min(v for v, (a, b) in zip(d.distance, d.pairs) if a != "panda_link0") >= 0.01  # checked apart
    np.testing.assert_allclose(robot.fk(r.q)[:3, 3], T[:3, 3], atol=1e-5)
    assert r.restarts > 0  # it went on past the colliding solution
    assert r.to_dict()["min_distance"] == pytest.approx(r.min_distance)


def test_the_batch_gives_each_element_the_single_solve(setup) -> None:
    robot, T, scene = setup
    col = dlsik.Collision(scene, min_distance=0.01)
    batch = dlsik.solve_ik_batch(robot, np.stack([T, T]), np.stack([Q_A, Q_A]), collision=col)
    one = dlsik.solve_ik(robot, T, Q_A, timeout=None, collision=col)
    assert batch.success.all()
    np.testing.assert_array_equal(batch.q[0], one.q)
    assert np.all(batch.min_distance >= 0.01)
    assert batch[1].min_distance == pytest.approx(batch.min_distance[1])


def test_a_collision_that_is_not_a_collision_object_is_refused(setup) -> None:
    robot, T, _ = setup
    with pytest.raises(InputError, match="collision: expected a dlsik.Collision or None, got str"):
        dlsik.solve_ik(robot, T, collision="table")
