"""The servo step on a kinematic tree: several frame tasks (stacked main task, priority levels,
tasks.Frame), against the serial chain's step and the task-priority property."""

from __future__ import annotations

import numpy as np
import pytest
from tree_cases import DUAL, DUAL_TIPS

import dlsik
from dlsik import tasks
from dlsik.clik._frame_plan import as_tree
from dlsik.errors import InputError, ShapeError, UnknownNameError

LEFT, RIGHT = DUAL_TIPS
DT = 1e-3


@pytest.fixture(scope="module")
def dual() -> dlsik.Robot:
    return dlsik.Robot.from_urdf(DUAL, tip=DUAL_TIPS)


def _q0(robot: dlsik.Robot) -> np.ndarray:
    return np.clip(np.full(robot.dof, 0.3), robot.lower + 0.1, robot.upper - 0.1)


def _shift(T: np.ndarray, d: tuple[float, float, float]) -> np.ndarray:
    out = T.copy()
    out[:3, 3] += d
    return out


def _run(clik: dlsik.Clik, q0: np.ndarray, targets: list, steps: int) -> np.ndarray:
    """dq of each step towards fixed targets (q integrated)."""
    q, out = q0.copy(), []
    for _ in range(steps):
        s = clik.step(q, *targets)
        out.append(s.dq)
        q = q + DT * s.dq
    return np.array(out)


@pytest.mark.parametrize("tasks_", [(), (tasks.Posture(),), (tasks.SingularityAvoidance(), tasks.Posture())])
def test_a_chain_as_a_one_tip_tree_steps_bit_identically(tasks_: tuple) -> None:
    chain = dlsik.load_robot("panda")
    tree = as_tree(chain)
    q0 = _q0(chain)
    T = _shift(chain.fk(q0), (0.2, -0.1, 0.1))  # far: the limits and the damping act
    a = _run(dlsik.Clik(chain, gain=100.0, tasks=tasks_), q0, [T, np.zeros(6)], 60)
    b = _run(dlsik.Clik(tree, gain=100.0, tasks=tasks_), q0, [{tree.tips[0]: T}, {tree.tips[0]: np.zeros(6)}], 60)
    np.testing.assert_array_equal(a, b)


def test_a_chain_takes_its_tip_as_a_dict_with_the_same_step() -> None:
    chain = dlsik.load_robot("ur5")
    q0 = _q0(chain)
    T = _shift(chain.fk(q0), (0.05, 0.0, 0.02))
    a = dlsik.Clik(chain).step(q0, T, np.zeros(6))
    b = dlsik.Clik(chain).step(q0, {"tip": T}, {"tip": np.zeros(6)})
    np.testing.assert_array_equal(a.dq, b.dq)
    with pytest.raises(UnknownNameError, match="one tip 'tip'"):
        dlsik.Clik(chain).step(q0, {"tool": T}, {"tool": np.zeros(6)})


def test_the_main_task_stacks_both_tips_and_meets_them_within_the_limits(dual: dlsik.Robot) -> None:
    q0 = _q0(dual)
    T = dual.fk(q0)
    goal = {LEFT: _shift(T[0], (0.002, 0.0, 0.0)), RIGHT: _shift(T[1], (0.0, -0.002, 0.001))}
    s = dlsik.Clik(dual, gain=100.0).step(q0, goal, {LEFT: np.zeros(6), RIGHT: np.zeros(6)})
    assert s.frames == DUAL_TIPS and s.error.shape == (12,)
    J = dual.jacobian(q0)
    assert s.task_scale == 1.0
    np.testing.assert_allclose(J @ s.dq, 100.0 * s.error, atol=1e-9)  # sigma_min far above the band: undamped
    np.testing.assert_allclose(s.frame_errors[RIGHT][:3], (0.0, -0.002, 0.001), atol=1e-12)


