"""Properties of the damped inverse on matrices sampled near singularity on purpose."""

from __future__ import annotations

import numpy as np
from _near_singular import near_singular, with_singular_values
from hypothesis import given, settings
from hypothesis import strategies as st

import dlsik
from dlsik.damping import Constant, OptimalVelocityBound, SigmaBand, VelocityBound
from dlsik.singular import ExactSVD, IncrementalSVD, InverseIteration

SETTINGS = settings(derandomize=True, deadline=None, max_examples=60)


def _estimators() -> list:
    return [ExactSVD(), IncrementalSVD(), InverseIteration(1), InverseIteration(2)]


@SETTINGS
@given(near_singular(), st.sampled_from([1e-3, 0.01, 0.04, 0.3]))
def test_dq_bounded_by_v_over_two_lambda(case: tuple[np.ndarray, np.ndarray], lam: float) -> None:
    J, v = case
    for est in _estimators():
        step = dlsik.DampedInverse(Constant(lam), est).solve(J, v)
        assert np.all(np.isfinite(step.dq))
        assert np.linalg.norm(step.dq) <= np.linalg.norm(v) / (2 * lam) * (1 + 1e-9) + 1e-300


@SETTINGS
@given(near_singular())
def test_band_damping_bounded_and_finite(case: tuple[np.ndarray, np.ndarray]) -> None:
    J, v = case
    for est in _estimators():
        for mode in ("isotropic", "filtered"):
            step = dlsik.DampedInverse(SigmaBand(0.04, 0.04), est, mode=mode).solve(J, v)
            assert np.all(np.isfinite(step.dq)) and np.all(np.isfinite(step.sigma_est))
            if step.lam2 > 0.0 and mode == "isotropic":
                bound = np.linalg.norm(v) / (2 * np.sqrt(step.lam2))
                assert np.linalg.norm(step.dq) <= bound * (1 + 1e-9)


@SETTINGS
@given(near_singular())
def test_zero_damping_is_the_truncated_pseudoinverse(case: tuple[np.ndarray, np.ndarray]) -> None:
    J, v = case
    step = dlsik.DampedInverse(Constant(0.0), InverseIteration(2)).solve(J, v)
    ref = dlsik.pinv(J) @ v
    assert np.all(np.isfinite(step.dq))
    scale = max(1.0, np.linalg.norm(ref))
    s = np.linalg.svd(J, compute_uv=False)
    # above s_min = 1e-4 |J|_F the Cholesky path is used, which squares the condition number
    cond = s[0] / s[-1] if s[-1] > 1e-4 * np.linalg.norm(J) else 1.0
    assert np.linalg.norm(step.dq - ref) <= (1e-9 + 1e-15 * cond**2) * scale


@SETTINGS
@given(st.integers(1, 7), st.integers(1, 7), st.integers(0, 2**31 - 1))
def test_full_rank_zero_damping_equals_lstsq(m: int, n: int, seed: int) -> None:
    rng = np.random.default_rng(seed)
    s = np.sort(rng.uniform(0.3, 3.0, min(m, n)))[::-1]
    J = with_singular_values(rng, m, n, s)
    v = rng.standard_normal(m)
    ref = np.linalg.lstsq(J, v, rcond=None)[0]
    for est in _estimators():
        step = dlsik.DampedInverse(SigmaBand(0.04, 0.04), est).solve(J, v)
        assert step.lam2 == 0.0
        np.testing.assert_allclose(step.dq, ref, rtol=1e-9, atol=1e-11)
    if m == n:
        np.testing.assert_allclose(step.dq, np.linalg.solve(J, v), rtol=1e-9, atol=1e-11)


@SETTINGS
@given(near_singular(), st.sampled_from([0.05, 0.5, 2.0]))
def test_velocity_bounds_are_met(case: tuple[np.ndarray, np.ndarray], qd_max: float) -> None:
    J, v = case
    for sched in (VelocityBound(qd_max), OptimalVelocityBound(qd_max)):
        step = dlsik.DampedInverse(sched, ExactSVD()).solve(J, v)
        assert np.linalg.norm(step.dq) <= qd_max * (1 + 1e-9)


def _dq_norm(J: np.ndarray, v: np.ndarray, lam2: float) -> float:
    U, s, Vt = np.linalg.svd(J, full_matrices=False)
    keep = s > 1e-10 * s[0] if lam2 == 0.0 else s > 0.0
    g = U.T @ v
    return float(np.linalg.norm((s[keep] / (s[keep] ** 2 + lam2)) * g[keep]))


@SETTINGS
@given(near_singular(), st.sampled_from([0.05, 0.5, 2.0]))
def test_optimal_bound_uses_the_least_damping(case: tuple[np.ndarray, np.ndarray], qd_max: float) -> None:
    J, v = case
    step = dlsik.DampedInverse(OptimalVelocityBound(qd_max), ExactSVD()).solve(J, v)
    if _dq_norm(J, v, 0.0) <= qd_max:
        assert step.lam2 == 0.0
        return
    lo, hi = 0.0, 1.0
    while _dq_norm(J, v, hi) > qd_max:
        hi *= 4.0
    for _ in range(200):  # bisection on the monotone |dq(lam2)|
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if _dq_norm(J, v, mid) > qd_max else (lo, mid)
    assert abs(step.lam2 - hi) <= 1e-7 * hi + 1e-15
    fixed = dlsik.DampedInverse(VelocityBound(qd_max), ExactSVD()).solve(J, v)
    assert step.lam2 <= fixed.lam2 * (1 + 1e-9) + 1e-15


@SETTINGS
@given(near_singular(), st.integers(0, 2**31 - 1), st.sampled_from([0.01, 0.04]))
def test_weighted_bound_and_residual(case: tuple[np.ndarray, np.ndarray], seed: int, lam: float) -> None:
    J, v = case
    m, n = J.shape
    rng = np.random.default_rng(seed)
    w = rng.uniform(0.1, 2.0, m)
    wq = rng.uniform(0.5, 2.0, n)
    step = dlsik.DampedInverse(Constant(lam), InverseIteration(2), weights=w, joint_weights=wq).solve(J, v)
    assert np.linalg.norm(wq * step.dq) <= np.linalg.norm(w * v) / (2 * lam) * (1 + 1e-9) + 1e-300
    # W (v - J dq) = sum_i lam^2 / (s_i^2 + lam^2) (u_i^T W v) u_i over the SVD of Jt = W J Wq^-1
    Jt = (w[:, None] * J) / wq[None, :]
    U, s, _ = np.linalg.svd(Jt)
    s_full = np.zeros(m)
    s_full[: s.shape[0]] = s
    ref = U @ (lam**2 / (s_full**2 + lam**2) * (U.T @ (w * v)))
    np.testing.assert_allclose(w * (v - J @ step.dq), ref, rtol=1e-7, atol=1e-9 * max(1.0, np.linalg.norm(v)))


@SETTINGS
@given(near_singular())
def test_filtered_mode_is_exact_outside_the_band(case: tuple[np.ndarray, np.ndarray]) -> None:
    J, v = case
    step = dlsik.DampedInverse(SigmaBand(0.04, 0.04), ExactSVD(), mode="filtered", beta=0.0).solve(J, v)
    U, s, _ = np.linalg.svd(J, full_matrices=False)
    g = U.T @ (v - J @ step.dq)
    outside = s >= 0.04
    assert np.all(np.abs(g[outside]) <= 1e-8 * max(1.0, np.linalg.norm(v)))
