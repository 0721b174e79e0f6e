"""One quick reproduction of the IRb2000 (``dlsik reproduce --quick``) per test session.

tests/unit/test_reproduce.py reads its files and tests/unit/test_reproduce_full.py compares the
full run's verdicts with its own: the suite's worker processes (pytest-xdist) share one run
instead of each making its own (about half a minute of a core). The first process that asks
makes it under a file lock in the run's shared temporary folder; the others wait for it, then
read it. Nobody writes into it afterwards.
"""

from __future__ import annotations

import fcntl
import os
import shutil
from pathlib import Path

import pytest
from click.testing import CliRunner

from dlsik.cli import main

__all__ = ["quick_reproduction"]


def _shared_folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The temporary folder of this pytest run: the workers' common parent under xdist."""
    base = tmp_path_factory.getbasetemp()
    return base.parent if os.environ.get("PYTEST_XDIST_WORKER") else base


def quick_reproduction(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The output folder of the session's quick run (figures, recordings, report.md, metrics.json)."""
    shared = _shared_folder(tmp_path_factory)
    folder, done = shared / "quick-reproduction", shared / "quick-reproduction.done"
    with open(shared / "quick-reproduction.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)  # released when the file is closed
        if not done.is_file():
            shutil.rmtree(folder, ignore_errors=True)  # a failed attempt of another worker
            result = CliRunner().invoke(main, ["reproduce", "--quick", "--no-progress", "--out", str(folder)])
            assert result.exit_code == 0, result.output + repr(result.exception)
            assert "wrote" in result.output
            done.write_text(result.output)
    return folder
