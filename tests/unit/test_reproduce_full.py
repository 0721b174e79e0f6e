"""`dlsik reproduce`: the quick run and the full run give the same verdicts on the IRb2000.

Its own file (and its own quick run) so that the suite's workers run it beside
tests/unit/test_reproduce.py instead of after it (tests/conftest.py starts both first).
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from click.testing import CliRunner
from report_checks import overstatements, report_problems

from dlsik.cli import main


@pytest.fixture(scope="module")
def metrics(tmp_path_factory: pytest.TempPathFactory) -> dict:
    folder = tmp_path_factory.mktemp("quick")
    result = CliRunner().invoke(main, ["reproduce", "--quick", "--no-progress", "--no-figures", "--no-recordings",
                                       "--out", str(folder)])
    assert result.exit_code == 0, result.output + repr(result.exception)
    return json.loads((folder / "metrics.json").read_text())


@pytest.mark.slow  # the full run takes 5-15 minutes: CI and `make test-all` run it
def test_quick_and_full_runs_give_the_same_verdicts(metrics: dict, tmp_path: Path) -> None:
    result = CliRunner().invoke(
        main, ["reproduce", "--no-progress", "--no-figures", "--no-recordings", "--out", str(tmp_path)]
    )
    assert result.exit_code == 0, result.output
    text = (tmp_path / "report.md").read_text()
    assert report_problems(text) == [] and overstatements(text) == []  # the full report too ('1 points')
    assert "judges the angle-axis rows as well" in text  # C1's departure: the full run judges both forms
    full = json.loads((tmp_path / "metrics.json").read_text())
    assert full["premise"]["P0"]["verdict"] == metrics["premise"]["P0"]["verdict"]
    for key, claim in metrics["claims"].items():
        rows = {
            json.dumps({k: v for k, v in r.items() if k not in ("verdict", "reason")}): r["verdict"]
            for r in full["claims"][key]["conditions"]
        }
        for r in claim["conditions"]:
            if r["verdict"] == "not judged in the quick run":
                continue
            keys = json.dumps({k: v for k, v in r.items() if k not in ("verdict", "reason")})
            assert rows[keys] == r["verdict"], (key, keys)
