"""Named results of position-level IK (docs/architecture.md rule 3)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from dlsik._typing import FloatArray

__all__ = ["IKResult", "BatchIKResult", "Reason", "REASONS"]

Reason = Literal["converged", "unreachable", "timeout", "max_iterations", "max_restarts"]
REASONS: tuple[str, ...] = ("converged", "unreachable", "timeout", "max_iterations", "max_restarts")


@dataclass(frozen=True)
class IKResult:
    """The answer of :func:`dlsik.solve_ik`.

    Attributes:
        q: joint positions (n,) [rad or m]; always within the joint limits, continuous
            joints in (-pi, pi]. On failure, the best configuration found (lowest cost).
        success: position_error <= pos_tol and rotation_error <= rot_tol, checked on the FK
            of ``q`` itself.
        position_error: |p_d - p(q)| [m] over the position axes with non-zero weight.
        rotation_error: |log(R_d R(q)^T)| [rad] over the rotation axes with non-zero weight
            (the rotation angle when every rotation weight is non-zero).
        iterations: Levenberg-Marquardt iterations over all attempts.
        restarts: attempts after the first (each from a random configuration).
        reason: ``"converged"``; ``"unreachable"`` (the target lies beyond the arm's reach,
            no iteration run); or the budget that ran out: ``"timeout"``,
            ``"max_iterations"``, ``"max_restarts"``.
        elapsed: wall-clock time of the solve [s].
    """

    q: FloatArray
    success: bool
    position_error: float
    rotation_error: float
    iterations: int
    restarts: int
    reason: Reason
    elapsed: float


@dataclass(frozen=True)
class BatchIKResult:
    """The answers of :func:`dlsik.solve_ik_batch` for B targets.

    Attributes:
        q: (B, n) joint positions, each as in :class:`IKResult`.
        success: (B,) bool.
        position_error: (B,) [m]; rotation_error: (B,) [rad] (masked as in IKResult).
        iterations: (B,) int; restarts: (B,) int.
        reason: (B,) reason per target, as in :class:`IKResult` (never ``"timeout"``).
        elapsed: wall-clock time of the whole batch [s].
    """

    q: FloatArray
    success: np.ndarray
    position_error: FloatArray
    rotation_error: FloatArray
    iterations: np.ndarray
    restarts: np.ndarray
    reason: tuple[Reason, ...]
    elapsed: float

    def __len__(self) -> int:
        return int(self.q.shape[0])

    @property
    def success_rate(self) -> float:
        """Fraction of targets solved, in [0, 1] (0 for an empty batch)."""
        return float(np.mean(self.success)) if len(self) else 0.0

    def __getitem__(self, index: int) -> IKResult:
        """The b-th answer as an :class:`IKResult` (``elapsed`` is that of the whole batch)."""
        return IKResult(
            q=self.q[index].copy(),
            success=bool(self.success[index]),
            position_error=float(self.position_error[index]),
            rotation_error=float(self.rotation_error[index]),
            iterations=int(self.iterations[index]),
            restarts=int(self.restarts[index]),
            reason=self.reason[index],
            elapsed=self.elapsed,
        )
