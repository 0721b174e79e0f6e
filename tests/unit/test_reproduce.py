"""`dlsik reproduce --quick`: the files, the schema, the numbers in the text, and other arms."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import pytest
from click.testing import CliRunner
from quick_reproduction import quick_reproduction
from report_checks import overstatements, report_problems

import dlsik
from dlsik.cli import main
from dlsik.experiments.metrics import METRIC_KEYS
from dlsik.experiments.reproduction import QUICK_METHODS

SCENARIOS = ("wrist", "shoulder", "wrist-shoulder", "wrist-end", "wrist-stay")
VERDICTS = {"supported", "partly", "not supported"}
CONDITION_VERDICTS = VERDICTS | {"not evaluable", "not judged in the quick run"}


def _run(*args: str) -> object:
    return CliRunner().invoke(main, ["reproduce", "--quick", "--no-progress", *args])


@pytest.fixture(scope="module")
def out(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The session's quick run (shared with tests/unit/test_reproduce_full.py)."""
    return quick_reproduction(tmp_path_factory)


@pytest.fixture(scope="module")
def metrics(out: Path) -> dict:
    return json.loads((out / "metrics.json").read_text())


def test_metrics_json_follows_the_schema(metrics: dict) -> None:
    assert {"robot", "premise", "claims", "scenarios", "parameters", "versions", "rates", "seconds"} <= set(
        metrics
    )
    assert metrics["robot"]["name"] == "irb2000" and len(metrics["robot"]["dh"]) == 6
    assert set(metrics["claims"]) == {"C1", "C2", "C3", "C4"} and set(metrics["premise"]) == {"P0"}
    for claim in [*metrics["claims"].values(), metrics["premise"]["P0"]]:
        assert claim["verdict"] in VERDICTS and set(claim["evidence"]) == {
            "wrist",
            "shoulder",
            "wrist-shoulder",
        }
    assert tuple(metrics["scenarios"]) == SCENARIOS
    assert "elbow" in metrics["missing_scenarios"]  # outside the IRb2000's q3 range
    for name, entry in metrics["scenarios"].items():
        assert tuple(entry["methods"]) == QUICK_METHODS  # the quick run: every run a verdict reads
        for m in entry["methods"].values():
            assert set(METRIC_KEYS) <= set(m)
            assert all(v is None or math.isfinite(v) for v in m.values())
        if entry["kind"] == "crossing":
            sweep = entry["constant_sweep"]
            assert (
                len(sweep) >= 9
                and sweep[0]["lam"] == pytest.approx(1e-3)
                and sweep[-1]["lam"] == pytest.approx(0.3)
            )
            assert set(sweep[0]) == {"lam", "peak_joint_speed_ratio", "rms_position_error_outside_band"}


def test_claims_carry_their_conditions(metrics: dict) -> None:
    c1 = metrics["claims"]["C1"]
    rows = c1["conditions"]
    assert len(rows) == 3 + 18 and [r["loop"] for r in rows[:3]] == ["open"] * 3  # led by open loop
    closed = [r for r in rows if r["loop"] == "closed"]
    assert {(r["threshold"], r["gain"], r["orientation_error"]) for r in closed} == {
        (t, k, o)
        for t in (1e-6, 1e-5, 1e-4)
        for k in (50.0, 100.0, 200.0)
        for o in ("quaternion", "angle-axis")
    }
    for r in closed:  # the quick run does not rerun other gains and error forms
        judged = r["gain"] == 100.0 and r["orientation_error"] == "quaternion"
        assert (r["verdict"] == "not judged in the quick run") != judged, r
    ref = next(
        r
        for r in closed
        if (r["threshold"], r["gain"], r["orientation_error"]) == (1e-6, 100.0, "quaternion")
    )
    assert c1["headline"].startswith(
        f"open loop: {rows[0]['verdict']} at threshold 1e-06 m; {ref['verdict']} at the "
        "reference (closed loop, threshold 1e-06 m"
    )
    for claim in metrics["claims"].values():
        assert all(r["verdict"] in CONDITION_VERDICTS for r in claim["conditions"])
    assert sorted(r["band_scale"] for r in metrics["claims"]["C3"]["conditions"]) == pytest.approx(
        [0.1, 0.1**0.5, 1.0]
    )


def test_quick_keeps_the_paths_of_the_full_run(metrics: dict) -> None:
    from dlsik.experiments.scenarios import _DEFAULTS

    for name, par in metrics["parameters"]["scenarios"].items():
        assert par["duration"] == _DEFAULTS[name]["duration"] and par["hold"] == _DEFAULTS[name]["hold"], name
    assert metrics["parameters"]["k_p"] == 100.0 and metrics["parameters"]["dt"] == 1e-3


