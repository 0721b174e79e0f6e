"""Named results of position-level IK (docs/architecture.md rule 3)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from dlsik._typing import FloatArray

__all__ = ["IKResult", "ik_result", "BatchIKResult", "MultiIKResult", "MultiBatchIKResult", "Reason", "REASONS"]


def _num(x: float) -> float | None:
    """A float for JSON: finite values as they are, NaN and infinity as None (null)."""
    x = float(x)
    return x if math.isfinite(x) else None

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
        position_error_norm: the position residual |p_d - p(q)| [m] (a number) over the
            position axes with non-zero weight; ``position_error`` is the same number under
            its first name (kept). A tracking :class:`~dlsik.Recording` has the series: its
            ``position_error_norm`` (N,) and the vectors ``position_error_vector`` (N, 3).
        rotation_error: |log(R_d R(q)^T)| [rad] over the rotation axes with non-zero weight
            (the rotation angle when every rotation weight is non-zero).
        iterations: Levenberg-Marquardt iterations over all attempts.
        restarts: attempts after the first (each from a random configuration).
        reason: ``"converged"``; ``"unreachable"`` (the target lies beyond the arm's reach,
            no iteration run); or the budget that ran out: ``"timeout"``,
            ``"max_iterations"``, ``"max_restarts"``.
        elapsed: wall-clock time of the solve [s], not counting the one-off compilation (or
            loading from numba's cache) of the kernels on first use in a process.
        min_distance: with ``collision=``, the smallest distance [m] of the checked pairs at
            ``q`` (success needs it >= min_distance); None without.
    """

    q: FloatArray
    success: bool
    position_error: float
    rotation_error: float
    iterations: int
    restarts: int
    reason: Reason
    elapsed: float
    min_distance: float | None = None

    @property
    def position_error_norm(self) -> float:
        """|p_d - p(q)| [m], a number: the same as ``position_error``."""
        return float(self.position_error)

    def to_dict(self) -> dict[str, Any]:
        """Plain Python types for JSON (``json.dumps(r.to_dict(), allow_nan=False)`` works).

        A value that is not finite (none is expected: inputs are checked finite) would
        become None rather than the non-JSON ``Infinity``.
        """
        return {
            "q": [float(v) for v in self.q], "success": bool(self.success),
            "position_error": _num(self.position_error), "rotation_error": _num(self.rotation_error),
            "iterations": int(self.iterations), "restarts": int(self.restarts), "reason": str(self.reason),
            "elapsed": float(self.elapsed),
        } | ({} if self.min_distance is None else {"min_distance": _num(self.min_distance)})


def ik_result(q: FloatArray, success: bool, position_error: float, rotation_error: float, iterations: int,
              restarts: int, reason: Reason, elapsed: float, min_distance: float | None) -> IKResult:
    """``IKResult(...)`` of these fields, built without the frozen dataclass's ``__init__``,
    which sets each field through ``object.__setattr__`` (about 1 us of a 10 us solve_ik): the
    same object (fields, equality, repr, pickling), for the solver's per-call path."""
    r = object.__new__(IKResult)
    d = r.__dict__
    d["q"] = q
    d["success"] = success
    d["position_error"] = position_error
    d["rotation_error"] = rotation_error
    d["iterations"] = iterations
    d["restarts"] = restarts
    d["reason"] = reason
    d["elapsed"] = elapsed
    d["min_distance"] = min_distance
    return r


@dataclass(frozen=True)
class BatchIKResult:
    """The answers of :func:`dlsik.solve_ik_batch` for B targets.

    Attributes:
        q: (B, n) joint positions, each as in :class:`IKResult`.
        success: (B,) bool.
        position_error_norm: (B,) the position residuals [m] (``position_error``: the same
            array, its first name); rotation_error: (B,) [rad] (masked as in IKResult).
        iterations: (B,) int; restarts: (B,) int.
        reason: (B,) reason per target, as in :class:`IKResult`; ``"timeout"`` when the
            batch's ``timeout`` or the target's ``target_timeout`` stopped it.
        elapsed: wall-clock time of the whole batch [s] (compilation on first use excluded).
        target_elapsed: (B,) time spent on each target [s]: its share of the wall-clock time
            of the bursts it took part in (all of a burst when no more targets than cores
            were active, else cores / active of it); None when no time budget was given
            (the batch then runs in one compiled call).
        min_distance: with ``collision=``, (B,) the smallest distance [m] of the checked pairs
            at each answer; None without.
    """

    q: FloatArray
    success: np.ndarray
    position_error: FloatArray
    rotation_error: FloatArray
    iterations: np.ndarray
    restarts: np.ndarray
    reason: tuple[Reason, ...]
    elapsed: float
    target_elapsed: FloatArray | None = field(default=None)
    min_distance: FloatArray | None = field(default=None)

    def to_dict(self) -> dict[str, Any]:
        """Plain Python types for JSON (lists per field; non-finite errors become None)."""
        return {
            "q": self.q.tolist(), "success": [bool(v) for v in self.success],
            "position_error": [_num(v) for v in self.position_error],
            "rotation_error": [_num(v) for v in self.rotation_error],
            "iterations": [int(v) for v in self.iterations], "restarts": [int(v) for v in self.restarts],
            "reason": list(self.reason), "elapsed": float(self.elapsed),
            "target_elapsed": None if self.target_elapsed is None else [float(v) for v in self.target_elapsed],
            "success_rate": self.success_rate,
        } | ({} if self.min_distance is None else {"min_distance": [_num(v) for v in self.min_distance]})

    def __len__(self) -> int:
        return int(self.q.shape[0])

    @property
    def position_error_norm(self) -> FloatArray:
        """(B,) |p_d - p(q)| [m] per target: the same array as ``position_error``."""
        return self.position_error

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
            min_distance=None if self.min_distance is None else float(self.min_distance[index]),
        )


