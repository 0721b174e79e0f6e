"""Named frames, out= arrays, URDF text and pickling of the model (Pinocchio checks: test_pinocchio_kinematics)."""

from __future__ import annotations

import pickle
import warnings
from pathlib import Path

import numpy as np
import pytest

import dlsik
from dlsik.errors import InputError, UnknownNameError, UrdfError

LIMIT = '<limit lower="-2" upper="2" velocity="1" effort="1"/>'
XML = (
    '<robot name="arm"><link name="base"/><link name="a"/><link name="b"/><link name="c"/><link name="tool"/>'
    '<joint name="j1" type="revolute"><parent link="base"/><child link="a"/><origin xyz="0 0 0.3"/>'
    '<axis xyz="0 0 1"/>' + LIMIT + '</joint>'
    '<joint name="f" type="fixed"><parent link="a"/><child link="b"/><origin xyz="0.1 0 0" rpy="0.3 0 0"/></joint>'
    '<joint name="j2" type="revolute"><parent link="b"/><child link="c"/><origin xyz="0.4 0 0"/>'
    '<axis xyz="0 1 0"/>' + LIMIT + '</joint>'
    '<joint name="t" type="fixed"><parent link="c"/><child link="tool"/><origin xyz="0 0 0.2"/></joint></robot>'
)


@pytest.fixture(scope="module")
def arm() -> dlsik.Robot:
    return dlsik.Robot.from_urdf_string(XML, tip="tool")


def test_frame_names_are_the_chain_links(arm: dlsik.Robot) -> None:
    assert arm.frame_names == ("base", "a", "b", "c", "tool")
    q = np.array([0.4, -0.7])
    np.testing.assert_allclose(arm.fk(q, frame="tool"), arm.fk(q), atol=1e-15)
    np.testing.assert_array_equal(arm.fk(q, frame="base"), np.eye(4))
    np.testing.assert_array_equal(arm.jacobian(q, frame="base"), np.zeros((6, 2)))


def test_frame_jacobian_matches_finite_differences(arm: dlsik.Robot) -> None:
    from dlsik.spatial import log_so3

    q = np.array([0.4, -0.7])
    for frame in arm.frame_names:
        _, J = arm.fk_jacobian(q, frame=frame)
        for i in range(arm.dof):
            dq = np.zeros(2)
            dq[i] = 1e-6
            Tp, Tm = arm.fk(q + dq, frame=frame), arm.fk(q - dq, frame=frame)
            np.testing.assert_allclose(J[:3, i], (Tp[:3, 3] - Tm[:3, 3]) / 2e-6, atol=1e-8)
            np.testing.assert_allclose(J[3:, i], log_so3(Tp[:3, :3] @ Tm[:3, :3].T) / 2e-6, atol=1e-8)
    assert np.all(arm.jacobian(q, frame="a")[:, 1] == 0.0)  # j2 comes after link a


def test_default_frames_of_a_dh_robot_are_its_joints() -> None:
    robot = dlsik.load_robot("irb2000")
    assert robot.frame_names == ("base", *robot.joint_names)
    q = robot.configuration("home")
    frames = robot.frames(q)
    for i, name in enumerate(robot.joint_names):
        np.testing.assert_allclose(robot.fk(q, frame=name), frames[i], atol=1e-14)


def test_unknown_frame_lists_the_frames(arm: dlsik.Robot) -> None:
    with pytest.raises(UnknownNameError, match=r"frame: unknown frame 'elbow' of arm; frames: tip, base, a, b, c, tool"):
        arm.fk(np.zeros(2), frame="elbow")
    with pytest.raises(InputError, match=r"frame: expected a frame name \(str\), got int 3"):
        arm.jacobian(np.zeros(2), frame=3)  # type: ignore[arg-type]


def test_a_bad_joint_after_the_frame_is_still_refused(arm: dlsik.Robot) -> None:
    with pytest.raises(InputError, match=r"q: expected finite values, got nan at index 1"):
        arm.fk(np.array([0.0, np.nan]), frame="a")


