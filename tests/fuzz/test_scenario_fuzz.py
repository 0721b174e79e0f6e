"""Scenarios on random 6R arms: each is valid by the pre-simulation checks or reported not applicable.

For random DH geometries (half of them with a spherical wrist, the others anything) with random
joint and speed limits, :func:`available_scenarios` with the arm's band either builds a
scenario that passes :func:`check_scenario` (start, singular and closest configurations inside
the limits, the path entering and leaving the band) or lists it as not applicable with a
reason; it never raises and never simulates (``dlsik.clik.track`` is replaced by a trap).

Deterministic in CI (``derandomize=True``, few examples); ``DLSIK_FUZZ=long`` runs many more.
"""

from __future__ import annotations

import math
import os

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import dlsik
from dlsik.experiments.scenarios import (
    ALL_SCENARIOS,
    SCENARIOS,
    available_scenarios,
    band_scale,
    check_scenario,
)

LONG = os.environ.get("DLSIK_FUZZ", "") == "long"
FUZZ = settings(
    max_examples=300 if LONG else 8,
    derandomize=not LONG,
    deadline=None,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)
HALF_PI = math.pi / 2


@st.composite
def arms(draw: st.DrawFn) -> dlsik.Robot:
    length = st.floats(0.0, 1.0)
    twist = st.sampled_from([0.0, HALF_PI, -HALF_PI, math.pi])
    rows = [[draw(length), draw(twist), draw(length), draw(st.floats(-math.pi, math.pi))] for _ in range(6)]
    if draw(st.booleans()):  # a spherical wrist: axes 4, 5, 6 through one point
        rows[3][:3] = [0.0, -HALF_PI, rows[3][2]]
        rows[4][:3] = [0.0, HALF_PI, 0.0]
        rows[5][:3] = [0.0, 0.0, draw(st.floats(0.0, 0.3))]
    rows[1][0] = max(rows[1][0], 0.2)  # some reach
    centre = np.array([draw(st.floats(-1.0, 1.0)) for _ in range(6)])
    half = np.array([draw(st.floats(0.5, math.pi)) for _ in range(6)])
    speed = np.array([draw(st.floats(1.0, 6.0)) for _ in range(6)])
    return dlsik.Robot.from_dh(
        rows, lower=centre - half, upper=centre + half, velocity_limits=speed, name="random6r"
    )


def _trap(*args: object, **kwargs: object) -> None:
    raise AssertionError("a scenario check simulated")


@FUZZ
@given(robot=arms())
def test_scenarios_on_random_arms_are_valid_or_not_applicable(
    robot: dlsik.Robot, monkeypatch: pytest.MonkeyPatch
) -> None:
    import dlsik.clik
    import dlsik.experiments.runner

    monkeypatch.setattr(dlsik.clik, "track", _trap)
    monkeypatch.setattr(dlsik.experiments.runner, "track", _trap)
    eps = 0.04 * band_scale(robot)
    built, missing = available_scenarios(robot, eps_band=eps)
    assert set(built) | set(missing) == set(ALL_SCENARIOS) and not set(built) & set(missing)
    for name, why in missing.items():
        assert isinstance(why, str) and len(why) > 20, (name, why)
    for name, sc in built.items():
        assert check_scenario(sc, eps) is None
        assert robot.within_limits(sc.q0) and robot.within_limits(sc.q_crossing), name
        assert np.linalg.svd(robot.jacobian(sc.q0), compute_uv=False)[-1] >= eps, name
        if name in SCENARIOS:
            end = sc.trajectory.pose(sc.parameters["duration"])
            assert np.all(np.isfinite(end)), name
