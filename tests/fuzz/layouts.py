"""The array layouts the fuzz tests of the native built-ins hand them (a helper module, no tests)."""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["LAYOUTS", "relayout"]

LAYOUTS = ["plain", "strided", "fortran", "readonly", "subclass", "unaligned", "list"]
_SUB = type("Sub", (np.ndarray,), {})


def relayout(a: np.ndarray, how: str, subclass: type | None = None) -> Any:
    """``a``'s values in the layout ``how`` (one of :data:`LAYOUTS`): every other element of a
    wider last axis, Fortran order, read-only, a view as ``subclass`` (an ndarray subclass by
    default), one byte off alignment (dtypes wider than a byte), or nested lists."""
    if how == "strided" and a.ndim >= 1:
        wide = np.zeros((*a.shape[:-1], 2 * a.shape[-1]), dtype=a.dtype)
        wide[..., ::2] = a
        return wide[..., ::2]
    if how == "fortran":
        return np.asfortranarray(a)
    if how == "readonly":
        a = a.copy()
        a.setflags(write=False)
        return a
    if how == "subclass":
        return a.view(subclass or _SUB)
    if how == "unaligned" and a.dtype.itemsize > 1:
        raw = np.zeros(a.size * a.dtype.itemsize + 1, dtype=np.uint8)
        u = raw[1:].view(a.dtype).reshape(a.shape)
        u[...] = a
        return u
    if how == "list":
        return a.tolist()
    return a