def test_a_lower_level_does_not_change_the_levels_above(dual: dlsik.Robot) -> None:
    """Without bounds, adding a level leaves J_i dq of every level above it as it was (to rounding)."""
    q0 = _q0(dual)
    T = dual.fk(q0)
    goal = {LEFT: _shift(T[0], (0.05, 0.02, 0.0)), RIGHT: _shift(T[1], (0.0, -0.05, 0.03))}
    tw = {LEFT: np.zeros(6), RIGHT: np.zeros(6)}
    prio = [[LEFT], [RIGHT]]
    elbow = tasks.Frame("right_panda_link4", target=_shift(dual.fk(q0, frame="right_panda_link4"), (0.1, 0, 0)))
    stacks = [(), (elbow,), (elbow, tasks.Posture(q_rest=np.zeros(dual.dof)))]
    dqs = [dlsik.Clik(dual, limits=None, priority=prio, tasks=t).step(q0, goal, tw).dq for t in stacks]
    J_left, J_right = dual.jacobian(q0, frame=LEFT), dual.jacobian(q0, frame=RIGHT)
    J_elbow = dual.jacobian(q0, frame="right_panda_link4")
    scale = np.abs(dqs[0]).max()
    np.testing.assert_allclose(J_left @ dqs[1], J_left @ dqs[0], atol=1e-9 * scale)
    np.testing.assert_allclose(J_right @ dqs[1], J_right @ dqs[0], atol=1e-9 * scale)
    np.testing.assert_allclose(J_left @ dqs[2], J_left @ dqs[1], atol=1e-9 * scale)
    np.testing.assert_allclose(J_right @ dqs[2], J_right @ dqs[1], atol=1e-9 * scale)
    assert np.abs(J_elbow @ (dqs[1] - dqs[0])).max() > 1e-3  # the elbow level did move something


def test_a_frame_task_pulls_a_link_on_a_chain() -> None:
    chain = dlsik.load_robot("panda")
    q0 = _q0(chain)
    T = chain.fk(q0)
    link = "panda_joint4"
    goal = _shift(chain.fk(q0, frame=link), (0.0, 0.05, 0.0))
    clik = dlsik.Clik(chain, gain=100.0, tasks=[tasks.Frame(link, target=goal, position_only=True, gain=50.0)])
    s = clik.step(q0, T, np.zeros(6))
    assert clik.frames == ("tip", link) and s.error.shape == (12,)
    v_link = chain.jacobian(q0, frame=link)[:3] @ s.dq
    assert v_link[1] > 0.0  # towards the elbow's target
    np.testing.assert_allclose(chain.jacobian(q0) @ s.dq, np.zeros(6), atol=1e-9)  # the tip holds


def test_a_frame_task_without_a_target_holds_its_first_pose(dual: dlsik.Robot) -> None:
    q0 = _q0(dual)
    T = dual.fk(q0)
    clik = dlsik.Clik(dual, tasks=[tasks.Frame("left_panda_link4")])
    s = clik.step(q0, {LEFT: T[0], RIGHT: T[1]}, {LEFT: np.zeros(6), RIGHT: np.zeros(6)})
    np.testing.assert_allclose(s.frame_errors["left_panda_link4"], 0.0, atol=1e-15)


def test_track_records_every_frames_error_and_saves_it(dual: dlsik.Robot, tmp_path) -> None:
    q0 = _q0(dual)
    T = dual.fk(q0)
    traj = {LEFT: dlsik.Trajectory.line(T[0], _shift(T[0], (0.05, 0.0, 0.0)), 0.6),
            RIGHT: dlsik.Trajectory.line(T[1], _shift(T[1], (0.0, 0.05, 0.0)), 0.4)}
    rec = dlsik.track(dual, traj, q0, tasks=[tasks.Posture()])
    assert rec.frames == DUAL_TIPS and rec.frame_error.shape == (len(rec), 2, 6)
    assert rec.frame_rotation_error.shape == (len(rec), 2)
    assert np.abs(rec.frame_error).max() < 1e-3 and not rec.position_limits.exceeded
    back = dlsik.Recording.load(rec.save(tmp_path / "tree"))
    assert back.frames == DUAL_TIPS
    np.testing.assert_array_equal(back.frame_error, rec.frame_error)