@dataclass(frozen=True)
class MultiIKResult(IKResult):
    """The answer of :func:`dlsik.solve_ik` for several tips (a dict of targets, docs/trees.md).

    As :class:`IKResult`, with ``success`` meaning every targeted tip within pos_tol and
    rot_tol and ``position_error`` / ``rotation_error`` the largest over the tips; and
    ``tips``: the targeted tips, in the robot's tip order; ``tip_position_error`` (k,) [m] and
    ``tip_rotation_error`` (k,) [rad]: each tip's masked errors at ``q``.
    """

    tips: tuple[str, ...] = ()
    tip_position_error: FloatArray = field(default_factory=lambda: np.zeros(0))
    tip_rotation_error: FloatArray = field(default_factory=lambda: np.zeros(0))

    def to_dict(self) -> dict[str, Any]:
        """As :meth:`IKResult.to_dict`, with ``tips`` and the per-tip errors."""
        out = super().to_dict()
        out["tips"] = list(self.tips)
        out["tip_position_error"] = [_num(v) for v in self.tip_position_error]
        out["tip_rotation_error"] = [_num(v) for v in self.tip_rotation_error]
        return out


def multi_ik_result(q: FloatArray, success: bool, position_error: float, rotation_error: float, iterations: int,
                    restarts: int, reason: Reason, elapsed: float, tips: tuple[str, ...],
                    tip_position_error: FloatArray, tip_rotation_error: FloatArray,
                    min_distance: float | None = None) -> MultiIKResult:
    """``MultiIKResult(...)`` of these fields, built without the frozen dataclass's ``__init__``,
    as :func:`ik_result`: the same object, for the per-call path."""
    r = object.__new__(MultiIKResult)
    d = r.__dict__
    d["q"] = q
    d["success"] = success
    d["position_error"] = position_error
    d["rotation_error"] = rotation_error
    d["iterations"] = iterations
    d["restarts"] = restarts
    d["reason"] = reason
    d["elapsed"] = elapsed
    d["min_distance"] = min_distance
    d["tips"] = tips
    d["tip_position_error"] = tip_position_error
    d["tip_rotation_error"] = tip_rotation_error
    return r


@dataclass(frozen=True)
class MultiBatchIKResult(BatchIKResult):
    """The answers of :func:`dlsik.solve_ik_batch` for several tips: as :class:`BatchIKResult`
    (errors: the largest over the tips), with ``tips`` and ``tip_position_error`` /
    ``tip_rotation_error`` (B, k)."""

    tips: tuple[str, ...] = ()
    tip_position_error: FloatArray = field(default_factory=lambda: np.zeros((0, 0)))
    tip_rotation_error: FloatArray = field(default_factory=lambda: np.zeros((0, 0)))

    def to_dict(self) -> dict[str, Any]:
        out = super().to_dict()
        out["tips"] = list(self.tips)
        out["tip_position_error"] = [[_num(v) for v in row] for row in self.tip_position_error]
        out["tip_rotation_error"] = [[_num(v) for v in row] for row in self.tip_rotation_error]
        return out

    def __getitem__(self, index: int) -> MultiIKResult:  # type: ignore[override]
        """The b-th answer as a :class:`MultiIKResult` (``elapsed`` is that of the whole batch)."""
        one = BatchIKResult.__getitem__(self, index)
        return MultiIKResult(one.q, one.success, one.position_error, one.rotation_error, one.iterations,
                             one.restarts, one.reason, one.elapsed, one.min_distance, tips=self.tips,
                             tip_position_error=self.tip_position_error[index].copy(),
                             tip_rotation_error=self.tip_rotation_error[index].copy())
