"""Fuzz the numeric API: any finite or non-finite input gives finite results within their
documented bounds, or raises from the DlsikError tree. Nothing else (no NaN, no inf, no bare
numpy/numba exception).

Deterministic in CI (``derandomize=True``, a fixed number of examples). ``DLSIK_FUZZ=long``
(``make fuzz``) runs many more examples with fresh random seeds.
"""

from __future__ import annotations

import math

import os
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import dlsik
from dlsik import DampedInverse, DlsikError
from dlsik.damping import Constant, Manipulability, OptimalVelocityBound, SigmaBand, VelocityBound
from dlsik.inverse import pinv, sdls_step
from dlsik.singular import ExactSVD, IncrementalSVD, InverseIteration
from dlsik.spatial import exp_so3, matrix_from_quat, rot_axis_angle

LONG = os.environ.get("DLSIK_FUZZ", "") == "long"
FUZZ = settings(
    max_examples=3000 if LONG else 60,
    derandomize=not LONG,
    deadline=None,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)

# numbers from the whole float64 range, with the special values and extremes on purpose
ANY = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True, width=64),
    st.sampled_from([0.0, -0.0, 1e-320, -1e-310, 1e-300, 1e300, -1e308, 1.7e308, np.nan, np.inf, -np.inf]),
    st.floats(-10.0, 10.0),
)
SCALE = st.sampled_from([1e-320, 1e-300, 1e-200, 1e-60, 1e-8, 1.0, 1e8, 1e60, 1e200, 1e300, 1e308])
FINITE_MAX = 1.7976931348623157e308


@st.composite
def matrices(draw: st.DrawFn, rows: int | None = None) -> np.ndarray:
    """An m x n matrix: a unit-scale part times a scale, often rank-deficient, sometimes poisoned."""
    m = rows if rows is not None else draw(st.integers(1, 7))
    n = draw(st.integers(1, 7))
    base = np.array(draw(st.lists(st.floats(-1.0, 1.0), min_size=m * n, max_size=m * n))).reshape(m, n)
    if draw(st.booleans()) and n > 1:
        base[:, -1] = base[:, 0]  # rank loss
    J = base * draw(SCALE)
    if draw(st.integers(0, 5)) == 0:
        J[draw(st.integers(0, m - 1)), draw(st.integers(0, n - 1))] = draw(ANY)
    return J


@st.composite
def vectors(draw: st.DrawFn, size: int) -> np.ndarray:
    v = np.array(draw(st.lists(st.floats(-1.0, 1.0), min_size=size, max_size=size))) * draw(SCALE)
    if draw(st.integers(0, 5)) == 0:
        v[draw(st.integers(0, size - 1))] = draw(ANY)
    return v


SCHEDULES: list[Callable[[float, float], Any]] = [
    lambda a, b: Constant(a),
    lambda a, b: SigmaBand(a, b),
    lambda a, b: Manipulability(a, b),
    lambda a, b: VelocityBound(a),
    lambda a, b: OptimalVelocityBound(a),
]
PARAM = st.one_of(ANY, st.sampled_from([0.04, 0.1, 1.0, 2.6]))
ESTIMATORS: list[Callable[[], Any]] = [ExactSVD, IncrementalSVD, InverseIteration, lambda: InverseIteration(2)]


def _finite(x: Any) -> bool:
    return bool(np.all(np.abs(np.asarray(x, dtype=float)) <= FINITE_MAX))


def _norm(x: np.ndarray) -> float:
    """|x| without overflow of the squares (inf only when |x| itself exceeds float64)."""
    big = float(np.abs(x).max(initial=0.0))
    return 0.0 if big == 0.0 else big * float(np.linalg.norm(x / big))


def _attempt(fn: Callable[[], Any]) -> Any:
    """fn(), or None when it raised from the DlsikError tree (any other exception fails the test)."""
    try:
        return fn()
    except DlsikError:
        return None


@FUZZ
@given(st.integers(0, 4), PARAM, PARAM, st.integers(0, 3), st.sampled_from(["isotropic", "filtered"]),
       st.data())
