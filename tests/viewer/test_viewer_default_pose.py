"""The pose the viewer shows by default is clear of a singularity: the first named configuration
that is (sigma_min well above zero), else the middle of the ranges nudged; a recording shows its
first sample. (No browser: the page data.)"""

from __future__ import annotations

import math

import numpy as np

import dlsik
from dlsik.view._content import CLEAR_OF_SINGULAR, default_pose, single_run

# the UR5's DH table, as a user would type it: no named configurations, and at the middle of its
# [-2 pi, 2 pi] ranges (q = 0) the arm is stretched with the wrist aligned: sigma_min 1.7e-18
UR5_DH = [[0, math.pi / 2, 0.089159, 0], [-0.425, 0, 0, 0], [-0.39225, 0, 0, 0],
          [0, math.pi / 2, 0.10915, 0], [0, -math.pi / 2, 0.09465, 0], [0, 0, 0.0823, 0]]


def _sigmas(robot: dlsik.Robot, q: np.ndarray) -> np.ndarray:
    return np.linalg.svd(robot.jacobian(q), compute_uv=False)


def _shown(robot: dlsik.Robot) -> dict:
    return single_run(robot, recording=None, ik=None, targets=None, q=None, eps_band=None)[0]["scene"]


def test_an_arm_whose_middle_is_singular_is_shown_clear_of_it() -> None:
    arm = dlsik.Robot.from_dh(UR5_DH, lower=[-2 * math.pi] * 6, upper=[2 * math.pi] * 6, name="ur5_dh")
    assert _sigmas(arm, arm.mid_configuration())[-1] < 1e-15  # the premise
    scene = _shown(arm)
    s = _sigmas(arm, default_pose(arm))
    assert s[-1] >= CLEAR_OF_SINGULAR * s[0]
    assert scene["signals"]["sigma_min"][0] > 1e-3  # what the page shows: well clear of zero


def test_the_first_named_configuration_that_is_not_singular_is_shown() -> None:
    ur5 = dlsik.load_robot("ur5")
    named = {"zero": ur5.configuration("zero"), "wrist_singular": ur5.configuration("wrist_singular"),
             "ready": ur5.configuration("home"), "upright": ur5.configuration("upright")}  # no "home"
    arm = dlsik.Robot(ur5.joints, base=ur5.base, tool=ur5.tool, name="ur5_named", configurations=named)
    assert _sigmas(arm, named["zero"])[-1] < 1e-15 and _sigmas(arm, arm.mid_configuration())[-1] < 1e-15
    np.testing.assert_array_equal(default_pose(arm), ur5.configuration("home"))
    assert _shown(arm)["signals"]["sigma_min"][0] > 0.1


def test_the_built_in_arms_show_home() -> None:
    for name in dlsik.list_robots():
        robot = dlsik.load_robot(name)
        np.testing.assert_array_equal(default_pose(robot), robot.configuration("home"))


def test_a_recording_is_shown_from_its_first_sample(wrist_run: dlsik.Recording, irb2000: dlsik.Robot) -> None:
    scene = single_run(irb2000, recording=wrist_run, ik=None, targets=None, q=None, eps_band=None)[0]["scene"]
    tip = np.array(scene["frames"][0][-1]).reshape(4, 4).T  # column-major
    np.testing.assert_allclose(tip, irb2000.fk(wrist_run.q[0]), atol=1e-5)
