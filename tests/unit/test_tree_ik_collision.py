"""Collision-free position IK with several tips (solve_ik / solve_ik_batch with a dict of targets
and collision=) on the dual-Panda test tree with a capsule per arm link: a converged answer in
collision is dropped and the restarts go on; the answer's distance is reported."""

from __future__ import annotations

import numpy as np
import pytest
from collision_tree_urdf import TIPS, dual_panda

import dlsik
from dlsik import geometry as g
from dlsik.errors import InputError
from dlsik.ik._collision import FreeCheck

LEFT, RIGHT = TIPS


@pytest.fixture(scope="module")
def tree() -> dlsik.Robot:
    return dlsik.Robot.from_urdf_string(dual_panda(), tip=TIPS)


@pytest.fixture(scope="module")
def setup(tree: dlsik.Robot) -> tuple[np.ndarray, dict[str, np.ndarray], dlsik.Scene]:
    """A start q_a, the hands' poses at q_a, and a ball on the left elbow of q_a: the answer
    next to the start collides with it."""
    q_a = tree.mid_configuration().copy()
    q_a[tree.joint_names.index("left_panda_joint2")] += 0.3
    q_a[tree.joint_names.index("right_panda_joint2")] -= 0.2
    T = tree.fk(q_a)
    elbow = tree.fk(q_a, frame="left_panda_link4")[:3, 3]
    return q_a, {LEFT: T[0], RIGHT: T[1]}, dlsik.Scene({"ball": g.Sphere(elbow, 0.06)})


def _checked(tree: dlsik.Robot, q: np.ndarray, scene: dlsik.Scene, d_s: float) -> float:
    return float(FreeCheck(tree, dlsik.Collision(scene, min_distance=d_s)).distances(q).min())


def test_the_answer_next_to_the_start_collides_without_the_check(tree: dlsik.Robot, setup) -> None:
    q_a, targets, scene = setup
    plain = dlsik.solve_ik(tree, targets, q_a, timeout=None)
    assert plain.success and plain.min_distance is None
    assert _checked(tree, plain.q, scene, 0.01) < 0.0  # the premise


def test_with_the_check_both_hands_reach_and_every_pair_is_apart(tree: dlsik.Robot, setup) -> None:
    q_a, targets, scene = setup
    col = dlsik.Collision(scene, min_distance=0.01)
    r = dlsik.solve_ik(tree, targets, q_a, timeout=None, collision=col)
    assert r.success and r.reason == "converged" and r.restarts > 0
    assert r.min_distance >= 0.01
    assert _checked(tree, r.q, scene, 0.01) == pytest.approx(r.min_distance, abs=1e-12)
    T = tree.fk(r.q)
    for t, tip in enumerate(TIPS):
        np.testing.assert_allclose(T[t][:3, 3], targets[tip][:3, 3], atol=1e-5)
    assert r.to_dict()["min_distance"] == pytest.approx(r.min_distance)


def test_the_batch_gives_each_element_the_single_solve(tree: dlsik.Robot, setup) -> None:
    q_a, targets, scene = setup
    col = dlsik.Collision(scene, min_distance=0.01)
    many = {tip: np.stack([T, T]) for tip, T in targets.items()}
    batch = dlsik.solve_ik_batch(tree, many, np.stack([q_a, q_a]), collision=col)
    one = dlsik.solve_ik(tree, targets, q_a, timeout=None, collision=col)
    assert batch.success.all() and np.all(batch.min_distance >= 0.01)
    np.testing.assert_array_equal(batch.q[0], one.q)
    assert batch[1].min_distance == pytest.approx(batch.min_distance[1])
    assert batch.restarts[0] == one.restarts and batch.iterations[0] == one.iterations


def test_an_unreachable_free_solution_is_a_failure_with_its_distance(tree: dlsik.Robot, setup) -> None:
    q_a, targets, _ = setup
    # the ball swallows the left hand's target: no free solution exists
    scene = dlsik.Scene({"ball": g.Sphere(targets[LEFT][:3, 3], 0.1)})
    r = dlsik.solve_ik(tree, targets, q_a, timeout=None, restarts=6, collision=dlsik.Collision(scene))
    assert not r.success and r.min_distance < 0.01


def test_a_collision_that_is_not_a_collision_object_is_refused(tree: dlsik.Robot, setup) -> None:
    q_a, targets, _ = setup
    with pytest.raises(InputError, match="collision: expected a dlsik.Collision or None, got str"):
        dlsik.solve_ik(tree, targets, q_a, collision="ball")
    with pytest.raises(InputError, match="collision: expected a dlsik.Collision or None, got int"):
        dlsik.solve_ik_batch(tree, {tip: T[None] for tip, T in targets.items()}, collision=3)


def test_cli_ik_with_obstacles_on_a_tree_gives_a_free_answer(tree: dlsik.Robot, setup, tmp_path) -> None:  # type: ignore[no-untyped-def]
    import json

    from click.testing import CliRunner

    from dlsik.cli import main

    q_a, targets, scene = setup
    urdf = tmp_path / "dual.urdf"
    urdf.write_text(dual_panda())
    elbow = tree.fk(q_a, frame="left_panda_link4")[:3, 3]  # the fixture's ball
    obstacles = tmp_path / "ball.json"
    obstacles.write_text(json.dumps({"obstacles": {"ball": {"type": "sphere", "center": elbow.tolist(),
                                                            "radius": 0.06}}}))
    xyz = {tip: ",".join(repr(float(v)) for v in T[:3, 3]) for tip, T in targets.items()}
    args = ["ik", "--urdf", str(urdf), "--tip", LEFT, "--tip", RIGHT, "--target", f"{LEFT}:{xyz[LEFT]}",
            "--target", f"{RIGHT}:{xyz[RIGHT]}", "--q0", " ".join(repr(float(v)) for v in q_a), "--json",
            "--obstacles", str(obstacles)]
    result = CliRunner().invoke(main, args)
    assert result.exit_code == 0, result.output
    out = json.loads(result.output)
    assert out["success"] and out["min_distance"] >= 0.01
    assert _checked(tree, np.array(out["q"]), scene, 0.01) >= 0.01
