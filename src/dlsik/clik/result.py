"""The result of one CLIK cycle: :class:`ClikStep`."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from dlsik._typing import FloatArray

__all__ = ["ClikStep", "chain_servo_fields", "decode_raw"]


def decode_raw(raw: FloatArray, n: int, ne: int = 6) -> dict[str, Any]:
    """The servo step's per-cycle outputs from its raw rows (..., n + ne + 4 + 3 L + 2 n).

    Layout (see dlsik.clik._layout): dq (n), e (ne: 6 per frame, 6 for a chain), task scale,
    sigma_min_est, infeasible, iterations, lam2 (L), level scale (L), level sigma (L),
    saturated (n), conflict (n).
    """
    L = (raw.shape[-1] - 3 * n - ne - 4) // 3
    o = n + ne + 4
    m = o + 3 * L
    return {"task_scale": raw[..., n + ne], "lam2_levels": raw[..., o : o + L],
            "level_scale": raw[..., o + L : o + 2 * L], "sigma_levels": raw[..., o + 2 * L : m],
            "saturated": raw[..., m : m + n] != 0.0, "limit_conflict": raw[..., m + n : m + 2 * n] != 0.0}


_LAZY = frozenset(("error", "solve"))


def chain_servo_fields(raw: FloatArray, dq: FloatArray, ne: int = 6) -> dict[str, Any]:
    """``error`` (ne,) and ``solve`` (a ``DlsStep`` of the main level: dq, lam2, sigma_min_est)
    of a servo step, as views of its raw row (layout: :func:`decode_raw`; ne = 6 for a chain,
    6 K for a tree's K frame tasks)."""
    from dlsik.inverse import DlsStep

    n = dq.shape[0]
    res = object.__new__(DlsStep)
    res.__dict__.update(dq=dq, lam2=raw[n + ne + 4], sigma_est=raw[n + ne + 1 : n + ne + 2])
    return {"error": raw[n : n + ne], "solve": res}


@dataclass(frozen=True)
class ClikStep:
    """The result of one CLIK cycle at the measured q (the next q is ``q + dt * dq``).

    Attributes:
        dq: joint speed command (n,) [rad/s] (or m/s for prismatic joints).
        error: pose error e = [e_p; e_o] (6,) at q, before the step; on a tree (or with
            :class:`dlsik.tasks.Frame` tasks) the errors of every frame task, 6 each, in the
            order of ``frames`` (6 K,).
        solve: the inverse's own result (a ``DlsStep`` for ``DampedInverse``; in the servo step
            a ``DlsStep`` of the main level: its dq, lam2 and sigma_min).
        raw: the servo step's output row (None for the plain step), read by the properties
            ``task_scale``, ``saturated``, ``lam2_levels``, ``level_scale``, ``sigma_levels``
            and ``limit_conflict``.
        min_distance: with collision avoidance (``collision=``), the smallest signed distance
            [m] of the checked pairs at q (inf without).
        held: with collision avoidance, what :attr:`active_pairs` names (the packed pairs, the
            rows' held flags and their pairs), None when no row was held.
        frames: the frame tasks' names in the order of ``error`` (the main task's tips, the
            lower levels' tips, the Frame tasks' links); () for a chain's one tip.
    """

    dq: FloatArray
    error: FloatArray
    solve: Any
    raw: FloatArray | None = None
    min_distance: float = float("inf")
    held: Any = None
    frames: tuple[str, ...] = ()

    def __getattr__(self, name: str) -> Any:
        """``error`` and ``solve`` of a servo step, made from ``raw`` on first read (the per-cycle
        paths store ``dq``, ``raw`` and a tree's ``frames`` only: :func:`chain_servo_fields`)."""
        d = self.__dict__
        if name in _LAZY and d.get("raw") is not None and "dq" in d:
            d.update(chain_servo_fields(d["raw"], d["dq"], 6 * len(d.get("frames", ())) or 6))
            return d[name]
        raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")

    @property
    def frame_errors(self) -> dict[str, FloatArray]:
        """Each frame task's error e = [e_p; e_o] (6,) by name (a chain: its tip as ``"tip"``)."""
        names = self.frames or ("tip",)
        return {name: self.error[6 * i : 6 * i + 6] for i, name in enumerate(names)}

    @property
    def active_pairs(self) -> tuple[tuple[str, str], ...]:
        """The named pairs (link, link or link, obstacle) whose damper constraint was held at its
        bound this cycle (named on first read)."""
        if self.held is None:
            return ()
        from dlsik.clik.collision import active_pairs

        return active_pairs(*self.held)

    def _field(self, name: str) -> Any:
        return None if self.raw is None else decode_raw(self.raw, self.dq.shape[0], self.error.shape[0])[name]

    @property
    def task_scale(self) -> float:
        """s in [0, 1]: the share of the main task's commanded twist met within the bounds (1.0:
        met; docs/servo.md). Always 1.0 in the plain step."""
        return 1.0 if self.raw is None else float(self.raw[self.dq.shape[0] + self.error.shape[0]])

    @property
    def saturated(self) -> np.ndarray | None:
        """(n,) bool, joints held at a speed bound this cycle (None in the plain step)."""
        return self._field("saturated")

    @property
    def lam2_levels(self) -> FloatArray | None:
        """(L,) damping lambda^2 of each level, main task first (None in the plain step)."""
        return self._field("lam2_levels")

    @property
    def level_scale(self) -> FloatArray | None:
        """(L,) the scale applied to each level (1.0: met in full)."""
        return self._field("level_scale")

    @property
    def sigma_levels(self) -> FloatArray | None:
        """(L,) the smallest relevant singular value of each level's Jacobian in the null space
        above it (the main task's sigma_min first; near 0: an algorithmic singularity, damped by
        that level's schedule)."""
        return self._field("sigma_levels")

    @property
    def limit_conflict(self) -> np.ndarray | None:
        """(n,) bool, joints whose bounds conflicted (a start outside the position range, driven
        back at the speed limit; or a brake beyond the acceleration limit)."""
        return self._field("limit_conflict")

    @property
    def position_error(self) -> FloatArray:
        """e_p = p_d - p(q) (3,) [m] (of the first frame task on a tree: see :attr:`frame_errors`;
        also ``position_error_vector``)."""
        return self.error[:3]

    @property
    def position_error_vector(self) -> FloatArray:
        """e_p = p_d - p(q) (3,) [m]: the same vector as ``position_error``."""
        return self.error[:3]

    @property
    def orientation_error(self) -> FloatArray:
        """e_o (3,) as fed back (quaternion: |e_o| = sin(theta/2), theta the rotation error)."""
        return self.error[3:]

    @property
    def lam2(self) -> float:
        """Damping factor lambda^2 used by the inverse."""
        return float(self.solve.lam2)

    @property
    def sigma_min_est(self) -> float:
        """The inverse's estimate of the smallest singular value of J(q)."""
        return float(self.solve.sigma_min_est)
