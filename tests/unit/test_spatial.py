"""Rotations, quaternions and the pose error."""

from __future__ import annotations

import numpy as np
import pytest

from dlsik import InputError, ShapeError
from dlsik.spatial import (
    exp_so3,
    log_so3,
    matrix_from_quat,
    pose_error,
    quat_from_matrix,
    rotation_angle,
    slerp,
    transform,
)


def _random_rotation(rng: np.random.Generator) -> np.ndarray:
    return exp_so3(rng.normal(size=3))


def test_quaternion_round_trip() -> None:
    rng = np.random.default_rng(0)
    for _ in range(50):
        R = _random_rotation(rng)
        np.testing.assert_allclose(matrix_from_quat(quat_from_matrix(R)), R, atol=1e-12)


@pytest.mark.parametrize("angle", [0.0, 1e-9, 1e-4, 1.0, np.pi - 1e-7, np.pi])
def test_log_exp_round_trip_including_small_and_near_pi(angle: float) -> None:
    axis = np.array([1.0, -2.0, 0.5]) / np.linalg.norm([1.0, -2.0, 0.5])
    R = exp_so3(axis * angle)
    w = log_so3(R)
    np.testing.assert_allclose(exp_so3(w), R, atol=1e-12)
    assert abs(np.linalg.norm(w) - angle) < 1e-9


def test_pose_error_modes_agree_on_small_errors() -> None:
    rng = np.random.default_rng(1)
    R = _random_rotation(rng)
    T = transform(R, [0.1, 0.2, 0.3])
    dw = np.array([1e-4, -2e-4, 3e-4])
    T_des = transform(exp_so3(dw) @ R, [0.1, 0.2, 0.35])
    e_q = pose_error(T, T_des, orientation_error="quaternion")
    e_a = pose_error(T, T_des, orientation_error="angle-axis")
    np.testing.assert_allclose(e_q[:3], [0.0, 0.0, 0.05], atol=1e-15)
    # quaternion error is sin(theta/2) r ~ dw/2; angle-axis is sin(theta) r ~ dw
    np.testing.assert_allclose(2 * e_q[3:], dw, rtol=1e-6)
    np.testing.assert_allclose(e_a[3:], dw, rtol=1e-6)


def test_quaternion_error_takes_the_short_way() -> None:
    w = np.array([0.0, 0.0, 3.0])  # 3 rad about z
    e = pose_error(np.eye(4), transform(exp_so3(w)), orientation_error="quaternion")
    assert e[5] > 0 and abs(e[5] - np.sin(1.5)) < 1e-12


def test_rotation_angle_and_slerp() -> None:
    R1 = exp_so3([0.0, 0.0, 1.2])
    assert abs(rotation_angle(np.eye(3), R1) - 1.2) < 1e-12
    np.testing.assert_allclose(slerp(np.eye(3), R1, 0.5), exp_so3([0.0, 0.0, 0.6]), atol=1e-12)


def test_bad_inputs_raise_with_clear_messages() -> None:
    with pytest.raises(ShapeError, match=r"T: expected shape \(4, 4\), got \(3, 3\)"):
        pose_error(np.eye(3), np.eye(4))
    with pytest.raises(InputError, match="unknown orientation_error 'euler'; expected one of: quaternion, angle-axis"):
        pose_error(np.eye(4), np.eye(4), orientation_error="euler")  # type: ignore[arg-type]
    with pytest.raises(InputError, match="T_des: expected a homogeneous transform"):
        pose_error(np.eye(4), 2 * np.eye(4))
    with pytest.raises(InputError, match="quat: expected a non-zero quaternion"):
        matrix_from_quat([0, 0, 0, 0])