def test_damped_solve_is_finite_and_bounded_or_raises(kind: int, a: float, b: float, est: int, mode: str,
                                                     data: st.DataObject) -> None:
    inv = _attempt(lambda: DampedInverse(SCHEDULES[kind](a, b), ESTIMATORS[est](), mode=mode))
    if inv is None:
        return
    J = data.draw(matrices())
    for v in (data.draw(vectors(J.shape[0])), data.draw(vectors(J.shape[0]))):  # twice: the state
        step = _attempt(lambda: inv.solve(J, v))
        if step is None:
            continue
        assert step.dq.shape == (J.shape[1],)
        assert _finite(step.dq) and _finite(step.sigma_est) and _finite(step.lam2)
        assert step.lam2 >= 0.0 and np.all(step.sigma_est >= 0.0)
        if mode == "isotropic" and step.lam2 > 0.0:
            # every gain s / (s^2 + lam^2) <= 1 / (2 lam): |dq| <= |v| / (2 lam), multiplied out so that
            # a tiny lam with |v| near 1e308 does not overflow the bound (Python floats: no warning)
            two_lam = 2.0 * math.sqrt(float(step.lam2))
            assert _norm(step.dq) * two_lam <= _norm(v) * (1.0 + 1e-6) + 1e-300


@FUZZ
@given(st.integers(0, 3), st.data())
def test_estimators_return_finite_values_or_raise(est: int, data: st.DataObject) -> None:
    estimator = ESTIMATORS[est]()
    for _ in range(2):
        J = data.draw(matrices())
        s = _attempt(lambda: estimator.update(J))
        if s is not None:
            assert s.ndim == 1 and 1 <= s.size <= min(J.shape)
            assert _finite(s) and np.all(s >= 0.0) and np.all(np.diff(s) >= 0.0)


@FUZZ
@given(st.integers(0, 4), PARAM, PARAM, st.lists(ANY, min_size=1, max_size=6), ANY, ANY)
def test_schedules_give_a_finite_damping_or_raise(kind: int, a: float, b: float, sigma: list[float],
                                                  v_norm: float, w: float) -> None:
    schedule = _attempt(lambda: SCHEDULES[kind](a, b))
    if schedule is None:
        return
    g = np.ones(len(sigma))
    lam2 = _attempt(lambda: schedule.lam2(sigma, v_norm=v_norm, w=w, g=g))
    if lam2 is not None:
        assert 0.0 <= lam2 <= FINITE_MAX


def _is_rotation(R: np.ndarray) -> bool:
    return bool(np.allclose(R @ R.T, np.eye(3), atol=1e-9) and abs(np.linalg.det(R) - 1.0) < 1e-9)


@FUZZ
@given(st.lists(ANY, min_size=4, max_size=4), st.lists(ANY, min_size=3, max_size=3), ANY)
def test_rotations_are_rotations_or_raise(quat: list[float], w: list[float], angle: float) -> None:
    for fn in (lambda: matrix_from_quat(quat), lambda: exp_so3(w), lambda: rot_axis_angle(w, angle)):
        R = _attempt(fn)
        if R is not None:
            assert _is_rotation(R)


@FUZZ
@given(st.data())
def test_pinv_and_sdls_are_finite_or_raise(data: st.DataObject) -> None:
    J = data.draw(matrices())
    P = _attempt(lambda: pinv(J))
    if P is not None:
        assert P.shape == (J.shape[1], J.shape[0]) and _finite(P)
    e = data.draw(vectors(J.shape[0]))
    dq = _attempt(lambda: sdls_step(J, e))
    if dq is not None:
        assert dq.shape == (J.shape[1],) and _finite(dq)
        assert np.abs(dq).max(initial=0.0) <= np.pi / 4 * (1.0 + 1e-12)


@pytest.fixture(scope="module")
def ur5() -> dlsik.Robot:
    return dlsik.load_robot("ur5")


@settings(FUZZ, max_examples=300 if LONG else 15)
@given(st.sampled_from([3, 7]), st.lists(ANY, min_size=7, max_size=7), st.booleans(), st.data())
def test_solve_ik_is_finite_within_limits_or_raises(ur5: dlsik.Robot, size: int, values: list[float],
                                                    xyzw: bool, data: st.DataObject) -> None:
    target = np.array(values[:size])
    if data.draw(st.booleans()):
        target[:3] = np.clip(np.nan_to_num(target[:3]), -1.0, 1.0)  # often a reachable-sized position
    res = _attempt(lambda: dlsik.solve_ik(ur5, target, timeout=None, restarts=2, xyzw=xyzw))
    if res is None:
        return
    assert _finite(res.q) and _finite(res.position_error) and _finite(res.rotation_error)
    assert np.all(res.q >= ur5.lower) and np.all(res.q <= ur5.upper)
    if res.success:
        assert res.position_error <= 1e-5 and res.rotation_error <= 1e-4
