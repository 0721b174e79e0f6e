"""Estimators of the smallest singular values (docs/theory.md section 4): tracking, crossings, errors.

The tracking tests print the largest error against the exact SVD (absolute, and relative to
s_1) and the re-seed count of every estimator (``pytest -s`` shows them).
"""

from __future__ import annotations

import numpy as np
import pytest

import dlsik
from dlsik.errors import InputError, NonFiniteError, ShapeError
from dlsik.singular import ExactSVD, IncrementalSVD, InverseIteration


def _orthogonal(rng: np.random.Generator, k: int) -> np.ndarray:
    q, r = np.linalg.qr(rng.standard_normal((k, k)))
    return q * np.sign(np.diag(r))


def _rotation(S: np.ndarray, angle: float) -> np.ndarray:
    """exp(angle S) for a skew S, via its eigen-decomposition (no scipy needed)."""
    w, X = np.linalg.eig(S)
    return np.real(X @ np.diag(np.exp(angle * w)) @ np.linalg.inv(X))


def _skew(rng: np.random.Generator, k: int) -> np.ndarray:
    a = rng.standard_normal((k, k))
    return a - a.T


def _track(path: list[np.ndarray], est) -> tuple[float, int]:  # noqa: ANN001
    """Largest |estimate - exact| along the path (after a reset at its start), re-seeds."""
    est.reset(path[0])
    worst = 0.0
    for J in path[1:]:
        values = est.update(J)
        exact = np.sort(np.linalg.svd(J, compute_uv=False))[: values.shape[0]]
        worst = max(worst, float(np.max(np.abs(values - exact))))
    return worst, est.reseeds


def _report(name: str, path: list[np.ndarray], certify: float = 0.0) -> dict[str, float]:
    """Errors of the estimators along ``path``; uncertified by default (the algorithms themselves)."""
    s1 = max(np.linalg.norm(J, 2) for J in path)
    out = {}
    for label, est in (("incremental", IncrementalSVD()), ("inverse-1", InverseIteration(1, certify=certify)),
                       ("inverse-2", InverseIteration(2, certify=certify))):
        err, reseeds = _track(path, est)
        out[label] = err
        print(f"{name:>10} {label:>12}: max error {err:.3g} (relative to s_1 {err / s1:.3g}), re-seeds {reseeds}")
    return out


def _smooth_path(seed: int = 0) -> list[np.ndarray]:
    rng = np.random.default_rng(seed)
    J0, J1, J2 = (rng.standard_normal((6, 6)) for _ in range(3))
    return [J0 + np.sin(2 * t) * J1 + t * t * J2 for t in np.linspace(0.0, 1.0, 501)]


def _svd_path(s_of_t, turn: float, seed: int = 1) -> list[np.ndarray]:  # noqa: ANN001
    rng = np.random.default_rng(seed)
    U0, V0, Su, Sv = _orthogonal(rng, 6), _orthogonal(rng, 6), _skew(rng, 6), _skew(rng, 6)
    path = []
    for t in np.linspace(-1.0, 1.0, 501):
        U = U0 @ _rotation(Su, turn * t)
        V = V0 @ _rotation(Sv, turn * t)
        path.append(np.ascontiguousarray((U * s_of_t(t)) @ V.T))
    return path


def test_estimators_track_a_smooth_random_path() -> None:
    err = _report("smooth", _smooth_path())
    assert err["incremental"] < 1e-8
    assert err["inverse-2"] < 1e-4
    # the path brings s_5 and s_6 within 0.03 of each other: one vector lags, the block does not
    assert err["inverse-1"] < 1e-2
    assert err["inverse-2"] < err["inverse-1"] / 10


def test_estimators_track_a_path_through_rank_loss() -> None:
    path = _svd_path(lambda t: np.array([2.0, 1.5, 1.0, 0.7, 0.3, abs(0.1 * t)]), turn=0.3)
    err = _report("rank loss", path)
    assert max(err.values()) < 1e-6


def test_two_value_estimate_survives_a_crossing_where_one_value_fails() -> None:
    # s_5 and s_6 cross at t = 0 (both 0.05); the directions turn slowly
    path = _svd_path(lambda t: np.array([2.0, 1.5, 1.0, 0.7, 0.05 + 0.03 * t, 0.05 - 0.03 * t]), turn=0.05)
    err = _report("crossing", path)
    assert err["inverse-1"] > 1e-3  # locked onto the wrong direction after the crossing
    assert err["inverse-2"] < 1e-8
    assert err["incremental"] < 1e-8


def test_the_certificate_catches_the_one_value_lock_on_at_a_crossing() -> None:
    path = _svd_path(lambda t: np.array([2.0, 1.5, 1.0, 0.7, 0.05 + 0.03 * t, 0.05 - 0.03 * t]), turn=0.05)
    est = InverseIteration(1)  # certify=1e-6, the default
    err, reseeds = _track(path, est)
    s_min = min(float(np.linalg.svd(J, compute_uv=False)[-1]) for J in path)
    assert err <= 1e-6 * 0.08 + 1e-12  # right to 1e-6 of the largest s_min on the path (0.08) ...
    assert reseeds > 0 and s_min > 0.0  # ... because the certificate re-seeded where the vector locked on


