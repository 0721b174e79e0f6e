"""solve_ik's one-call fast path (dlsik.ik._first) and the kernels' damped step."""

from __future__ import annotations

import sys
from typing import Any

import numpy as np
import pytest

import dlsik
from dlsik.errors import InputError
from dlsik.ik import _kernels as K
from dlsik.ik import solve as S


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


def _fields(r: Any) -> tuple[Any, ...]:
    return (r.q.tobytes(), r.success, r.position_error, r.rotation_error, r.iterations, r.restarts, r.reason)


def _validating(robot: Any, target: Any, q0: Any, **kw: Any) -> Any:
    """solve_ik by its validating path (the fast path turned off)."""
    saved = S._solve_fast
    S._solve_fast = lambda *args: None
    try:
        return dlsik.solve_ik(robot, target, q0, **kw)
    finally:
        S._solve_fast = saved


def test_a_warm_pose_solve_runs_no_python_check_of_its_own() -> None:
    robot = dlsik.load_robot("ur5")
    T = robot.fk(robot.mid_configuration() + 0.3)
    dlsik.solve_ik(robot, T)
    calls = _calls_during(lambda: dlsik.solve_ik(robot, T))
    checks = [c for c in calls if c[0] == "dlsik.ik._setup" and c[1].startswith("check_") and c[1] != "check_budgets"]
    assert checks == [], f"a warm (4, 4) solve ran the Python checks: {checks}"


@pytest.mark.parametrize("restarts", [0, 3, 40])
def test_the_fast_path_answers_as_the_validating_path(restarts: int) -> None:
    robot = dlsik.load_robot("ur5")
    rng = np.random.default_rng(4)
    for k in range(12):
        T = robot.fk(rng.uniform(robot.lower, robot.upper))
        q0 = None if k % 2 else rng.uniform(robot.lower, robot.upper)
        kw = {"timeout": None, "restarts": restarts, "attempt_iterations": 8 if k % 3 == 0 else 30, "seed": k}
        assert _fields(dlsik.solve_ik(robot, T, q0, **kw)) == _fields(_validating(robot, T, q0, **kw))


def test_the_fast_path_takes_any_layout_and_read_only_inputs_unchanged() -> None:
    robot = dlsik.load_robot("ur5")
    rng = np.random.default_rng(5)
    T = robot.fk(rng.uniform(robot.lower, robot.upper))
    q0 = rng.uniform(robot.lower, robot.upper)
    w = np.array([1.0, 1.0, 1.0, 0.3, 0.3, 0.3])
    T_f, q0_s, w_s = np.asfortranarray(T), np.repeat(q0, 2)[::2], np.repeat(w, 2)[::2]
    for a in (T_f, q0_s, w_s):
        a.setflags(write=False)
    got = dlsik.solve_ik(robot, T_f, q0_s, weights=w_s, timeout=None)
    want = _validating(robot, T, q0, weights=w, timeout=None)
    assert _fields(got) == _fields(want)
    assert got.success
    np.testing.assert_array_equal(q0_s, q0)  # the start is copied, never written


def test_weights_are_scaled_on_the_fast_path_as_by_check_weights() -> None:
    robot = dlsik.load_robot("ur5")
    T = robot.fk(robot.mid_configuration() + 0.4)
    a = dlsik.solve_ik(robot, T, weights=np.array([2.0, 2.0, 2.0, 0.2, 0.2, 0.2]), timeout=None)
    b = dlsik.solve_ik(robot, T, weights=np.array([1.0, 1.0, 1.0, 0.1, 0.1, 0.1]), timeout=None)
    assert _fields(a) == _fields(b)


@pytest.mark.parametrize("bad, match", [
    ({"target": np.eye(4) * 2.0}, "target"),
    ({"target": np.zeros((3, 4))}, "target"),
    ({"q0": np.array([0.0, np.nan, 0.0, 0.0, 0.0, 0.0])}, "q0"),
    ({"q0": np.zeros(5)}, "q0"),
    ({"weights": np.array([1.0, 1.0, -1.0, 0.0, 0.0, 0.0])}, "weights"),
    ({"weights": np.zeros(6)}, "weights"),
    ({"weights": np.ones(5)}, "weights"),
])
def test_what_the_fast_path_refuses_raises_from_the_validating_path(bad: dict[str, Any], match: str) -> None:
    robot = dlsik.load_robot("ur5")
    args: dict[str, Any] = {"target": robot.fk(robot.mid_configuration()), "q0": None, "weights": None}
    args.update(bad)
    with pytest.raises(InputError, match=match):
        dlsik.solve_ik(robot, args["target"], args["q0"], weights=args["weights"])


@pytest.mark.parametrize("n, weights", [
    (6, (1, 1, 1, 0.1, 0.1, 0.1)), (7, (1, 1, 1, 0.1, 0.1, 0.1)), (5, (1, 1, 1, 0, 0, 0)), (7, (0, 1, 1, 0, 0.5, 0)),
    (2, (1, 1, 1, 0, 0, 0)),
])
def test_the_damped_step_is_the_levenberg_marquardt_step_in_either_space(n: int, weights: tuple[float, ...]) -> None:
    """g = (J^T W J + lam I)^-1 J^T W e, whether solved in joint space (m >= n) or task space (m < n)."""
    rng = np.random.default_rng(n)
    we = np.array(weights, dtype=float)
    J, e, lam = rng.normal(size=(6, n)), rng.normal(size=6), 1e-3
    want = np.linalg.solve(J.T @ np.diag(we) @ J + lam * np.eye(n), J.T @ (we * e))
    rows, wr = np.empty(6, dtype=np.int64), np.empty(6)
    Jr, er = np.empty((6, n)), np.empty(6)
    A, g, y = np.empty((max(n, 6), max(n, 6))), np.empty(n), np.empty(6)
    got = _step(J, e, we, lam, rows, wr, Jr, er, A, g, y)
    np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-12)


_RUN: list[Any] = []


def _step(J: Any, e: Any, we: Any, lam: float, *scratch: Any) -> Any:
    """The kernels' row selection and damped step, in one compiled function made once for every
    case of the test (the cases share its argument types: one compilation, not one per case)."""
    if not _RUN:
        import numba as nb

        @nb.njit
        def run(J, e, we, lam, rows, wr, Jr, er, A, g, y):  # type: ignore[no-untyped-def]
            m = K._active_rows(we, rows, wr)
            K._keep_rows(J, e, rows, m, Jr, er)
            K._lm_step(Jr, er, wr, m, lam, A, g, y)
            return g

        _RUN.append(run)
    return _RUN[0](J, e, we, lam, *scratch)