def test_report_has_no_python_reprs_and_no_duplicated_rows(out: Path) -> None:
    text = (out / "report.md").read_text()
    assert report_problems(text) == []
    assert "| velocity-bound | least damping with \\|W_q dq\\| <= qd_max" in text  # a norm inside a cell
    page_one = text.split("## Verdicts under their conditions")[0]
    for must in (
        "reconstruction",
        "## What was run",
        "## Verdicts",
        "## Recommendation",
        "constant_damping.png",
        "weighted_split.png",
        "decay.png",
        "Departures from the paper",
        "angle-axis",
    ):
        assert must in page_one, must


def _section(text: str, heading: str) -> str:
    """The report's text from ``heading`` (a whole line) to the next heading of the same level."""
    level = heading.split(" ")[0] + " "
    rest = text.split("\n" + heading + "\n", 1)[1]
    return re.split(rf"^{level}(?!#)", rest, maxsplit=1, flags=re.MULTILINE)[0]


def _flags(section: str) -> list[str]:
    return [line for line in section.splitlines() if line.startswith("- Departure from the paper:")]


def test_each_section_flags_the_departures_that_concern_it(out: Path, metrics: dict) -> None:
    """Reconstruction wording: every claim's section, the C1 conditions table, the rates and the
    orientation error parameter flag their departures in place; nothing says "reruns"."""
    text = (out / "report.md").read_text()
    assert overstatements(text) == [], overstatements(text)
    verdict = {"P0": metrics["premise"]["P0"]["verdict"], **{k: c["verdict"] for k, c in metrics["claims"].items()}}
    sections = {key: _section(text, f"## {key}: {v}") for key, v in verdict.items()}
    for key, sec in sections.items():
        assert _flags(sec), key
    c1 = _flags(sections["C1"])
    assert any("quaternion error" in x and "angle-axis" in x and "not judged in the quick run" in x for x in c1), c1
    assert any("inverse iteration" in x for x in _flags(sections["C2"]))
    assert any("band scale" in x for x in _flags(sections["C3"]))
    assert any("k_o / 2" in x and "angle-axis" in x for x in _flags(sections["C4"]))
    assert all(any("paths" in x for x in _flags(sections[k])) for k in ("P0", "C1", "C3"))
    table = _section(text, f"### C1: {verdict['C1']}")
    assert any("angle-axis the form CLIK fed back" in x for x in _flags(table)), table
    params = _section(text, "## Parameters and why")
    assert "| orientation_error | quaternion | the quaternion error (vector part of Q_d Q^-1); a departure" in params
    assert any("quaternion error" in x for x in _flags(params))  # beside the measured rates


def test_limited_runs_keep_every_joint_within_its_limits(metrics: dict) -> None:
    for entry in metrics["scenarios"].values():
        for name, m in entry["methods"].items():
            if name.endswith("-limited"):
                assert m["peak_joint_speed_ratio"] <= 1.0 + 1e-9, name
                assert m["position_limit_samples"] == 0.0, name


def test_report_numbers_come_from_the_run(out: Path, metrics: dict) -> None:
    text = (out / "report.md").read_text()
    for key in ("P0", "C1", "C2", "C3", "C4"):
        claim = metrics["premise"][key] if key == "P0" else metrics["claims"][key]
        assert f"## {key}: {claim['verdict']}" in text
    rates = metrics["rates"]["measured"]
    assert (
        f"orientation {rates['orientation']:.4g} 1/s" in text
        and f"position {rates['position']:.4g} 1/s" in text
    )
    width = metrics["band_width"]["wrist"]["values"]
    assert f"{min(width):.3g}..{max(width):.3g} deg of q5" in text
    assert f"command {metrics['seconds']['command']:.1f} s" in text
    band = metrics["scenarios"]["shoulder"]["methods"]["dls-band-online"]
    assert f"| dls-band-online | closed | off | {band['peak_joint_speed_ratio']:.2f} |" in text


