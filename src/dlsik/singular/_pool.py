"""Fresh output rows handed out cheaply: one NumPy allocation serves many results.

Allocating a small array from Python costs about as much as a whole compiled 6x6 solve, so
result arrays (each step's dq, sigma_est) are rows of a block allocated ``BLOCK`` at a time.
Every row is handed out once: results never share memory.
"""

from __future__ import annotations

import numpy as np

from dlsik._typing import FloatArray

__all__ = ["RowPool"]

BLOCK = 256


class RowPool:
    """Hands out distinct, uninitialised float64 rows of a fixed width."""

    __slots__ = ("width", "rows")

    def __init__(self, width: int) -> None:
        self.width = width
        self.rows: list[FloatArray] = []  # hot loops may pop from it directly when not empty

    def take(self) -> FloatArray:
        """A fresh row (width,), C-contiguous, never handed out before."""
        rows = self.rows
        if not rows:
            rows.extend(np.empty((BLOCK, self.width)))
        return rows.pop()
