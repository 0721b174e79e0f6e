"""The chain servo step called without numba's type dispatch (``Clik.step``'s per-cycle path).

One servo cycle of :func:`dlsik.clik._servo.servo_step` costs a few microseconds of arithmetic;
numba's dispatcher adds the typing of its ten array arguments (about 0.1 us each) on every
call. :func:`servo_fast` is the same step behind a shim that checks what the dispatcher's
typing would have, and :class:`FastServo` calls the shim's compiled overload directly (its
entry point, found once, on the first cycle of each controller, after the dispatcher's own
call). The shim keeps numba's reference counting: without it (``_nrt=False``, as
:mod:`dlsik.model._fastpath`) the step's state views (:mod:`dlsik.singular._views`) do not
compile.

What the entry point does not check, the caller and the shim do: the caller passes ndarrays of
float64 with the right number of dimensions (a wrong ndim would make the unboxing write past
its structure), and the shim checks the shapes and that q, T_des and twist_des are contiguous
(their strides), returning :data:`LAYOUT` before anything is written; the caller then takes
the validating path, which copies or raises. The arrays of the controller's state are its
own (C-contiguous, writeable, float64 / int64), as the overload was compiled for.
"""

from __future__ import annotations

from typing import Any

import numba as nb

from dlsik._typing import FloatArray, IntArray
from dlsik.clik._servo import servo_step

__all__ = ["FastServo", "servo_fast", "LAYOUT"]

# the status of an argument of another shape or layout (the caller validates and copies)
LAYOUT = -1


def _servo_fast(F: FloatArray, jtype: IntArray, ws: FloatArray, ci: IntArray, cfg: FloatArray, st: FloatArray,
                out: FloatArray, q: FloatArray, T_des: FloatArray, twist_des: FloatArray) -> int:
    """:func:`dlsik.clik._servo.servo_step` (its statuses) when q (n,), T_des (4, 4) and
    twist_des (6,) have these shapes and contiguous strides, else LAYOUT (nothing written).
    The state comes first, so that a partial application leaves the per-cycle arguments."""
    n = jtype.shape[0]
    if (q.shape[0] != n or q.strides[0] != 8 or T_des.shape[0] != 4 or T_des.shape[1] != 4
            or T_des.strides[0] != 32 or T_des.strides[1] != 8 or twist_des.shape[0] != 6
            or twist_des.strides[0] != 8):
        return LAYOUT
    return servo_step(F, jtype, q, T_des, twist_des, ws, ci, cfg, st, out)


servo_fast = nb.njit(cache=True)(_servo_fast)


def _overload(dispatcher: Any, args: tuple[Any, ...]) -> Any:
    """The compiled overload of ``dispatcher`` for ``args`` (after a call), or the dispatcher."""
    signature = tuple(nb.typeof(a) for a in args)
    overload = getattr(dispatcher, "overloads", {}).get(signature)
    return getattr(overload, "entry_point", dispatcher)


class FastServo:
    """``call(q, T_des, twist_des) -> status``: one cycle on a controller's state arrays.

    The first call goes through the dispatcher (compiling or loading the shim) and resolves the
    entry point for the later ones; arguments as the module docstring says.
    """

    __slots__ = ("call", "_state")

    def __init__(self, F: FloatArray, jtype: IntArray, ws: FloatArray, ci: IntArray, cfg: FloatArray,
                 st: FloatArray, out: FloatArray) -> None:
        self._state = (F, jtype, ws, ci, cfg, st, out)
        self.call = self._first

    def _first(self, q: FloatArray, T_des: FloatArray, twist_des: FloatArray) -> int:
        from functools import partial

        # the overload for C-contiguous writeable arrays (a read-only one would compile another):
        # other arrays take the validating path until a first such call
        if not (q.flags.carray and T_des.flags.carray and twist_des.flags.carray):
            return LAYOUT
        args = (*self._state, q, T_des, twist_des)
        status = int(servo_fast(*args))
        self.call = partial(_overload(servo_fast, args), *self._state)
        return status