@pytest.fixture(scope="module")
def irb2000() -> dlsik.Robot:
    return dlsik.load_robot("irb2000")


@pytest.mark.parametrize(
    ("name", "q_of_t"),
    [
        ("wrist", lambda t: [0.2, 0.3, 0.1, 0.4, 0.3 * t, 0.1]),
        ("shoulder", lambda t: [0.1, -0.6, -0.3393 + 0.15 * t, 0.3, 0.5, 0.2]),
        ("both", lambda t: [0.1, -0.6, -0.3393 + 0.1 * t, 0.3, 0.05 * t, 0.2]),
    ],
)
def test_estimators_track_irb2000_paths_through_singularities(irb2000, name: str, q_of_t) -> None:  # noqa: ANN001
    path = [np.ascontiguousarray(irb2000.jacobian(np.array(q_of_t(t)))) for t in np.linspace(1.0, -1.0, 601)]
    s_min = [np.linalg.svd(J, compute_uv=False)[-1] for J in path]
    assert min(s_min) < 1e-3  # the path does pass the singularity
    err = _report(name, path)
    assert max(err.values()) < 1e-6


@pytest.mark.parametrize("shape", [(6, 6), (3, 7), (7, 3), (1, 4), (4, 1), (1, 1)])
def test_reset_gives_the_exact_smallest_values(shape: tuple[int, int]) -> None:
    J = np.random.default_rng(3).standard_normal(shape)
    exact = np.sort(np.linalg.svd(J, compute_uv=False))
    for est, count in ((ExactSVD(), min(shape)), (IncrementalSVD(), min(shape)),
                       (InverseIteration(1), 1), (InverseIteration(2), min(2, min(shape)))):
        values = est.reset(J)
        assert values.shape == (count,)
        np.testing.assert_allclose(values, exact[:count], rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(est.update(J), exact[:count], rtol=1e-9, atol=1e-12)
        assert est.reseeds == 0


def test_a_jump_fails_the_self_check_and_reseeds() -> None:
    rng = np.random.default_rng(4)
    J0 = rng.standard_normal((6, 6))
    J1 = rng.standard_normal((6, 6))
    exact = np.sort(np.linalg.svd(J1, compute_uv=False))
    for est in (IncrementalSVD(max_sweeps=1), InverseIteration(2)):
        est.reset(J0)
        values = est.update(J1)
        assert est.reseeds == 1
        np.testing.assert_allclose(values, exact[: values.shape[0]], rtol=1e-10)


def test_zero_matrix_and_fresh_outputs() -> None:
    est = InverseIteration(2)
    np.testing.assert_array_equal(est.reset(np.zeros((6, 6))), [0.0, 0.0])
    a = est.update(np.eye(6))
    b = est.update(np.eye(6))
    assert a is not b and not np.shares_memory(a, b)
    np.testing.assert_allclose(b, [1.0, 1.0])


def test_shape_change_reseeds_without_counting() -> None:
    est = InverseIteration(1)
    est.update(np.eye(6))
    np.testing.assert_allclose(est.update(np.diag([3.0, 2.0, 0.5])), [0.5])
    assert est.reseeds == 0


def test_estimator_errors() -> None:
    with pytest.raises(InputError, match=r"count: expected an integer <= 2, got 3"):
        InverseIteration(3)
    with pytest.raises(InputError, match=r"iterations: expected an integer >= 1, got 0"):
        InverseIteration(1, iterations=0)
    with pytest.raises(InputError, match=r"check_tol: expected a number > 0.0, got 0.0"):
        InverseIteration(1, check_tol=0.0)
    with pytest.raises(InputError, match=r"check_tol: expected a number <= 1.0, got 2.0"):
        IncrementalSVD(check_tol=2.0)
    with pytest.raises(InputError, match=r"count: expected an integer, got float 2.0"):
        InverseIteration(2.0)  # type: ignore[arg-type]
    with pytest.raises(InputError, match=r"max_sweeps: expected an integer >= 1, got 0"):
        IncrementalSVD(max_sweeps=0)
    with pytest.raises(NonFiniteError, match=r"J: expected finite values, got nan at index \(0, 1\)"):
        InverseIteration(1).update(np.array([[1.0, np.nan], [0.0, 1.0]]))
    with pytest.raises(ShapeError, match=r"J: expected shape \(\*, \*\), got \(6,\)"):
        ExactSVD().update(np.ones(6))
    with pytest.raises(InputError, match=r"J: expected at least one row and one column, got shape \(0, 3\)"):
        IncrementalSVD().reset(np.zeros((0, 3)))
