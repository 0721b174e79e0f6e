"""What makes one Python call of ``Robot.fk``/``fk_jacobian`` cheap (see ``benchmarks/kinematics.py``).

Numba's type dispatch costs about 0.1 us per array argument plus a fixed cost, as much as the
kinematics itself (about 0.3 us for six joints). ``FK_JAC``/``FK_ONLY`` are the compiled
overloads of :func:`dlsik.model._kernels.fk_jac_tip` and ``fk_only`` for q a 1-D float64 array
of any layout, called without dispatch. They are found on the first call (the module attribute
swaps itself). Callers must pass exactly those types: the read-only ``Robot.chain`` arrays
F (n+1, 4, 4) and jtype (n,), q float64 (n,), fresh float64 C-contiguous outputs.

Tried and dropped (measured in one process, interleaved): a pool of preallocated outputs
(no gain over ``np.empty``); packing F and jtype into one array (the unpacking inside the
kernel cost more than the argument saved).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from dlsik._typing import FloatArray, IntArray
from dlsik.model import _kernels as K

__all__ = ["FK_JAC", "FK_ONLY"]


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


# (F, jtype, q, T, J) -> bool and (F, jtype, q, T) -> bool; False when q is not finite
FK_JAC: Any = _bootstrap_fk_jac
FK_ONLY: Any = _bootstrap_fk_only