def test_out_arrays_are_written_in_place(arm: dlsik.Robot) -> None:
    q = np.array([0.4, -0.7])
    T, J = np.empty((4, 4)), np.empty((6, 2))
    T2, J2 = arm.fk_jacobian(q, out=(T, J))
    assert T2 is T and J2 is J
    ref = arm.fk_jacobian(q)
    np.testing.assert_array_equal(T, ref[0])
    np.testing.assert_array_equal(J, ref[1])
    Q = np.stack([q, 2 * q])
    TB, JB = np.empty((2, 4, 4)), np.empty((2, 6, 2))
    assert arm.fk_jacobian(Q, out=(TB, JB))[1] is JB
    np.testing.assert_array_equal(JB, arm.jacobian(Q))


@pytest.mark.parametrize("out", [(np.empty((4, 4)),), (np.empty((4, 4)), np.empty((6, 3))),
                                 (np.empty((4, 4), dtype=np.float32), np.empty((6, 2))),
                                 (np.empty((4, 8))[:, ::2], np.empty((6, 2))), [np.empty((4, 4)), np.empty((6, 2))]])
def test_bad_out_is_refused(arm: dlsik.Robot, out: object) -> None:
    with pytest.raises(InputError, match=r"out: expected a tuple \(T, J\) of writable C-contiguous float64 arrays "
                                         r"of shapes \(4, 4\) and \(6, 2\), got"):
        arm.fk_jacobian(np.zeros(2), out=out)  # type: ignore[arg-type]


def test_read_only_out_is_refused(arm: dlsik.Robot) -> None:
    T, J = np.empty((4, 4)), np.empty((6, 2))
    J.setflags(write=False)
    with pytest.raises(InputError, match=r"out: expected a tuple \(T, J\) of writable"):
        arm.fk_jacobian(np.zeros(2), out=(T, J))


def test_pickle_keeps_frames_and_drops_caches(arm: dlsik.Robot) -> None:
    q = np.array([0.1, 0.2])
    arm.fk(q, frame="b")  # fills the per-robot cache
    dlsik.solve_ik(arm, arm.fk(q)[:3, 3], seed=0)
    copy = pickle.loads(pickle.dumps(arm))
    assert copy.frame_names == arm.frame_names and copy._cache == {}
    np.testing.assert_array_equal(copy.fk(q, frame="b"), arm.fk(q, frame="b"))


def test_urdf_file_and_string_give_the_same_model(arm: dlsik.Robot, tmp_path: Path) -> None:
    path = tmp_path / "arm.urdf"
    path.write_text(XML)
    from_file = dlsik.Robot.from_urdf(path, tip="tool")
    for name in ("lower", "upper", "velocity_limits", "tool", "base"):
        np.testing.assert_array_equal(getattr(from_file, name), getattr(arm, name))
    np.testing.assert_array_equal(from_file.chain[0], arm.chain[0])
    assert from_file.frame_names == arm.frame_names and arm.source == "<string>" and from_file.source == str(path)


def test_urdf_text_given_as_a_path_says_so() -> None:
    with pytest.raises(UrdfError, match=r"path: expected a file path, got URDF text \('<robot name=\"arm\">.*use "
                                        r"Robot.from_urdf_string\(xml, tip=...\)"):
        dlsik.Robot.from_urdf(XML, tip="tool")
    with pytest.raises(UrdfError, match=r"path: not a usable file path: 'xxxx.*File name too long"):
        dlsik.Robot.from_urdf("x" * 300, tip="tool")


def test_urdf_text_of_wrong_type() -> None:
    with pytest.raises(UrdfError, match=r"xml: expected URDF text \(str or bytes\), got int"):
        dlsik.Robot.from_urdf_string(5, tip="tool")  # type: ignore[arg-type]


