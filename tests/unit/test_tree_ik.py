"""Position IK with several targets on a tree: solve_ik / solve_ik_batch with a dict {tip: target}
(docs/trees.md)."""

from __future__ import annotations

import json

import numpy as np
import pytest

import dlsik
from dlsik.errors import InputError, ModelInputError, UnknownNameError
from dlsik.ik.result import MultiBatchIKResult, MultiIKResult
from dlsik.spatial import log_so3
from tree_cases import DUAL, DUAL_TIPS

LEFT, RIGHT = DUAL_TIPS


@pytest.fixture(scope="module")
def tree():
    return dlsik.Robot.from_urdf(DUAL, tip=DUAL_TIPS)


@pytest.fixture(scope="module")
def poses(tree):
    """Reachable hand poses (8, 2, 4, 4): the FK of random configurations."""
    return tree.fk(tree.random_configurations(8, seed=21))


def _errors(T, T_des):
    return np.linalg.norm(T[:3, 3] - T_des[:3, 3]), np.linalg.norm(log_so3(T_des[:3, :3] @ T[:3, :3].T))


def test_two_hand_poses_are_reached_together(tree, poses) -> None:
    for b in range(4):
        r = dlsik.solve_ik(tree, {LEFT: poses[b, 0], RIGHT: poses[b, 1]}, timeout=None, seed=b)
        assert isinstance(r, MultiIKResult) and r.success and r.reason == "converged" and r.tips == DUAL_TIPS
        T = tree.fk(r.q)
        for t in range(2):
            pe, re = _errors(T[t], poses[b, t])
            assert pe <= 1e-5 and re <= 1e-4
            assert abs(pe - r.tip_position_error[t]) < 1e-12
        assert r.position_error == max(r.tip_position_error) and tree.within_limits(r.q)
    assert json.loads(json.dumps(r.to_dict(), allow_nan=False))["tips"] == list(DUAL_TIPS)


def test_targets_take_every_single_target_form(tree, poses) -> None:
    T_l, T_r = poses[0]
    quat = dlsik.spatial.quat_from_matrix(T_r[:3, :3])  # scalar first
    r = dlsik.solve_ik(tree, {LEFT: T_l[:3, 3], RIGHT: np.concatenate([T_r[:3, 3], quat])}, timeout=None)
    assert r.success
    T = tree.fk(r.q)
    assert np.linalg.norm(T[0, :3, 3] - T_l[:3, 3]) <= 1e-5  # a position: orientation free
    assert max(_errors(T[1], T_r)) <= 1e-4


def test_a_tip_left_out_is_free(tree, poses) -> None:
    r = dlsik.solve_ik(tree, {RIGHT: poses[1, 1]}, timeout=None)
    assert r.success and r.tips == (RIGHT,) and r.tip_position_error.shape == (1,)
    assert _errors(tree.fk(r.q, frame=RIGHT), poses[1, 1])[0] <= 1e-5
    start = tree.mid_configuration()
    left_only = [i for i, n in enumerate(tree.joint_names) if n.startswith("left_")]
    assert np.array_equal(r.q[left_only], start[left_only])  # no task moves the free arm


def test_per_tip_weights_drop_a_tips_orientation(tree, poses) -> None:
    T_l = poses[2, 0].copy()
    T_l[:3, :3] = np.eye(3)  # an orientation the position-only weights ignore
    r = dlsik.solve_ik(tree, {LEFT: T_l, RIGHT: poses[2, 1]}, timeout=None,
                       weights={LEFT: [1, 1, 1, 0, 0, 0]})
    assert r.success
    assert _errors(tree.fk(r.q)[0], T_l)[0] <= 1e-5


def test_the_batch_equals_the_single_solves(tree, poses) -> None:
    batch = dlsik.solve_ik_batch(tree, {LEFT: poses[:, 0], RIGHT: poses[:, 1]})
    assert isinstance(batch, MultiBatchIKResult) and batch.tip_position_error.shape == (8, 2)
    for b in range(3):
        one = dlsik.solve_ik(tree, {LEFT: poses[b, 0], RIGHT: poses[b, 1]}, timeout=None)
        assert np.array_equal(batch.q[b], one.q) and batch.success[b] == one.success
        assert isinstance(batch[b], MultiIKResult) and np.array_equal(batch[b].tip_position_error, one.tip_position_error)
    assert batch.success_rate == 1.0
    assert len(json.loads(json.dumps(batch.to_dict(), allow_nan=False))["tip_position_error"]) == 8


def test_a_budgeted_batch_runs_in_bursts_to_the_same_answers(tree, poses) -> None:
    plain = dlsik.solve_ik_batch(tree, {LEFT: poses[:4, 0], RIGHT: poses[:4, 1]})
    timed = dlsik.solve_ik_batch(tree, {LEFT: poses[:4, 0], RIGHT: poses[:4, 1]}, timeout=60.0)
    assert np.array_equal(plain.q, timed.q) and timed.target_elapsed is not None


