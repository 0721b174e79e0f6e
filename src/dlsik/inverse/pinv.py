"""The truncated pseudoinverse (docs/theory.md section 1: lam = 0 at rank loss)."""

from __future__ import annotations

from dlsik._typing import ArrayLike, FloatArray
import numpy as np

from dlsik.errors import RangeError, ShapeError
from dlsik.inverse._svd_path import pinv_kernel
from dlsik.validation import check_array, check_scalar

__all__ = ["pinv"]


def pinv(J: ArrayLike, rcond: float = 1e-10) -> FloatArray:
    """Truncated pseudoinverse J^+ (n, m) of J (m, n): J^+ = sum_{s_i > rcond s_1} v_i u_i^T / s_i.

    Raises:
        RangeError: J^+ is not representable (kept singular values below about 1e-308).

    Args:
        J: any finite m x n matrix (m, n >= 1).
        rcond: singular values at or below ``rcond * s_1`` are dropped, so
            |J^+| <= 1 / (rcond s_1); J = 0 gives the zero matrix.
    """
    Jc = check_array(J, "J", [(None, None)])
    if Jc.shape[0] < 1 or Jc.shape[1] < 1:
        raise ShapeError(f"J: expected at least one row and one column, got shape {Jc.shape}")
    rc = check_scalar(rcond, "rcond", low=0.0, high=1.0)
    out = pinv_kernel(Jc, rc)
    if not np.isfinite(out).all():  # 1 / s_i overflows for s_i below about 1e-308
        raise RangeError("J: expected a matrix whose pseudoinverse is representable in float64, got "
                         "singular values so small (or large) that J^+ overflows; rescale J or raise rcond")
    return out