def test_a_chain_recording_has_no_tree_fields(tmp_path) -> None:
    chain = dlsik.load_robot("ur5")
    q0 = _q0(chain)
    rec = dlsik.track(chain, dlsik.Trajectory.line(chain.fk(q0), _shift(chain.fk(q0), (0.01, 0, 0)), 0.02), q0)
    assert rec.frames == () and rec.frame_error is None
    import json
    meta = json.loads(str(np.load(rec.save(tmp_path / "chain"))["__meta__"]))
    assert not {"frames", "frame_error", "frame_rotation_error"} & set(meta)


def test_frames_must_name_each_column_of_frame_error(dual: dlsik.Robot, tmp_path) -> None:
    q0 = _q0(dual)
    T = dual.fk(q0)
    rec = dlsik.track(dual, {LEFT: dlsik.Trajectory.line(T[0], T[0], 0.01)}, q0)
    assert rec.frames == (LEFT,)
    import dataclasses
    bad = dataclasses.replace(rec, frames=(LEFT, RIGHT))
    with pytest.raises(ShapeError, match="frames: expected 1 names"):
        bad.save(tmp_path / "bad")


# ---- bad input: each names the argument and lists the valid names

def _targets(dual: dlsik.Robot) -> tuple[dict, dict]:
    T = dual.fk(_q0(dual))
    return {LEFT: T[0], RIGHT: T[1]}, {LEFT: np.zeros(6), RIGHT: np.zeros(6)}


def test_a_target_for_a_name_that_is_not_a_tip_is_refused(dual: dlsik.Robot) -> None:
    poses, twists = _targets(dual)
    poses["left_panda_link4"] = poses[LEFT]
    with pytest.raises(UnknownNameError, match=rf"pose_des: 'left_panda_link4' is not a tasked tip; expected the "
                                               rf"tips {LEFT}, {RIGHT}"):
        dlsik.Clik(dual).step(_q0(dual), poses, twists)


def test_target_and_twist_keys_must_agree(dual: dlsik.Robot) -> None:
    poses, twists = _targets(dual)
    del twists[RIGHT]
    with pytest.raises(InputError, match=rf"twist_des: expected targets for every tasked tip \({LEFT}, {RIGHT}\), "
                                         rf"missing {RIGHT}"):
        dlsik.Clik(dual).step(_q0(dual), poses, twists)


def test_a_target_of_the_wrong_shape_names_its_tip(dual: dlsik.Robot) -> None:
    poses, twists = _targets(dual)
    twists[LEFT] = np.zeros(3)
    with pytest.raises(ShapeError, match=rf"twist_des\['{LEFT}'\]"):
        dlsik.Clik(dual).step(_q0(dual), poses, twists)


def test_a_non_finite_target_names_its_tip(dual: dlsik.Robot) -> None:
    poses, twists = _targets(dual)
    poses[RIGHT] = poses[RIGHT].copy()
    poses[RIGHT][0, 3] = np.nan
    with pytest.raises(dlsik.errors.NonFiniteError, match=rf"pose_des\['{RIGHT}'\]"):
        dlsik.Clik(dual).step(_q0(dual), poses, twists)


@pytest.mark.parametrize(("priority", "match"), [
    ([[LEFT], ["nope"]], rf"priority\[1\]: 'nope' is not a tip of the robot; tips: {LEFT}, {RIGHT}"),
    ([[LEFT], [LEFT]], rf"priority\[1\]: tip '{LEFT}' is named twice.*tips: {LEFT}, {RIGHT}"),
    ([[LEFT, LEFT]], rf"priority\[0\]: tip '{LEFT}' is named twice"),
    ([[]], r"priority\[0\]: expected a non-empty list of tip names"),
    (LEFT, r"priority: expected a non-empty list of lists of tip names"),
])
def test_bad_priority_is_refused_naming_the_tips(dual: dlsik.Robot, priority: object, match: str) -> None:
    with pytest.raises(InputError, match=match):
        dlsik.Clik(dual, priority=priority)


