"""Every command's exit status against the documented table (README "Command line", ``dlsik --help``).

0 success; 1 ran but did not succeed; 2 bad arguments or bad input (a missing optional extra
too, the same for every command); 3 the system refused to read or write; 4 an internal error.
Each case runs the real command in a subprocess (stderr a pipe) and checks the status and that
the failure is one line naming the option it is about.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

# runs `dlsik ARGS...` with the top-level packages HIDE (comma-separated) made unimportable, as
# when their optional extra is not installed, and the function BREAK (module:name) raising a bug
RUNNER = """
import importlib, sys
hide, broken, args = sys.argv[1], sys.argv[2], sys.argv[3:]
HIDDEN = set(filter(None, hide.split(",")))
class _Hide:
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in HIDDEN:
            raise ModuleNotFoundError(f"No module named {name!r}", name=name)
        return None
sys.meta_path.insert(0, _Hide())
if broken:
    module, attr = broken.split(":")
    def bug(*a, **k):
        raise ZeroDivisionError("float division by zero")
    setattr(importlib.import_module(module), attr, bug)
from dlsik.cli import main
main(args, prog_name="dlsik")
"""


def dlsik(*args: str, cwd: Path, hide: str = "", broken: str = "", stdout: int | None = subprocess.PIPE
          ) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ, DLSIK_COMPILE_NOTICE="0")
    return subprocess.run([sys.executable, "-c", RUNNER, hide, broken, *args], cwd=cwd, env=env, stdout=stdout,
                          stderr=subprocess.PIPE, text=True, timeout=600, check=False)


def error_line(done: subprocess.CompletedProcess[str]) -> str:
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("Error: ") and "Traceback" not in done.stderr, done.stderr
    return lines[0]


@pytest.fixture()
def here(tmp_path: Path) -> Path:
    (tmp_path / "afile").write_text("x")
    (tmp_path / "notes.txt").write_text("not a recording")
    return tmp_path


UNREACHABLE = ["ik", "ur5", "--xyz", "10", "10", "10"]
REACH = ["reach", "ur5", "--resolution", "0.3", "--orientations", "2", "--no-progress", "--no-figures"]

# (command line, exit status, what the one error line contains)
CASES = [
    (["robots", "nosuch"], 2, "unknown robot 'nosuch'"),
    (["robots", "--urdf", "missing.urdf", "--tip", "t"], 2, "--urdf: URDF file not found"),
    (["robots", "--urdf", "notes.txt", "--tip", "t"], 2, "--urdf: malformed XML in notes.txt"),
    (["ik", "nosuch", "--xyz", "0", "0", "0"], 2, "unknown robot 'nosuch'"),
    (["ik", "ur5", "--xyz", "0.3", "0.1", "0.3", "--quat", "0", "0", "0", "0"], 2, "--quat"),
    (["bench", "--urdf", "missing.urdf", "--tip", "t"], 2, "--urdf"),
    (["bench", "--configs", "0"], 2, "--configs"),
    (["reproduce", "--robot", "nosuch", "--out", "o"], 2, "nosuch"),
    (["reproduce", "--out", "/sys/dlsik_exit_table", "--quick"], 3, "--out '/sys/dlsik_exit_table' cannot be written"),
    (["reproduce", "--out", "afile/sub", "--quick"], 3, "--out 'afile/sub' cannot be written: Not a directory"),
    (["reproduce", "--out", "afile", "--quick"], 2, "exists and is not a folder"),
    (["view", "ur5", "--recording", "notes.txt", "--export", "x.html"], 2, "--recording: 'notes.txt' is not a .npz"),
    (["view", "ur5", "--eps-band", "0", "--export", "x.html"], 2, "--eps-band"),
    (["view", "ur5", "--export", "/sys/dlsik_exit_table.html"], 3, "--export '/sys/dlsik_exit_table.html' cannot be"),
    (["view", "ur5", "--export", "afile/x.html"], 3, "--export 'afile/x.html' cannot be written: Not a directory"),
    (["warmup", "--workers", "0"], 2, "--workers"),
    ([*REACH[:3], "-1", "--out", "r"], 2, "--resolution: expected a number > 0.0"),
    ([*REACH, "--out", "/sys/dlsik_exit_table"], 3, "--out: cannot create '/sys/dlsik_exit_table'"),
    ([*REACH, "--out", "afile/sub"], 3, "--out: cannot create 'afile/sub': Not a directory"),
    ([*REACH, "--scheduler", "nowhere", "--out", "r"], 2, "--scheduler"),
    (["nosuch"], 2, "No such command 'nosuch'"),
]


@pytest.mark.parametrize(("args", "status", "says"), CASES, ids=[" ".join(c[0]) for c in CASES])
def test_failure_status_and_message(here: Path, args: list[str], status: int, says: str) -> None:
    done = dlsik(*args, cwd=here)
    assert done.returncode == status, done.stderr
    assert says in error_line(done)


@pytest.mark.parametrize(("args", "hide", "extra"), [
    (["view", "ur5", "--export", "x.html"], "meshcat", "viewer"),
    ([*REACH, "--out", "r"], "zarr,dask", "distributed"),
    (["reach", "ur5", "--workers", "2", "--out", "r"], "dask,distributed", "distributed"),
], ids=["view", "reach", "reach-workers"])
def test_a_missing_extra_is_2_for_every_command(here: Path, args: list[str], hide: str, extra: str) -> None:
    done = dlsik(*args, cwd=here, hide=hide)
    assert done.returncode == 2, done.stderr
    assert f"pip install 'dlsik[{extra}]'" in error_line(done)


def test_ik_without_a_solution_is_1(here: Path) -> None:
    done = dlsik(*UNREACHABLE, "--json", cwd=here)
    assert done.returncode == 1, done.stderr
    assert '"success": false' in done.stdout


@pytest.mark.parametrize("args", [["robots", "ur5"], ["ik", "ur5", "--xyz", "0.3", "0.1", "0.3", "--position-only"],
                                  ["view", "ur5", "--export", "x.html"]], ids=["robots", "ik", "view"])
def test_success_is_0(here: Path, args: list[str]) -> None:
    done = dlsik(*args, cwd=here)
    assert done.returncode == 0, done.stderr


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="needs /dev/full")
@pytest.mark.parametrize("args", [["ik", "ur5", "--xyz", "0.3", "0.1", "0.3", "--position-only", "--json"],
                                  ["view", "ur5", "--export", "page.html"]], ids=["ik", "view"])
def test_output_the_system_refuses_is_3(here: Path, args: list[str]) -> None:
    with open("/dev/full", "w") as full:
        done = dlsik(*args, cwd=here, stdout=full)
    assert done.returncode == 3, done.stderr
    assert error_line(done) == "Error: No space left on device"


def test_an_internal_error_is_4(here: Path) -> None:
    done = dlsik("robots", "ur5", cwd=here, broken="dlsik.cli.robots:_sigma")
    assert done.returncode == 4, done.stderr
    assert error_line(done) == "Error: internal error: ZeroDivisionError: float division by zero; please report"
