"""Threads: stateful objects detect concurrent use; immutable ones and per-thread objects stay safe.

Rule (documented in DampedInverse and the estimators): an inverse or an estimator carries
state from one call to the next and belongs to one thread at a time; a second thread
entering it raises ConcurrentUseError. A Robot and the schedules are immutable and may be
shared; one inverse per thread gives the single-threaded answers.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from typing import Any

import numpy as np
import pytest

import dlsik
from dlsik import ConcurrentUseError, DampedInverse
from dlsik.inverse import DecoupledInverse
from dlsik.singular import ExactSVD, IncrementalSVD, InverseIteration

ESTIMATORS: list[Callable[[], Any]] = [ExactSVD, IncrementalSVD, lambda: InverseIteration(2)]


class _Blocking:
    """An array-like whose conversion waits until released: holds a thread inside a call."""

    def __init__(self, value: np.ndarray) -> None:
        self.value = value
        self.entered = threading.Event()
        self.release = threading.Event()

    def __array__(self, dtype: Any = None, copy: Any = None) -> np.ndarray:
        self.entered.set()
        assert self.release.wait(10.0)
        return self.value


def _hold(call: Callable[[Any], Any], blocking: _Blocking) -> threading.Thread:
    thread = threading.Thread(target=call, args=(blocking,))
    thread.start()
    assert blocking.entered.wait(10.0)
    return thread


def _jacobians(seed: int, count: int = 20) -> list[np.ndarray]:
    rng = np.random.default_rng(seed)
    return [rng.standard_normal((6, 6)) for _ in range(count)]


@pytest.mark.parametrize("make", ESTIMATORS, ids=["exact", "incremental", "inverse_iteration"])
def test_estimator_used_by_two_threads_raises(make: Callable[[], Any]) -> None:
    est = make()
    J = _jacobians(0, 1)[0]
    est.reset(J)
    blocking = _Blocking(J)
    thread = _hold(est.update, blocking)
    try:
        with pytest.raises(ConcurrentUseError, match=r"used by two threads at once; .* give each thread its own"):
            est.update(J)
        with pytest.raises(ConcurrentUseError, match="used by two threads at once"):
            est.reset(J)
    finally:
        blocking.release.set()
        thread.join()
    assert np.all(np.isfinite(est.update(J)))  # usable again once the other thread left


def test_damped_inverse_used_by_two_threads_raises() -> None:
    inv = DampedInverse()
    J = _jacobians(1, 1)[0]
    v = np.ones(6)
    inv.solve(J, v)
    blocking = _Blocking(J)
    thread = _hold(lambda b: inv.solve(b, v), blocking)
    try:
        with pytest.raises(ConcurrentUseError, match=r"DampedInverse: used by two threads at once"):
            inv.solve(J, v)
        with pytest.raises(ConcurrentUseError, match=r"used by two threads at once"):
            inv.reset()
        with pytest.raises(ConcurrentUseError, match=r"used by two threads at once"):
            inv.estimator.update(J)  # the estimator is part of the inverse's state
    finally:
        blocking.release.set()
        thread.join()


def test_decoupled_inverse_used_by_two_threads_raises() -> None:
    dec = DecoupledInverse()
    rng = np.random.default_rng(2)
    J11, J21, J22 = (rng.standard_normal((3, 3)) for _ in range(3))
    v = np.ones(6)
    blocking = _Blocking(J11)
    thread = _hold(lambda b: dec.arm.solve(b, v[:3].copy()), blocking)
    try:
        with pytest.raises(ConcurrentUseError, match="used by two threads at once"):
            dec.solve(J11, J21, J22, v)
    finally:
        blocking.release.set()
        thread.join()


def test_shared_inverse_hammered_by_threads_is_right_or_raises() -> None:
    """Free-running threads on one inverse: every answer is exact, or the call raised.

    ExactSVD + SigmaBand makes dq a function of J and v alone (no memory), so each answer
    can be checked against a private inverse whatever the interleaving.
    """
    shared = DampedInverse(estimator=ExactSVD())
    v = np.linspace(-1.0, 1.0, 6)

    def work(seed: int) -> tuple[int, int]:
        ok = raised = 0
        ref = DampedInverse(estimator=ExactSVD())
        for J in _jacobians(seed, 200):
            try:
                dq = shared.solve(J, v).dq
            except ConcurrentUseError:
                raised += 1
                continue
            np.testing.assert_allclose(dq, ref.solve(J, v).dq, rtol=1e-12, atol=1e-12)
            ok += 1
        return ok, raised

    with ThreadPoolExecutor(4) as pool:
        counts = list(pool.map(work, range(4)))
    assert sum(ok for ok, _ in counts) > 0
    assert sum(ok + raised for ok, raised in counts) == 800


def test_one_inverse_per_thread_equals_single_threaded() -> None:
    mats = _jacobians(3, 100)
    v = np.linspace(1.0, -1.0, 6)

    def run(_: int) -> np.ndarray:
        inv = DampedInverse()  # InverseIteration: stateful, private to this thread
        return np.array([inv.solve(J, v).dq for J in mats])

    expected = run(0)
    with ThreadPoolExecutor(4) as pool:
        results = list(pool.map(run, range(4)))
    for res in results:
        np.testing.assert_array_equal(res, expected)


def test_shared_robot_across_threads_gives_the_sequential_answers() -> None:
    robot = dlsik.load_robot("ur5")
    rng = np.random.default_rng(4)
    qs = rng.uniform(-2.0, 2.0, (8, 6))
    targets = [robot.fk(q) for q in qs]

    def run(k: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        T = targets[k]
        J = robot.jacobian(qs[k])
        res = dlsik.solve_ik(robot, T, timeout=None, seed=k)
        return robot.fk(qs[k]), J, res.q

    expected = [run(k) for k in range(8)]
    with ThreadPoolExecutor(4) as pool:
        results = list(pool.map(run, range(8)))
    for got, exp in zip(results, expected, strict=True):
        for a, b in zip(got, exp, strict=True):
            np.testing.assert_array_equal(a, b)