def test_a_tip_in_no_level_is_free_and_takes_no_target(dual: dlsik.Robot) -> None:
    poses, twists = _targets(dual)
    clik = dlsik.Clik(dual, priority=[[LEFT]])
    assert clik.step(_q0(dual), {LEFT: poses[LEFT]}, {LEFT: twists[LEFT]}).error.shape == (6,)
    with pytest.raises(UnknownNameError, match=rf"'{RIGHT}' is not a tasked tip.*not in priority=: {RIGHT}"):
        clik.step(_q0(dual), poses, twists)


def test_a_frame_task_for_an_unknown_link_is_refused(dual: dlsik.Robot) -> None:
    with pytest.raises(UnknownNameError, match="unknown frame 'elbow'"):
        dlsik.Clik(dual, tasks=[tasks.Frame("elbow")])


def test_a_tree_without_collision_shapes_steps_with_collision_and_no_pair(dual: dlsik.Robot) -> None:
    # collision avoidance on trees: tests/unit/test_tree_servo_collision.py; this URDF has no <collision>
    col = dlsik.Collision(None, self_collision=True)
    q = _q0(dual)
    T = dual.fk(q)
    s = dlsik.Clik(dual, collision=col).step(q, T, np.zeros((2, 6)))
    plain = dlsik.Clik(dual).step(q, T, np.zeros((2, 6)))
    assert s.min_distance == np.inf and s.active_pairs == ()
    np.testing.assert_array_equal(s.dq, plain.dq)


def test_track_refuses_a_trajectory_for_a_name_that_is_not_a_tip(dual: dlsik.Robot) -> None:
    T = dual.fk(_q0(dual))
    with pytest.raises(UnknownNameError, match=rf"trajectory: 'hand' is not a tip of dual_panda; tips: {LEFT}, {RIGHT}"):
        dlsik.track(dual, {"hand": dlsik.Trajectory.line(T[0], T[0], 0.01)}, _q0(dual))


def test_a_pose_that_is_not_rigid_names_its_tip(dual: dlsik.Robot) -> None:
    poses, twists = _targets(dual)
    poses[LEFT] = poses[LEFT].copy()
    poses[LEFT][:3, :3] *= 1.01
    with pytest.raises(InputError, match=rf"pose_des\['{LEFT}'\]: expected a homogeneous transform with an "
                                         r"orthonormal rotation"):
        dlsik.Clik(dual).step(_q0(dual), poses, twists)


def test_stacked_arrays_in_frame_order_step_as_the_dicts(dual: dlsik.Robot) -> None:
    poses, twists = _targets(dual)
    poses[RIGHT] = _shift(poses[RIGHT], (0.01, 0.0, 0.0))
    a = dlsik.Clik(dual).step(_q0(dual), poses, twists)
    b = dlsik.Clik(dual).step(_q0(dual), np.stack([poses[LEFT], poses[RIGHT]]), np.zeros((2, 6)))
    np.testing.assert_array_equal(a.dq, b.dq)
    with pytest.raises(ShapeError, match=r"pose_des: expected shape \(2, 4, 4\)"):
        dlsik.Clik(dual).step(_q0(dual), poses[LEFT], np.zeros((2, 6)))


def test_a_non_finite_twist_in_stacked_arrays_names_its_tip(dual: dlsik.Robot) -> None:
    poses, _ = _targets(dual)
    twists = np.zeros((2, 6))
    twists[1, 4] = np.inf
    with pytest.raises(dlsik.errors.NonFiniteError, match=rf"twist_des\['{RIGHT}'\]: expected finite values"):
        dlsik.Clik(dual).step(_q0(dual), np.stack([poses[LEFT], poses[RIGHT]]), twists)


