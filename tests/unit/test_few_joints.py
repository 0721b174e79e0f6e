"""Arms of fewer than six joints: the default task is what the arm can do (the position), with
one notice naming ``weights=``; ``weights=`` asks for more, under the same name everywhere."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from few_joint_arms import AL5D_Q, SO100_Q, al5d, five_joint_dh, so100

import dlsik
from dlsik.errors import InputError, ReducedTaskWarning

ARMS = {"al5d": (al5d, AL5D_Q), "so100": (so100, SO100_Q), "youbot5": (five_joint_dh, np.array([0.3, 0.5, -0.8, 0.6, 0.2]))}
NOTICE = r"has {n} joints \(fewer than 6, so it cannot reach every orientation\): the target is position-only by default"


def _arm(name: str) -> tuple[dlsik.Robot, np.ndarray]:
    build, q = ARMS[name]
    return build(), q


def _pose_at(robot: dlsik.Robot, q: np.ndarray) -> np.ndarray:
    """The identity orientation at the tip position of q: a pose the arm cannot take."""
    T = np.eye(4)
    T[:3, 3] = robot.fk(q)[:3, 3]
    return T


@pytest.mark.parametrize("name", list(ARMS))
def test_solve_ik_of_a_pose_solves_the_position_with_a_notice(name: str) -> None:
    robot, q = _arm(name)
    T = _pose_at(robot, q)
    with pytest.warns(ReducedTaskWarning, match=rf"solve_ik: robot {robot.name!r} " + NOTICE.format(n=robot.dof)
                      + r".*pass weights=\(1, 1, 1, w, w, w\) to weight the orientation too"):
        res = dlsik.solve_ik(robot, T, timeout=None)
    assert res.success, res
    assert np.linalg.norm(robot.fk(res.q)[:3, 3] - T[:3, 3]) <= 1e-5


@pytest.mark.parametrize("name", ["al5d", "so100"])
def test_solve_ik_batch_of_poses_solves_the_positions(name: str) -> None:
    robot, q = _arm(name)
    targets = np.stack([_pose_at(robot, q), _pose_at(robot, 0.5 * q)])
    with pytest.warns(ReducedTaskWarning, match=r"solve_ik_batch: .*position-only by default"):
        batch = dlsik.solve_ik_batch(robot, targets)
    assert batch.success.all()


def test_weights_ask_for_the_orientation_too() -> None:
    robot, q = _arm("al5d")
    with warnings.catch_warnings():
        warnings.simplefilter("error", ReducedTaskWarning)  # asked for: no notice
        res = dlsik.solve_ik(robot, _pose_at(robot, q), weights=(1, 1, 1, 0.1, 0.1, 0.1), timeout=None,
                             restarts=3)
    assert not res.success and res.rotation_error > 0.1  # the identity orientation is out of its reach


def test_a_six_joint_arm_keeps_the_full_pose_without_a_notice() -> None:
    robot = dlsik.load_robot("ur5")
    T = robot.fk(np.full(6, 0.4))
    with warnings.catch_warnings():
        warnings.simplefilter("error", ReducedTaskWarning)
        res = dlsik.solve_ik(robot, T, timeout=None)
        inv = dlsik.Clik(robot).inverse
    assert res.success and res.rotation_error <= 1e-4
    assert inv.weights is None


def _line(robot: dlsik.Robot, q0: np.ndarray) -> tuple[dlsik.Trajectory, np.ndarray]:
    T0 = robot.fk(q0)
    T1 = T0.copy()
    T1[:3, 3] += [0.0, 0.05, -0.03]
    return dlsik.Trajectory.line(T0, T1, duration=1.0), T1


@pytest.mark.parametrize("name", ["al5d", "so100"])
def test_track_follows_a_line_that_the_full_pose_would_miss(name: str) -> None:
    robot, q0 = _arm(name)
    traj, T1 = _line(robot, q0)
    with pytest.warns(ReducedTaskWarning, match=r"track: .*position-only by default"):
        rec = dlsik.track(robot, traj, q0, dt=1e-2)
    # before: 47 mm off the end of the line on the AL5D, without a word
    assert np.linalg.norm(robot.fk(rec.q[-1])[:3, 3] - T1[:3, 3]) <= 1e-4
    assert np.abs(rec.position_error).max() <= 1e-3


def test_track_weights_keep_the_full_pose_without_a_notice() -> None:
    robot, q0 = _arm("al5d")
    traj, T1 = _line(robot, q0)
    with warnings.catch_warnings():
        warnings.simplefilter("error", ReducedTaskWarning)
        rec = dlsik.track(robot, traj, q0, dt=1e-2, weights=np.ones(6))
    assert np.linalg.norm(robot.fk(rec.q[-1])[:3, 3] - T1[:3, 3]) > 1e-2  # the 6-D task it asked for


def test_clik_default_is_position_only_and_converges() -> None:
    robot, q = _arm("so100")
    with pytest.warns(ReducedTaskWarning, match=r"Clik: robot 'so_arm100' has 5 joints"):
        clik = dlsik.Clik(robot, gain=(20.0, 20.0), dt=1e-2)
    assert clik.inverse.weights.tolist() == [1.0, 1.0, 1.0, 0.0, 0.0, 0.0]
    T = _pose_at(robot, q)
    x = 0.5 * q
    for _ in range(400):
        x = x + clik.dt * clik.step(x, T, np.zeros(6)).dq
    assert np.linalg.norm(robot.fk(x)[:3, 3] - T[:3, 3]) <= 1e-5


def test_clik_weights_go_to_the_default_inverse() -> None:
    robot, _ = _arm("al5d")
    with warnings.catch_warnings():
        warnings.simplefilter("error", ReducedTaskWarning)
        clik = dlsik.Clik(robot, weights=[1, 1, 1, 0.5, 0.5, 0])
    assert clik.inverse.weights.tolist() == [1.0, 1.0, 1.0, 0.5, 0.5, 0.0]


def test_clik_weights_beside_an_inverse_are_refused() -> None:
    robot, _ = _arm("al5d")
    with pytest.raises(InputError, match=r"weights: with inverse= given, put the task weights in that inverse"):
        dlsik.Clik(robot, inverse=dlsik.DampedInverse(), weights=[1, 1, 1, 0, 0, 0])
    with pytest.raises(InputError, match=r"weights: expected 6 task weights >= 0 .* got \[1.0, 1.0, 1.0, -1.0, 0.0, 0.0\]"):
        dlsik.Clik(robot, weights=[1, 1, 1, -1, 0, 0])


def test_a_given_inverse_is_used_as_it_is() -> None:
    robot, _ = _arm("al5d")
    inv = dlsik.DampedInverse()
    with warnings.catch_warnings():
        warnings.simplefilter("error", ReducedTaskWarning)
        assert dlsik.Clik(robot, inverse=inv).inverse is inv


def test_reach_maps_the_positions_of_a_four_joint_arm() -> None:
    robot, _ = _arm("al5d")
    with pytest.warns(ReducedTaskWarning, match=r"dlsik.reach.compute: .*pass task='pose' \(CLI: --task pose\)"):
        m = dlsik.reach.compute(robot, resolution=0.08, attempts=2, chunk=4)
    assert m.settings.task == "position" and m.settings.orientations == 1
    assert (m.solutions > 0).sum() > 10  # before: 0 voxels reached (the full pose at 32 orientations)


def test_reach_with_orientations_asked_maps_the_pose() -> None:
    robot, _ = _arm("al5d")
    with warnings.catch_warnings():
        warnings.simplefilter("error", ReducedTaskWarning)
        settings = dlsik.reach.compute(robot, resolution=0.5, orientations=2, attempts=1, max_blocks=0).settings
    assert settings.task == "pose"


class TestDampedInverseWeights:
    """``DampedInverse(weights=)``, the name of ``solve_ik``; ``task_weights=`` is its deprecated alias."""

    J = np.array([[1.0, 0.2, 0.0], [0.0, 1.0, 0.3], [0.1, 0.0, 1.0], [0.2, 0.3, 0.4]])
    v = np.array([0.1, -0.2, 0.3, 0.05])
    w = (1.0, 1.0, 0.5, 0.0)

    def test_the_old_name_warns_and_does_the_same(self) -> None:
        new = dlsik.DampedInverse(weights=self.w).solve(self.J, self.v).dq
        with pytest.warns(DeprecationWarning, match=r"DampedInverse\(task_weights=\) is deprecated: use weights="):
            old = dlsik.DampedInverse(task_weights=self.w).solve(self.J, self.v).dq
        assert np.array_equal(new, old)

    def test_both_names_are_refused(self) -> None:
        with pytest.raises(InputError, match=r"task_weights: the deprecated name of weights; got both"):
            dlsik.DampedInverse(weights=self.w, task_weights=self.w)

    def test_weights_are_read_only(self) -> None:
        inv = dlsik.DampedInverse(weights=self.w)
        assert inv.weights.tolist() == list(self.w) and not inv.weights.flags.writeable
        assert dlsik.DampedInverse().weights is None


def test_the_benchmark_keeps_pose_goals_on_the_five_joint_arm() -> None:
    from dlsik.bench.arms import ARMS

    arms = {a.label: a for a in ARMS}
    assert arms["so100 pose"].dlsik_weights(5).tolist() == [1.0, 1.0, 1.0, 0.1, 0.1, 0.1]  # not the n < 6 default
    assert arms["so100 position"].dlsik_weights(5).tolist() == [1.0, 1.0, 1.0, 0.0, 0.0, 0.0]
    assert arms["ur5"].dlsik_weights(6) is None
