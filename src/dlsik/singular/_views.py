"""Reference-count-free views into state arrays, and the finiteness test of the kernels.

A view is ``numba.carray`` over the pointer (``double *`` or ``int64_t *``) that ``cffi.FFI().from_buffer`` gives for a
contiguous array: both are documented nopython-mode features of numba (its cffi support and
``numba.carray``), so nothing here depends on numba's internals. They replace an earlier
``numba.extending.intrinsic`` at the same speed (``benchmarks/views.py``, docs/compat.md).
"""

from __future__ import annotations

import cffi
import numba as nb

from dlsik._typing import FloatArray

__all__ = ["view1", "view2", "view3", "all_finite"]  # views of float64 and int64 arrays

# An in-line FFI object: numba types its from_buffer() without any registration.
_FFI = cffi.FFI()


@nb.njit(cache=True, error_model="numpy", inline="always")
def _flat(a: FloatArray) -> FloatArray:
    """A C-contiguous array (1-D or 2-D) as a 1-D view of all its entries, without a reference count."""
    return nb.carray(_FFI.from_buffer(a), (a.size,))


@nb.njit(cache=True, error_model="numpy", inline="always")
def view1(a: FloatArray, offset: int, k: int) -> FloatArray:
    """Entries offset .. offset + k - 1 of a C-contiguous ``a`` as a (k,) view without a reference count.

    State arrays are carved into blocks this way: slicing and reshaping create reference-
    counted views (atomic operations, a helper call per reshape), which cost more than the
    6x6 arithmetic itself. The view is valid while ``a`` is alive (always the case inside the
    kernel that received ``a`` as an argument). The caller keeps offset + k <= a.size.
    """
    return nb.carray(_FFI.from_buffer(_flat(a)[offset:]), (k,))


@nb.njit(cache=True, error_model="numpy", inline="always")
def view2(a: FloatArray, offset: int, rows: int, cols: int) -> FloatArray:
    """Entries offset .. offset + rows*cols - 1 of ``a`` as a C-contiguous (rows, cols) view (see view1)."""
    return nb.carray(_FFI.from_buffer(_flat(a)[offset:]), (rows, cols))


@nb.njit(cache=True, error_model="numpy", inline="always")
def view3(a: FloatArray, offset: int, d0: int, d1: int, d2: int) -> FloatArray:
    """Entries offset .. offset + d0*d1*d2 - 1 of ``a`` as a C-contiguous (d0, d1, d2) view (see view1)."""
    return nb.carray(_FFI.from_buffer(_flat(a)[offset:]), (d0, d1, d2))


@nb.njit(cache=True, error_model="numpy")
def all_finite(x: FloatArray) -> bool:
    """True when every entry of x (1-D or 2-D, C-contiguous) is finite."""
    flat = view1(x, 0, x.size)
    acc = 0.0
    for i in range(flat.shape[0]):
        acc += flat[i] * 0.0  # NaN as soon as one entry is NaN or infinite
    return acc == 0.0
