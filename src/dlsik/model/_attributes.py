"""The read-only attributes of :class:`dlsik.Robot` and its named configurations (a mixin:
``robot.py`` keeps construction and kinematics)."""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from dlsik._typing import ArrayLike, FloatArray, IntArray
from dlsik.model.joint import Joint
from dlsik.validation import check_int

__all__ = ["RobotAttributes"]


class RobotAttributes:
    """Names, limits, transforms and configurations; the slots are :class:`dlsik.Robot`'s."""

    __slots__ = ()
    _name: str
    _source: str
    _dof: int
    _joints: tuple[Joint, ...]
    _names: tuple[str, ...]
    _lower: FloatArray
    _upper: FloatArray
    _vel: FloatArray
    _continuous: FloatArray
    _base: FloatArray
    _tool: FloatArray
    _configurations: Mapping[str, FloatArray]
    _wrist_offset: FloatArray | None
    _F: FloatArray
    _jtype: IntArray

    @property
    def name(self) -> str:
        return self._name

    @property
    def source(self) -> str:
        """Where the model's parameters come from."""
        return self._source

    @property
    def dof(self) -> int:
        """Number of actuated joints n."""
        return self._dof

    @property
    def joints(self) -> tuple[Joint, ...]:
        return self._joints

    @property
    def joint_names(self) -> tuple[str, ...]:
        """Joint names, base to tip."""
        return self._names

    @property
    def joint_types(self) -> tuple[str, ...]:
        return tuple(j.type for j in self._joints)

    @property
    def lower(self) -> FloatArray:
        """Lower position limits (n,) [rad or m]; ``-inf`` for continuous joints."""
        return self._lower

    @property
    def upper(self) -> FloatArray:
        """Upper position limits (n,) [rad or m]; ``inf`` for continuous joints."""
        return self._upper

    @property
    def velocity_limits(self) -> FloatArray:
        """Joint speed limits (n,) [rad/s or m/s]; ``inf`` where unknown."""
        return self._vel

    @property
    def continuous(self) -> FloatArray:
        """Boolean mask (n,) of continuous (unbounded, wrapping) joints."""
        return self._continuous

    @property
    def base(self) -> FloatArray:
        return self._base

    @property
    def tool(self) -> FloatArray:
        return self._tool

    @property
    def configurations(self) -> Mapping[str, FloatArray]:
        """Named joint configurations (read-only)."""
        return self._configurations

    @property
    def wrist_offset(self) -> FloatArray | None:
        """The wrist centre (3,) [m] in the tip frame, or None when the arm has none."""
        return self._wrist_offset

    @property
    def chain(self) -> tuple[FloatArray, IntArray]:
        """Kernel form ``(F (n+1, 4, 4), jtype (n,))`` for compiled code (see ``_kernels``)."""
        return self._F, self._jtype

    def configuration(self, name: str) -> FloatArray:
        """The named configuration ``name``; the message lists the names there are."""
        try:
            return self._configurations[name]
        except KeyError:
            from dlsik.errors import UnknownNameError

            names = ", ".join(self._configurations) or "(none)"
            raise UnknownNameError(f"unknown configuration {name!r} of {self._name}; configurations: {names}") from None

    def mid_configuration(self) -> FloatArray:
        """The middle of the joint range (n,); 0 for unbounded joints."""
        finite = np.isfinite(self._lower) & np.isfinite(self._upper)
        return np.where(finite, 0.5 * (np.where(finite, self._lower, 0) + np.where(finite, self._upper, 0)), 0.0)

    def random_configurations(self, count: int, *, seed: int | None = 0) -> FloatArray:
        """``count`` configurations (count, n) uniform within the limits ([-pi, pi] if unbounded)."""
        count = check_int(count, "count", low=0)
        if seed is not None:
            seed = check_int(seed, "seed", low=0)
        rng = np.random.default_rng(seed)
        lo = np.where(np.isfinite(self._lower), self._lower, -math.pi)
        hi = np.where(np.isfinite(self._upper), self._upper, math.pi)
        return rng.uniform(lo, hi, size=(count, self._dof))

    def within_limits(self, q: ArrayLike, *, tol: float = 0.0) -> bool | np.ndarray:
        """Whether q (n,) or (B, n) lies within the position limits (to ``tol``)."""
        qa = self._check_q(q)  # type: ignore[attr-defined]
        ok = np.all((qa >= self._lower - tol) & (qa <= self._upper + tol), axis=-1)
        return bool(ok) if qa.ndim == 1 else ok

    # ------------------------------------------------------------------ kinematics