def test_a_chain_takes_a_dict_of_its_one_tip_as_the_single_solve() -> None:
    chain = dlsik.Robot.from_urdf(DUAL, tip=LEFT)
    T = chain.fk(chain.random_configurations(1, seed=3)[0])
    one = dlsik.solve_ik(chain, T, timeout=None)
    for key in (LEFT, "tip"):
        r = dlsik.solve_ik(chain, {key: T}, timeout=None)
        assert type(r) is dlsik.IKResult and np.array_equal(r.q, one.q)
    rb = dlsik.solve_ik_batch(chain, {LEFT: T[None]})
    assert np.array_equal(rb.q[0], one.q)
    with pytest.raises(UnknownNameError, match=r"target: 'right_panda_hand_tcp' is not a tip of dual_panda; "
                                               r"tips: left_panda_hand_tcp"):
        dlsik.solve_ik(chain, {RIGHT: T})


def test_a_name_that_is_not_a_tip_lists_the_tips(tree, poses) -> None:
    with pytest.raises(UnknownNameError, match=r"target: 'left_panda_link4' is not a tip of dual_panda; "
                                               r"tips: left_panda_hand_tcp, right_panda_hand_tcp"):
        dlsik.solve_ik(tree, {"left_panda_link4": poses[0, 0]})
    with pytest.raises(UnknownNameError, match=r"targets: 'nope' is not a tip of dual_panda; tips: "):
        dlsik.solve_ik_batch(tree, {"nope": poses[:, 0]})


def test_bad_dicts_are_refused(tree, poses) -> None:
    with pytest.raises(InputError, match=r"target: expected at least one tip target, got an empty mapping; tips: "):
        dlsik.solve_ik(tree, {})
    with pytest.raises(UnknownNameError, match=r"weights: 'right_panda_hand_tcp' is not a targeted tip; targeted: "
                                               r"left_panda_hand_tcp"):
        dlsik.solve_ik(tree, {LEFT: poses[0, 0]}, weights={RIGHT: np.ones(6)})
    with pytest.raises(InputError, match=r"weights\['left_panda_hand_tcp'\]: expected at least one positive weight"):
        dlsik.solve_ik(tree, {LEFT: poses[0, 0]}, weights={LEFT: np.zeros(6)})
    with pytest.raises(InputError, match=r"targets: expected the same number of targets for every tip, got "):
        dlsik.solve_ik_batch(tree, {LEFT: poses[:3, 0], RIGHT: poses[:2, 1]})
    with pytest.raises(dlsik.errors.ShapeError, match=r"target\['right_panda_hand_tcp'\]"):
        dlsik.solve_ik(tree, {RIGHT: np.zeros(5)})
    bad = poses[0, 0].copy()
    bad[0, 0] = np.nan
    with pytest.raises(InputError, match=r"target\['left_panda_hand_tcp'\]"):
        dlsik.solve_ik(tree, {LEFT: bad})


def test_a_single_target_on_a_tree_is_refused(tree, poses) -> None:
    with pytest.raises(ModelInputError, match=r"several tips: not yet supported by a single target"):
        dlsik.solve_ik_batch(tree, poses[:, 0])


def test_a_partial_restart_keeps_the_joints_of_the_solved_tip(tree) -> None:
    from dlsik.ik import _multi, _multi_kernels as MK
    from dlsik.model._tree_kernels import tree_view

    setup = _multi.tree_setup(tree)
    params = np.zeros(16)
    params[0], params[1] = 1e-5, 1e-4
    task = MK.MultiTask(tree.tip_bodies.copy(), np.ones(12), setup.limits, setup.wrap, params)
    q_best, fresh = np.full(16, 0.5), np.full(16, -0.5)
    q = fresh.copy()
    MK._keep_solved(tree_view(tree.tree), task, q_best, np.array([[0.0, 0.0], [1.0, 1.0]]), q)  # left solved
    for i, name in enumerate(tree.joint_names):
        assert q[i] == (-0.5 if name.startswith("right_") else 0.5), name  # torso and left arm kept
    q = fresh.copy()
    MK._keep_solved(tree_view(tree.tree), task, q_best, np.ones((2, 2)), q)  # nothing solved: all fresh
    assert np.array_equal(q, fresh)


def test_the_per_call_result_is_the_dataclass() -> None:
    import dataclasses

    from dlsik.ik.result import multi_ik_result

    args = (np.arange(3.0), True, 1e-6, 2e-5, 7, 1, "converged", 1e-4, ("a", "b"), np.array([1e-6, 0.0]),
            np.array([2e-5, 0.0]))
    fast, slow = multi_ik_result(*args), MultiIKResult(*args[:8], None, tips=args[8], tip_position_error=args[9],
                                                       tip_rotation_error=args[10])
    assert type(fast) is MultiIKResult and repr(fast) == repr(slow)
    assert [f.name for f in dataclasses.fields(fast)] == list(vars(fast))
    near = multi_ik_result(*args, min_distance=0.01)
    assert repr(near) == repr(dataclasses.replace(slow, min_distance=0.01))


