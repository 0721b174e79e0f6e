"""The numeric boundary: layouts, extreme values and parameters (issue 10, items 4, 7, 9, 10)."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

import dlsik
from dlsik import DampedInverse, InputError, RangeError
from dlsik.damping import Constant, Manipulability, OptimalVelocityBound, SigmaBand, VelocityBound
from dlsik.inverse import _kernels as IK
from dlsik.singular import ExactSVD, IncrementalSVD, InverseIteration
from dlsik.singular import estimators as E
from dlsik.spatial import exp_so3, matrix_from_quat, rot_x

ESTIMATORS: list[Callable[[], Any]] = [ExactSVD, IncrementalSVD, lambda: InverseIteration(2)]


def _layouts(A: np.ndarray) -> list[Any]:
    """The same values as read-only, Fortran-ordered, strided, int-typed (when integral) and list."""
    ro = A.copy()
    ro.setflags(write=False)
    wide = np.zeros((A.shape[0], 2 * A.shape[-1])) if A.ndim == 2 else np.zeros(2 * A.shape[0])
    wide[..., ::2] = A
    return [ro, np.asfortranarray(A), wide[..., ::2], A.tolist()]


def test_every_layout_gives_the_same_answer_and_no_new_compiled_signature() -> None:
    rng = np.random.default_rng(0)
    J = rng.standard_normal((6, 6))
    v = rng.standard_normal(6)
    ref = DampedInverse(estimator=ExactSVD()).solve(J, v).dq
    ExactSVD().update(J)  # the standalone estimator kernel compiles on its first use
    counts = (len(IK.dls_solve.signatures), len(E._nb_update.signatures))
    assert counts == (1, 1)
    for Jx in _layouts(J):
        for vx in _layouts(v):
            np.testing.assert_allclose(DampedInverse(estimator=ExactSVD()).solve(Jx, vx).dq, ref, rtol=1e-12)
    for make in ESTIMATORS:
        est = make()
        expected = make().update(J)
        for Jx in _layouts(J):
            np.testing.assert_allclose(est.reset(Jx), expected, rtol=1e-12)
            np.testing.assert_allclose(est.update(Jx), expected, rtol=1e-6)
    assert (len(IK.dls_solve.signatures), len(E._nb_update.signatures)) == counts


def test_batch_q0_of_one_row_compiles_nothing_new() -> None:
    from dlsik.ik import _kernels as K

    robot = dlsik.load_robot("ur5")
    targets = np.stack([robot.fk(np.full(6, 0.3)), robot.fk(np.full(6, -0.2))])
    dlsik.solve_ik_batch(robot, targets, restarts=1)
    before = len(K.solve_batch.signatures)
    q0 = np.zeros(6)
    q0.setflags(write=False)
    for start in (q0, np.zeros((2, 6)), np.zeros((6, 2)).T, [0.0] * 6):
        dlsik.solve_ik_batch(robot, targets, start, restarts=1)
    assert len(K.solve_batch.signatures) == before


@pytest.mark.parametrize("make", [lambda: DampedInverse(), lambda: DampedInverse(estimator=ExactSVD()),
                                  lambda: DampedInverse(VelocityBound(1.0), ExactSVD())])
def test_overflowing_damped_solve_raises_range_error(make: Callable[[], DampedInverse]) -> None:
    J = np.random.default_rng(1).standard_normal((6, 6)) * 0.1  # gains > 1: dq = J^-1 v overflows
    with pytest.raises(RangeError, match=r"J, v: expected input whose damped solve is representable"):
        make().solve(J, np.full(6, 1e308))


def test_velocity_bound_holds_or_raises_at_tiny_scales() -> None:
    inv = DampedInverse(VelocityBound(qd_max=1.0), ExactSVD())
    with pytest.raises(RangeError, match="velocity bound that underflows"):
        inv.solve(np.array([[1e-304]]), np.array([1e-300]))
    step = inv.solve(np.array([[1e-60]]), np.array([1e-56]))  # representable: the bound holds
    assert abs(step.dq[0]) <= 1.0 * (1 + 1e-9)


def test_manipulability_on_a_huge_rank_deficient_matrix_is_finite() -> None:
    J = np.zeros((6, 6))
    J[:5, :5] = np.eye(5) * 1e300
    step = DampedInverse(Manipulability(w0=0.1, lam0=0.1), ExactSVD()).solve(J, np.ones(6))
    assert np.isfinite(step.lam2) and step.lam2 == pytest.approx(0.01)
    assert np.all(np.isfinite(step.dq))


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda: Constant(1e300), r"lam: expected a number <= 1e\+100, got 1e\+300"),
        (lambda: VelocityBound(qd_max=1e-300), r"qd_max: expected a number in \[1e-100, 1e\+100\]"),
        (lambda: SigmaBand(eps=1e-200), r"eps: expected a number in \[1e-100, 1e\+100\]"),
        (lambda: SigmaBand(lam_max=1e-200), r"lam_max: expected 0 or a number in \[1e-100, 1e\+100\]"),
        (lambda: OptimalVelocityBound(qd_max=1e101), r"qd_max: expected a number <= 1e\+100"),
        (lambda: DampedInverse(beta=1e200), r"beta: expected a number <= 1e\+100"),
        (lambda: SigmaBand().lam2([-0.5]), r"sigma_est: expected singular values >= 0, got min -0.5"),
        (lambda: OptimalVelocityBound(1.0).lam2([1e-320], g=[1.0]), r"lam2: expected a finite damping, got inf"),
    ],
)
def test_parameters_out_of_range_raise(make: Callable[[], Any], message: str) -> None:
    with pytest.raises(InputError, match=message):
        make()


def test_input_errors_of_the_numeric_layers_are_value_errors() -> None:
    for make in (lambda: Constant(-1.0), lambda: DampedInverse().solve(np.eye(2), [np.nan, 0.0]),
                 lambda: matrix_from_quat([0, 0, 0, 0]), lambda: DampedInverse().solve(0.5 * np.eye(2), [1e308, 1e308])):
        with pytest.raises(ValueError, match=r"expected"):
            make()


def test_quaternion_with_large_components_is_normalised_safely() -> None:
    np.testing.assert_allclose(matrix_from_quat([1e155, 1e155, 0, 0]), rot_x(np.pi / 2), atol=1e-15)
    np.testing.assert_allclose(matrix_from_quat([1e-300, 1e-300, 0, 0]), rot_x(np.pi / 2), atol=1e-15)


def test_huge_rotation_vector_gives_a_rotation_about_its_axis() -> None:
    R = exp_so3([0.0, 0.0, 1e300])
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-15)
    np.testing.assert_allclose(R[:, 2], [0.0, 0.0, 1.0], atol=1e-15)  # the axis is kept


def test_estimator_on_near_overflow_matrix_raises_or_is_finite() -> None:
    J = np.full((3, 3), 1.7e308)
    for make in ESTIMATORS:
        try:
            s = make().update(J)
        except RangeError as exc:
            assert "representable" in str(exc)
        else:
            assert np.all(np.isfinite(s))


def test_trajectory_refuses_an_absurd_number_of_samples() -> None:
    traj = dlsik.Trajectory.line(np.eye(4), np.eye(4), duration=1e12)
    with pytest.raises(InputError, match=r"dt: expected at most 1e\+09 samples over the 1e\+12 s trajectory"):
        traj.times(1e-3)
    with pytest.raises(InputError, match=r"dt: expected at most 1e\+09 samples"):
        dlsik.Trajectory.line(np.eye(4), np.eye(4), duration=1.0).times(1e-320)


def test_spatial_and_ik_kernels_keep_one_signature_across_layouts() -> None:
    from dlsik import spatial as S
    from dlsik.ik import _kernels as K

    robot = dlsik.load_robot("ur5")
    T = robot.fk(np.full(6, 0.3))
    q = np.full(6, 0.1)
    quat = np.array([0.9, 0.1, 0.2, 0.3])
    w = np.ones(6)

    def run(Tx: Any, qx: Any, quatx: Any, wx: Any) -> None:
        S.matrix_from_quat(quatx)
        S.exp_so3(qx[:3] if isinstance(qx, np.ndarray) else qx[:3])
        S.pose_error(Tx, Tx)
        dlsik.solve_ik(robot, Tx, qx, weights=wx, timeout=None, restarts=1)

    layouts = list(zip(_layouts(T), _layouts(q), _layouts(quat), _layouts(w), strict=True))
    run(T, q, quat, w)
    # solve_ik's fast path does not call solve_attempts: its first compile (or load) for the
    # validating path comes with the lists (a worker's earlier tests may have made it)
    run(*layouts[-1])
    kernels = [S._nb_rot_from_quat, S._nb_exp_so3, S._nb_pose_error, K.solve_attempts]
    counts = [len(k.signatures) for k in kernels]
    assert counts == [1, 1, 1, 1]
    for args in layouts[:-1]:
        run(*args)
    assert [len(k.signatures) for k in kernels] == counts
