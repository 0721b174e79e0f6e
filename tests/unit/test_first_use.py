"""First use: ``import dlsik`` compiles nothing; compiling is announced once; clocks leave it out."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import numba as nb
import numpy as np
import pytest

from dlsik import _compile

COUNT_COMPILES = """
from numba.core import event
with event.install_recorder("numba:compile") as rec:
    import dlsik, dlsik.cli, dlsik.warmup
    {extra}
funcs = [getattr(ev.data.get("dispatcher"), "py_func", None) for _, ev in rec.buffer if ev.is_start]
ours = sorted({{f.__qualname__ for f in funcs if f is not None and f.__module__.startswith("dlsik")}})
print(len(funcs), ours)
"""


def _fresh(code: str, cache: Path, notice: str = "") -> subprocess.CompletedProcess[str]:
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache), DLSIK_COMPILE_NOTICE=notice)
    return subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=300,
                          check=True)


def test_import_compiles_nothing_with_an_empty_cache(tmp_path: Path) -> None:
    out = _fresh(COUNT_COMPILES.format(extra=""), tmp_path).stdout
    assert out.strip() == "0 []"
    assert not any(tmp_path.rglob("*.nbi"))  # nothing written to the fresh cache either


def test_loading_every_robot_compiles_nothing_with_an_empty_cache(tmp_path: Path) -> None:
    """A first solve_ik pays only for its own kernels: the loads before it compile none."""
    out = _fresh(COUNT_COMPILES.format(extra="[dlsik.load_robot(name) for name in dlsik.list_robots()]"), tmp_path)
    assert out.stdout.strip() == "0 []"


def test_an_uncompiled_kernel_gives_the_compiled_bits() -> None:
    from dlsik.spatial import _nb_exp_so3

    python = _compile.uncompiled(_nb_exp_so3)
    assert _compile.uncompiled(_nb_exp_so3) is python and not hasattr(python, "py_func")
    rng = np.random.default_rng(0)
    for scale in (1e-9, 1e-3, 1.0, 1e6, 1e160, 1e300):  # the small-angle, general and huge-angle forms
        for _ in range(50):
            w = rng.standard_normal(3) * scale
            got, want = np.empty((3, 3)), np.empty((3, 3))
            python(w, got)
            _nb_exp_so3(w, want)
            assert np.array_equal(got, want), w


def test_first_compilation_is_announced_once_on_stderr(tmp_path: Path) -> None:
    extra = "dlsik.spatial.matrix_from_quat([1.0, 0, 0, 0]); dlsik.spatial.matrix_from_quat([0, 1.0, 0, 0])"
    res = _fresh(COUNT_COMPILES.format(extra=extra), tmp_path, notice="1")
    assert res.stdout.rstrip().endswith("['_nb_rot_from_quat']")  # (numba may add its own helpers)
    assert res.stderr.count("compiling kernels (first use only") == 1


def test_no_notice_when_stderr_is_not_a_terminal(tmp_path: Path) -> None:
    res = _fresh(COUNT_COMPILES.format(extra="dlsik.spatial.matrix_from_quat([1.0, 0, 0, 0])"), tmp_path)
    assert res.stdout.rstrip().endswith("['_nb_rot_from_quat']") and res.stderr == ""


# a command of the real `dlsik` group that compiles two small kernels (a real command compiles
# dozens: tens of seconds into an empty cache)
CLI_TINY = """
import sys, click, dlsik.spatial
from dlsik.cli import main
@main.command("tiny")
def tiny():
    dlsik.spatial.quat_from_matrix(dlsik.spatial.matrix_from_quat([0, 1.0, 0, 0]))
    click.echo("done")
main(sys.argv[1:], prog_name="dlsik")
"""
CLI_NOTICE = "dlsik: compiling kernels (first use only; `dlsik warmup` caches them all) ..."


def _cli(cache: Path, *args: str) -> subprocess.CompletedProcess[str]:
    env = {k: v for k, v in os.environ.items() if k != "DLSIK_COMPILE_NOTICE"}
    return subprocess.run([sys.executable, "-c", CLI_TINY, *args], env=env | {"NUMBA_CACHE_DIR": str(cache)},
                          capture_output=True, text=True, timeout=300, check=True)


def test_the_command_line_announces_compiling_when_stderr_is_not_a_terminal(tmp_path: Path) -> None:
    res = _cli(tmp_path, "tiny")  # stderr is a pipe here
    assert res.stdout == "done\n"
    assert res.stderr.splitlines() == [CLI_NOTICE]  # one whole line, once, for both kernels


def test_quiet_silences_the_notice_of_the_command_line(tmp_path: Path) -> None:
    res = _cli(tmp_path, "tiny", "--quiet")
    assert res.stdout == "done\n" and res.stderr == ""
    assert any(tmp_path.rglob("*.nbi"))  # it did compile


def test_no_notice_from_the_command_line_when_nothing_compiles(tmp_path: Path) -> None:
    _cli(tmp_path, "tiny", "--quiet")
    assert _cli(tmp_path, "tiny").stderr == ""  # loaded from the cache: nothing to say


def test_every_command_takes_quiet() -> None:
    from dlsik.cli import main

    for name, command in main.commands.items():
        assert "--quiet" in [o for p in command.params for o in getattr(p, "opts", ())], name


def test_the_notice_rule_is_restored_after_a_command() -> None:
    from click.testing import CliRunner

    from dlsik.cli import main

    assert CliRunner().invoke(main, ["robots", "--quiet", "--help"]).exit_code == 0
    assert _compile._state["always"] is False and _compile._state["quiet"] is False


def test_ensure_counts_its_time_and_allows_one_signature_only() -> None:
    f = nb.njit(lambda x: x[0] + 1.0)
    before = _compile.compile_seconds()
    t0 = time.perf_counter()
    _compile.ensure(f, (nb.float64[::1],))
    took = time.perf_counter() - t0
    assert 0.0 < _compile.compile_seconds() - before <= took
    assert f(np.zeros(3)) == 1.0
    ro = np.zeros(3)
    ro.setflags(write=False)
    with pytest.raises(TypeError):
        f(ro)  # another layout: refused, not compiled mid-loop
    assert len(f.signatures) == 1


def test_solve_ik_timeout_and_elapsed_leave_compile_time_out(monkeypatch: pytest.MonkeyPatch) -> None:
    """Time spent compiling does not run the clock: here all time is declared compile time."""
    import dlsik
    from dlsik.ik import solve as S

    robot = dlsik.load_robot("ur5")
    T = robot.fk(np.full(6, 0.3))
    dlsik.solve_ik(robot, T)  # compile outside the patched clock
    base = time.perf_counter()
    monkeypatch.setattr(S, "compile_seconds", lambda: time.perf_counter() - base)
    wall = time.perf_counter()
    res = dlsik.solve_ik(robot, T, pos_tol=1e-300, restarts=20, timeout=1e-9)
    wall = time.perf_counter() - wall
    assert res.reason in ("max_restarts", "converged")  # never "timeout": the clock did not move
    # the clock reads perf_counter() - compile_seconds() = base up to the gap between its two
    # perf_counter calls (a preemption on a loaded machine): a small share of the solve's time
    assert abs(res.elapsed) <= 1e-6 + 0.1 * wall
