"""Hardware effects (--hardware): each effect changes the run as it should; the verdicts read them."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

import dlsik
from dlsik.experiments.hardware import (
    HardwareCase,
    _simulate,
    hardware_cases,
    run_hardware,
)
from dlsik.experiments.methods import Parameters
from dlsik.report.hardware import hardware_verdicts
from dlsik.experiments.scenarios import build_scenario

P = Parameters()


@pytest.fixture(scope="module")
def sc():
    return build_scenario("wrist", dlsik.load_robot("irb2000"), duration=0.6, hold=0.3)


def test_the_hardware_set_covers_every_effect_and_the_sample_times() -> None:
    cases = hardware_cases(P)
    assert [c.label for c in cases[:5]] == ["ideal", "delay", "quantisation", "noise", "saturation"]
    assert sorted({c.dt for c in cases}) == [4e-3, 8e-3, 16e-3]
    every = cases[-1]
    assert every.delay_samples == 1 and every.encoder_resolution == pytest.approx(2 * math.pi / 2**17)
    assert hardware_cases(replace(P, q_noise=1e-3))[3].q_noise == 1e-3  # the Parameters field is used


def test_quantisation_and_noise_leave_a_floor_the_ideal_run_does_not(sc) -> None:
    ideal = _simulate(sc, P, HardwareCase("ideal", 4e-3), 0)
    quant = _simulate(sc, P, HardwareCase("q", 4e-3, encoder_resolution=1e-4), 0)
    noisy = _simulate(sc, P, HardwareCase("n", 4e-3, q_noise=1e-4), 0)
    assert ideal["final_position_error"] < 1e-9
    assert quant["final_position_error"] > 1e-6 and noisy["final_position_error"] > 1e-6


def test_saturation_bounds_the_applied_speed_and_acceleration(sc) -> None:
    fast = replace(P, k_p=250.0, k_o=250.0)
    free = _simulate(sc, fast, HardwareCase("ideal", 4e-3), 0)
    sat = _simulate(sc, fast, HardwareCase("s", 4e-3, acceleration_limit=2.0), 0)
    assert sat["peak_joint_speed_ratio"] <= 1.0 + 1e-12
    assert sat["peak_joint_acceleration"] <= 2.0 + 1e-9 < free["peak_joint_acceleration"]


def test_the_gain_rule_keeps_the_delayed_loop_stable_at_16_ms_and_an_infeasible_command_fails(sc) -> None:
    # K = 100 at T = 16 ms with one sample of delay: e_{k+1} = e_k - 1.6 e_{k-1} grows; the rule uses 0.25 / T
    run = _simulate(sc, P, HardwareCase("all", 16e-3, delay_samples=1), 0)
    assert run["gain"] == pytest.approx(0.25 / 16e-3) and run["final_position_error"] < 1e-4
    hw = {
        "cases": [{"label": "x"}],
        "scenarios": {"wrist": {"x": {**run, "commanded_peak_speed_ratio": 1.5}}},
    }
    assert hardware_verdicts(hw, P.eps_band)[0]["feasible"] == "not supported"


def test_run_hardware_gives_one_row_per_case(sc) -> None:
    p = replace(P, hardware_seed=3)
    hw = run_hardware({"wrist": sc}, p)
    rows = hardware_verdicts(hw, P.eps_band)
    assert [r["case"] for r in rows] == [c.label for c in hardware_cases(p)]
    assert all(r["estimator"] == "supported" for r in rows)
    assert np.isfinite([v["peak_position_error"] for v in hw["scenarios"]["wrist"].values()]).all()
