"""The kernels' sine and cosine (dlsik.model._trig) against the C library's."""

from __future__ import annotations

import math

import numba as nb
import numpy as np
import pytest

import dlsik
from dlsik.model._trig import TRIG_MAX, sincos, sincos_any


@nb.njit(cache=False)
def _table(x: np.ndarray, wide: bool) -> tuple[np.ndarray, np.ndarray]:
    s, c = np.empty_like(x), np.empty_like(x)
    for i in range(x.shape[0]):
        s[i], c[i] = sincos_any(x[i]) if wide else sincos(x[i])
    return s, c


def _errors(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    s, c = _table(x, False)
    return np.abs(s - np.sin(x)), np.abs(c - np.cos(x))


@pytest.mark.parametrize("width", [1.0, 4.0, 100.0, TRIG_MAX])
def test_within_one_ulp_of_the_c_library(width: float) -> None:
    x = np.random.default_rng(0).uniform(-width, width, 100_000)
    err_s, err_c = _errors(x)
    assert np.all(err_s <= np.spacing(np.abs(np.sin(x))))
    assert np.all(err_c <= np.spacing(np.abs(np.cos(x))))


def test_next_to_the_zeros_the_absolute_error_is_tiny() -> None:
    """At k pi/2 (+ a little) the result is tiny, so ulps mislead: the absolute error counts."""
    rng = np.random.default_rng(1)
    k = rng.integers(-600_000, 600_000, 50_000)
    x = np.concatenate([k * (np.pi / 2), k * (np.pi / 2) + rng.uniform(-1e-6, 1e-6, k.size)])
    err_s, err_c = _errors(x)
    assert max(err_s.max(), err_c.max()) < 1e-20


def test_signed_zero_and_tiny_arguments() -> None:
    x = np.array([0.0, -0.0, 1e-300, -5e-324])
    s, c = _table(x, False)
    np.testing.assert_array_equal(s, x)
    assert np.signbit(s[1]) and np.all(c == 1.0)


def test_beyond_the_reduction_range_the_c_library_is_used() -> None:
    x = np.array([TRIG_MAX * 1.5, -3e9, 1e300])
    s, c = _table(x, True)
    np.testing.assert_array_equal(s, [math.sin(v) for v in x])
    np.testing.assert_array_equal(c, [math.cos(v) for v in x])


def test_a_continuous_joint_far_beyond_the_range_gives_the_same_pose() -> None:
    """q and q + 2 pi m (m ~ 3e5): the kernels take the C library's path for the large angle."""
    robot = dlsik.load_robot("ur5")
    q = robot.random_configurations(1, seed=3)[0]
    big = q.copy()
    big[5] += 2 * np.pi * 318_310  # ~2e6 rad, beyond TRIG_MAX
    T, J = robot.fk_jacobian(q)
    Tb, Jb = robot.fk_jacobian(big)
    np.testing.assert_allclose(Tb, T, atol=1e-9)  # the sum itself rounds to ~2e6 * 1e-16 rad
    np.testing.assert_allclose(Jb, J, atol=1e-9)
