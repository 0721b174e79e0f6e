"""`dlsik reproduce` with stderr piped to a log: one line per scenario, no bar, no carriage returns."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import dlsik


def test_piped_progress_is_one_line_per_scenario(tmp_path: Path) -> None:
    env = dict(os.environ, PYTHONPATH=str(Path(dlsik.__file__).parents[1]))
    args = ["reproduce", "--quick", "--no-figures", "--no-recordings", "--out", str(tmp_path / "r")]
    for name in ("wrist-end", "elbow", "wrist-stay"):  # the IRb2000 has no elbow scenario
        args += ["--scenario", name]
    run = subprocess.run(
        [sys.executable, "-m", "dlsik.cli", *args],
        capture_output=True,  # stderr a pipe, not a terminal
        env=env,
        text=True,
        timeout=1800,
        check=False,
    )
    assert run.returncode == 0, run.stderr
    assert "\r" not in run.stderr
    lines = run.stderr.splitlines()
    assert len(lines) == 4, lines
    assert lines[0].startswith("compiling (first run only")
    assert lines[1].startswith("not applicable: elbow: robot 'irb2000': the elbow singularity")
    assert re.fullmatch(r"simulating: wrist-end done \(1 of 2, \d+ s\)", lines[2]), lines[2]
    assert re.fullmatch(r"simulating: wrist-stay done \(2 of 2, \d+ s\)", lines[3]), lines[3]
    assert run.stdout.startswith("wrote ")
