"""The damped inverse (docs/theory.md sections 1 and 3): exactness, weights, filtering, errors."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import dlsik
from dlsik.damping import Constant, OptimalVelocityBound, SigmaBand, VelocityBound
from dlsik.errors import InputError, NonFiniteError, ShapeError, UnknownNameError
from dlsik.singular import ExactSVD, IncrementalSVD, InverseIteration


def _orthogonal(rng: np.random.Generator, k: int) -> np.ndarray:
    q, r = np.linalg.qr(rng.standard_normal((k, k)))
    return q * np.sign(np.diag(r))


def _matrix(s: list[float], seed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    U, V = _orthogonal(rng, len(s)), _orthogonal(rng, len(s))
    return np.ascontiguousarray((U * np.array(s)) @ V.T), U, V


ESTIMATORS = [ExactSVD, IncrementalSVD, lambda: InverseIteration(1), lambda: InverseIteration(2)]


def test_defaults_and_step_fields() -> None:
    inv = dlsik.DampedInverse()
    assert inv.schedule == SigmaBand(eps=0.04, lam_max=0.04)
    assert isinstance(inv.estimator, InverseIteration) and inv.estimator.count == 2
    J, _, _ = _matrix([2.0, 1.5, 1.0, 0.7, 0.3, 0.02])
    step = inv.solve(J, np.ones(6))
    assert step.lam2 == pytest.approx(0.04**2 * (1 - (0.02 / 0.04) ** 2))
    assert step.sigma_min_est == pytest.approx(0.02) and step.sigma_est.shape == (2,)
    assert step.sigma_min_exact is None and step.lam == pytest.approx(np.sqrt(step.lam2))
    with pytest.raises(dataclasses.FrozenInstanceError):
        step.lam2 = 0.0  # type: ignore[misc]
    exact = dlsik.DampedInverse(estimator=ExactSVD()).solve(J, np.ones(6))
    assert exact.sigma_min_exact == pytest.approx(0.02)


@pytest.mark.parametrize("make", ESTIMATORS)
def test_damped_solution_matches_the_svd_formula(make) -> None:  # noqa: ANN001
    J, U, V = _matrix([2.0, 1.5, 1.0, 0.7, 0.03, 0.01])
    v = np.arange(1.0, 7.0)
    for _ in range(3):  # repeated solves reuse the estimator's state and factorisation
        step = dlsik.DampedInverse(SigmaBand(0.04, 0.04), make()).solve(J, v)
        s = np.array([2.0, 1.5, 1.0, 0.7, 0.03, 0.01])
        ref = V @ (s / (s**2 + step.lam2) * (U.T @ v))
        np.testing.assert_allclose(step.dq, ref, rtol=1e-9)


def test_inverse_iteration_shares_the_factorisation_outside_the_band() -> None:
    J, _, _ = _matrix([2.0, 1.5, 1.0, 0.7, 0.3, 0.2])
    inv = dlsik.DampedInverse()
    inv.solve(J, np.ones(6))
    inv.solve(J, np.ones(6))
    assert inv.last_path == "shared"


@pytest.mark.parametrize("shape", [(6, 6), (6, 7), (6, 3), (3, 6), (2, 2), (1, 1), (1, 4), (4, 1)])
def test_any_shape_zero_matrix_gives_zero(shape: tuple[int, int]) -> None:
    for sched in (SigmaBand(), Constant(0.0), VelocityBound(1.0), OptimalVelocityBound(1.0)):
        for make in ESTIMATORS:
            step = dlsik.DampedInverse(sched, make()).solve(np.zeros(shape), np.ones(shape[0]))
            assert step.dq.shape == (shape[1],)
            np.testing.assert_array_equal(step.dq, np.zeros(shape[1]))
            assert np.all(np.isfinite(step.sigma_est))


def test_zero_damping_at_rank_loss_takes_the_pseudoinverse_path() -> None:
    J, _, _ = _matrix([2.0, 1.5, 1.0, 0.7, 0.3, 0.0])
    v = np.ones(6)
    inv = dlsik.DampedInverse(Constant(0.0))
    step = inv.solve(J, v)
    np.testing.assert_allclose(step.dq, dlsik.pinv(J) @ v, rtol=1e-9, atol=1e-12)
    assert inv.last_path == "svd" and inv.fallbacks == 1


def test_redundant_and_short_tasks_give_least_squares_solutions() -> None:
    rng = np.random.default_rng(5)
    for shape in ((6, 7), (3, 7), (6, 4), (2, 3)):
        J = rng.standard_normal(shape)
        v = rng.standard_normal(shape[0])
        step = dlsik.DampedInverse(Constant(0.0)).solve(J, v)
        np.testing.assert_allclose(step.dq, np.linalg.lstsq(J, v, rcond=None)[0], rtol=1e-9, atol=1e-12)


def test_weighted_residual_lies_along_w_inverse_u_m() -> None:
    J, _, _ = _matrix([2.0, 1.5, 1.0, 0.7, 0.3, 0.005], seed=2)
    w = np.array([1.0, 1.0, 1.0, 0.2, 0.2, 0.2])
    v = np.random.default_rng(6).standard_normal(6)
    step = dlsik.DampedInverse(SigmaBand(0.04, 0.04), ExactSVD(), weights=w).solve(J, v)
    Jt = w[:, None] * J
    Ut, st, _ = np.linalg.svd(Jt)
    assert step.sigma_min_exact == pytest.approx(st[-1])  # the schedule ran on Jt
    residual = v - J @ step.dq
    ref = (1.0 / w) * (Ut @ (step.lam2 / (st**2 + step.lam2) * (Ut.T @ (w * v))))
    np.testing.assert_allclose(residual, ref, rtol=1e-8, atol=1e-12)
    direction = (1.0 / w) * Ut[:, -1]
    cosine = abs(residual @ direction) / (np.linalg.norm(residual) * np.linalg.norm(direction))
    assert cosine > 0.999


def test_zero_task_weight_ignores_the_coordinate_and_zero_joint_weight_freezes() -> None:
    rng = np.random.default_rng(7)
    J = rng.standard_normal((6, 7))
    v = rng.standard_normal(6)
    inv = dlsik.DampedInverse(weights=[1, 1, 1, 1, 1, 0], joint_weights=[1, 1, 0, 1, 1, 1, 2])
    a = inv.solve(J, v)
    v2 = v.copy()
    v2[5] += 100.0
    b = inv.solve(J, v2)
    np.testing.assert_allclose(a.dq, b.dq, rtol=1e-12, atol=1e-14)
    assert a.dq[2] == 0.0
    keep = [0, 1, 3, 4, 5, 6]
    r = (J @ a.dq - v)[:5]
    assert np.linalg.norm(r) < 1e-9  # 5 rows, 6 free joints: the weighted task is met
    assert np.all(np.isfinite(a.dq[keep]))
    # a frozen joint on a square arm leaves a tall 6 x 5 problem: least squares, no damping
    sq = rng.standard_normal((6, 6))
    frozen = dlsik.DampedInverse(joint_weights=[1, 1, 1, 0, 1, 1]).solve(sq, v)
    ref = np.linalg.lstsq(np.delete(sq, 3, axis=1), v, rcond=None)[0]
    np.testing.assert_allclose(np.delete(frozen.dq, 3), ref, rtol=1e-9)
    assert frozen.dq[3] == 0.0 and frozen.lam2 == 0.0


def test_filtered_mode_leaves_well_conditioned_directions_exact() -> None:
    s = [2.0, 1.5, 1.0, 0.7, 0.03, 0.01]
    J, U, _ = _matrix(s, seed=8)
    v = np.random.default_rng(9).standard_normal(6)
    for beta, tol in ((0.0, 1e-12), (1e-3, 1e-5)):
        for make in (ExactSVD, lambda: InverseIteration(2)):
            step = dlsik.DampedInverse(SigmaBand(0.04, 0.04), make(), mode="filtered", beta=beta).solve(J, v)
            g = U.T @ (v - J @ step.dq)
            assert np.max(np.abs(g[:4])) < tol * np.linalg.norm(v)  # outside the band: exact
            assert np.all(np.abs(g[4:]) > 1e-3 * np.abs(U.T @ v)[4:])  # inside: damped
    iso = dlsik.DampedInverse(SigmaBand(0.04, 0.04), ExactSVD()).solve(J, v)
    assert np.max(np.abs((U.T @ (v - J @ iso.dq))[:4])) > 1e-4  # isotropic damping touches all


def test_velocity_bound_schedules_meet_the_bound_near_singularity() -> None:
    J, _, _ = _matrix([2.0, 1.5, 1.0, 0.7, 0.3, 1e-4])
    v = np.ones(6)
    for sched in (VelocityBound(2.0), OptimalVelocityBound(2.0)):
        step = dlsik.DampedInverse(sched, ExactSVD()).solve(J, v)
        assert np.linalg.norm(step.dq) <= 2.0 * (1 + 1e-9)


def test_input_coercion_and_reset() -> None:
    inv = dlsik.DampedInverse(Constant(0.0))
    J = np.asfortranarray(np.diag([1.0, 2.0, 4.0]))
    np.testing.assert_allclose(inv.solve(J, [1, 2, 4]).dq, [1.0, 1.0, 1.0])
    np.testing.assert_allclose(inv.solve([[2]], [1]).dq, [0.5])
    inv.reset()
    np.testing.assert_allclose(inv.solve(np.eye(2, dtype=np.float32), np.ones(2)).dq, [1.0, 1.0])


def test_decoupled_solve_matches_the_full_inverse() -> None:
    rng = np.random.default_rng(10)
    J11, J21, J22 = (rng.standard_normal((3, 3)) for _ in range(3))
    v = rng.standard_normal(6)
    dec = dlsik.inverse.DecoupledInverse(dlsik.DampedInverse(Constant(0.0)), dlsik.DampedInverse(Constant(0.0)))
    step = dec.solve(J11, J21, J22, v)
    full = np.block([[J11, np.zeros((3, 3))], [J21, J22]])
    np.testing.assert_allclose(step.dq, np.linalg.solve(full, v), rtol=1e-9)
    J22s = J22.copy()
    J22s[:, 2] = J22s[:, 0]  # wrist singular: only the wrist block is damped
    damped = dlsik.inverse.DecoupledInverse().solve(J11, J21, J22s, v)
    assert damped.arm.lam2 == 0.0 and damped.wrist.lam2 > 0.0
    assert np.all(np.isfinite(damped.dq)) and damped.sigma_min_est < 1e-8


def test_pinv_and_sdls() -> None:
    rng = np.random.default_rng(11)
    J = rng.standard_normal((6, 7))
    np.testing.assert_allclose(dlsik.pinv(J), np.linalg.pinv(J), rtol=1e-9, atol=1e-12)
    np.testing.assert_array_equal(dlsik.pinv(np.zeros((2, 3))), np.zeros((3, 2)))
    Js, _, _ = _matrix([2.0, 1.0, 1e-14])
    assert np.linalg.norm(dlsik.pinv(Js)) < 2.0  # the tiny value is truncated
    e = 1e-3 * rng.standard_normal(6)
    Jq = rng.standard_normal((6, 6))
    np.testing.assert_allclose(dlsik.inverse.sdls_step(Jq, e), np.linalg.solve(Jq, e), rtol=1e-9)
    big = dlsik.inverse.sdls_step(Js @ np.eye(3), np.array([1.0, 1.0, 1.0]), gamma_max=0.5)
    assert np.max(np.abs(big)) <= 0.5 + 1e-12


def test_error_messages() -> None:
    inv = dlsik.DampedInverse()
    with pytest.raises(NonFiniteError, match=r"J: expected finite values, got inf at index \(1, 1\)"):
        inv.solve(np.diag([1.0, np.inf]), np.ones(2))
    with pytest.raises(NonFiniteError, match=r"v: expected finite values, got nan at index 0"):
        inv.solve(np.eye(2), np.array([np.nan, 1.0]))
    with pytest.raises(ShapeError, match=r"v: expected shape \(2,\), got \(3,\)"):
        inv.solve(np.eye(2), np.ones(3))
    with pytest.raises(ShapeError, match=r"J: expected shape \(\*, \*\), got \(2,\)"):
        inv.solve(np.ones(2), np.ones(2))
    with pytest.raises(ShapeError, match=r"J: expected at least one row and one column, got shape \(0, 2\)"):
        inv.solve(np.zeros((0, 2)), np.zeros(0))
    with pytest.raises(ShapeError, match=r"J: expected 6 rows to match weights, got 3"):
        dlsik.DampedInverse(weights=np.ones(6)).solve(np.eye(3), np.ones(3))
    with pytest.raises(ShapeError, match=r"J: expected 3 columns to match joint_weights, got 2"):
        dlsik.DampedInverse(joint_weights=np.ones(3)).solve(np.eye(2), np.ones(2))
    with pytest.raises(InputError, match=r"weights: expected a non-empty 1-D array of weights >= 0, got \[1.0, -1.0\]"):
        dlsik.DampedInverse(weights=[1.0, -1.0])
    with pytest.raises(InputError, match=r"joint_weights: expected at least one positive weight, got \[0.0, 0.0\]"):
        dlsik.DampedInverse(joint_weights=[0.0, 0.0])
    with pytest.raises(UnknownNameError, match=r"unknown mode 'fast'; expected one of: isotropic, filtered"):
        dlsik.DampedInverse(mode="fast")  # type: ignore[arg-type]
    with pytest.raises(InputError, match=r"mode='filtered' needs a schedule with a per-direction law"):
        dlsik.DampedInverse(VelocityBound(1.0), mode="filtered")
    with pytest.raises(InputError, match=r"schedule: expected a dlsik.damping schedule, got float"):
        dlsik.DampedInverse(0.04)  # type: ignore[arg-type]
    with pytest.raises(InputError, match=r"estimator: expected a dlsik.singular estimator, got str"):
        dlsik.DampedInverse(estimator="svd")  # type: ignore[arg-type]
    with pytest.raises(InputError, match=r"beta: expected a number >= 0.0, got -1.0"):
        dlsik.DampedInverse(beta=-1.0)
    with pytest.raises(InputError, match=r"rcond: expected a number <= 1.0, got 2.0"):
        dlsik.pinv(np.eye(2), rcond=2.0)
    with pytest.raises(InputError, match=r"block: expected a divisor of the 6 rows of J, got 4"):
        dlsik.inverse.sdls_step(np.eye(6), np.ones(6), block=4)
    with pytest.raises(InputError, match=r"gamma_max: expected a number > 0.0, got 0.0"):
        dlsik.inverse.sdls_step(np.eye(6), np.ones(6), gamma_max=0.0)
    with pytest.raises(ShapeError, match=r"J21: expected shape \(3, 3\), got \(3, 2\)"):
        dlsik.inverse.DecoupledInverse().solve(np.eye(3), np.ones((3, 2)), np.eye(3), np.ones(6))
    with pytest.raises(InputError, match=r"rcond: expected a number >= 0.0, got -1.0"):
        dlsik.DampedInverse(rcond=-1.0)
    with pytest.raises(ShapeError, match=r"weights: expected shape \(\*,\), got \(2, 3\)"):
        dlsik.DampedInverse(weights=np.ones((2, 3)))
    with pytest.raises(ShapeError, match=r"J: expected at least one row and one column, got shape \(2, 0\)"):
        dlsik.pinv(np.zeros((2, 0)))
    with pytest.raises(ShapeError, match=r"J: expected at least one row and one column, got shape \(0, 0\)"):
        dlsik.inverse.sdls_step(np.zeros((0, 0)), np.zeros(0))
    with pytest.raises(ShapeError, match=r"e: expected shape \(6,\), got \(5,\)"):
        dlsik.inverse.sdls_step(np.eye(6), np.ones(5))
    with pytest.raises(ShapeError, match=r"J11, J22: expected at least one column each, got \(3, 0\) and \(3, 3\)"):
        dlsik.inverse.DecoupledInverse().solve(np.zeros((3, 0)), np.zeros((3, 0)), np.eye(3), np.ones(6))
    with pytest.raises(ShapeError, match=r"v: expected shape \(6,\), got \(3,\)"):
        dlsik.inverse.DecoupledInverse().solve(np.eye(3), np.eye(3), np.eye(3), np.ones(3))
    with pytest.raises(InputError, match=r"arm: expected a DampedInverse, got int"):
        dlsik.inverse.DecoupledInverse(arm=3)  # type: ignore[arg-type]
    with pytest.raises(InputError, match=r"wrist: expected its own estimator, got the arm's"):
        est = InverseIteration(2)
        dlsik.inverse.DecoupledInverse(dlsik.DampedInverse(estimator=est), dlsik.DampedInverse(estimator=est))


@pytest.mark.parametrize("scale", [1e-300, 1e-150, 1e-45, 1e45, 1e150, 1e300])
def test_extreme_scales_stay_finite(scale: float) -> None:
    rng = np.random.default_rng(12)
    J = scale * rng.standard_normal((6, 6))
    v = rng.standard_normal(6)
    exact = np.sort(np.linalg.svd(J, compute_uv=False))
    for make in ESTIMATORS:
        for sched in (SigmaBand(), Constant(0.0), VelocityBound(1.0), OptimalVelocityBound(1.0)):
            inv = dlsik.DampedInverse(sched, make())
            for _ in range(2):
                step = inv.solve(J, v)
                assert np.all(np.isfinite(step.dq)) and np.isfinite(step.lam2)
                np.testing.assert_allclose(step.sigma_est, exact[: step.sigma_est.shape[0]], rtol=1e-8)
            if isinstance(sched, (VelocityBound, OptimalVelocityBound)):
                assert np.linalg.norm(step.dq) <= 1.0 + 1e-9
        est = make()
        est.reset(J)
        values = est.update(J * 1.001)
        np.testing.assert_allclose(values, 1.001 * exact[: values.shape[0]], rtol=1e-6)