def test_figures_recordings_and_details_are_written(out: Path, metrics: dict) -> None:
    text = (out / "report.md").read_text()
    figures = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", text)
    assert {"constant_damping.png", "gain.png", "sample_time.png", "weighted_split.png", "decay.png"} <= set(
        figures
    )
    for f in figures:
        assert (out / f).stat().st_size > 10_000, f
    recordings = sorted((out / "recordings").glob("*.npz"))
    assert len(recordings) == len(SCENARIOS) * len(QUICK_METHODS)
    rec = dlsik.Recording.load(out / "recordings" / "wrist__pinv-limited.npz")
    assert rec.robot_name == "irb2000" and rec.joint_speed_ratio.max() <= 1.0 + 1e-9
    details = json.loads((out / "details.json").read_text())
    assert details["wrist"]["methods"]["dls-band-exact"]["estimator_reseeds"] is None
    assert isinstance(details["wrist"]["methods"]["dls-band-online"]["estimator_reseeds"], int)


@pytest.mark.parametrize(
    ("args", "robot"),
    [(("--robot", "irb140"), "irb140"),
     # the second arm adds --qd-max; slow (a whole reproduction): CI runs it
     pytest.param(("--robot", "puma560", "--qd-max", "3"), "puma560", marks=pytest.mark.slow)],
)
def test_other_arms_write_all_outputs(tmp_path: Path, args: tuple[str, ...], robot: str) -> None:
    result = _run("--out", str(tmp_path), "--scenario", "wrist", *args)
    assert result.exit_code == 0, result.output + repr(result.exception)
    doc = json.loads((tmp_path / "metrics.json").read_text())
    assert doc["robot"]["name"] == robot and tuple(doc["scenarios"]) == ("wrist",)
    assert doc["claims"]["C1"]["verdict"] in VERDICTS
    assert (tmp_path / "report.md").is_file() and (tmp_path / "wrist.png").is_file()
    assert (tmp_path / "recordings" / "wrist__dls-band-online.npz").is_file()
    report = (tmp_path / "report.md").read_text()  # the band is scaled to the arm: eps at 3 digits
    assert report_problems(report) == [] and overstatements(report) == []
    assert f"band eps = {doc['parameters']['eps_band']:.3g}," in report


def _irb140_urdf() -> Path:
    import sys

    sys.path.insert(0, str(Path(__file__).parent))
    from kinematics_paths import rtb_irb140

    path = rtb_irb140()
    assert path is not None, "rtb-data (the test extra) is needed for the URDF arm"
    return path


@pytest.mark.slow  # a whole reproduction of a URDF arm: CI runs it
def test_a_urdf_arm_writes_all_outputs(tmp_path: Path) -> None:
    result = _run(
        "--out", str(tmp_path / "r"), "--urdf", str(_irb140_urdf()), "--tip", "tool0", "--scenario", "wrist"
    )
    assert result.exit_code == 0, result.output + repr(result.exception)
    doc = json.loads((tmp_path / "r" / "metrics.json").read_text())
    assert doc["robot"]["urdf"].endswith("irb140.urdf")
    assert report_problems((tmp_path / "r" / "report.md").read_text()) == []


def test_the_ur5_urdf_report_passes_the_report_checks(tmp_path: Path) -> None:
    """A URDF arm nobody here wrote (one scenario, about 20 s): the report checks and the scaled band."""
    from dlsik.bench.data import erd_robots

    root = erd_robots()
    assert root is not None, "example-robot-data is a test dependency"
    urdf = root / "ur_description" / "urdf" / "ur5_robot.urdf"
    result = _run("--out", str(tmp_path), "--urdf", str(urdf), "--tip", "tool0", "--scenario", "wrist")
    assert result.exit_code == 0, result.output + repr(result.exception)
    report = (tmp_path / "report.md").read_text()
    assert report_problems(report) == [] and overstatements(report) == []
    doc = json.loads((tmp_path / "metrics.json").read_text())
    eps = doc["parameters"]["eps_band"]
    assert abs(eps - 0.04) > 1e-3 and f"the band s_min < {eps:.3g} is entered/left" in report  # scaled band
    assert doc["band_rule"]["scale"] == pytest.approx(eps / 0.04)


def test_the_hardware_report_passes_the_report_checks(tmp_path: Path) -> None:
    """The hardware set on one scenario (about 25 s): its section and page one, through the report checks."""
    result = _run("--out", str(tmp_path), "--hardware", "--scenario", "wrist", "--no-recordings")
    assert result.exit_code == 0, result.output + repr(result.exception)
    report = (tmp_path / "report.md").read_text()
    assert report_problems(report) == [] and overstatements(report) == []
    hardware = _section(report, "## Hardware effects")
    assert any("not the paper's hardware" in x for x in _flags(hardware))
    doc = json.loads((tmp_path / "metrics.json").read_text())
    assert [c["label"] for c in doc["hardware"]["cases"]][-1] == "all, 16 ms"
    assert f"| {doc['hardware']['cases'][-1]['label']} | 16 | 1 |" in hardware
    n = len(doc["hardware"]["cases"])
    assert f"- Hardware effects (`--hardware`): {n} cases of the band law at T = 4 to 16 ms" in report


