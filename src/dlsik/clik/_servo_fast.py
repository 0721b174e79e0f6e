"""The chain servo step called without numba's type dispatch (``Clik.step``'s per-cycle path).

One servo cycle of :func:`dlsik.clik._servo.servo_step` costs a few microseconds of arithmetic;
numba's dispatcher adds the typing of its ten array arguments on every call, and even a
compiled overload's entry point unboxes each array it is given (about 0.1 us each).
:func:`servo_packed` is the same step behind a shim that takes the controller's state in two
arrays, ``fb`` (float64: the chain F, ws, cfg, st and out, one after the other) and ``ib``
(int64: the header of the ``P_*`` indices, then jtype and ci), cut into the step's arrays inside
the compiled call (reference-count-free views, :mod:`dlsik.singular._views`); it checks what
the dispatcher's typing would have, and :class:`FastServo` calls its compiled overload directly
(its entry point, found once, on the first cycle of each controller, after the dispatcher's own
call). The controller's arrays are then views of ``fb`` and ``ib`` (:attr:`FastServo.views`),
so that what Python writes between cycles (a reset, a captured posture) is what the step reads.

What the entry point does not check, the caller and the shim do: the caller passes ndarrays of
float64 with the right number of dimensions (a wrong ndim would make the unboxing write past
its structure), and the shim checks the shapes and that q, T_des and twist_des are contiguous
(their strides), returning :data:`LAYOUT` before anything is written; the caller then takes
the validating path, which copies or raises. ``fb`` and ``ib`` are the controller's own
(C-contiguous, writeable), as the overload was compiled for.
"""

from __future__ import annotations

from typing import Any

import numba as nb
import numpy as np

from dlsik._typing import FloatArray, IntArray
from dlsik.clik._servo import servo_step
from dlsik.singular._views import view1, view3

__all__ = ["FastServo", "servo_packed", "LAYOUT"]

# the status of an argument of another shape or layout (the caller validates and copies)
LAYOUT = -1
# the header of ib: n, the lengths of ws, ci, cfg, st, out (F is (n + 1, 4, 4) at fb[0])
P_N, P_WS, P_CI, P_CFG, P_ST, P_OUT = range(6)
P_H = 6


def _servo_packed(fb: FloatArray, ib: IntArray, q: FloatArray, T_des: FloatArray, twist_des: FloatArray) -> int:
    """:func:`dlsik.clik._servo.servo_step` (its statuses) on the state packed in fb and ib when
    q (n,), T_des (4, 4) and twist_des (6,) have these shapes and contiguous strides, else LAYOUT
    (nothing written)."""
    n = ib[P_N]
    if (q.shape[0] != n or q.strides[0] != 8 or T_des.shape[0] != 4 or T_des.shape[1] != 4
            or T_des.strides[0] != 32 or T_des.strides[1] != 8 or twist_des.shape[0] != 6
            or twist_des.strides[0] != 8):
        return LAYOUT
    F = view3(fb, 0, n + 1, 4, 4)
    o = 16 * (n + 1)
    ws = view1(fb, o, ib[P_WS])
    o += ib[P_WS]
    cfg = view1(fb, o, ib[P_CFG])
    o += ib[P_CFG]
    st = view1(fb, o, ib[P_ST])
    o += ib[P_ST]
    out = view1(fb, o, ib[P_OUT])
    jtype = view1(ib, P_H, n)
    ci = view1(ib, P_H + n, ib[P_CI])
    return servo_step(F, jtype, q, T_des, twist_des, ws, ci, cfg, st, out)


servo_packed = nb.njit(cache=True)(_servo_packed)


def _overload(dispatcher: Any, args: tuple[Any, ...]) -> Any:
    """The compiled overload of ``dispatcher`` for ``args`` (after a call), or the dispatcher."""
    signature = tuple(nb.typeof(a) for a in args)
    overload = getattr(dispatcher, "overloads", {}).get(signature)
    return getattr(overload, "entry_point", dispatcher)


def _pack(arrays: tuple[Any, ...], dtype: Any) -> tuple[Any, list[Any]]:
    """One array of ``dtype`` holding ``arrays`` one after the other, and views of it shaped as they are."""
    blob = np.concatenate([np.ravel(a) for a in arrays]).astype(dtype, copy=False)
    views, o = [], 0
    for a in arrays:
        views.append(blob[o : o + a.size].reshape(a.shape))
        o += a.size
    return blob, views


class FastServo:
    """``call(q, T_des, twist_des) -> status``: one cycle on a controller's state.

    Takes copies of the state arrays (F (n + 1, 4, 4), jtype, ws, ci, cfg, st, out) into the
    packed ``fb`` and ``ib``; :attr:`views` are the same seven as views of them, which the
    controller keeps in their place. The first call goes through the dispatcher (compiling or
    loading the shim) and resolves the entry point for the later ones; arguments as the module
    docstring says.
    """

    __slots__ = ("call", "views", "_fb", "_ib")

    def __init__(self, F: FloatArray, jtype: IntArray, ws: FloatArray, ci: IntArray, cfg: FloatArray,
                 st: FloatArray, out: FloatArray) -> None:
        n = jtype.shape[0]
        head = np.zeros(P_H, dtype=np.int64)
        head[P_N], head[P_WS], head[P_CI], head[P_CFG], head[P_ST], head[P_OUT] = (
            n, ws.size, ci.size, cfg.size, st.size, out.size)
        self._fb, (F2, ws2, cfg2, st2, out2) = _pack((F, ws, cfg, st, out), np.float64)
        self._ib, (_, jt2, ci2) = _pack((head, jtype, ci), np.int64)
        self.views = (F2, jt2, ws2, ci2, cfg2, st2, out2)
        self.call = self._first

    def _first(self, q: FloatArray, T_des: FloatArray, twist_des: FloatArray) -> int:
        from functools import partial

        # the overload for C-contiguous writeable arrays (a read-only one would compile another):
        # other arrays take the validating path until a first such call
        if not (q.flags.carray and T_des.flags.carray and twist_des.flags.carray):
            return LAYOUT
        args = (self._fb, self._ib, q, T_des, twist_des)
        status = int(servo_packed(*args))
        self.call = partial(_overload(servo_packed, args), self._fb, self._ib)
        return status