def test_out_reshaped_in_place_after_first_use_still_gets_the_values(arm: dlsik.Robot) -> None:
    """The fast path writes through views of an accepted tuple's arrays, taken when they were
    checked: reshaping T in place later changes how the caller sees the values, not where they go."""
    T, J = np.empty((4, 4)), np.empty((6, 2))
    out = (T, J)
    q = np.array([0.3, -0.2])
    arm.fk_jacobian(np.zeros(2), out=out)
    try:  # numpy 2.5 deprecates setting .shape; a numpy without it cannot reshape in place at all
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", DeprecationWarning)
            T.shape = (16,)
    except AttributeError:
        pytest.skip("this numpy cannot reshape an array in place, the case this test is about")
    arm.fk_jacobian(q, out=out)
    np.testing.assert_array_equal(T, arm.fk(q).ravel())
    np.testing.assert_array_equal(J, arm.jacobian(q))


def test_square_batch_is_not_taken_for_one_configuration() -> None:
    """q of shape (n, n) is a batch of n configurations, also on the fast path's dtype."""
    robot = dlsik.load_robot("ur5")
    Q = robot.random_configurations(6, seed=2)
    T, J = robot.fk_jacobian(Q)
    assert T.shape == (6, 4, 4) and J.shape == (6, 6, 6)
    np.testing.assert_array_equal(J[3], robot.jacobian(Q[3].copy()))


def test_wrong_length_on_the_fast_path_is_a_shape_error(arm: dlsik.Robot) -> None:
    with pytest.raises(InputError, match=r"q: expected shape \(2,\) or \(\*, 2\), got \(3,\)"):
        arm.fk_jacobian(np.zeros(3))
    with pytest.raises(InputError, match=r"q: expected shape \(2,\) or \(\*, 2\), got \(3,\)"):
        arm.fk_jacobian(np.zeros(3), out=(np.empty((4, 4)), np.empty((6, 2))))


def test_a_shared_robot_is_safe_across_threads(arm: dlsik.Robot) -> None:
    """Threads share one robot (its caches fill concurrently), each with its own out arrays."""
    from concurrent.futures import ThreadPoolExecutor

    Q = np.random.default_rng(4).uniform(-1.5, 1.5, size=(200, 2))
    expected = [(arm.fk(q, frame="b"), arm.fk_jacobian(q)) for q in Q]
    fresh = dlsik.Robot.from_urdf_string(XML, tip="tool")

    def work(offset: int) -> bool:
        out = (np.empty((4, 4)), np.empty((6, 2)))
        ok = True
        for k in range(len(Q)):
            i = (k + offset) % len(Q)
            T, J = fresh.fk_jacobian(Q[i], out=out)
            ok &= np.array_equal(T, expected[i][1][0]) and np.array_equal(J, expected[i][1][1])
            ok &= np.array_equal(fresh.fk(Q[i], frame="b"), expected[i][0])
        return ok

    with ThreadPoolExecutor(4) as pool:
        assert all(pool.map(work, range(0, 200, 50)))


def test_read_only_and_strided_inputs_compile_nothing_new() -> None:
    """Every kernel of the model keeps one compiled signature whatever the layout of q or point."""
    from dlsik.model import _kernels as K

    robot = dlsik.load_robot("ur5")
    Q = robot.random_configurations(4, seed=6)

    def calls(Q: np.ndarray, q: np.ndarray, point: np.ndarray) -> None:
        robot.fk(Q), robot.fk_jacobian(Q), robot.jacobian(Q, point=point), robot.frames(q)
        robot.fk(q, frame="base"), robot.jacobian(q, frame="wrist_1_joint"), robot.jacobian(q, point=point)
        robot.fk(Q, frame="elbow_joint"), robot.fk_jacobian(Q, frame="elbow_joint")

    calls(Q, Q[0], np.zeros(3))
    kernels = ("fk_batch", "fk_jac_batch", "fk_only", "fk_jac", "fk_frames")
    before = {k: len(getattr(K, k).signatures) for k in kernels}
    ro = Q.copy()
    ro.setflags(write=False)
    point = np.array([0.0, 0.0, 0.1])
    point.setflags(write=False)
    calls(ro, ro[1], point)
    calls(np.asfortranarray(Q), np.repeat(Q[2], 2)[::2], np.repeat(point, 2)[::2])
    assert {k: len(getattr(K, k).signatures) for k in kernels} == before
