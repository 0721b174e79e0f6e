"""The IRb2000 model against the reference values of docs/theory.md section 8.

Provenance: docs/theory.md section 8's table (tool point 0.15 m past the wrist centre; singular values of the
6x6 geometric Jacobian, m and rad mixed, rounded to 4 digits there) and its dimensions.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import dlsik
from dlsik.robots.irb2000 import shoulder_singular_q3

REFERENCE = [
    ((0, 0, 0, 0, 0, 0), (1.0, 0, 1.615), (2.2647, 1.4142, 1.4142, 0.6694, 0.3981, 0)),
    ((0, 0, 0, 0, 0.3, 0), (0.9933, 0, 1.5707), (2.2372, 1.4714, 1.3444, 0.6827, 0.3951, 0.1270)),
    ((0.2, 0.3, 0.1, 0.4, 0.05, 0.1), (1.1527, 0.2366, 1.1777), (2.2135, 1.6845, 1.2746, 0.6470, 0.4277, 0.0241)),
    ((0, -0.6, -0.3393, 0, 0.5, 0), (0.1358, 0, 2.1897), (2.3127, 1.5612, 0.7657, 0.7390, 0.3157, 0.0000)),
]


@pytest.mark.parametrize("q, tool_point, sigma", REFERENCE)
def test_tool_point_and_singular_values(q, tool_point, sigma) -> None:
    robot = dlsik.load_robot("irb2000")
    T, J = robot.fk_jacobian(np.array(q, dtype=float))
    np.testing.assert_allclose(T[:3, 3], tool_point, atol=5e-5)
    np.testing.assert_allclose(np.linalg.svd(J, compute_uv=False), sigma, atol=5e-5)


def test_wrist_centre_at_zero() -> None:
    robot = dlsik.load_robot("irb2000")
    T = robot.fk(np.zeros(6))
    np.testing.assert_allclose(T[:3, 3] + T[:3, :3] @ robot.wrist_offset, (0.85, 0.0, 1.615), atol=1e-15)


def test_limits_and_speeds() -> None:
    robot = dlsik.load_robot("irb2000")
    deg = math.pi / 180
    np.testing.assert_allclose(robot.upper, np.array([180, 100, 60, 200, 120, 200]) * deg)
    np.testing.assert_allclose(robot.lower, -robot.upper)
    np.testing.assert_allclose(robot.velocity_limits, np.array([150, 150, 150, 360, 360, 450]) * deg)


def test_shoulder_singular_q3_matches_the_reference() -> None:
    q3 = shoulder_singular_q3(-0.6)
    assert abs(q3 - -0.3393) < 5e-5
    a2, a3, d4 = 0.71, 0.125, 0.85  # r = 0: the wrist centre on axis 1
    assert abs(a2 * math.sin(-0.6) + a3 * math.sin(-0.6 + q3) + d4 * math.cos(-0.6 + q3)) < 1e-15


@pytest.mark.parametrize("name", dlsik.list_robots())
def test_named_singular_configurations_are_singular(name: str) -> None:
    robot = dlsik.load_robot(name)
    singular = {k: q for k, q in robot.configurations.items() if "singular" in k}
    assert singular, f"{name} has no named singular configuration"
    for key, q in singular.items():
        sigma_min = np.linalg.svd(robot.jacobian(q), compute_uv=False)[-1]
        assert sigma_min < 1e-9, (key, sigma_min)
        assert robot.within_limits(q), key
    home = np.linalg.svd(robot.jacobian(robot.configuration("home")), compute_uv=False)[-1]
    assert home > 0.1
