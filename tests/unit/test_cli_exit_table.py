"""Every command's exit status against the documented table (README "Command line", ``dlsik --help``).

0 success; 1 ran but did not succeed; 2 bad arguments or bad input (a missing optional extra
too, the same for every command); 3 the system refused to read or write; 4 an internal error.
Each case runs the real command in a process of its own (stderr not a terminal) and checks the
status and that the failure is one line naming the option it is about. The processes are forks
of one server process that has imported ``dlsik.cli`` once (``SERVER``; the import is most of
a command's second of CPU time): each case gets a fresh copy of that process, its own working
folder, stdout and stderr files and exit status, and nothing of another case. The cases that
write to /dev/full run a whole interpreter, whose exit flushes stdout.
"""

from __future__ import annotations

import json
import os
import select
import subprocess
import sys
from collections.abc import Iterator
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


# RUNNER's work for one request a line (JSON) on stdin, in a fork of a process that imported
# dlsik.cli once; the exit status a line on stdout. A hidden package that is already imported
# fails the case (status 99), as RUNNER's import of dlsik.cli would.
SERVER = """
import importlib, json, os, sys, traceback
from dlsik.cli import main
class _Hide:
    def __init__(self, hidden):
        self.hidden = hidden
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in self.hidden:
            raise ModuleNotFoundError(f"No module named {name!r}", name=name)
        return None
def case(req):
    os.chdir(req["cwd"])
    for fd, path in ((1, req["out"]), (2, req["err"])):
        os.dup2(os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC), fd)
    hidden = set(filter(None, req["hide"].split(",")))
    early = sorted(m for m in sys.modules if m.split(".")[0] in hidden)
    if early:
        sys.stderr.write(f"imported with dlsik.cli, so not hidden: {early}\\n")
        return 99
    sys.meta_path.insert(0, _Hide(hidden))
    if req["broken"]:
        module, attr = req["broken"].split(":")
        def bug(*a, **k):
            raise ZeroDivisionError("float division by zero")
        setattr(importlib.import_module(module), attr, bug)
    sys.argv = ["dlsik", *req["args"]]
    try:
        main(req["args"], prog_name="dlsik")
    except SystemExit as stop:
        if stop.code is None or isinstance(stop.code, int):
            return stop.code or 0
        sys.stderr.write(f"{stop.code}\\n")
        return 1
    except BaseException:
        traceback.print_exc()
        return 1
    return 0
while True:
    line = sys.stdin.readline()
    if not line:
        break
    pid = os.fork()
    if pid == 0:
        try:
            code = case(json.loads(line))
        except BaseException:
            traceback.print_exc()
            code = 98
        try:
            sys.stdout.flush()
            sys.stderr.flush()
        finally:
            os._exit(code)
    _, status = os.waitpid(pid, 0)
    print(os.waitstatus_to_exitcode(status), flush=True)
"""


@pytest.fixture(scope="module")
def server() -> Iterator[subprocess.Popen[str]]:
    env = dict(os.environ, DLSIK_COMPILE_NOTICE="0")
    proc = subprocess.Popen([sys.executable, "-c", SERVER], stdin=subprocess.PIPE, stdout=subprocess.PIPE, env=env,
                            text=True)
    try:
        yield proc
    finally:
        proc.stdin.close()  # type: ignore[union-attr]
        try:
            proc.wait(timeout=60)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


def dlsik(*args: str, cwd: Path, server: subprocess.Popen[str] | None = None, hide: str = "", broken: str = "",
          stdout: int | None = subprocess.PIPE) -> subprocess.CompletedProcess[str]:
    """``dlsik ARGS`` in a fork of ``server``, or with ``stdout`` given (or no server) a whole interpreter."""
    if server is None or stdout != subprocess.PIPE:
        env = dict(os.environ, DLSIK_COMPILE_NOTICE="0")
        return subprocess.run([sys.executable, "-c", RUNNER, hide, broken, *args], cwd=cwd, env=env, stdout=stdout,
                              stderr=subprocess.PIPE, text=True, timeout=600, check=False)
    out, err = cwd.parent / f"{cwd.name}.stdout", cwd.parent / f"{cwd.name}.stderr"
    req = {"cwd": str(cwd), "args": list(args), "hide": hide, "broken": broken, "out": str(out), "err": str(err)}
    server.stdin.write(json.dumps(req) + "\n")  # type: ignore[union-attr]
    server.stdin.flush()  # type: ignore[union-attr]
    ready, _, _ = select.select([server.stdout], [], [], 600)
    if not ready:
        server.kill()
        raise AssertionError(f"dlsik {' '.join(args)}: no exit status within 600 s")
    status = server.stdout.readline()  # type: ignore[union-attr]
    assert status.strip(), "the server process ended"
    return subprocess.CompletedProcess(list(args), int(status), out.read_text(), err.read_text())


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
def test_failure_status_and_message(server: subprocess.Popen[str], here: Path, args: list[str], status: int,
                                     says: str) -> None:
    done = dlsik(*args, cwd=here, server=server)
    assert done.returncode == status, done.stderr
    assert says in error_line(done)


@pytest.mark.parametrize(("args", "hide", "extra"), [
    (["view", "ur5", "--export", "x.html"], "meshcat", "viewer"),
    ([*REACH, "--out", "r"], "zarr,dask", "distributed"),
    (["reach", "ur5", "--workers", "2", "--out", "r"], "dask,distributed", "distributed"),
], ids=["view", "reach", "reach-workers"])
def test_a_missing_extra_is_2_for_every_command(server: subprocess.Popen[str], here: Path, args: list[str], hide: str,
                                                extra: str) -> None:
    done = dlsik(*args, cwd=here, server=server, hide=hide)
    assert done.returncode == 2, done.stderr
    assert f"pip install 'dlsik[{extra}]'" in error_line(done)


def test_ik_without_a_solution_is_1(server: subprocess.Popen[str], here: Path) -> None:
    done = dlsik(*UNREACHABLE, "--json", cwd=here, server=server)
    assert done.returncode == 1, done.stderr
    assert '"success": false' in done.stdout


@pytest.mark.parametrize("args", [["robots", "ur5"], ["ik", "ur5", "--xyz", "0.3", "0.1", "0.3", "--position-only"],
                                  ["view", "ur5", "--export", "x.html"]], ids=["robots", "ik", "view"])
def test_success_is_0(server: subprocess.Popen[str], here: Path, args: list[str]) -> None:
    done = dlsik(*args, cwd=here, server=server)
    assert done.returncode == 0, done.stderr


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="needs /dev/full")
@pytest.mark.parametrize("args", [["ik", "ur5", "--xyz", "0.3", "0.1", "0.3", "--position-only", "--json"],
                                  ["view", "ur5", "--export", "page.html"]], ids=["ik", "view"])
def test_output_the_system_refuses_is_3(here: Path, args: list[str]) -> None:
    with open("/dev/full", "w") as full:
        done = dlsik(*args, cwd=here, stdout=full)
    assert done.returncode == 3, done.stderr
    assert error_line(done) == "Error: No space left on device"


def test_an_internal_error_is_4(server: subprocess.Popen[str], here: Path) -> None:
    done = dlsik("robots", "ur5", cwd=here, server=server, broken="dlsik.cli.robots:_sigma")
    assert done.returncode == 4, done.stderr
    assert error_line(done) == "Error: internal error: ZeroDivisionError: float division by zero; please report"
