"""`dlsik reproduce`: the quick run and the full run give the same verdicts on the IRb2000.

Its own file so that the suite's workers run it beside tests/unit/test_reproduce.py instead of
after it (tests/conftest.py starts both first). The quick run is the session's, shared with
that file (tests/unit/quick_reproduction.py), and asked for after the full run: by then the
other worker has made it.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from click.testing import CliRunner
from quick_reproduction import quick_reproduction
from report_checks import overstatements, report_problems

from dlsik.cli import main


@pytest.mark.slow  # the full run takes 5-15 minutes: CI and `make test-all` run it
def test_quick_and_full_runs_give_the_same_verdicts(tmp_path_factory: pytest.TempPathFactory,
                                                    tmp_path: Path) -> None:
    result = CliRunner().invoke(
        main, ["reproduce", "--no-progress", "--no-figures", "--no-recordings", "--out", str(tmp_path)]
    )
    assert result.exit_code == 0, result.output
    metrics = json.loads((quick_reproduction(tmp_path_factory) / "metrics.json").read_text())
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
