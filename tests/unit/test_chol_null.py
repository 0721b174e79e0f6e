"""The lower levels' null direction by the Cholesky factor (clik/_tree_fast.chol_null) against the
QR's (qr_null): the same direction to rounding where it applies, -1 where it does not."""

from __future__ import annotations

import numpy as np

from dlsik.clik._tree_fast import NULL_COND, chol_null, qr_null


def _both(A: np.ndarray, free: np.ndarray) -> tuple[int, np.ndarray, int, np.ndarray]:
    m, n = A.shape
    A = A * free
    G = A @ A.T
    Zc, Zq = np.zeros((n, n)), np.zeros((n, n))
    rc = chol_null(A, G, float(np.trace(G)), free, m, n, np.zeros((n, n)), np.zeros((m, n)), Zc, np.zeros(n),
                   np.zeros(n))
    rq = qr_null(A, free, m, n, np.zeros((m, n)), Zq, np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n))
    return rc, Zc[:, 0], rq, Zq[:, 0]


def test_the_null_direction_is_the_qrs_to_rounding() -> None:
    rng = np.random.default_rng(3)
    taken = 0
    for trial in range(400):
        m = int(rng.choice([6, 6, 6, 12]))
        n = m + 1 + int(rng.integers(0, 2))
        A = rng.normal(size=(m, n)) * 10.0 ** rng.uniform(-1, 1, size=n)  # scaled columns too
        free = np.ones(n)
        if n > m + 1:  # one joint held: m + 1 free
            free[rng.integers(n)] = 0.0
        rc, zc, rq, zq = _both(A, free)
        assert rq == 1
        if rc < 0:  # (conditioned beyond NULL_COND: the QR's)
            G = (A * free) @ (A * free).T
            assert np.trace(G) * np.trace(np.linalg.inv(G)) > NULL_COND / 10
            continue
        taken += 1
        assert rc == 1 and abs(np.linalg.norm(zc) - 1.0) < 1e-14
        assert np.all(zc[free == 0.0] == 0.0)
        assert np.linalg.norm((A * free) @ zc) <= 1e-13 * np.linalg.norm(A * free)
        assert abs(abs(zc @ zq) - 1.0) < 1e-12, trial
    assert taken > 250


def test_it_declines_where_it_does_not_apply() -> None:
    rng = np.random.default_rng(4)
    A = rng.normal(size=(6, 7))
    assert _both(A, np.ones(7))[0] == 1
    two = np.ones(8)
    assert _both(rng.normal(size=(6, 8)), two)[0] == -1  # two null directions: the QR's
    held = np.ones(7)
    held[2] = 0.0
    assert _both(A, held)[0] == -1  # as many free joints as rows: no null direction
    near = A.copy()
    near[5] = near[4] + 3e-4 * rng.normal(size=7)  # cond(A A^T) beyond NULL_COND, a rank the QR proves
    G = near @ near.T
    assert np.trace(G) * np.trace(np.linalg.inv(G)) > NULL_COND
    rc, _, rq, _ = _both(near, np.ones(7))
    assert rc == -1 and rq == 1
    singular = A.copy()
    singular[5] = singular[4]
    assert _both(singular, np.ones(7))[0] == -1