def test_the_kept_default_weights_follow_each_tips_target_form(tree, poses) -> None:
    """The default weights kept on the robot are per targeted tips and position-only flags: a
    position target for a tip in between does not change the answers of full poses."""
    full = {LEFT: poses[0, 0], RIGHT: poses[0, 1]}
    fresh = dlsik.Robot.from_urdf(DUAL, tip=DUAL_TIPS)
    a = dlsik.solve_ik(fresh, full, timeout=None, seed=3)
    r = dlsik.solve_ik(tree, {LEFT: poses[1, 0], RIGHT: poses[1, 1][:3, 3]}, timeout=None, seed=3)
    assert r.success and r.tip_rotation_error[1] == 0.0  # masked: the right hand's orientation was free
    assert _errors(tree.fk(r.q)[1], poses[1, 1])[1] > 1e-4
    b = dlsik.solve_ik(tree, full, timeout=None, seed=3)
    assert np.array_equal(a.q, b.q) and b.tip_rotation_error[1] <= 1e-4


def test_a_step_past_a_limit_is_redone_with_that_joint_held() -> None:
    """_limit_step: the joint the LM step carries past its limit is held there, the others take
    the LM step towards the error that remains (numpy's solve of the reduced normal equations)."""
    from dlsik.ik._multi_kernels import _lm_step_rows, _limit_step

    rng = np.random.default_rng(4)
    J = rng.normal(size=(6, 3))
    we, lam = np.ones(6), 1e-3
    e = J @ np.array([0.5, 0.02, -0.03])  # the free step moves joint 0 by about 0.5
    lower, upper, wrap = np.full(3, -0.1), np.full(3, 0.1), np.zeros(3, dtype=np.int64)
    q_acc, A, g = np.zeros(3), np.empty((3, 3)), np.empty(3)
    _lm_step_rows(J, e, we, lam, A, g, np.empty((6, 3)))
    q = q_acc + g
    assert q[0] > 0.1 and np.all(np.abs(q[1:]) < 0.1)
    assert _limit_step(J, e, we, lam, A, g, q_acc, lower, upper, wrap, np.empty((6, 3)), np.empty(6), q, np.empty((6, 3)))
    rest = e - J[:, 0] * 0.1
    Jf = J[:, 1:]
    expect = np.linalg.solve(Jf.T @ Jf + lam * np.eye(2), Jf.T @ rest)
    assert q[0] == 0.1 and np.allclose(q[1:], expect, rtol=1e-10, atol=1e-14)
    q2 = np.array([0.05, 0.0, 0.0])  # within the limits: untouched
    assert not _limit_step(J, e, we, lam, A, g, q_acc, lower, upper, wrap, np.empty((6, 3)), np.empty(6), q2, np.empty((6, 3)))
    assert np.array_equal(q2, [0.05, 0.0, 0.0])


def test_the_per_call_path_gives_the_validating_paths_answers(tree, poses) -> None:
    """Pose targets with the default start take the per-call path (checks in the compiled call);
    the same solve with q0 given (the validating path) gives the same answer to the bit."""
    q_mid = tree.mid_configuration()
    for b in range(4):
        targets = {RIGHT: poses[b, 1], LEFT: poses[b, 0]}  # any key order
        fast = dlsik.solve_ik(tree, targets, timeout=None, seed=b, restarts=3)
        slow = dlsik.solve_ik(tree, targets, q_mid, timeout=None, seed=b, restarts=3)
        assert fast.tips == slow.tips == DUAL_TIPS
        for name in ("q", "tip_position_error", "tip_rotation_error"):
            assert np.array_equal(getattr(fast, name), getattr(slow, name))
        assert (fast.success, fast.iterations, fast.restarts, fast.reason) == (
            slow.success, slow.iterations, slow.restarts, slow.reason)


def test_the_per_call_path_leaves_bad_targets_to_the_validating_path(tree, poses) -> None:
    bent = poses[0, 0].copy()
    bent[0, 0] += 0.1  # not a rotation
    with pytest.raises(InputError, match=r"target\[.*left_panda_hand_tcp.*\]"):
        dlsik.solve_ik(tree, {LEFT: bent, RIGHT: poses[0, 1]})
    with pytest.raises(UnknownNameError, match="is not a tip"):
        dlsik.solve_ik(tree, {"nope": poses[0, 0]})
    r = dlsik.solve_ik(tree, {LEFT: poses[0, 0].T.copy().T, RIGHT: poses[0, 1]}, timeout=None)  # F-ordered: copied
    assert r.success
