"""The reference-count-free views of the kernels' state, on the installed numba and cffi.

They are ``numba.carray`` over ``cffi.FFI().from_buffer`` (numba's cffi support), so this
checks what the kernels rely on: a view aliases the array's memory at the right offset,
with the right shape, in C order, for a 1-D or a 2-D array; ``all_finite`` sees every entry.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from dlsik.singular._views import all_finite, view1, view2


@nb.njit(cache=False)
def _write_through_views(buf: np.ndarray) -> float:
    a = view1(buf, 3, 4)
    for i in range(4):
        a[i] = 10.0 + i
    B = view2(buf, 7, 2, 3)
    for i in range(2):
        for j in range(3):
            B[i, j] = 100.0 + 10 * i + j
    return a[3] + B[1, 2]


def test_views_alias_the_buffer_at_their_offsets() -> None:
    buf = np.zeros(16)
    assert _write_through_views(buf) == 13.0 + 112.0
    expected = np.zeros(16)
    expected[3:7] = [10.0, 11.0, 12.0, 13.0]
    expected[7:13] = [100.0, 101.0, 102.0, 110.0, 111.0, 112.0]
    np.testing.assert_array_equal(buf, expected)


@nb.njit(cache=False)
def _int_view_sum(ibuf: np.ndarray) -> int:
    a = view1(ibuf, 2, 3)
    a[0] = -7  # writes through to ibuf[2]
    return a[0] + a[1] + a[2]


def test_int64_views_alias_the_buffer_at_their_offsets() -> None:
    ibuf = np.arange(8, dtype=np.int64)
    assert _int_view_sum(ibuf) == -7 + 3 + 4
    np.testing.assert_array_equal(ibuf, [0, 1, -7, 3, 4, 5, 6, 7])


def test_all_finite_sees_every_entry() -> None:
    x = np.ones((3, 5))
    assert all_finite(x)
    for idx, bad in (((0, 0), np.nan), ((2, 4), np.inf), ((1, 2), -np.inf)):
        y = x.copy()
        y[idx] = bad
        assert not all_finite(y)


@nb.njit(cache=False)
def _views_of_a_matrix(M: np.ndarray) -> tuple[float, float]:
    row = view1(M, 4, 3)  # entries 4, 5, 6 of M in C order: across the end of row 1
    B = view2(M, 0, 3, 4)
    row[0] = -1.0
    return row[2], B[2, 3]


def test_views_of_a_2d_array_count_entries_in_c_order() -> None:
    M = np.arange(12.0).reshape(3, 4)
    assert _views_of_a_matrix(M) == (6.0, 11.0)
    assert M[1, 0] == -1.0 and M.sum() == np.arange(12.0).sum() - 5.0
