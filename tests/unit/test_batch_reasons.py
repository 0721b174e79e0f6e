"""solve_ik_batch's per-element reasons and restarts, computed on whole arrays, equal the single solve's."""

from __future__ import annotations

import itertools

import numpy as np

from dlsik.ik import _kernels as K
from dlsik.ik import solve as S


def test_batch_reasons_equal_the_per_element_rules() -> None:
    max_iterations, restarts = 100, 3
    cases = list(itertools.product([-1, K.UNREACHABLE, 0, 2], [0, 99, 100, 150], [0, 1, 3, 4, 5]))
    found = np.array([c[0] for c in cases], dtype=np.int64)
    iterations = np.array([c[1] for c in cases], dtype=np.int64)
    started = np.array([c[2] for c in cases], dtype=np.int64)
    reasons, used = S._batch_reasons(found, iterations, started, max_iterations, restarts)
    assert reasons == tuple(S._reason(f, i, max_iterations, s, restarts) for f, i, s in cases)
    assert used.tolist() == [S._restarts(f, s) for f, _, s in cases]
    assert used.dtype == np.int64 and all(type(r) is str for r in reasons)
    assert set(reasons) == {"converged", "unreachable", "max_iterations", "max_restarts", "timeout"}


def test_batch_reasons_of_an_empty_batch() -> None:
    empty = np.zeros(0, dtype=np.int64)
    reasons, used = S._batch_reasons(empty, empty, empty, 10, 1)
    assert reasons == () and used.shape == (0,) and used.dtype == np.int64