def test_the_tree_step_needs_a_damped_inverse(dual: dlsik.Robot) -> None:
    with pytest.raises(InputError, match=r"inverse: the tree step \(several frame tasks\) needs a dlsik.DampedInverse"):
        dlsik.Clik(dual, inverse=_Plain())


class _Plain:
    """An inverse with solve(J, v) that is not a DampedInverse."""

    def solve(self, J: np.ndarray, v: np.ndarray) -> np.ndarray:
        return np.linalg.lstsq(J, v, rcond=None)[0]

    def reset(self) -> None:
        pass


def test_the_stacked_tasks_shortcut_steps_as_the_eigen_path(dual: dlsik.Robot) -> None:
    """The shortcut of a main task of 12 rows (Cholesky solves, the smallest eigenvalue alone, the null space
    by QR) gives the commands of the eigen-decomposition path (taken with unit task weights) to
    rounding, with joints saturating (SNS iterations) and a posture in the null space."""
    q0 = _q0(dual)
    T = dual.fk(q0)
    goal = [{LEFT: _shift(T[0], (0.3, 0.2, -0.2)), RIGHT: _shift(T[1], (0.3, -0.2, -0.2))},
            {LEFT: np.zeros(6), RIGHT: np.zeros(6)}]
    stack = [tasks.Posture(q_rest=np.zeros(dual.dof), gain=5.0)]
    short = dlsik.Clik(dual, gain=100.0, tasks=stack)
    eigen = dlsik.Clik(dual, gain=100.0, tasks=stack, weights=np.ones(6))
    q = q0.copy()
    saturated = 0
    for _ in range(40):
        a, b = short.step(q, *goal), eigen.step(q, *goal)
        np.testing.assert_allclose(a.dq, b.dq, rtol=0, atol=1e-9 * np.abs(b.dq).max())
        np.testing.assert_allclose(a.lam2_levels, b.lam2_levels, rtol=1e-9, atol=1e-12)
        assert a.solve.sigma_est[0] == pytest.approx(b.solve.sigma_est[0], rel=1e-9)  # the smallest eigenvalue alone
        saturated += int(a.saturated.any())
        q = q + DT * b.dq
    assert saturated > 10  # the SNS iterations after the first were exercised


def test_a_damped_near_rank_loss_in_the_shortcut_steps_as_the_eigen_path(dual: dlsik.Robot) -> None:
    """Both hands driven fast (gain 1/dt) towards far targets from the arms' bent start: the SNS
    iterations saturate three joints, leaving 13 free joints for 12 rows with a smallest
    eigenvalue near 1e-9, below the shortcut's rank margin but damped by the schedule; the
    shortcut's Cholesky solve there gives the eigen path's commands to rounding."""
    arm = [0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8]
    q0 = np.clip(np.array([0.0, 0.0, *arm, *arm]), dual.lower, dual.upper)
    T = dual.fk(q0)
    goal = [{LEFT: _shift(T[0], (0.25, 0.2, -0.15)), RIGHT: _shift(T[1], (0.25, -0.2, -0.15))},
            {LEFT: np.zeros(6), RIGHT: np.zeros(6)}]
    stack = [tasks.Posture()]
    short = dlsik.Clik(dual, gain=1.0 / DT, tasks=stack)
    eigen = dlsik.Clik(dual, gain=1.0 / DT, tasks=stack, weights=np.ones(6))
    q = q0.copy()
    low = 0
    for _ in range(60):
        a, b = short.step(q, *goal), eigen.step(q, *goal)
        np.testing.assert_allclose(a.dq, b.dq, rtol=0, atol=1e-9 * np.abs(b.dq).max())
        np.testing.assert_allclose(a.lam2_levels, b.lam2_levels, rtol=1e-9, atol=1e-12)
        low += int(a.saturated.sum() >= 3)
        q = q + DT * b.dq
    assert low > 10  # the iterations with 13 free joints were exercised
