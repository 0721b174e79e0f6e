"""`dlsik reproduce --quick`: the files, the schema, and the paper's claims on the numbers."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
from click.testing import CliRunner

from dlsik.cli import main
from dlsik.experiments.methods import METHOD_NAMES
from dlsik.experiments.metrics import METRIC_KEYS

SCENARIOS = ("wrist", "shoulder", "wrist-shoulder")


@pytest.fixture(scope="module")
def out(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("reproduce") / "results"
    result = CliRunner().invoke(main, ["reproduce", "--out", str(folder), "--quick", "--no-progress"])
    assert result.exit_code == 0, result.output + repr(result.exception)
    assert "wrote" in result.output
    return folder


@pytest.fixture(scope="module")
def metrics(out: Path) -> dict:
    return json.loads((out / "metrics.json").read_text())


def _m(metrics: dict, scenario: str, method: str) -> dict:
    return metrics["scenarios"][scenario]["methods"][method]


def test_metrics_json_follows_the_schema(metrics: dict) -> None:
    assert set(metrics) == {"scenarios", "parameters", "versions"}
    assert tuple(metrics["scenarios"]) == SCENARIOS
    for entry in metrics["scenarios"].values():
        assert set(entry) == {"methods"}
        assert tuple(entry["methods"]) == METHOD_NAMES
        for name, m in entry["methods"].items():
            assert tuple(m) == METRIC_KEYS
            for key, value in m.items():
                if key == "max_estimator_error" and value is None:
                    assert name in ("pinv-open", "pinv", "dls-constant-small", "dls-constant-large",
                                    "dls-band-exact", "velocity-bound")
                else:
                    assert isinstance(value, float) and value >= 0.0, (name, key, value)
    p = metrics["parameters"]
    assert p["quick"] is True and p["dt"] == 1e-3 and p["eps_band"] == 0.04
    assert {"python", "numpy", "numba", "dlsik"} <= set(metrics["versions"])


def test_report_and_figures_are_written(out: Path) -> None:
    text = (out / "report.md").read_text()
    for heading in ("## Scenarios", "## Methods", "## Parameters and why", "## The paper's four claims"):
        assert heading in text
    for claim in ("C1", "C2", "C3", "C4"):
        assert re.search(rf"### {claim}: (supported|contradicted|partly supported|not supported)", text)
    for name in SCENARIOS:
        assert f"## Scenario `{name}`" in text
    figures = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", text)
    assert len(figures) >= 3 + 3  # quick: one overview per scenario and the sweeps
    for f in figures:
        assert (out / f).stat().st_size > 10_000, f
    details = json.loads((out / "details.json").read_text())
    for name in SCENARIOS:
        runs = details[name]["methods"]
        assert runs["dls-band-exact"]["estimator_reseeds"] is None
        assert isinstance(runs["dls-band-online"]["estimator_reseeds"], int)
    assert "re-seeds forced by the estimators' self-check" in text


@pytest.mark.parametrize("scenario", SCENARIOS)
def test_pinv_explodes_where_band_damping_stays_within_the_limits(metrics: dict, scenario: str) -> None:
    pinv = _m(metrics, scenario, "pinv")["peak_joint_speed_ratio"]
    band = _m(metrics, scenario, "dls-band-online")["peak_joint_speed_ratio"]
    assert pinv > 3.0 * band and pinv > 1.0
    assert band <= 1.0


@pytest.mark.parametrize("scenario", SCENARIOS)
def test_constant_damping_is_either_unsafe_or_inaccurate(metrics: dict, scenario: str) -> None:
    band = _m(metrics, scenario, "dls-band-online")
    small = _m(metrics, scenario, "dls-constant-small")
    large = _m(metrics, scenario, "dls-constant-large")
    assert small["peak_joint_speed_ratio"] > 1.0 >= band["peak_joint_speed_ratio"]
    assert band["rms_position_error_outside_band"] < 1e-6
    assert large["rms_position_error_outside_band"] > 1e-5
    assert large["peak_joint_speed_ratio"] < 1.0


@pytest.mark.parametrize("scenario", SCENARIOS)
def test_feedback_recovers_the_error_and_the_open_loop_does_not(metrics: dict, scenario: str) -> None:
    for closed, opened in (("dls-band-online", "dls-band-online-open"), ("pinv", "pinv-open")):
        c, o = _m(metrics, scenario, closed), _m(metrics, scenario, opened)
        assert c["final_position_error"] < 1e-5 and c["final_orientation_error"] < 1e-4
        assert o["final_position_error"] >= 1e-5 or o["final_orientation_error"] >= 1e-4


@pytest.mark.parametrize(("scenario", "deweighted"),
                         [("wrist", "orientation"), ("shoulder", "position"), ("wrist-shoulder", "orientation")])
def test_weighting_moves_the_error_into_the_deweighted_coordinates(metrics: dict, scenario: str,
                                                                   deweighted: str) -> None:
    band = _m(metrics, scenario, "dls-band-online")
    w = _m(metrics, scenario, "weighted")
    kept, moved = (("peak_position_error", "peak_orientation_error") if deweighted == "orientation"
                   else ("peak_orientation_error", "peak_position_error"))
    assert w[kept] < 0.3 * band[kept]
    assert w[moved] >= band[moved]


@pytest.mark.parametrize("scenario", SCENARIOS)
def test_online_estimate_is_accurate(metrics: dict, scenario: str) -> None:
    two = _m(metrics, scenario, "dls-band-online")
    exact = _m(metrics, scenario, "dls-band-exact")
    assert two["max_estimator_error"] < 1e-3  # eps = 0.04
    assert two["peak_joint_speed_ratio"] == pytest.approx(exact["peak_joint_speed_ratio"], rel=0.05)
    assert two["peak_position_error"] == pytest.approx(exact["peak_position_error"], rel=0.05)


def test_one_value_estimate_is_worse_where_two_values_are_small(metrics: dict) -> None:
    one = _m(metrics, "wrist-shoulder", "dls-band-online-1")["max_estimator_error"]
    two = _m(metrics, "wrist-shoulder", "dls-band-online")["max_estimator_error"]
    assert one > 1e3 * two and one > 2e-3  # a clear error where s5 and s6 cross (eps = 0.04)


def test_cli_rejects_bad_arguments(tmp_path: Path) -> None:
    runner = CliRunner()
    missing = runner.invoke(main, ["reproduce"])
    assert missing.exit_code == 2 and "Missing option '--out'" in missing.output
    afile = tmp_path / "a.txt"
    afile.write_text("x")
    clash = runner.invoke(main, ["reproduce", "--out", str(afile)])
    assert clash.exit_code == 2
    assert "exists and is not a folder; give a folder for the results" in clash.output
    bad = runner.invoke(main, ["reproduce", "--out", str(tmp_path / "r"), "--scenario", "elbow"])
    assert bad.exit_code == 2
    assert "Invalid value for '--scenario': 'elbow' is not one of 'wrist', 'shoulder', 'wrist-shoulder'" in bad.output
    unknown = runner.invoke(main, ["reproduce", "--out", str(tmp_path / "r"), "--fast"])
    assert unknown.exit_code == 2 and re.search(r"No such option:? '?--fast", unknown.output)
