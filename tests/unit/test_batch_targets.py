"""check_targets' compiled fast path for (B, 4, 4) batches accepts exactly what check_pose accepts."""

from __future__ import annotations

import numpy as np
import pytest

import dlsik
from dlsik.errors import InputError, NonFiniteError, RangeError
from dlsik.ik._setup import POSE_TOL, _are_poses, check_targets


@pytest.fixture(scope="module")
def poses() -> np.ndarray:
    robot = dlsik.load_robot("ur5")
    return robot.fk(robot.random_configurations(6, seed=4))


def test_a_valid_batch_is_taken_as_it_is(poses: np.ndarray) -> None:
    T, position_only = check_targets(poses)
    assert T is poses and position_only is False
    assert _are_poses(poses, POSE_TOL) and _are_poses(poses[:0], POSE_TOL)


@pytest.mark.parametrize("where, value, error, match", [
    ((3, 0, 1), 1e-3, InputError, "first bad pose at index 3"),       # rotation not orthonormal
    ((2, 3, 0), 1e-3, InputError, "first bad pose at index 2"),       # last row not 0 0 0 1
    ((4, 1, 1), np.nan, NonFiniteError, "targets"),
    ((5, 0, 3), 1e300, RangeError, "index 5"),
])
def test_a_bad_pose_takes_the_validating_path(poses: np.ndarray, where: tuple[int, int, int], value: float,
                                              error: type, match: str) -> None:
    bad = poses.copy()
    bad[where] += value
    assert not _are_poses(bad, POSE_TOL)
    with pytest.raises(error, match=match):
        check_targets(bad)


def test_a_reflection_is_refused(poses: np.ndarray) -> None:
    bad = poses.copy()
    bad[1, :3, 0] *= -1.0  # orthonormal, det -1
    assert not _are_poses(bad, POSE_TOL)
    with pytest.raises(InputError, match="index 1"):
        check_targets(bad)


def test_within_the_tolerance_both_paths_accept(poses: np.ndarray) -> None:
    near = poses.copy()
    near[0, 0, 0] += 0.2 * POSE_TOL
    assert _are_poses(near, POSE_TOL)
    np.testing.assert_array_equal(check_targets(near.copy(order="F"))[0], near)  # the validating path
