"""Single full-speed runs behind the report's claims on the IRb2000 (each a few thousand samples)."""

from __future__ import annotations

import pytest

import dlsik
from dlsik.experiments.methods import Parameters
from dlsik.experiments.metrics import run_metrics
from dlsik.experiments.runner import run_method
from dlsik.experiments.scenarios import build_scenario

P = Parameters()


@pytest.fixture(scope="module")
def robot() -> dlsik.Robot:
    return dlsik.load_robot("irb2000")


def _m(robot: dlsik.Robot, scenario: str, method: str) -> dict:
    rec = run_method(build_scenario(scenario, robot), method, P)
    return run_metrics(rec, P.eps_band, P.settle_time)


def test_saturated_pseudoinverse_respects_the_limits_and_loses_the_path(robot: dlsik.Robot) -> None:
    free, limited = _m(robot, "shoulder", "pinv"), _m(robot, "shoulder", "pinv-limited")
    assert free["peak_joint_speed_ratio"] > 3.0
    assert limited["peak_joint_speed_ratio"] <= 1.0 + 1e-12
    assert limited["peak_position_error"] > 0.05  # tens of mm once the speeds saturate


def test_weighted_dls_with_the_scaled_band_keeps_the_position(robot: dlsik.Robot) -> None:
    band, weighted = _m(robot, "wrist", "dls-band-online"), _m(robot, "wrist", "weighted")
    assert weighted["peak_position_error"] < 0.1 * band["peak_position_error"]
    assert weighted["peak_orientation_error"] >= band["peak_orientation_error"]
    assert weighted["damped_fraction"] < 0.5 * band["damped_fraction"] + 0.05  # not damped on every sample
    assert weighted["rms_position_error_outside_band"] < 1e-6


def test_filtering_on_one_value_exceeds_the_limits_where_two_values_do_not(robot: dlsik.Robot) -> None:
    one, two = _m(robot, "wrist-shoulder", "filtered-1"), _m(robot, "wrist-shoulder", "filtered")
    assert one["peak_joint_speed_ratio"] > 1.0 > two["peak_joint_speed_ratio"]


def test_feedback_converges_on_the_singular_goal_but_not_along_the_lost_direction(robot: dlsik.Robot) -> None:
    end, stay = _m(robot, "wrist-end", "dls-band-online"), _m(robot, "wrist-stay", "dls-band-online")
    assert end["final_position_error"] < 1e-5 and end["final_orientation_error"] < 1e-4
    assert stay["final_position_error"] > 1e-4 or stay["final_orientation_error"] > 1e-3
