"""Kinematic trees in the model: joint order, stacking, chains unchanged, pickling and bad input
(docs/trees.md)."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

import dlsik
from dlsik.errors import InputError, ModelInputError, UrdfError
from dlsik.model import TreeRobot
from tree_cases import DUAL, DUAL_TIPS

LEFT, RIGHT = DUAL_TIPS


@pytest.fixture(scope="module")
def tree() -> TreeRobot:
    return dlsik.Robot.from_urdf(DUAL, tip=DUAL_TIPS)


@pytest.fixture(scope="module")
def left() -> dlsik.Robot:
    return dlsik.Robot.from_urdf(DUAL, tip=LEFT)


def test_joint_order_is_depth_first_in_the_order_of_the_tips() -> None:
    robot = dlsik.Robot.from_urdf(DUAL, tip=(RIGHT, "camera_link", LEFT))
    names = robot.joint_names
    assert names[:2] == ("torso_yaw", "torso_pitch")
    assert names[2:9] == tuple(f"right_panda_joint{i}" for i in range(1, 8))
    assert names[9] == "head_pan"
    assert names[10:] == tuple(f"left_panda_joint{i}" for i in range(1, 8))
    assert robot.parents[:3] == (-1, 0, 1) and robot.parents[9] == 1 and robot.parents[10] == 1
    assert all(p < i for i, p in enumerate(robot.parents))
    assert robot.tips == (RIGHT, "camera_link", LEFT)


def test_a_tree_takes_only_the_joints_on_the_paths_to_its_tips(tree: TreeRobot) -> None:
    assert tree.dof == 16
    assert "head_pan" not in tree.joint_names and "left_panda_finger_joint" not in tree.joint_names


def test_one_tip_is_the_chain_of_today_bit_for_bit(left: dlsik.Robot) -> None:
    one = dlsik.Robot.from_urdf(DUAL, tip=(LEFT,))
    assert type(one) is dlsik.Robot and one.tips == (LEFT,) and left.tips == (LEFT,)
    Q = left.random_configurations(8, seed=2)
    for q in Q:
        for a, b in zip(one.fk_jacobian(q), left.fk_jacobian(q)):
            assert np.array_equal(a, b)


def test_the_tree_kernels_on_a_chain_equal_the_chain_kernels_bit_for_bit(left: dlsik.Robot) -> None:
    as_tree = TreeRobot(left.joints, parents=tuple(range(-1, left.dof - 1)), frames=dict(left._frames), tips=(LEFT,))
    Q = left.random_configurations(16, seed=9)
    Q[0, 0] = 3e6  # beyond the fast sine's range: the C library's, in both
    for q in Q:
        T, J = left.fk_jacobian(q)
        Tt, Jt = as_tree.fk_jacobian(q)
        assert np.array_equal(Tt[0], T) and np.array_equal(Jt, J)
        assert np.array_equal(as_tree.fk(q)[0], left.fk(q))
        for frame in ("left_panda_link4", "base_link"):
            assert np.array_equal(as_tree.fk_jacobian(q, frame=frame)[1], left.fk_jacobian(q, frame=frame)[1])


def test_each_tip_of_the_tree_equals_its_own_chain_bit_for_bit(tree: TreeRobot, left: dlsik.Robot) -> None:
    right = dlsik.Robot.from_urdf(DUAL, tip=RIGHT)
    for q in tree.random_configurations(8, seed=1):
        T, J = tree.fk_jacobian(q)
        for t, chain in enumerate((left, right)):
            cols = [tree.joint_names.index(n) for n in chain.joint_names]
            Tc, Jc = chain.fk_jacobian(q[cols])
            assert np.array_equal(T[t], Tc) and np.array_equal(J[6 * t:6 * t + 6, cols], Jc)
            off = np.setdiff1d(np.arange(tree.dof), cols)
            assert not J[6 * t:6 * t + 6, off].any()  # joints off the tip's path: zero columns


def test_shapes_stacked_and_batched(tree: TreeRobot) -> None:
    Q = tree.random_configurations(4, seed=0)
    T, J = tree.fk_jacobian(Q)
    assert T.shape == (4, 2, 4, 4) and J.shape == (4, 12, 16)
    assert tree.fk(Q[1]).shape == (2, 4, 4) and tree.jacobian(Q[1]).shape == (12, 16)
    assert np.array_equal(tree.fk(Q[1]), T[1]) and np.array_equal(tree.jacobian(Q[1]), J[1])
    Tf, Jf = tree.fk_jacobian(Q, frame=RIGHT)
    assert Tf.shape == (4, 4, 4) and np.array_equal(Tf, T[:, 1]) and np.array_equal(Jf, J[:, 6:])
    assert tree.frames(Q[0]).shape == (16 + 2, 4, 4)


def test_out_arrays_are_written_in_place(tree: TreeRobot) -> None:
    q = tree.random_configurations(1, seed=4)[0]
    out = (np.empty((2, 4, 4)), np.empty((12, 16)))
    assert tree.fk_jacobian(q, out=out) is out
    assert np.array_equal(out[1], tree.jacobian(q))


def test_a_point_offset_moves_the_linear_rows(tree: TreeRobot) -> None:
    q = tree.random_configurations(1, seed=6)[0]
    T, J = tree.fk_jacobian(q, frame=LEFT)
    Jp = tree.jacobian(q, frame=LEFT, point=[0.0, 0.0, 0.1])
    r = T[:3, :3] @ np.array([0.0, 0.0, 0.1])
    np.testing.assert_allclose(Jp[:3], J[:3] + np.cross(J[3:].T, r).T, atol=1e-14)


def test_pickle_keeps_the_tree(tree: TreeRobot) -> None:
    back = pickle.loads(pickle.dumps(tree))
    assert type(back) is TreeRobot and back.tips == tree.tips and back.parents == tree.parents
    q = tree.random_configurations(1, seed=7)[0]
    assert np.array_equal(back.jacobian(q), tree.jacobian(q))


def test_limits_and_mid_configuration_follow_the_joint_order(tree: TreeRobot) -> None:
    i = tree.joint_names.index("left_panda_joint4")
    assert tree.lower[i] == -3.0718 and tree.upper[i] == -0.0698
    assert tree.mid_configuration().shape == (16,) and tree.within_limits(tree.mid_configuration())


def test_the_same_tip_twice_is_refused() -> None:
    with pytest.raises(InputError, match=r"tip: each tip must be given once, got 'left_panda_hand_tcp'"):
        dlsik.Robot.from_urdf(DUAL, tip=(LEFT, RIGHT, LEFT))


def test_a_tip_above_another_tip_is_refused_and_named_as_a_frame() -> None:
    with pytest.raises(ModelInputError, match=r"tip: 'left_panda_link4' lies on the path from the base to "
                                              r"'left_panda_hand_tcp'.*frame='left_panda_link4'.*tips: "):
        dlsik.Robot.from_urdf(DUAL, tip=("left_panda_link4", LEFT))


def test_a_tip_not_below_the_base_lists_the_links_below_it() -> None:
    with pytest.raises(UrdfError, match=r"tip: link 'right_panda_hand_tcp' is not below base 'left_panda_link2'.*"
                                        r"links below 'left_panda_link2': left_panda_link3, "):
        dlsik.Robot.from_urdf(DUAL, tip=DUAL_TIPS, base="left_panda_link2")


def test_an_unknown_tip_lists_the_links() -> None:
    with pytest.raises(UrdfError, match=r"tip: unknown link 'left_hand'.*links: base_link, "):
        dlsik.Robot.from_urdf(DUAL, tip=("left_hand", RIGHT))


def test_an_empty_tip_tuple_is_refused() -> None:
    with pytest.raises(InputError, match=r"tip: expected a link name or a non-empty tuple of link names, got \(\)"):
        dlsik.Robot.from_urdf(DUAL, tip=())


def test_a_tool_is_refused_with_several_tips() -> None:
    with pytest.raises(InputError, match=r"tool: not taken with several tips \(tips: left_panda_hand_tcp, "):
        dlsik.Robot.from_urdf(DUAL, tip=DUAL_TIPS, tool=np.eye(4))


def test_frame_tip_and_unknown_frames_list_the_names(tree: TreeRobot) -> None:
    q = tree.mid_configuration()
    with pytest.raises(InputError, match=r"frame: dual_panda has several tips; name one of: left_panda_hand_tcp, "):
        tree.fk(q, frame="tip")
    with pytest.raises(dlsik.errors.UnknownNameError, match=r"frame: unknown frame 'head_link' of dual_panda; "
                                                           r"frames: tip, base_link, "):
        tree.jacobian(q, frame="head_link")


def test_bad_q_is_refused(tree: TreeRobot) -> None:
    q = tree.mid_configuration()
    q[3] = np.nan
    with pytest.raises(dlsik.errors.NonFiniteError, match=r"q"):
        tree.fk_jacobian(q)
    with pytest.raises(dlsik.errors.ShapeError, match=r"q"):
        tree.fk(np.zeros(7))


def test_chain_code_paths_refuse_a_tree(tree: TreeRobot) -> None:
    # the servo step takes trees and their collision rows (tests/unit/test_tree_servo_collision.py)
    with pytest.raises(ModelInputError, match=r"several tips: not yet supported by robot.chain"):
        tree.chain
    with pytest.raises(ModelInputError, match=r"several tips: not yet supported by with_tool"):
        tree.with_tool(np.eye(4))
    with pytest.raises(ModelInputError, match=r"several tips: not yet supported by a single target \(give solve_ik"):
        dlsik.solve_ik(tree, np.eye(4))
    # dlsik.reach.compute maps one tip of a tree and dlsik.view draws a tree: tests/unit/test_reach_tree.py,
    # tests/viewer/test_viewer_tree.py
    from dlsik.experiments.geometry import check_six_joint_arm, with_speed_limits

    for call in (lambda: with_speed_limits(tree, 1.0), lambda: check_six_joint_arm(tree)):
        with pytest.raises(ModelInputError, match=r"several tips: not yet supported by the experiments"):
            call()


def test_a_tree_from_parents_checks_them(left: dlsik.Robot) -> None:
    with pytest.raises(InputError, match=r"parents: expected -1 \(the base\) or an earlier joint's index for joint 1, got 1"):
        TreeRobot(left.joints, parents=(-1, 1, 1, 2, 3, 4, 5, 6, 7), frames=dict(left._frames), tips=(LEFT,))
    with pytest.raises(dlsik.errors.UnknownNameError, match=r"frame: unknown frame 'nope'"):
        TreeRobot(left.joints, parents=tuple(range(-1, 8)), frames=dict(left._frames), tips=("nope",))
