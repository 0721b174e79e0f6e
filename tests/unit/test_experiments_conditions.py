"""Metrics over empty sets, unstable sweep points and the C4 decay measured on a scenario run."""

from __future__ import annotations

import json
import math
from dataclasses import replace

import pytest

import dlsik
from dlsik.experiments.methods import Parameters
from dlsik.experiments.metrics import SET_KEYS, run_details, run_metrics
from dlsik.experiments.runner import run_method
from dlsik.experiments.scenarios import build_scenario
from dlsik.experiments.sweeps import run_sweeps, unstable
from dlsik.report.document import json_ready

P = Parameters()


@pytest.fixture(scope="module")
def robot() -> dlsik.Robot:
    return dlsik.load_robot("irb2000")


@pytest.fixture(scope="module")
def short(robot: dlsik.Robot):
    return build_scenario("wrist", robot, duration=0.2, hold=0.05)


def test_metrics_over_an_empty_set_are_undefined_not_zero(short) -> None:
    rec = run_method(short, "dls-band-online", P)
    met = run_metrics(rec, 1e3, P.settle_time)  # every sample inside the band: nothing outside it
    for key in (
        "rms_position_error_outside_band",
        "peak_position_error_outside_band",
        "open_drift_outside_band",
    ):
        assert math.isnan(met[key]), key
    assert json.loads(json.dumps(json_ready(met), allow_nan=False))["rms_position_error_outside_band"] is None
    det = run_details(rec, 1e-12, P.settle_time)  # never inside
    assert math.isnan(det["peak_position_error_inside_band"]) and math.isnan(
        det["rms_position_error_inside_band"]
    )
    assert all(math.isfinite(v) for k, v in met.items() if k not in SET_KEYS and v is not None)


def test_the_stability_limit_of_the_discrete_loop() -> None:
    assert unstable(replace(P, k_p=200.0, k_o=200.0, dt=0.016)).startswith("T k_p = 3.2 >= 2")
    assert unstable(replace(P, k_p=200.0, k_o=200.0, dt=0.008)) is None
    assert "T k_o = 2.4" in unstable(replace(P, k_p=1.0, k_o=300.0, dt=0.008, orientation_error="angle-axis"))


def test_unstable_sweep_points_are_skipped_and_listed_not_raised(short) -> None:
    p = replace(P, k_p=200.0, k_o=200.0)
    sw = run_sweeps({"wrist": short}, p)["scenarios"]["wrist"]
    skipped = [s for s in sw["skipped"] if s["sweep"] == "dt_fixed_gain"]
    assert [s["dt"] for s in skipped] == [0.016] and "unstable" in skipped[0]["reason"]
    assert 0.016 not in [x["dt"] for x in sw["dt_fixed_gain"]] and len(sw["dt_fixed_gain"]) == 5


def test_c4_decay_after_the_band_matches_the_prediction_on_the_wrist(robot: dlsik.Robot) -> None:
    sc = build_scenario("wrist", robot)
    met = run_metrics(run_method(sc, "dls-band-online", P), P.eps_band, P.settle_time)
    assert met["exit_time"] > 2.0
    assert met["exit_rate_position_predicted"] == pytest.approx(-math.log(1 - 0.1) / 1e-3)
    assert met["exit_rate_orientation_predicted"] == pytest.approx(-math.log(1 - 0.05) / 1e-3)
    for key in ("position", "orientation"):
        assert abs(met[f"exit_rate_{key}"] / met[f"exit_rate_{key}_predicted"] - 1.0) < 0.1, key
    slow = run_metrics(
        run_method(sc, "dls-band-online", replace(P, k_p=20.0, k_o=20.0)), P.eps_band, P.settle_time
    )
    assert slow["exit_rate_position"] < 0.5 * met["exit_rate_position"]  # the measurement follows the gain


def test_open_loop_runs_have_no_decay_to_measure(short) -> None:
    met = run_metrics(run_method(short, "dls-band-online-open", P), P.eps_band, P.settle_time)
    assert math.isnan(met["exit_rate_position"]) and math.isnan(met["exit_time"])


def test_reproduce_at_k_200_skips_the_unstable_sample_times_instead_of_raising(
    robot: dlsik.Robot, monkeypatch: pytest.MonkeyPatch
) -> None:
    from dlsik.experiments import scenarios as S
    from dlsik.experiments.reproduction import reproduce

    # the full grid (T up to 16 ms) on a shortened wrist path: the same code path, a tenth of the samples
    monkeypatch.setitem(S._DEFAULTS, "wrist", {**S._DEFAULTS["wrist"], "duration": 0.4, "hold": 0.1})
    res = reproduce(robot, params=Parameters(k_p=200, k_o=200), names=("wrist",), hardware=True)
    skipped = res.sweeps["scenarios"]["wrist"]["skipped"]
    fixed_gain = [s for s in skipped if s["sweep"] == "dt_fixed_gain"]
    assert [s["dt"] for s in fixed_gain] == [0.016] and "unstable" in fixed_gain[0]["reason"]
    assert set(res.extra["hardware"]["scenarios"]["wrist"]) == {c["label"] for c in res.extra["hardware"]["cases"]}
