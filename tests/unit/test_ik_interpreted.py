"""The first solve_ik of a process runs interpreted (dlsik.ik._first.interpret): the compiled answer's
bits, no compilation, and a solve it does not finish goes on compiled to the same answer."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from typing import Any

import numpy as np
import pytest

import dlsik
from dlsik.ik import _first
from dlsik.ik import _kernels as K
from dlsik.ik import solve as S
from dlsik.ik._setup import chain_of


def _origin(x: float) -> np.ndarray:
    T = np.eye(4)
    T[0, 3] = x
    return T


def mixed_arm() -> dlsik.Robot:
    """Continuous (wrapped), prismatic and revolute joints: every branch of the kernels."""
    z, y = np.array([0.0, 0.0, 1.0]), np.array([0.0, 1.0, 0.0])
    joints = [dlsik.Joint("a", "continuous", axis=z),
              dlsik.Joint("b", "prismatic", origin=_origin(0.2), axis=z, lower=-0.3, upper=0.4),
              dlsik.Joint("c", "revolute", origin=_origin(0.4), axis=y, lower=-2.5, upper=2.5),
              dlsik.Joint("d", "continuous", origin=_origin(0.3), axis=y)]
    return dlsik.Robot(joints, tool=_origin(0.2), name="mixed4")


def five_dof() -> dlsik.Robot:
    puma = dlsik.load_robot("puma560")
    return dlsik.Robot(puma.joints[:5], base=puma.base, name="puma5")


ARMS = {"ur5": lambda: dlsik.load_robot("ur5"), "panda": lambda: dlsik.load_robot("panda"),
        "irb140": lambda: dlsik.load_robot("irb140"), "puma5": five_dof, "mixed4": mixed_arm}


def _fields(r: Any) -> tuple[Any, ...]:
    return (r.q.tobytes(), r.success, r.position_error, r.rotation_error, r.iterations, r.restarts, r.reason)


def _compiled(chain: Any, T: Any, q0: Any, we: Any, params: Any, seed: int, attempts: int) -> tuple[Any, ...]:
    """solve_start over all attempts in bursts of 4 (as solve_ik without a timeout)."""
    q_best = np.empty(q0.shape[0])
    state = np.empty(K.N_STATE)
    found, first = -1, 0
    while first < attempts:
        last = min(first + 4, attempts)
        found = _first.solve_start(chain.F, chain.jtype, chain.limits, chain.wrap, T, q0, we, params, seed, first,
                                   last, q_best, state)
        first = last
        if found != -1 or state[K.ST_ITER] >= params[K.P_MAX_ITERS]:
            break
    return found, q_best.tobytes(), state.tobytes()


def _interpreted(monkeypatch: pytest.MonkeyPatch, chain: Any, T: Any, q0: Any, we: Any, params: Any, seed: int,
                 attempts: int) -> tuple[Any, ...]:
    monkeypatch.setattr(_first, "_INTERPRETED", [])
    monkeypatch.setattr(_first, "INTERPRET_SECONDS", 600.0)
    q_best = np.empty(q0.shape[0])
    state = np.empty(K.N_STATE)
    found, _ = _first.interpret(chain.F, chain.jtype, chain.limits, chain.wrap, T, q0, we, params, seed, attempts,
                                int(params[K.P_MAX_ITERS]), q_best, state)
    return found, q_best.tobytes(), state.tobytes()


@pytest.mark.parametrize("name", sorted(ARMS))
def test_the_interpreted_solve_gives_the_compiled_bits(name: str, monkeypatch: pytest.MonkeyPatch) -> None:
    robot = ARMS[name]()
    chain = chain_of(robot)
    n = chain.F.shape[0] - 1
    rng = np.random.default_rng(7)
    weights = [np.ones(6), np.array([1.0, 1.0, 1.0, 0.0, 0.0, 0.0]), np.array([1.0, 1.0, 1.0, 0.5, 0.5, 0.5])]
    for k in range(9):
        T = robot.fk(rng.uniform(np.maximum(robot.lower, -3.0), np.minimum(robot.upper, 3.0)))
        if k == 8:
            T[:3, 3] += 10.0  # beyond reach
        q0 = rng.uniform(-4.0, 4.0, n) if k % 2 else chain.q_mid  # projected into the limits first
        we = weights[k % 3]
        tol = 1e-300 if k % 4 == 3 else 1e-5  # never converges: every attempt runs, restarts drawn
        params = S._params(chain, tol, 1e-4, 400, 30)
        attempts = 6
        want = _compiled(chain, T, q0, we, params, k, attempts)
        got = _interpreted(monkeypatch, chain, T, q0, we, params, k, attempts)
        assert got == want, (name, n, k)


def test_a_first_solve_it_does_not_finish_goes_on_compiled_to_the_same_answer(
        monkeypatch: pytest.MonkeyPatch) -> None:
    robot = dlsik.load_robot("ur5")
    chain = chain_of(robot)
    T = robot.fk(np.full(6, 0.3))
    T[:3, 3] = chain.origin + [0.98 * chain.reach, 0.0, 0.0]  # inside the reach ball, outside the workspace
    kw: dict[str, Any] = {"restarts": 9, "timeout": None, "seed": 3}
    warm = dlsik.solve_ik(robot, T, **kw)
    warm = dlsik.solve_ik(robot, T, **kw)  # compiled (the first call of the process may have run interpreted)
    monkeypatch.setattr(_first, "_INTERPRETED", [])
    monkeypatch.setattr(_first, "SOLVE_START", None)
    monkeypatch.setattr(_first, "INTERPRET_SECONDS", 0.0)  # one attempt interpreted, then compiled
    monkeypatch.setattr(_first, "cached", lambda chain: False)  # as in a process whose cache lacks the kernel
    ran: list[tuple[int, int]] = []
    interpret = _first.interpret

    def spy(*args: Any) -> tuple[int, int]:
        ran.append(interpret(*args))
        return ran[-1]

    monkeypatch.setattr(_first, "interpret", spy)
    first = dlsik.solve_ik(robot, T, **kw)
    assert ran == [(-1, 1)]  # attempt 0 interpreted, attempts 1 .. 9 compiled
    assert _first.SOLVE_START is not None
    assert _fields(first) == _fields(warm)
    assert first.reason == "max_restarts" and first.restarts == 9


def test_only_the_first_solve_of_a_process_runs_interpreted(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(_first, "_INTERPRETED", [True])
    q = np.empty(6)
    state = np.full(K.N_STATE, 7.0)
    assert _first.interpret(None, None, None, None, None, None, None, None, 0, 1, 1, q, state) == (-1, 0)
    assert (state == 7.0).all()  # nothing run


def test_an_error_in_the_interpreter_leaves_the_solve_to_the_compiled_kernel(monkeypatch: pytest.MonkeyPatch) -> None:
    robot = dlsik.load_robot("ur5")
    chain = chain_of(robot)
    T = robot.fk(np.full(6, 0.3))
    params = S._params(chain, 1e-300, 1e-4, 400, 30)  # never converges: attempt 1 draws its start
    monkeypatch.setattr(_first, "_INTERPRETED", [])
    q_best = np.empty(6)
    state = np.empty(K.N_STATE)
    # seed -1: np.uint64(-1) raises in the interpreter when attempt 1 draws its start (compiled code wraps it)
    assert _first.interpret(chain.F, chain.jtype, chain.limits, chain.wrap, T, chain.q_mid, np.ones(6), params, -1,
                            4, 400, q_best, state) == (-1, 0)
    monkeypatch.setattr(_first, "_INTERPRETED", [])
    broken = np.ones(5)  # the wrong number of weights: refused, nothing run
    assert _first.interpret(chain.F, chain.jtype, chain.limits, chain.wrap, T, chain.q_mid, broken, params, 0, 4, 400,
                            q_best, state) == (_first.REFUSED, 0)


FRESH = textwrap.dedent("""
    import json
    import numpy as np
    from numba.core import event
    import dlsik
    robot = dlsik.load_robot("ur5")
    with event.install_recorder("numba:compile") as rec:  # an empty cache: anything used would compile
        T = robot.fk(np.full(6, 0.3))
        first = dlsik.solve_ik(robot, T)
    funcs = [getattr(ev.data.get("dispatcher"), "py_func", None) for _, ev in rec.buffer if ev.is_start]
    print(json.dumps({"compiled": [f.__qualname__ for f in funcs if f is not None], "q": first.q.tobytes().hex(),
                      "fields": [first.iterations, first.position_error, first.rotation_error, first.reason],
                      "success": bool(first.success), "elapsed": first.elapsed}))
