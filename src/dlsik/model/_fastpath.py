"""What makes one Python call of ``Robot.fk``/``fk_jacobian`` cheap (see ``benchmarks/kinematics.py``).

Numba's type dispatch costs about 0.1 us per array argument plus a fixed cost, as much as the
kinematics itself (about 0.3 us for six joints). ``FK_JAC``/``FK_ONLY``/``FK_JAC_PACKED`` are
the compiled overloads of :func:`dlsik.model._kernels.fk_jac_tip`, ``fk_only`` and
``fk_jac_packed`` for q a 1-D float64 array of any layout (and, for ``FK_JAC_PACKED``, T and J
2-D float64 arrays of any layout), called without dispatch. They are found on the first call
(the module attribute swaps itself). Nothing checks the arguments' types, so callers must pass
exactly those: the read-only ``Robot.chain`` arrays F (n+1, 4, 4) and jtype (n,) (or the packed
chain), float64 arrays of the stated number of dimensions, writable outputs. (A wrong number
of dimensions would corrupt memory; ``fk_jac_packed`` checks the sizes itself.)

Tried and dropped (measured in one process, interleaved): a pool of preallocated outputs
(no gain over ``np.empty``); allocating T and J inside the kernel (boxing two arrays costs
more than two ``np.empty``); numba's dispatcher with compilation disabled (its type checks in
C cost more than the Python checks of the fast path).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from dlsik._typing import FloatArray, IntArray
from dlsik.errors import InputError
from dlsik.model import _kernels as K

__all__ = ["FK_JAC", "FK_ONLY", "FK_JAC_PACKED", "check_out"]


def _strided(q: FloatArray) -> FloatArray:
    """A non-contiguous copy of q (n,): the overload compiled for it takes any 1-D layout."""
    out = np.empty(2 * q.shape[0])[::2]
    out[:] = q
    return out


def _bootstrap_fk_jac(F: FloatArray, jtype: IntArray, q: FloatArray, T: FloatArray, J: FloatArray) -> bool:
    global FK_JAC
    FK_JAC = K.entry_point(K.fk_jac_tip, F, jtype, _strided(q), T, J)
    return bool(FK_JAC(F, jtype, q, T, J))


def _bootstrap_fk_only(F: FloatArray, jtype: IntArray, q: FloatArray, T: FloatArray) -> bool:
    global FK_ONLY
    FK_ONLY = K.entry_point(K.fk_only, F, jtype, _strided(q), T)
    return bool(FK_ONLY(F, jtype, q, T))


def _bootstrap_fk_jac_packed(Fp: FloatArray, q: FloatArray, T: FloatArray, J: FloatArray) -> int:
    global FK_JAC_PACKED
    FK_JAC_PACKED = K.entry_point(K.fk_jac_packed, Fp, _strided(q), _strided_2d(T), _strided_2d(J))
    return int(FK_JAC_PACKED(Fp, q, T, J))


def _strided_2d(a: FloatArray) -> FloatArray:
    """A non-contiguous (r, c) array: the overload compiled for it takes any 2-D layout."""
    return np.empty((a.shape[0], 2 * a.shape[1]))[:, ::2]


# (Fp, q, T, J) -> 0 done, 1 q not finite, 2 a wrong shape; any layout, float64, T and J writable
FK_JAC_PACKED: Any = _bootstrap_fk_jac_packed
# (F, jtype, q, T, J) -> bool and (F, jtype, q, T) -> bool; False when q is not finite
FK_JAC: Any = _bootstrap_fk_jac
FK_ONLY: Any = _bootstrap_fk_only


def check_out(out: Any, t_shape: tuple[int, ...], j_shape: tuple[int, ...]) -> tuple[FloatArray, FloatArray]:
    """``out = (T, J)``: float64, C-contiguous, writable, of shapes t_shape and j_shape."""
    if type(out) is tuple and len(out) == 2:
        T, J = out
        if (type(T) is np.ndarray and type(J) is np.ndarray and T.dtype == np.float64 and J.dtype == np.float64
                and T.shape == t_shape and J.shape == j_shape and T.flags.carray and J.flags.carray):
            return T, J
    got = [(type(a).__name__, getattr(a, "dtype", None), getattr(a, "shape", None)) for a in
           (out if isinstance(out, (tuple, list)) else (out,))]
    raise InputError(f"out: expected a tuple (T, J) of writable C-contiguous float64 arrays of shapes "
                     f"{t_shape} and {j_shape}, got {got}")
