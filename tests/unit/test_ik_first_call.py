"""solve_ik's per-call path: a warm call does no numba typing and no kernel loading; a first call
in a fresh process does its one-off work before its clock starts."""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import dlsik
from dlsik._compile import ensure as _ensure

sys.path.insert(0, str(Path(__file__).parent))
from servo_arms import iiwa14  # noqa: E402


def _calls_during(fn: Any) -> list[tuple[str, str]]:
    """(module, function) of every Python-level call made while running fn()."""
    seen: list[tuple[str, str]] = []

    def prof(frame: Any, event: str, arg: Any) -> None:
        if event == "call":
            seen.append((frame.f_globals.get("__name__", ""), frame.f_code.co_name))

    sys.setprofile(prof)
    try:
        fn()
    finally:
        sys.setprofile(None)
    return seen


def test_a_warm_solve_ik_does_no_numba_typing_and_no_kernel_loading() -> None:
    robot = dlsik.load_robot("ur5")
    T = robot.fk(robot.mid_configuration() + 0.3)
    dlsik.solve_ik(robot, T)  # the first call of a process runs interpreted (dlsik.ik._first.interpret) ...
    dlsik.solve_ik(robot, T)  # ... the next one loads or compiles the kernel
    calls = _calls_during(lambda: dlsik.solve_ik(robot, T))
    assert calls, "the profiler saw no call at all"
    assert any(name == "solve_ik" for _, name in calls)
    into_numba = [c for c in calls if c[0].startswith("numba")]
    assert into_numba == [], f"a warm call entered numba's Python code: {into_numba[:5]}"
    loads = [c for c in calls if c[1] in ("ensure", "_ready", _ensure.__name__) and c[0].startswith("dlsik")]
    assert loads == []


def test_a_warm_solve_ik_batch_does_no_numba_typing() -> None:
    robot = dlsik.load_robot("ur5")
    T = robot.fk(np.stack([robot.mid_configuration() + 0.3, robot.mid_configuration() - 0.2]))
    dlsik.solve_ik_batch(robot, T)
    calls = _calls_during(lambda: dlsik.solve_ik_batch(robot, T))
    assert [c for c in calls if c[0].startswith("numba")] == []


FIRST_CALL = textwrap.dedent("""
    import json, sys
    import numpy as np
    sys.path.insert(0, {here!r})
    import dlsik
    from servo_arms import iiwa14
    robot = iiwa14()
    T = robot.fk(np.random.default_rng(1).uniform(robot.lower, robot.upper))
    first = dlsik.solve_ik(robot, T)          # the default timeout (5 ms)
    again = dlsik.solve_ik(robot, T, timeout=None)
    print(json.dumps({{"success": bool(first.success), "reason": first.reason, "elapsed": first.elapsed,
                      "iterations": int(again.iterations), "same": first.q.tobytes() == again.q.tobytes()}}))
""")


def test_a_first_solve_ik_in_a_fresh_process_meets_its_default_timeout() -> None:
    if iiwa14() is None:
        pytest.skip("rtb-data (the iiwa14 URDF) is not installed")
    code = FIRST_CALL.format(here=str(Path(__file__).parent))
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300, check=True)
    got = json.loads(out.stdout.strip().splitlines()[-1])
    assert got["iterations"] >= 50  # the premise: a target that needs many iterations
    assert got["success"], got
    assert got["reason"] == "converged"
    assert got["same"]  # the answer of a solve without a timeout
    # the kernel is in numba's cache (the warmup put it there): loaded off the clock, then solved compiled
    assert got["elapsed"] < 5e-3
