"""Moving a shape row by a rigid transform (compiled; the scene and the robot's links use it)."""

from __future__ import annotations

import numba as nb

from dlsik.geometry._layout import BOX, PLANE

__all__ = ["place_row"]


@nb.njit(cache=True)
def place_row(kind: int, row, T, out) -> None:  # type: ignore[no-untyped-def]
    """out (16,) <- the shape (kind, row) moved by T (4, 4) (only T[:3, :4] is read).

    Points move by ``R x + p``, directions (a plane's normal, a box's axes) by ``R u``;
    radii and sizes are copied. ``out`` may not be ``row``.
    """
    for k in range(row.shape[0]):
        out[k] = row[k]
    if kind == BOX:
        for r in range(3):
            for c in range(3):
                out[3 * r + c] = T[r, 0] * row[c] + T[r, 1] * row[3 + c] + T[r, 2] * row[6 + c]
            out[9 + r] = T[r, 0] * row[9] + T[r, 1] * row[10] + T[r, 2] * row[11] + T[r, 3]
        return
    for r in range(3):
        out[r] = T[r, 0] * row[0] + T[r, 1] * row[1] + T[r, 2] * row[2] + T[r, 3]
        shift = 0.0 if kind == PLANE else T[r, 3]
        out[3 + r] = T[r, 0] * row[3] + T[r, 1] * row[4] + T[r, 2] * row[5] + shift
