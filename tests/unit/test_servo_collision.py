"""Collision avoidance in the servo step (dlsik.Collision): hard like the joint limits, the main task
only scaled, nothing changed when no pair is near, reported per step and per sample."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import dlsik
from dlsik.errors import InputError
from dlsik.geometry import Plane, Sphere

PANDA_Q0 = np.array([0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8])
TOL = 1e-5  # the guarantee: no sample closer than min_distance - TOL


@pytest.fixture(scope="module")
def panda() -> dlsik.Robot:
    return dlsik.load_robot("panda")


def _line(robot: dlsik.Robot, dp: np.ndarray, duration: float = 1.5) -> dlsik.Trajectory:
    T0 = robot.fk(PANDA_Q0)
    T1 = T0.copy()
    T1[:3, 3] += dp
    return dlsik.Trajectory.line(T0, T1, duration=duration)


def _min_model_distance(robot: dlsik.Robot, Q: np.ndarray, scene: dlsik.Scene, col: dlsik.Collision) -> float:
    """The smallest distance the robot's own model gives over the run's samples (checked pairs)."""
    d = robot.distances(Q, scene)
    keep = [i for i, (a, b) in enumerate(d.pairs)
            if (col.self_collision or b in scene) and not (a == "panda_link0" and b in scene)]
    return float(d.distance[:, keep].min())


def test_no_pair_within_the_influence_distance_leaves_the_step_unchanged(panda: dlsik.Robot) -> None:
    scene = dlsik.Scene({"far": Sphere([2.0, 2.0, 2.0], 0.05)})
    col = dlsik.Collision(scene, self_collision=False, min_distance=0.01, influence=0.05)
    tasks = (dlsik.tasks.Posture(),)
    plain, guarded = dlsik.Clik(panda, tasks=tasks), dlsik.Clik(panda, tasks=tasks, collision=col)
    T = panda.fk(PANDA_Q0)
    T[:3, 3] += (0.01, -0.02, 0.01)
    q = PANDA_Q0.copy()
    for _ in range(50):
        a, b = plain.step(q, T, np.zeros(6)), guarded.step(q, T, np.zeros(6))
        np.testing.assert_allclose(b.dq, a.dq, rtol=0, atol=1e-12)
        assert b.active_pairs == () and b.min_distance > 0.05
        q = q + 1e-3 * a.dq


def test_a_line_through_a_ball_stops_at_min_distance_and_reports_the_pair(panda: dlsik.Robot) -> None:
    p = panda.fk(PANDA_Q0)[:3, 3]
    scene = dlsik.Scene({"ball": Sphere(p + (0.15, 0.0, 0.0), 0.05)})
    col = dlsik.Collision(scene, min_distance=0.01, influence=0.1)
    rec = dlsik.track(panda, _line(panda, np.array([0.3, 0.0, 0.0])), PANDA_Q0, collision=col)
    assert rec.min_distance.shape == (len(rec),)
    assert rec.min_distance.min() >= 0.01 - TOL
    assert _min_model_distance(panda, rec.q, scene, col) >= 0.01 - TOL
    assert rec.collision_active.shape == (len(rec), len(rec.collision_pairs))
    held = {rec.collision_pairs[g] for g in np.flatnonzero(rec.collision_active.any(axis=0))}
    assert any(b == "ball" for _, b in held)
    assert not rec.position_limits.exceeded and not rec.speed_limits.exceeded
    # the tip does not get to the far end of the line: the ball is in the way
    assert np.linalg.norm(rec.position_error[-1]) > 0.05


def test_the_recording_keeps_the_collision_fields(panda: dlsik.Robot, tmp_path: Path) -> None:
    p = panda.fk(PANDA_Q0)[:3, 3]
    scene = dlsik.Scene({"ball": Sphere(p + (0.12, 0.0, 0.0), 0.04)})
    rec = dlsik.track(panda, _line(panda, np.array([0.2, 0.0, 0.0]), 0.5), PANDA_Q0,
                      collision=dlsik.Collision(scene))
    back = dlsik.Recording.load(rec.save(tmp_path / "run.npz"))
    np.testing.assert_array_equal(back.min_distance, rec.min_distance)
    np.testing.assert_array_equal(back.collision_active, rec.collision_active)
    assert back.collision_pairs == rec.collision_pairs
    assert all(isinstance(pair, tuple) for pair in back.collision_pairs)


def test_a_start_inside_the_minimum_distance_is_driven_out_not_raised(panda: dlsik.Robot) -> None:
    p = panda.fk(PANDA_Q0)[:3, 3]
    scene = dlsik.Scene({"ball": Sphere(p + (0.0, 0.0, 0.09), 0.05)})
    col = dlsik.Collision(scene, self_collision=False, min_distance=0.02, influence=0.1)
    clik = dlsik.Clik(panda, collision=col)
    T = panda.fk(PANDA_Q0)
    q = PANDA_Q0.copy()
    first = clik.step(q, T, np.zeros(6))
    assert first.min_distance < 0.02  # the premise: the start is too close
    seen = []
    for _ in range(2000):  # pushed apart at up to 0.1 m/s: 0.12 m in about 1.2 s
        s = clik.step(q, T, np.zeros(6))
        seen.append(s.min_distance)
        q = q + 1e-3 * s.dq
    assert s.min_distance >= 0.02 - TOL
    assert np.all(np.diff(seen) > -TOL)  # never pushed further in on the way out
    assert np.all(np.isfinite(q))


def test_moving_the_scene_between_steps_moves_the_constraint(panda: dlsik.Robot) -> None:
    p = panda.fk(PANDA_Q0)[:3, 3]
    scene = dlsik.Scene({"ball": Sphere(p + (2.0, 0.0, 0.0), 0.05)})
    clik = dlsik.Clik(panda, collision=dlsik.Collision(scene, self_collision=False))
    T = panda.fk(PANDA_Q0)
    before = clik.step(PANDA_Q0, T, np.zeros(6)).min_distance
    shift = np.eye(4)
    shift[:3, 3] = (-1.85, 0.0, 0.0)  # the ball now sits 0.15 m in front of the hand
    scene.move("ball", shift)
    after = clik.step(PANDA_Q0, T, np.zeros(6)).min_distance
    assert before > 1.0 and after < 0.15


@settings(max_examples=6, derandomize=True, deadline=None, database=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(direction=st.tuples(*[st.floats(-1.0, 1.0)] * 3).filter(lambda v: np.linalg.norm(v) > 0.3),
       offset=st.floats(0.08, 0.2), radius=st.floats(0.02, 0.08), d_s=st.floats(0.0, 0.03))
def test_no_sample_comes_closer_than_min_distance(panda: dlsik.Robot, direction: tuple[float, float, float],
                                                  offset: float, radius: float, d_s: float) -> None:
    u = np.asarray(direction) / np.linalg.norm(direction)
    p = panda.fk(PANDA_Q0)[:3, 3]
    scene = dlsik.Scene({"ball": Sphere(p + (offset + radius + 0.04) * u, radius),
                         "table": Plane([0.0, 0.0, 0.05], [0.0, 0.0, 1.0])})
    col = dlsik.Collision(scene, min_distance=d_s, influence=d_s + 0.08)
    assume(_min_model_distance(panda, PANDA_Q0[None, :], scene, col) >= d_s)  # the guarantee's premise
    rec = dlsik.track(panda, _line(panda, 0.4 * u, 1.0), PANDA_Q0, collision=col,
                      tasks=(dlsik.tasks.Posture(),))
    assert rec.min_distance.min() >= d_s - TOL
    assert _min_model_distance(panda, rec.q, scene, col) >= d_s - TOL
    assert not rec.position_limits.exceeded and not rec.speed_limits.exceeded


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"min_distance": 0.2, "influence": 0.1}, "influence: expected a distance > min_distance"),
    ({"min_distance": -0.01}, "min_distance"),
    ({"influence": float("nan")}, "influence"),
    ({"gain": 1.5}, r"gain: expected a value in \(0, 1\]"),
    ({"gain": 0.0}, "gain"),
    ({"scene": {"ball": 1}}, "scene: expected a dlsik.Scene or None, got dict"),
    ({"self_collision": "yes"}, "self_collision: expected True or False"),
])
def test_bad_settings_raise_naming_the_argument(kwargs: dict, match: str) -> None:
    with pytest.raises(InputError, match=match):
        dlsik.Collision(**kwargs)


def test_a_collision_that_is_not_a_collision_object_is_refused(panda: dlsik.Robot) -> None:
    with pytest.raises(InputError, match="collision: expected a dlsik.Collision or None, got float"):
        dlsik.Clik(panda, collision=0.01)


def test_a_run_keeps_its_obstacles_as_they_stood_at_each_sample(panda: dlsik.Robot) -> None:
    """scene_motion moves the ball before each step; the recording holds the ball where it stood, and
    the step saw it there (the distance recorded is the model's distance to that ball)."""
    p = panda.fk(PANDA_Q0)[:3, 3]
    start = p + (0.2, 0.0, 0.0)
    scene = dlsik.Scene({"ball": Sphere(start, 0.05), "table": Plane([0.0, 0.0, 0.0], [0.0, 0.0, 1.0])})
    col = dlsik.Collision(scene, min_distance=0.01, influence=0.1)
    seen: list[float] = []

    def roll(t: float, s: dlsik.Scene) -> None:
        seen.append(t)
        pose = np.eye(4)
        pose[1, 3] = 0.05 * t
        s.move("ball", pose)

    rec = dlsik.track(panda, _line(panda, np.array([0.1, 0.0, 0.0]), duration=0.3), PANDA_Q0, collision=col,
                      scene_motion=roll)
    np.testing.assert_array_equal(np.array(seen), rec.t)
    assert rec.obstacle_names == ("ball", "table") and rec.scenes_change()
    for k in (0, len(rec) // 2, len(rec) - 1):
        at = rec.scene_at(k)
        np.testing.assert_allclose(at.shape("ball").center, start + (0.0, 0.05 * rec.t[k], 0.0), atol=1e-12)
        d = panda.distances(rec.q[k], at)
        checked = [i for i, (a, b) in enumerate(d.pairs) if not (a == "panda_link0" and b in at)]
        assert rec.min_distance[k] == pytest.approx(float(d.distance[checked].min()), abs=1e-9)


def test_a_run_on_a_scene_at_rest_keeps_it_unchanged(panda: dlsik.Robot) -> None:
    scene = dlsik.Scene({"ball": Sphere([0.6, 0.3, 0.5], 0.05)})
    rec = dlsik.track(panda, _line(panda, np.array([0.05, 0.0, 0.0]), duration=0.05), PANDA_Q0,
                      collision=dlsik.Collision(scene))
    assert rec.obstacle_rows.shape == (len(rec), 1, 16) and not rec.scenes_change()
    plain = dlsik.track(panda, _line(panda, np.array([0.05, 0.0, 0.0]), duration=0.05), PANDA_Q0,
                        collision=dlsik.Collision())
    assert plain.obstacle_rows is None and plain.scene_at(0) is None


@pytest.mark.parametrize(("collision", "motion", "match"), [
    (None, lambda t, s: None, (r"scene_motion: expected a callable \(t, scene\) and a collision= with a scene, "
                               r"got no scene to move")),
    ("self", lambda t, s: None, r"got no scene to move"),
    ("scene", 3.0, r"scene_motion: expected a callable \(t, scene\) and a collision= with a scene, got float"),
])
def test_scene_motion_needs_a_scene_to_move(panda: dlsik.Robot, collision: str | None, motion: object,
                                            match: str) -> None:
    col = {None: None, "self": dlsik.Collision(), "scene": dlsik.Collision(dlsik.Scene({}))}[collision]
    with pytest.raises(InputError, match=match):
        dlsik.track(panda, _line(panda, np.array([0.05, 0.0, 0.0]), duration=0.05), PANDA_Q0, collision=col,
                    scene_motion=motion)