""")


def test_the_first_solve_of_a_fresh_process_compiles_nothing_and_answers_as_compiled(tmp_path: Any) -> None:
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path))  # the kernels are not in this cache
    out = subprocess.run([sys.executable, "-c", FRESH], capture_output=True, text=True, timeout=600, check=True,
                         env=env)
    got = json.loads(out.stdout.strip().splitlines()[-1])
    assert got["compiled"] == []
    assert got["success"]
    assert 0.0 < got["elapsed"] < 1.0
    robot = dlsik.load_robot("ur5")
    T = robot.fk(np.full(6, 0.3))
    dlsik.solve_ik(robot, T)  # this process's first solve may have run interpreted
    again = dlsik.solve_ik(robot, T)  # compiled
    assert bytes.fromhex(got["q"]) == again.q.tobytes()
    assert got["fields"] == [again.iterations, again.position_error, again.rotation_error, again.reason]


def test_a_first_solve_runs_compiled_when_the_cache_holds_its_kernel(monkeypatch: pytest.MonkeyPatch) -> None:
    robot = dlsik.load_robot("ur5")
    chain = chain_of(robot)
    _first.resolve(chain)  # compiled or loaded, and so in numba's cache on disk
    assert _first.cached(chain)
    monkeypatch.setattr(_first, "_INTERPRETED", [])
    monkeypatch.setattr(_first, "SOLVE_START", None)
    ran: list[Any] = []
    monkeypatch.setattr(_first, "interpret", lambda *args: ran.append(args) or (-1, 0))
    res = dlsik.solve_ik(robot, robot.fk(np.full(6, 0.3)))
    assert res.success and ran == []  # loaded from the cache, not interpreted
    assert _first.SOLVE_START is not None


def test_an_unreadable_cache_index_counts_as_not_cached(monkeypatch: pytest.MonkeyPatch) -> None:
    chain = chain_of(dlsik.load_robot("ur5"))

    def broken() -> dict[Any, Any]:
        raise OSError("index unreadable")

    monkeypatch.setattr(_first.solve_start._cache._cache_file, "_load_index", broken)
    assert _first.cached(chain) is False


FRESH_FK = textwrap.dedent("""
    import json
    import numpy as np
    from numba.core import event
    import dlsik
    robot = dlsik.load_robot("ur5")
    q = np.random.default_rng(0).uniform(robot.lower, robot.upper)
    with event.install_recorder("numba:compile") as rec:
        first = robot.fk(q)  # the first of the process, with an empty cache: interpreted
    compiled = len([1 for _, ev in rec.buffer if ev.is_start])
    print(json.dumps([compiled, first.tobytes() == robot.fk(q).tobytes()]))  # the second compiles
""")


def test_the_first_fk_of_a_fresh_process_compiles_nothing_and_answers_as_compiled(tmp_path: Any) -> None:
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path))  # an empty cache: robot.fk's kernel is not in it
    out = subprocess.run([sys.executable, "-c", FRESH_FK], capture_output=True, text=True, timeout=600, check=True,
                         env=env)
    assert json.loads(out.stdout.strip().splitlines()[-1]) == [0, True]
