"""Per-solution measures of a map and their distribution over a voxel's solutions.

For a solution q of a target and the task's rows of the geometric Jacobian J(q) (m, n)
(all six for ``"pose"``, [vx vy vz] for ``"position"``, [vx vy wz] for ``"planar"``), with
singular values s_1 >= ... >= s_r, r = min(m, n):

- ``sigma_min = s_r``, the closeness to a singularity that schedules the damping of damped
  least squares (docs/reach.md); it mixes metres and radians for ``"pose"``, as J
  does, so compare it only between maps of the same task;
- ``manipulability = s_1 s_2 ... s_r`` = sqrt(det(J J^T)) when m <= n (Yoshikawa's measure);
- ``margin = min_j min(q_j - lo_j, hi_j - q_j) / (hi_j - lo_j)`` over the joints with finite
  limits, in [0, 0.5] (0: at a limit, 0.5: every joint mid-range; 0.5 for an arm without
  finite limits).

Per voxel, over its O orientations, each measure is summarised over the reached ones by the
quantiles :data:`QUANTILES` (linear interpolation between order statistics, as numpy's
default); NaN where none was reached, which is what the map's arrays say, not an error.
"""

from __future__ import annotations

import numpy as np

from dlsik._typing import FloatArray
from dlsik.model import Robot
from dlsik.reach._kernels import MAX_SWEEPS, ORTHOGONALITY_TOL, measure_batch

__all__ = ["QUANTILES", "measure_arguments", "quantiles_by_row", "solution_measures"]

QUANTILES: tuple[float, ...] = (0.0, 0.25, 0.5, 0.75, 1.0)


def solution_measures(robot: Robot, q: FloatArray, rows: tuple[int, ...]) -> tuple[FloatArray, FloatArray, FloatArray]:
    """``(sigma_min, manipulability, margin)``, each (B,), of the configurations q (B, n)."""
    q = np.ascontiguousarray(q, dtype=np.float64)
    B = q.shape[0]
    out = tuple(np.empty(B) for _ in range(3))
    if B == 0:
        return out  # type: ignore[return-value]
    F, jtype = robot.chain
    measure_batch(F, jtype, q, *measure_arguments(robot, rows), *out)
    return out  # type: ignore[return-value]


def measure_arguments(robot: Robot, rows: tuple[int, ...]) -> tuple[np.ndarray, FloatArray, FloatArray, float, int]:
    """The measure kernels' arguments after the chain: (rows (m,) int64, lo (n,), span (n,), tol, max_sweeps).

    ``span_j = hi_j - lo_j`` for joints with finite limits and hi > lo, else 0 (left out of the margin).
    """
    lo, hi = robot.lower, robot.upper
    bounded = np.isfinite(lo) & np.isfinite(hi) & (hi > lo)
    span = np.where(bounded, hi - lo, 0.0)
    return np.array(rows, dtype=np.int64), np.where(bounded, lo, 0.0), span, ORTHOGONALITY_TOL, MAX_SWEEPS


def quantiles_by_row(values: FloatArray) -> FloatArray:
    """Quantiles (V, len(QUANTILES)) of each row of ``values`` (V, O), NaN entries left out.

    A row without any finite entry gives NaN. Each row's answer depends on that row only.
    """
    V, O = values.shape
    out = np.full((V, len(QUANTILES)), np.nan)
    if V == 0 or O == 0:
        return out
    srt = np.sort(values, axis=1)  # NaN sort last
    count = np.sum(~np.isnan(values), axis=1)
    has = count > 0
    rows = np.nonzero(has)[0]
    if rows.size == 0:
        return out
    k = count[rows]
    for j, p in enumerate(QUANTILES):
        h = (k - 1) * p
        below = np.floor(h).astype(np.int64)
        above = np.minimum(below + 1, k - 1)
        v0 = srt[rows, below]
        v1 = srt[rows, above]
        out[rows, j] = v0 + (h - below) * (v1 - v0)
    return out
