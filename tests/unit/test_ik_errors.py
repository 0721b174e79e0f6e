"""Bad input to solve_ik / solve_ik_batch raises from the DlsikError tree with a clear message."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

import dlsik
from dlsik import InputError, NonFiniteError, ShapeError, solve_ik, solve_ik_batch


@pytest.fixture(scope="module")
def ur5() -> dlsik.Robot:
    return dlsik.load_robot("ur5")


def _target(ur5: dlsik.Robot) -> np.ndarray:
    return ur5.fk(np.full(6, 0.3))


def test_robot_must_be_a_robot(ur5: dlsik.Robot) -> None:
    with pytest.raises(InputError, match=r"robot: expected a dlsik.Robot, got str"):
        solve_ik("ur5", _target(ur5))  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("target", "error", "message"),
    [
        (np.eye(3), ShapeError, r"target: expected shape \(3,\) or \(7,\) or \(4, 4\), got \(3, 3\)"),
        ("pose", InputError, r"target: expected an array of real numbers, got str"),
        (np.full((4, 4), np.nan), NonFiniteError, r"target: expected finite values, got nan"),
        (np.diag([2.0, 1.0, 1.0, 1.0]), InputError, r"target: expected a homogeneous transform with an orthonormal"),
        ([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [1, 0, 0, 1]], InputError, r"last row \(0, 0, 0, 1\)"),
    ],
)
def test_bad_target(ur5: dlsik.Robot, target: Any, error: type, message: str) -> None:
    with pytest.raises(error, match=message):
        solve_ik(ur5, target)


@pytest.mark.parametrize(
    ("q0", "error", "message"),
    [
        (np.zeros(5), ShapeError, r"q0: expected shape \(6,\), got \(5,\)"),
        ([0, 0, np.nan, 0, 0, 0], NonFiniteError, r"q0: expected finite values, got nan at index 2"),
        (np.array([0, 0, np.inf, 0, 0, 0.0]), NonFiniteError, r"q0: expected finite values, got inf at index 2"),
        ("zero", InputError, r"q0: expected an array of real numbers, got str"),
    ],
)
def test_bad_q0(ur5: dlsik.Robot, q0: Any, error: type, message: str) -> None:
    with pytest.raises(error, match=message):
        solve_ik(ur5, _target(ur5), q0)


@pytest.mark.parametrize(
    ("weights", "error", "message"),
    [
        ((1, 1, 1), ShapeError, r"weights: expected shape \(6,\), got \(3,\)"),
        ((1, 1, 1, -1, 0, 0), InputError, r"weights: expected 6 values >= 0, got \[1.0, 1.0, 1.0, -1.0, 0.0, 0.0\]"),
        (np.array([1, 1, 1, -1, 0, 0.0]), InputError, r"weights: expected 6 values >= 0"),
        (np.zeros(6), InputError, r"weights: expected at least one positive weight, got all zero"),
        ((1, 1, 1, np.nan, 1, 1), NonFiniteError, r"weights: expected finite values, got nan at index 3"),
    ],
)
def test_bad_weights(ur5: dlsik.Robot, weights: Any, error: type, message: str) -> None:
    with pytest.raises(error, match=message):
        solve_ik(ur5, _target(ur5), weights=weights)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"pos_tol": 0.0}, r"pos_tol: expected a number > 0.0, got 0.0"),
        ({"rot_tol": -1e-4}, r"rot_tol: expected a number > 0.0, got -0.0001"),
        ({"pos_tol": "1e-5"}, r"pos_tol: expected a real number, got str '1e-5'"),
        ({"timeout": 0}, r"timeout: expected a number > 0.0, got 0.0"),
        ({"timeout": float("inf")}, r"timeout: expected a finite number, got inf"),
        ({"max_iterations": 0}, r"max_iterations: expected an integer >= 1, got 0"),
        ({"max_iterations": 10.0}, r"max_iterations: expected an integer, got float 10.0"),
        ({"restarts": -1}, r"restarts: expected an integer >= 0, got -1"),
        ({"seed": -1}, r"seed: expected an integer >= 0, got -1"),
        ({"seed": 2**63}, r"seed: expected an integer <= 9223372036854775807"),
        ({"seed": True}, r"seed: expected an integer, got bool True"),
        ({"attempt_iterations": 0}, r"attempt_iterations: expected an integer >= 1, got 0"),
    ],
)
def test_bad_options(ur5: dlsik.Robot, kwargs: dict[str, Any], message: str) -> None:
    with pytest.raises(InputError, match=message):
        solve_ik(ur5, _target(ur5), **kwargs)


def test_bad_batch_input(ur5: dlsik.Robot) -> None:
    with pytest.raises(ShapeError, match=r"targets: expected shape \(\*, 3\) or \(\*, 7\) or \(\*, 4, 4\), got \(4, 4\)"):
        solve_ik_batch(ur5, _target(ur5))
    targets = np.repeat(_target(ur5)[None], 3, axis=0)
    with pytest.raises(ShapeError, match=r"q0: expected shape \(6,\) or \(3, 6\), got \(2, 6\)"):
        solve_ik_batch(ur5, targets, np.zeros((2, 6)))
    bad = targets.copy()
    bad[1, :3, 0] *= 3.0  # det 3 at index 1 (pose 0 is fine: its det 1 must not be reported)
    with pytest.raises(InputError, match=r"targets: .*first bad pose at index 1\); rotation error 8, det 3,"):
        solve_ik_batch(ur5, bad)
    with pytest.raises(InputError, match=r"restarts: expected an integer >= 0, got -2"):
        solve_ik_batch(ur5, targets, restarts=-2)


def test_errors_are_dlsik_errors_and_value_errors(ur5: dlsik.Robot) -> None:
    with pytest.raises(dlsik.DlsikError, match="weights"):
        solve_ik(ur5, _target(ur5), weights=np.zeros(6))
    with pytest.raises(ValueError, match="pos_tol"):
        solve_ik(ur5, _target(ur5), pos_tol=-1.0)