def test_a_urdf_without_speed_limits_asks_for_them(tmp_path: Path) -> None:
    source = _irb140_urdf().read_text()
    bare = tmp_path / "bare.urdf"
    bare.write_text(re.sub(r'velocity="[^"]*"', 'velocity="0"', source))  # 0: no speed limit given
    result = _run("--out", str(tmp_path / "r"), "--urdf", str(bare), "--tip", "tool0")
    assert result.exit_code == 2
    assert re.search(r"has no speed limit for joints joint_1, .*: give them with --qd-max", result.output)
    assert not (tmp_path / "r").exists()  # nothing written before the arguments are right


def _bad_out(value: str, code: int = 3) -> object:
    """The one error line of an --out the system refuses (exit 3) or that is a bad name (exit 2)."""
    result = CliRunner().invoke(
        main, ["reproduce", "--quick", "--no-progress", "--out", value, "--no-figures"]
    )
    assert result.exit_code == code, result.output
    assert (
        "Traceback" not in result.output
        and result.exception is None
        or isinstance(result.exception, SystemExit)
    )
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("Error: --out "), result.stderr
    return lines[0]


def test_out_with_a_file_in_the_path(tmp_path: Path) -> None:
    (tmp_path / "a.txt").write_text("x")
    assert "exists and is not a folder" in _bad_out(str(tmp_path / "a.txt"), 2)
    assert "cannot be written: Not a directory" in _bad_out(str(tmp_path / "a.txt" / "sub"))


def test_out_in_proc() -> None:
    assert re.search(
        r"cannot be written: (No such file or directory|Permission denied|Operation not permitted)",
        _bad_out("/proc/dlsik-results"),
    )


def test_out_without_permission(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    # the tests may run as root, which ignores file modes: the OS's refusal is simulated
    def refuse(self: Path, *args: object, **kwargs: object) -> None:
        raise PermissionError(13, "Permission denied", str(self))

    monkeypatch.setattr(Path, "mkdir", refuse)
    assert "cannot be written: Permission denied" in _bad_out(str(tmp_path / "r"))


def test_out_with_a_name_too_long(tmp_path: Path) -> None:
    assert "cannot be written: File name too long" in _bad_out(str(tmp_path / ("x" * 300)))


def test_out_with_an_invalid_utf8_byte(tmp_path: Path) -> None:
    name = str(tmp_path) + "/r\udcff"  # how Python hands over the byte 0xff of a command-line argument
    assert "the name is not valid UTF-8" in _bad_out(name, 2)


def test_cli_rejects_bad_arguments(tmp_path: Path) -> None:
    runner = CliRunner()
    missing = runner.invoke(main, ["reproduce"])
    assert missing.exit_code == 2 and "Missing option '--out'" in missing.output
    bad = runner.invoke(main, ["reproduce", "--out", str(tmp_path / "r"), "--scenario", "knee"])
    assert (
        bad.exit_code == 2 and "Invalid value for '--scenario': 'knee' is not one of 'wrist'," in bad.output
    )
    robot = runner.invoke(main, ["reproduce", "--out", str(tmp_path / "r"), "--robot", "abb"])
    assert robot.exit_code == 2 and "unknown robot 'abb'; robots: " in robot.output
    puma = runner.invoke(main, ["reproduce", "--out", str(tmp_path / "r"), "--robot", "puma560"])
    assert puma.exit_code == 2 and "give them with --qd-max" in puma.output
    count = runner.invoke(
        main,
        ["reproduce", "--out", str(tmp_path / "r"), "--robot", "puma560", "--qd-max", "1", "--qd-max", "2"],
    )
    assert count.exit_code == 2 and "expected 1 or 6 values [rad/s], got 2" in count.output
    assert not (tmp_path / "r").exists()


def test_progress_says_compiling_before_the_bar_starts(tmp_path: Path) -> None:
    args = [
        "reproduce",
        "--quick",
        "--out",
        str(tmp_path),
        "--scenario",
        "wrist-end",
        "--no-figures",
        "--no-recordings",
    ]
    result = CliRunner().invoke(main, args)
    assert result.exit_code == 0, result.output
    err = result.stderr
    assert "compiling (first run only" in err and err.index("compiling") < err.index("simulating")
    assert "\r" not in err and len(err.splitlines()) < 40  # not a terminal: a few plain lines, no bar updates
