"""What makes one Python call of ``Robot.fk``/``fk_jacobian`` cheap (see ``benchmarks/kinematics.py``).

Numba's type dispatch costs about 0.1 us per array argument plus a fixed cost, as much as the
kinematics itself (about 0.3 us for six joints). ``FK_JAC``/``FK_ONLY`` are the compiled
overloads of :func:`dlsik.model._kernels.fk_jac_packed` and ``fk_only_packed`` (the chain packed
into one array, so fewer arguments to pass) for q a 1-D float64 array of any layout, called
without dispatch. They are found on the first call (the module attribute swaps itself).
Callers must pass exactly those types: the read-only packed chain P from the Robot, q float64
(n,), fresh float64 C-contiguous outputs. (A pool of preallocated outputs was tried and gave
nothing over ``np.empty``.)
"""

from __future__ import annotations

from typing import Any

import numpy as np

from dlsik._typing import FloatArray
from dlsik.model import _kernels as K

__all__ = ["FK_JAC", "FK_ONLY"]


def _strided(q: FloatArray) -> FloatArray:
    """A non-contiguous copy of q (n,): the overload compiled for it takes any 1-D layout."""
    out = np.empty(2 * q.shape[0])[::2]
    out[:] = q
    return out


def _bootstrap_fk_jac(P: FloatArray, q: FloatArray, T: FloatArray, J: FloatArray) -> bool:
    global FK_JAC
    FK_JAC = K.entry_point(K.fk_jac_packed, P, _strided(q), T, J)
    return bool(FK_JAC(P, q, T, J))


def _bootstrap_fk_only(P: FloatArray, q: FloatArray, T: FloatArray) -> bool:
    global FK_ONLY
    FK_ONLY = K.entry_point(K.fk_only_packed, P, _strided(q), T)
    return bool(FK_ONLY(P, q, T))


# (P, q, T, J) -> bool and (P, q, T) -> bool; False when q is not finite
FK_JAC: Any = _bootstrap_fk_jac
FK_ONLY: Any = _bootstrap_fk_only
