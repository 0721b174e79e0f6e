"""solve_ik / solve_ik_batch: target forms, weight scale, JSON results, batch time budgets."""

from __future__ import annotations

import json

import numpy as np
import pytest

import dlsik
from dlsik import InputError, solve_ik, solve_ik_batch
from dlsik.ik._setup import chain_of
from dlsik.spatial import quat_from_matrix


@pytest.fixture(scope="module")
def ur5() -> dlsik.Robot:
    return dlsik.load_robot("ur5")


def _targets(robot: dlsik.Robot, count: int, seed: int) -> np.ndarray:
    qs = robot.random_configurations(count, seed=seed)
    return np.stack([robot.fk(q) for q in qs])


@pytest.mark.parametrize("scale", [1e-12, 1e-6, 3e-4, 1e-4, 1.0, 1e8, 1e12])
def test_convergence_does_not_depend_on_the_scale_of_the_weights(ur5: dlsik.Robot, scale: float) -> None:
    targets = _targets(ur5, 10, seed=5)
    base = np.array([1.0, 1.0, 1.0, 0.3, 0.3, 0.3])
    ref = solve_ik_batch(ur5, targets, weights=base, restarts=50)
    got = solve_ik_batch(ur5, targets, weights=base * scale, restarts=50)
    assert ref.success.all()
    np.testing.assert_array_equal(got.success, ref.success)
    np.testing.assert_allclose(got.q, ref.q, atol=1e-9)
    single = solve_ik(ur5, targets[0], weights=np.full(6, scale), timeout=None)
    assert single.success, single


def test_position_target_uses_position_only_weights(ur5: dlsik.Robot) -> None:
    T = ur5.fk(np.full(6, 0.4))
    res = solve_ik(ur5, T[:3, 3], timeout=None)
    assert res.success and res.rotation_error == 0.0  # rotation is not part of the cost
    np.testing.assert_allclose(ur5.fk(res.q)[:3, 3], T[:3, 3], atol=1e-5)


@pytest.mark.parametrize("xyzw", [False, True])
def test_position_and_quaternion_target_equals_the_pose(ur5: dlsik.Robot, xyzw: bool) -> None:
    T = ur5.fk(np.full(6, 0.4))
    w, x, y, z = quat_from_matrix(T)
    quat = [x, y, z, w] if xyzw else [w, x, y, z]
    seven = np.concatenate([T[:3, 3], np.array(quat) * 1e150])  # scale-free, overflow-safe
    a = solve_ik(ur5, seven, timeout=None, xyzw=xyzw)
    b = solve_ik(ur5, T, timeout=None)
    assert a.success and b.success
    np.testing.assert_allclose(a.q, b.q, atol=1e-9)


def test_batch_accepts_positions_and_seven_vectors(ur5: dlsik.Robot) -> None:
    T = _targets(ur5, 3, seed=6)
    quats = np.stack([quat_from_matrix(t) for t in T])
    seven = np.concatenate([T[:, :3, 3], quats], axis=1)
    np.testing.assert_allclose(solve_ik_batch(ur5, seven).q, solve_ik_batch(ur5, T).q, atol=1e-9)
    pos = solve_ik_batch(ur5, T[:, :3, 3])
    assert pos.success.all() and np.all(pos.rotation_error == 0.0)


def test_zero_quaternion_is_rejected(ur5: dlsik.Robot) -> None:
    with pytest.raises(InputError, match=r"target: expected a non-zero quaternion, got \[0.0, 0.0, 0.0, 0.0\]"):
        solve_ik(ur5, [0.3, 0.1, 0.4, 0, 0, 0, 0])


def test_results_convert_to_strict_json(ur5: dlsik.Robot) -> None:
    T = _targets(ur5, 2, seed=7)
    one = solve_ik(ur5, T[0], timeout=None)
    batch = solve_ik_batch(ur5, T)
    d1 = json.loads(json.dumps(one.to_dict(), allow_nan=False))
    d2 = json.loads(json.dumps(batch.to_dict(), allow_nan=False))
    assert d1["q"] == one.q.tolist() and d1["reason"] == one.reason and d1["success"] is one.success
    assert d2["q"] == batch.q.tolist() and d2["reason"] == list(batch.reason)
    assert d2["success_rate"] == batch.success_rate


def test_generous_budgets_do_not_change_the_answers(ur5: dlsik.Robot) -> None:
    T = _targets(ur5, 6, seed=8)
    free = solve_ik_batch(ur5, T)
    bursts = solve_ik_batch(ur5, T, timeout=100.0, target_timeout=100.0)
    assert free.target_elapsed is None
    assert bursts.target_elapsed is not None and np.all(bursts.target_elapsed > 0.0)
    np.testing.assert_array_equal(bursts.q, free.q)
    assert bursts.reason == free.reason


@pytest.mark.parametrize("budget", ["timeout", "target_timeout"])
def test_a_time_budget_stops_the_batch_and_reports_timeout(ur5: dlsik.Robot, budget: str) -> None:
    # inside the reach ball (not refused at once as unreachable) yet out of reach: the tip far
    # out with its z axis pointing back at the base puts the wrist beyond where it can go, so
    # no iterate meets the tolerances and only a budget ends these solves
    chain = chain_of(ur5)
    T = np.tile(np.eye(4), (4, 1, 1))
    for k, phi in enumerate(np.linspace(0.0, 1.5 * np.pi, 4)):
        out = np.array([np.cos(phi), np.sin(phi), 0.0])
        z = -out
        x = np.array([0.0, 0.0, 1.0])
        T[k, :3, :3] = np.column_stack([x, np.cross(z, x), z])
        T[k, :3, 3] = chain.origin + 0.97 * chain.reach * out
    res = solve_ik_batch(ur5, T, restarts=10**6, max_iterations=10**9, **{budget: 0.02})
    assert res.reason == ("timeout",) * 4
    assert np.all(res.position_error > 0.1)  # the premise: out of reach by far (0.37 m here)
    assert res.elapsed < 5.0
    assert res.target_elapsed is not None and np.all(res.target_elapsed > 0.0)
    if budget == "target_timeout":  # a target is dropped only once its own time passed the budget
        assert all(t > 0.02 for t, r in zip(res.target_elapsed, res.reason, strict=True) if r == "timeout")


def test_budgets_are_validated(ur5: dlsik.Robot) -> None:
    T = _targets(ur5, 1, seed=9)
    with pytest.raises(InputError, match=r"target_timeout: expected a number > 0.0, got -1.0"):
        solve_ik_batch(ur5, T, target_timeout=-1.0)
    with pytest.raises(InputError, match=r"timeout: expected a finite number, got inf"):
        solve_ik_batch(ur5, T, timeout=float("inf"))


def test_xyzw_must_be_a_bool(ur5: dlsik.Robot) -> None:
    with pytest.raises(InputError, match=r"xyzw: expected True or False, got int 1"):
        solve_ik(ur5, [0.3, 0.1, 0.4, 1, 0, 0, 0], xyzw=1)  # type: ignore[arg-type]
