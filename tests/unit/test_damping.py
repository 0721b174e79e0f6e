"""Damping schedules (docs/theory.md section 2): laws, closed forms, parameter errors."""

from __future__ import annotations

import math

import numpy as np
import pytest

from dlsik.damping import Constant, Manipulability, OptimalVelocityBound, SigmaBand, VelocityBound
from dlsik.errors import InputError, NonFiniteError, ShapeError


def _band(s: np.ndarray, sched: SigmaBand) -> np.ndarray:
    return np.array([sched.lam2([x]) for x in s])


def test_band_is_zero_outside_and_lam_max_at_zero() -> None:
    sched = SigmaBand(eps=0.04, lam_max=0.04)
    assert sched.lam2([0.04]) == 0.0
    assert sched.lam2([0.5]) == 0.0
    assert sched.lam2([0.0]) == pytest.approx(0.04**2)
    assert sched.lam2([0.02]) == pytest.approx(0.75 * 0.04**2)


def test_band_is_continuous_at_eps_and_monotone() -> None:
    sched = SigmaBand(eps=0.04, lam_max=0.02)
    s = np.linspace(0.0, 0.08, 8001)
    lam2 = _band(s, sched)
    assert np.all(np.diff(lam2) <= 0.0)  # non-increasing in s
    # Lipschitz with constant 2 lam_max^2 / eps: no jump anywhere, in particular at eps
    assert np.max(np.abs(np.diff(lam2))) <= 2 * 0.02**2 / 0.04 * (s[1] - s[0]) * (1 + 1e-9)
    assert sched.lam2([0.04 - 1e-12]) == pytest.approx(0.0, abs=1e-13)


@pytest.mark.parametrize(("eps", "lam_max", "expected"), [(0.04, 0.04, 25.0), (0.04, 0.02, 28.8675)])
def test_band_worst_case_gain_matches_closed_form(eps: float, lam_max: float, expected: float) -> None:
    sched = SigmaBand(eps=eps, lam_max=lam_max)
    assert sched.max_gain == pytest.approx(expected, rel=1e-5)
    # the maximiser: s = eps (wide damping) or s* = lam_max / sqrt(1 - lam_max^2/eps^2)
    s_star = lam_max / np.sqrt(1 - (lam_max / eps) ** 2) if lam_max < eps / np.sqrt(2) else eps
    s = np.concatenate([np.linspace(1e-6, 0.2, 4001), [eps, s_star]])
    gain = s / (s**2 + _band(s, sched))
    assert gain.max() == pytest.approx(sched.max_gain, rel=1e-6)


def test_constant_and_manipulability_laws() -> None:
    assert Constant(0.1).lam2([5.0]) == pytest.approx(0.01)
    sched = Manipulability(w0=0.5, lam0=0.2)
    assert sched.lam2([0.1], w=0.6) == 0.0
    assert sched.lam2([0.1], w=0.25) == pytest.approx(0.04 * 0.25)
    assert sched.lam2([0.1], w=0.0) == pytest.approx(0.04)


def test_velocity_bound_law_pieces() -> None:
    sched = VelocityBound(qd_max=2.0)  # d = |v| / qd_max = 0.5 for |v| = 1
    assert sched.lam2([0.6], v_norm=1.0) == 0.0
    assert sched.lam2([0.3], v_norm=1.0) == pytest.approx(0.3 * 0.2)
    assert sched.lam2([0.1], v_norm=1.0) == pytest.approx(0.0625)
    # per-direction gain s/(s^2 + lam^2) never exceeds 1/d
    for s_min in np.linspace(0.0, 1.0, 101):
        lam2 = sched.lam2([s_min], v_norm=1.0)
        s = np.linspace(max(s_min, 1e-9), 3.0, 1000)
        assert np.all(s / (s**2 + lam2) <= 2.0 * (1 + 1e-12)) or s_min == 0.0


def test_optimal_velocity_bound_secular_equation() -> None:
    s = np.array([2.0, 1.0, 0.01])
    g = np.array([0.1, 0.2, 0.3])
    sched = OptimalVelocityBound(qd_max=1.0)
    mu = sched.lam2(s, g=g)
    assert np.linalg.norm(s * g / (s**2 + mu)) == pytest.approx(1.0, rel=1e-10)
    assert sched.lam2(s, g=np.array([0.1, 0.2, 0.0])) == 0.0  # the pseudoinverse meets the bound


@pytest.mark.parametrize(
    ("make", "match"),
    [
        (lambda: Constant(-0.1), r"lam: expected a number >= 0.0, got -0.1"),
        (lambda: Constant(float("nan")), r"lam: expected a finite number, got nan"),
        (lambda: SigmaBand(eps=0.0, lam_max=0.04), r"eps: expected a number > 0.0, got 0.0"),
        (lambda: SigmaBand(eps=0.04, lam_max=-1.0), r"lam_max: expected a number >= 0.0, got -1.0"),
        (lambda: Manipulability(w0=-1.0, lam0=0.1), r"w0: expected a number > 0.0, got -1.0"),
        (lambda: Manipulability(w0=1.0, lam0=-0.1), r"lam0: expected a number >= 0.0, got -0.1"),
        (lambda: VelocityBound(qd_max=0.0), r"qd_max: expected a number > 0.0, got 0.0"),
        (lambda: OptimalVelocityBound(qd_max=-2.0), r"qd_max: expected a number > 0.0, got -2.0"),
        (lambda: OptimalVelocityBound(qd_max=1.0, rcond=2.0), r"rcond: expected a number <= 1.0, got 2.0"),
        (lambda: SigmaBand(eps="wide"), r"eps: expected a real number, got str 'wide'"),
    ],
)
def test_parameter_errors(make, match: str) -> None:  # noqa: ANN001
    with pytest.raises(InputError, match=match):
        make()


def test_lam2_argument_errors() -> None:
    with pytest.raises(InputError, match=r"sigma_est: expected at least one singular value, got none"):
        SigmaBand().lam2([])
    with pytest.raises(ShapeError, match=r"sigma_est: expected shape \(\*,\), got \(2, 2\)"):
        SigmaBand().lam2(np.ones((2, 2)))
    with pytest.raises(NonFiniteError, match=r"sigma_est: expected finite values, got nan"):
        SigmaBand().lam2([math.nan])
    with pytest.raises(InputError, match=r"v_norm: expected a number >= 0.0, got -1.0"):
        VelocityBound(1.0).lam2([0.1], v_norm=-1.0)
    with pytest.raises(InputError, match=r"g: OptimalVelocityBound needs g = U\^T v"):
        OptimalVelocityBound(1.0).lam2([1.0, 0.5])
    with pytest.raises(ShapeError, match=r"g: expected shape \(2,\), got \(3,\)"):
        OptimalVelocityBound(1.0).lam2([1.0, 0.5], g=[1.0, 2.0, 3.0])
    with pytest.raises(InputError, match=r"sigma_est: expected singular values >= 0, got min -1.0"):
        OptimalVelocityBound(1.0).lam2([1.0, -1.0], g=[1.0, 2.0])


def test_schedules_are_frozen() -> None:
    sched = SigmaBand()
    with pytest.raises(AttributeError, match="cannot assign"):
        sched.eps = 0.1  # type: ignore[misc]
