"""Reference-count-free views into state arrays, and the finiteness test of the kernels."""

from __future__ import annotations

import numba as nb
from numba.core import types
from numba.extending import intrinsic

from dlsik._typing import FloatArray

__all__ = ["view1", "view2", "all_finite"]


@intrinsic
def _as_pointer(typingctx, address, like):  # type: ignore[no-untyped-def]  # noqa: ANN001, ANN202
    """An integer address as a pointer to the element type of the array ``like`` (for views that
    carry no reference count)."""
    ptr = types.CPointer(like.dtype)
    sig = ptr(types.uintp, like)

    def codegen(context, builder, signature, args):  # noqa: ANN001, ANN202
        return builder.inttoptr(args[0], context.get_value_type(ptr))

    return sig, codegen


@nb.njit(cache=True, error_model="numpy", inline="always")
def view1(a: FloatArray, offset: int, k: int) -> FloatArray:
    """a[offset : offset + k] (float64 or int64) as a C-contiguous view without a reference count.

    State arrays are carved into blocks this way: slicing and reshaping create reference-
    counted views (atomic operations, a helper call per reshape, non-contiguous layouts),
    which cost more than the 6x6 arithmetic itself. The view is valid while ``a`` is alive
    (always the case inside the kernel that received ``a`` as an argument).
    """
    return nb.carray(_as_pointer(a.ctypes.data + a.itemsize * offset, a), (k,))


@nb.njit(cache=True, error_model="numpy", inline="always")
def view2(a: FloatArray, offset: int, rows: int, cols: int) -> FloatArray:
    """a[offset : offset + rows*cols] as a C-contiguous (rows, cols) view (see view1)."""
    return nb.carray(_as_pointer(a.ctypes.data + a.itemsize * offset, a), (rows, cols))


@nb.njit(cache=True, error_model="numpy")
def all_finite(x: FloatArray) -> bool:
    """True when every entry of x (1-D or 2-D, C-contiguous) is finite."""
    flat = view1(x, 0, x.size)
    acc = 0.0
    for i in range(flat.shape[0]):
        acc += flat[i] * 0.0  # NaN as soon as one entry is NaN or infinite
    return acc == 0.0
