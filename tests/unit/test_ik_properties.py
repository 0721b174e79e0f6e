"""Properties of solve_ik over random arms, targets, tolerances and budgets (hypothesis, seeded)."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

import dlsik
from dlsik import solve_ik
from dlsik.spatial import rotation_angle

ROBOTS = {name: dlsik.load_robot(name) for name in ("ur5", "panda", "irb2000", "puma560")}


@settings(derandomize=True, deadline=None, max_examples=60)
@given(
    name=st.sampled_from(sorted(ROBOTS)),
    config_seed=st.integers(0, 10_000),
    seed=st.integers(0, 2**31),
    max_iterations=st.integers(1, 60),
    pos_exp=st.integers(-9, -2),
    rot_exp=st.integers(-9, -2),
    perturb=st.floats(0.0, 0.5),
)
def test_flag_errors_and_limits_agree_with_fk(
    name: str, config_seed: int, seed: int, max_iterations: int, pos_exp: int, rot_exp: int, perturb: float
) -> None:
    robot = ROBOTS[name]
    q_true = robot.random_configurations(1, seed=config_seed)[0]
    target = robot.fk(q_true)
    target[:3, 3] += perturb * np.array([1.0, -0.5, 0.25])  # sometimes out of reach
    pos_tol, rot_tol = 10.0**pos_exp, 10.0**rot_exp
    res = solve_ik(robot, target, pos_tol=pos_tol, rot_tol=rot_tol, seed=seed, max_iterations=max_iterations,
                   timeout=None)
    assert robot.within_limits(res.q)
    assert res.iterations <= max_iterations
    T = robot.fk(res.q)
    pe = float(np.linalg.norm(T[:3, 3] - target[:3, 3]))
    re = rotation_angle(T, target)
    assert abs(res.position_error - pe) <= 1e-12
    assert abs(res.rotation_error - re) <= 1e-9
    if res.success:
        assert pe <= pos_tol and re <= rot_tol and res.reason == "converged"
    else:
        assert res.reason in ("unreachable", "max_iterations", "max_restarts")
        if res.reason == "max_iterations":
            assert res.iterations == max_iterations
