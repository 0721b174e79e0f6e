"""Task shapes of the servo step: a lower level of any row count m (more rows than joints is a
least-squares level) is solved inside its arrays and equals the damped least-squares level
computed with NumPy. Marked ``boundscheck``: tests/unit/test_boundscheck.py runs them again
with numba's bounds checking on."""

from __future__ import annotations

import numpy as np
import pytest

import dlsik
from dlsik import tasks
from dlsik.damping import Constant
from servo_arms import PANDA_Q0

pytestmark = pytest.mark.boundscheck

LAM = 0.1  # the level's constant damping: the reference is the damped solve, not a pseudoinverse


@pytest.fixture(scope="module")
def panda() -> dlsik.Robot:
    return dlsik.load_robot("panda")


def _reference(J: np.ndarray, dq0: np.ndarray, Jl: np.ndarray, vl: np.ndarray) -> np.ndarray:
    """dq0 + P Jl^T (Jl P Jl^T + lam^2 I)^-1 (vl - Jl dq0), P the projector onto null(J)."""
    P = np.eye(J.shape[1]) - np.linalg.pinv(J) @ J
    res = vl - Jl @ dq0
    return dq0 + P @ Jl.T @ np.linalg.solve(Jl @ P @ Jl.T + LAM**2 * np.eye(Jl.shape[0]), res)


@pytest.mark.parametrize("m", [1, 6, 7, 8, 13, 21, 700])
def test_custom_level_of_m_rows_is_the_damped_least_squares_level(panda: dlsik.Robot, m: int) -> None:
    """m >= 8 rows on the 7-joint Panda used to write past the level's residual block (an
    IndexError with bounds checking, a segmentation fault from m = 618)."""
    rng = np.random.default_rng(m)
    Jl = rng.standard_normal((m, 7))
    vl = 0.01 * rng.standard_normal(m)
    T = panda.fk(PANDA_Q0)
    twist = np.array([0.01, -0.02, 0.005, 0.0, 0.01, 0.0])
    main = dlsik.Clik(panda).step(PANDA_Q0, T, twist)
    clik = dlsik.Clik(panda, tasks=[tasks.Custom(Jl, vl, damping=Constant(LAM))])
    for _ in range(2):  # the second cycle starts from the first one's warm-start memory
        s = clik.step(PANDA_Q0, T, twist)
        assert s.level_scale[1] == 1.0 and s.task_scale == 1.0
        np.testing.assert_allclose(s.dq, _reference(panda.jacobian(PANDA_Q0), main.dq, Jl, vl), rtol=0, atol=1e-10)


@pytest.mark.parametrize("m", [1, 2, 5, 9, 27])
def test_levels_of_any_rows_on_a_three_joint_arm_leave_the_main_step_alone(m: int) -> None:
    """No null space (n < 6): every lower level, of any shape, adds nothing."""
    arm = dlsik.Robot.from_dh([(0.0, np.pi / 2, 0.3, 0.0), (0.4, 0.0, 0.0, 0.0), (0.3, 0.0, 0.0, 0.0)])
    q = np.array([0.2, 0.4, -0.7])
    rng = np.random.default_rng(m)
    stack = [tasks.Custom(rng.standard_normal((m, 3)), rng.standard_normal(m)), tasks.Posture(),
             tasks.SingularityAvoidance()]
    twist = np.array([0.01, 0.0, -0.01, 0.0, 0.0, 0.0])
    full = np.ones(6)  # the 6-D frame task, asked for (the default on 3 joints is the position alone)
    alone = dlsik.Clik(arm, weights=full).step(q, arm.fk(q), twist)
    s = dlsik.Clik(arm, tasks=stack, weights=full).step(q, arm.fk(q), twist)
    np.testing.assert_array_equal(s.dq, alone.dq)


def test_the_scratch_grows_with_a_levels_rows_only_where_rows_are_held() -> None:
    """Blocks are sized by what they hold: per level J (M, n) and v (M,), and the lower levels'
    B = J_i Z (M, n) and residual (M,); the main task's blocks stay 6-row (they used to be M x M,
    288 MB for a 3000-row level on a 7-joint arm)."""
    from dlsik.clik import _layout as S

    n, L, extra = 7, 2, 6000
    assert S.st_size(n, L, 6 + extra) - S.st_size(n, L, 6) == (L + 1) * (n + 1) * extra
