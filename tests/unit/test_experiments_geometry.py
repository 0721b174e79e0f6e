"""Scenarios built from the arm's geometry: singular crossings on the IRb2000, IRB 140, PUMA 560."""

from __future__ import annotations

import math

import numpy as np
import pytest

import dlsik
from dlsik import ModelError
from dlsik.experiments import geometry as G
from dlsik.experiments.analysis import convergence_rates, theory_rates, worst_gain
from dlsik.experiments.methods import Parameters
from dlsik.experiments.scenarios import available_scenarios, build_scenario


def _arm(name: str) -> dlsik.Robot:
    robot = dlsik.load_robot(name)
    return robot if np.all(np.isfinite(robot.velocity_limits)) else G.with_speed_limits(robot, 3.0)


def _s(robot: dlsik.Robot, q: np.ndarray) -> np.ndarray:
    return np.linalg.svd(robot.jacobian(q), compute_uv=False)


@pytest.mark.parametrize("name", ["irb2000", "irb140", "puma560"])
def test_wrist_crossing_is_singular_and_the_start_pose_is_exact(name: str) -> None:
    robot = _arm(name)
    sc = build_scenario("wrist", robot)
    s = _s(robot, sc.q_crossing)
    assert s[-1] < 1e-10 * s[0] and s[-2] > 0.05 * s[0]  # exactly one value lost
    np.testing.assert_allclose(robot.fk(sc.q0), sc.trajectory.pose(0.0), atol=1e-12)
    assert robot.within_limits(sc.q0)


def test_irb140_has_every_scenario_and_its_elbow_is_the_documented_one() -> None:
    built, missing = available_scenarios(_arm("irb140"), ("wrist", "shoulder", "elbow"))
    assert set(built) == {"wrist", "shoulder", "elbow"} and not missing
    assert built["elbow"].q_crossing[2] == pytest.approx(-math.pi / 2, abs=1e-9)  # d4 cos q3 = 0
    assert abs(G.shoulder_measure(built["shoulder"].robot, built["shoulder"].q_crossing)) < 1e-12


def test_offset_shoulder_of_the_puma_is_found_and_missing_scenarios_say_why() -> None:
    puma = _arm("puma560")
    built, _ = available_scenarios(puma, ("shoulder",))
    q_c = built["shoulder"].q_crossing  # the PUMA's shoulder offset: on the plane of axis 1, not on it
    assert abs(G.shoulder_measure(puma, q_c)) < 1e-12 and _s(puma, q_c)[-1] < 1e-10
    _, missing = available_scenarios(dlsik.load_robot("irb2000"), ("elbow",))
    assert "lies outside q3's range [-60, 60] deg" in missing["elbow"]
    with pytest.raises(ModelError, match=r"has no speed limit for joints .*: give them with --qd-max"):
        build_scenario("wrist", dlsik.load_robot("puma560"))
    with pytest.raises(ModelError, match=r"need a 6-joint arm, got 'panda' with 7 joints"):
        build_scenario("wrist", dlsik.load_robot("panda"))


def test_speed_limits_are_replaced_and_checked() -> None:
    robot = G.with_speed_limits(dlsik.load_robot("puma560"), 2.5)
    assert np.all(robot.velocity_limits == 2.5)
    with pytest.raises(dlsik.DlsikError, match=r"qd_max: expected positive finite joint speed limits"):
        G.with_speed_limits(robot, -1.0)


def test_measured_convergence_rates_match_the_discrete_theory() -> None:
    p = Parameters()
    rates = convergence_rates(dlsik.load_robot("irb2000"), np.array([0.2, 0.3, 0.1, 0.4, 0.8, 0.1]), p)
    theory = theory_rates(p.k_p, p.k_o, p.dt)
    assert rates["damped"] == 0.0  # outside the band
    assert rates["position"] == pytest.approx(theory["position"], rel=1e-3)  # -ln(1 - T k_p) / T = 105.4
    assert rates["orientation"] == pytest.approx(theory["orientation"], rel=1e-3)  # about k_o / 2 = 51.3
    both = convergence_rates(
        dlsik.load_robot("irb2000"), np.array([0.2, 0.3, 0.1, 0.4, 0.8, 0.1]), Parameters(k_o=2 * p.k_o)
    )
    assert both["orientation"] == pytest.approx(theory_rates(p.k_p, 2 * p.k_o, p.dt)["orientation"], rel=1e-3)
    assert both["orientation"] == pytest.approx(both["position"], rel=0.05)  # k_o = 2 k_p: the same rate


def test_worst_gain_of_the_band_law() -> None:
    assert worst_gain(0.04, 0.04) == pytest.approx(25.0)
    assert worst_gain(0.04, 0.02) == pytest.approx(28.8675, rel=1e-5)


def test_the_ur5_rate_is_the_theory_at_the_rate_pose_and_the_damped_law_inside_the_band() -> None:
    from dlsik.experiments.reproduction import _rate_pose, arm_parameters, plan

    robot = dlsik.load_robot("ur5")
    p = arm_parameters(robot)
    built, _, _ = plan(robot, quick=True, params=p, names=("wrist", "shoulder"), sweeps=False)
    theory = theory_rates(p.k_p, p.k_o, p.dt)
    rates = convergence_rates(robot, _rate_pose(robot, built, p.eps_band), p)
    assert rates["damped"] == 0.0
    assert rates["position"] == pytest.approx(theory["position"], rel=1e-3)  # was 22 and 51 1/s on UR arms
    assert rates["orientation"] == pytest.approx(theory["orientation"], rel=1e-3)
    # the explanation of the old figure: a hold inside the band measures the damped law, slower
    inside = convergence_rates(robot, built["wrist"].q_crossing + 0.005, p)
    assert inside["damped"] > 0.0 and inside["position"] < 0.8 * theory["position"]
