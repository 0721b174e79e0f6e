"""The README's tour runs as written and does what its comments and prose say."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest

README = Path(__file__).resolve().parents[2] / "README.md"


@pytest.fixture(scope="module")
def tour() -> dict[str, Any]:
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(encoding="utf-8"), flags=re.S)
    assert blocks, "README.md has no python block"
    scope: dict[str, Any] = {}
    exec(compile(blocks[0], "README.md", "exec"), scope)  # noqa: S102
    return scope


def test_batched_fk_and_the_bounded_step(tour: dict[str, Any]) -> None:
    assert tour["Ts"].shape == (1000, 4, 4)
    step = tour["step"]
    lam = np.sqrt(step.lam2)
    assert lam > 0 and np.linalg.norm(step.dq) <= 0.1 / (2 * lam) + 1e-12


def test_tracking_enters_the_damping_band(tour: dict[str, Any]) -> None:
    rec, eps, lam_max = tour["rec"], 0.04, 0.04
    assert rec.sigma_min.min() < 1e-3 and rec.sigma_min_est.min() < eps  # through the singularity
    assert np.isclose(rec.lam2.max(), lam_max**2, rtol=1e-3)  # 0.0016, as the comment says
    assert 0.05 < np.mean(rec.lam2 > 0) < 0.5  # in the band for part of the path only
    assert rec.q[:, 4].max() >= 0.2 - 1e-9 and rec.q[:, 4].min() <= -0.2 + 1e-5  # q5 crosses 0


def test_tracking_stays_within_the_limits_and_recovers(tour: dict[str, Any]) -> None:
    rec, robot = tour["rec"], tour["robot"]
    assert rec.joint_speed_ratio.max() < 0.1  # "6 % of its limit"
    assert np.all(rec.q >= robot.lower) and np.all(rec.q <= robot.upper)
    assert rec.position_error_norm.max() < 1e-4  # about 0.06 mm inside the band
    assert rec.position_error_norm[-1] < 1e-7  # recovered by the feedback


def test_servo_step_on_the_path_respects_the_speed_limits(tour: dict[str, Any]) -> None:
    rec, robot, cmd = tour["rec"], tour["robot"], tour["cmd"]
    assert rec.t[500] == pytest.approx(0.5)
    assert np.all(np.abs(cmd.dq) <= robot.velocity_limits)
    np.testing.assert_allclose(cmd.dq, rec.dq[500], atol=1e-3)  # the same law as track's step 500


def test_position_ik(tour: dict[str, Any]) -> None:
    assert tour["res"].success and tour["batch"].success.all()
    every = tour["every"]  # every solution, the one solve_ik found first (nearest to it)
    assert len(every) >= 2 and all(s.success for s in every)
    assert np.linalg.norm(every[0].q - tour["res"].q) < 1e-3


def test_servo_tour_holds_a_redundant_arm_within_its_limits(tour: dict[str, Any]) -> None:
    cmd, panda = tour["servo_cmd"], tour["panda"]
    assert cmd.task_scale == pytest.approx(1.0)  # holding the pose is feasible: the task is met
    assert np.all(np.abs(cmd.dq) <= panda.velocity_limits + 1e-9)
    assert len(cmd.lam2_levels) == 3  # the frame task and the two null-space tasks, each with its damping
