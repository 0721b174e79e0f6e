"""The kernels' state layouts: named blocks tile their arrays, headers have distinct indices.

Each layout function (estimator, damped inverse, servo step) returns a NamedTuple of views into
one float64 array; adding 1 through every view must leave exactly 1 in every entry after the
header (no block overlaps another, none is left out, none runs past the end).
"""

from __future__ import annotations

import numba as nb
import numpy as np
import pytest
from numba import literal_unroll

from dlsik.clik import _layout as S
from dlsik.inverse import _layout as I
from dlsik.singular import _layout as E


@nb.njit(cache=False)
def _add_one(blocks) -> int:  # noqa: ANN001 - a NamedTuple of views
    total = 0
    for x in literal_unroll(blocks):
        x += 1.0
        total += x.size
    return total


@nb.njit(cache=False)
def _estimator(est: np.ndarray, m: int, n: int) -> int:
    return _add_one(E.est_blocks(est, m, n))


@nb.njit(cache=False)
def _inverse(ws: np.ndarray, m: int, n: int) -> int:
    return _add_one(I.dls_blocks(ws, m, n))


@nb.njit(cache=False)
def _servo(ci: np.ndarray, cfg: np.ndarray, st: np.ndarray, out: np.ndarray, n: int, L: int, M: int,
           R: int) -> int:
    total = 0
    for lev in range(L):
        total += _add_one(S.level_blocks(st, lev, n, M))
    total += _add_one(S.step_blocks(st, n, L, M)) + _add_one(S.lower_blocks(st, n, L, M))
    for it in range(n + 2):
        q = S.iteration_q(st, it, n, L, M)
        q += 1.0
        total += q.size
    total += _add_one(S.row_blocks(ci, cfg, st, n, L, M))  # the constraint rows: cfg's block and st's scratch
    flags = S.row_flags(out, n, L, R + 2)  # one flag per row, the smallest collision distance, rows held
    flags += 1.0
    return total + _add_one(S.out_blocks(out, n, L)) + flags.size


SHAPES = [(6, 6), (3, 7), (7, 2), (1, 1)]


@pytest.mark.parametrize(("m", "n"), SHAPES)
def test_estimator_blocks_tile_the_state(m: int, n: int) -> None:
    est = np.zeros(E.est_size(m, n))
    assert _estimator(est, m, n) == est.size - E.F_H
    np.testing.assert_array_equal(est[E.F_H :], 1.0)


@pytest.mark.parametrize(("m", "n"), SHAPES)
def test_inverse_blocks_tile_the_state(m: int, n: int) -> None:
    ws = np.zeros(I.ws_size(m, n))
    assert _inverse(ws, m, n) == ws.size - I.F_H
    np.testing.assert_array_equal(ws[I.F_H :], 1.0)


@pytest.mark.parametrize(("n", "L", "M"), [(7, 1, 6), (7, 3, 7), (6, 2, 6), (7, 2, 21), (2, 3, 6), (3, 2, 9)])
@pytest.mark.parametrize("R", [0, 3, 12])
def test_servo_blocks_tile_the_scratch_and_the_output(n: int, L: int, M: int, R: int) -> None:
    ci = np.zeros(S.ci_size(n, L), dtype=np.int64)
    ci[S.S_NR], ci[S.S_ROFF] = R, 0
    cfg = np.zeros(S.cfg_rows_size(n, R))
    st = np.zeros(S.st_size(n, L, M) + S.st_rows_size(n, R))
    out = np.zeros(S.out_size(n, L, R))
    assert _servo(ci, cfg, st, out, n, L, M, R) == cfg.size + st.size + out.size
    np.testing.assert_array_equal(cfg, 1.0)
    np.testing.assert_array_equal(st, 1.0)
    np.testing.assert_array_equal(out, 1.0)


@pytest.mark.parametrize(("module", "prefix", "size"), [
    (E, "E_", E.E_INTS), (E, "F_", E.F_H), (I, "I_", I.I_H), (I, "F_", I.F_H),
    (S, "S_", S.S_H), (S, "R_", S.R_INTS), (S, "C_", S.C_H), (S, "G_", S.R_FLOATS), (S, "O_", S.O_INFO),
])
def test_header_indices_are_distinct_and_inside_the_header(module: object, prefix: str, size: int) -> None:
    sizes = {"E_INTS", "F_H", "I_H", "S_H", "R_INTS", "R_FLOATS", "C_H", "O_INFO"}
    idx = [v for k, v in vars(module).items() if k.startswith(prefix) and k not in sizes
           and isinstance(v, int) and k[len(prefix) :].replace("_", "").isalnum() and k.isupper()]
    assert idx, prefix
    assert len(set(idx)) == len(idx) and 0 <= min(idx) and max(idx) < size


@nb.njit(cache=False)
def _mark_head(est: np.ndarray, m: int, n: int) -> None:
    s = E.est_blocks(est, m, n)
    s.Q[:] = 1.0
    s.V[:] = 2.0
    s.sigma[:] = 3.0


@pytest.mark.parametrize(("m", "n"), SHAPES)
def test_python_head_blocks_are_the_kernels_q_v_sigma(m: int, n: int) -> None:
    est = np.zeros(E.est_size(m, n))
    _mark_head(est, m, n)
    Q, V, sigma = E.head_blocks(est, m, n)
    p = min(m, n)
    assert Q.shape == (p, p) and V.shape == (n, n) and sigma.shape == (p,)
    assert np.all(Q == 1.0) and np.all(V == 2.0) and np.all(sigma == 3.0)
    assert np.count_nonzero(est) == Q.size + V.size + sigma.size
