"""The 7-joint (Panda) scenario: the singularity found, the plain step driven to it, the
avoidance task keeping clear, the verdicts, and `dlsik reproduce --robot panda --quick`."""

from __future__ import annotations

import copy
import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from report_checks import overstatements, report_problems

import dlsik
from dlsik.cli import main
from dlsik.errors import ModelError
from dlsik.experiments.methods import Parameters
from dlsik.experiments.redundant import (
    REDUNDANT_RUNS,
    SINGULAR_TOL,
    build_redundant_scenario,
    find_singular,
    run_redundant,
)
from dlsik.experiments.reproduction import QUICK_TIME_SCALE
from dlsik.report.redundant import redundant_json

EPS = Parameters().eps_band


@pytest.fixture(scope="module")
def panda() -> dlsik.Robot:
    return dlsik.load_robot("panda")


@pytest.fixture(scope="module")
def result(panda: dlsik.Robot):
    return run_redundant(panda, time_scale=QUICK_TIME_SCALE)


def test_the_singular_configuration_is_rank_five_within_the_limits(panda: dlsik.Robot) -> None:
    q_c = find_singular(panda)
    s = np.linalg.svd(panda.jacobian(q_c), compute_uv=False)
    assert s[-1] < SINGULAR_TOL and s[-2] > 0.1
    assert panda.within_limits(q_c)
    z = panda.jacobian(q_c)[3:].T
    assert abs(z[0] @ z[2]) == pytest.approx(1.0, abs=1e-9)  # axes 1 and 3 lined up


def test_a_six_joint_arm_has_no_redundant_scenario() -> None:
    with pytest.raises(ModelError, match=r"needs a 7-joint arm, got 'irb2000' with 6"):
        build_redundant_scenario(dlsik.load_robot("irb2000"))


def test_the_plain_step_approaches_the_singularity(result) -> None:
    for name in ("dls-band-online", "dls-band-online-limited"):
        m, rec = result.metrics[name], result.recordings[name]
        assert m["start_sigma"] > 1.5 * EPS
        assert m["min_sigma"] < 0.3 * EPS and m["min_sigma"] < 0.2 * m["start_sigma"]
        assert m["min_sigma"] == pytest.approx(float(rec.sigma_min.min()))
        assert m["damped_fraction"] > 0.1  # the band is entered, so the step loses accuracy there
        assert m["peak_position_error"] > 1e-4


def test_the_avoidance_task_keeps_sigma_min_high_and_tracks_within_a_tenth_of_a_mm(result) -> None:
    plain = result.metrics["dls-band-online-limited"]
    for name in ("dls-band-online+avoid-limited", "dls-band-online+avoid+posture-limited"):
        m = result.metrics[name]
        assert m["min_sigma"] > EPS and m["min_sigma"] > 3 * plain["min_sigma"]
        assert m["damped_fraction"] == 0.0
        assert m["peak_position_error"] < 1e-4
        assert m["peak_joint_speed_ratio"] <= 1.0 + 1e-9 and m["within_position_limits"]


def _doc(result, metrics=None):
    res = result if metrics is None else dataclasses.replace(result, metrics=metrics)
    return redundant_json(res, Parameters(), {"name": "panda", "dof": 7}, {}, {}, {})


def test_verdicts_on_the_run_and_on_constructed_metrics(result) -> None:
    doc = _doc(result)
    assert doc["extension"]["E1"]["verdict"] == "supported"
    assert doc["claims"]["C3"]["verdict"] == "not evaluated"
    worse = copy.deepcopy(result.metrics)
    worse["dls-band-online+avoid-limited"]["min_sigma"] = 0.5 * EPS
    assert _doc(result, worse)["extension"]["E1"]["verdict"] == "partly"
    worse["dls-band-online+avoid-limited"]["peak_position_error"] = 1e-2
    worse["dls-band-online+avoid-limited"]["peak_joint_speed_ratio"] = 2.0
    assert _doc(result, worse)["extension"]["E1"]["verdict"] == "not supported"
    assert doc["claims"]["C1"]["verdict"] == "supported"
    worse["dls-band-online"]["peak_joint_speed_ratio"] = 1.5
    assert _doc(result, worse)["claims"]["C1"]["verdict"] == "partly"
    worse["pinv"]["peak_joint_speed_ratio"] = 0.5
    worse["dls-band-online"]["rms_position_error_outside_band"] = 1.0
    assert _doc(result, worse)["claims"]["C1"]["verdict"] == "not supported"
    worse["dls-band-online-open"]["final_position_error"] = worse["dls-band-online"]["final_position_error"]
    assert _doc(result, worse)["claims"]["C4"]["verdict"] == "partly"


def test_reproduce_panda_quick_writes_every_output(tmp_path: Path) -> None:
    out = tmp_path / "panda"
    run = CliRunner().invoke(
        main, ["reproduce", "--quick", "--no-progress", "--robot", "panda", "--out", str(out)]
    )
    assert run.exit_code == 0, run.output + repr(run.exception)
    assert f"1 figure and {len(REDUNDANT_RUNS)} recordings in" in run.output and report_problems(run.output) == []
    doc = json.loads((out / "metrics.json").read_text())
    assert doc["robot"]["name"] == "panda" and set(doc["claims"]) == {"C1", "C2", "C3", "C4"}
    methods = doc["scenarios"]["redundant"]["methods"]
    assert set(methods) == {r.name for r in REDUNDANT_RUNS}
    report = (out / "report.md").read_text()
    assert "## The 7-joint scenario" in report and "Extension E1 (beyond the paper)" in report
    assert report_problems(report) == [] and "A reconstruction" in report
    assert overstatements(report) == [] and report.startswith("# Reconstruction on a redundant arm")
    flags = [line for line in report.splitlines() if line.startswith("- Departure from the paper:")]
    assert any("quaternion error" in x and "angle-axis" in x for x in flags), flags  # the form it runs
    assert any("inverse iteration" in x for x in flags), flags  # the estimator
    plain, avoid = methods["dls-band-online"], methods["dls-band-online+avoid-limited"]
    assert f"| dls-band-online | {plain['min_sigma']:.4f} | {plain['damped_fraction']:.3f} |" in report
    assert f"{1e3 * avoid['peak_position_error']:.4f} mm" in report
    assert f"{math.degrees(doc['scenarios']['redundant']['singularity']['axes_1_3_angle']):.2e}" in report
    assert (out / "redundant.png").stat().st_size > 0
    assert len(list((out / "recordings").glob("redundant__*.npz"))) == len(REDUNDANT_RUNS)
    assert (out / "details.json").is_file()


def test_a_6r_scenario_on_the_panda_is_refused(tmp_path: Path) -> None:
    args = ["reproduce", "--robot", "panda", "--scenario", "wrist", "--out", str(tmp_path / "r")]
    run = CliRunner().invoke(main, args)
    assert run.exit_code == 2 and "--scenario: 'panda' has 7 joints and runs its own scenario" in run.output
    assert not (tmp_path / "r").exists()
