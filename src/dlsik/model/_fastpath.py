"""What makes one call of ``Robot.fk`` / ``jacobian`` / ``fk_jacobian`` cheap (benchmarks/kinematics.py).

(An aligned C-contiguous float64 q without options first tries the native built-ins of
:mod:`dlsik.model._native`, which do the whole call in one C function; this path takes every
other single configuration, and ``out=``.)

One call of ``robot.fk_jacobian(q)`` costs little arithmetic (about 0.1 us for seven joints)
and, as first written, more than ten times that around it: numba's type dispatch (about
0.1 us per array argument plus a fixed cost), the reference-counted handle numba wraps around
every array it unboxes (about 40 ns each), two ``np.empty`` (about 0.1 us each, which stay)
and the Python checks. Here ``FK_JAC``, ``FK`` and ``JAC`` are the compiled overloads of
:func:`fk_jac_packed`, :func:`fk_packed` and :func:`jac_packed`, compiled without reference
counting (:func:`njit_uncounted`), for q a 1-D float64 array of any layout and T, J
C-contiguous float64 arrays, and called without dispatch. Each is found on its first call
(the module attribute swaps itself).

Nothing checks the arguments' types, so callers must pass exactly those: the read-only
``Robot._Fp`` chain, q a float64 ndarray with ndim 1, T and J writable C-contiguous float64
arrays with ndim 2 (a wrong number of dimensions or layout would read or write the wrong
memory). The kernels check the sizes, finiteness and overlap of q with the outputs
themselves and return a status: 0 done, 1 q not finite, 2 a wrong shape, 3 an output
overlaps q; on anything but 0 the caller takes its fully-validating path, which raises.

Trees (:mod:`dlsik.model.tree`) have the same: ``TREE_FK_JAC`` and ``TREE_FK``, the compiled
overloads of :func:`tree_fk_jac_packed` and :func:`tree_fk_packed`, for the read-only packed tree
``TreeRobot._tree``, the bodies' int64 indices, q as above, and the scratch W (n, 3, 4) and T
(k, 4, 4), J (6k, n), all C-contiguous float64 (same status codes).

Two numba details are relied on, each with a fallback (pinned by tests/unit/test_fastpath.py):
``dispatcher.overloads[signature].entry_point`` (without it the plain dispatcher is called)
and the ``_nrt=False`` option (refused: the same function compiled with reference counting).

Tried and dropped (measured in one process, interleaved): a pool of preallocated outputs
(no gain over ``np.empty``); allocating T and J inside the kernel (boxing two arrays costs
more than two ``np.empty``); one buffer for T and J with views, by slicing or by the fields
of a structured dtype (both cost more than two ``np.empty``); numba's dispatcher with
compilation disabled (its type checks in C cost more than the Python checks); the chain
passed as an address instead of an array (an int argument costs as much as an array once
nothing is reference-counted). The keyword-only options (point, frame, out) cost nothing
measurable: CPython 3.11 does not specialise the call of a function with keyword-only
parameters, yet the same method body with them positional took the same time per call
(Panda, thread CPU time, a loop of 2,000 calls, best of 40: 912 against 911 ns, called as a
method and as a bound method alike); the two ``np.empty`` and the compiled call are the cost.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numba as nb
import numpy as np

from dlsik._compile import in_cache, uncompiled
from dlsik._typing import FloatArray
from dlsik.errors import InputError
from dlsik.model import _kernels as K
from dlsik.model._kernels import _fk_jac_core  # by name: dlsik._compile.uncompiled swaps it for its Python
from dlsik.model import _tree_kernels as TK

__all__ = [
    "FK_JAC", "FK", "JAC", "fk_jac_packed", "fk_packed", "jac_packed", "njit_uncounted", "entry_point", "overload_entry",
    "resolve", "check_out", "TREE_FK_JAC", "TREE_FK", "tree_fk_jac_packed", "tree_fk_packed",
]


def njit_uncounted(py_func: Callable[..., Any]) -> Any:
    """``njit(cache=True)`` without numba's reference counting (its ``_nrt=False`` option).

    For the per-call kernels of this module, which allocate nothing: numba then unboxes an array
    argument without wrapping it in a reference-counted handle, and the kernel body counts no
    references, about 150 ns less per call with four arrays (measured as in
    ``benchmarks/kinematics.py``). The option is numba's own but undocumented; numba checks it
    only when the kernel compiles, and :func:`resolve` compiles the same function with
    reference counting when this numba refuses it.
    """
    return nb.njit(cache=True, _nrt=False)(py_func)


@nb.njit(inline="always")
def _span(a: FloatArray) -> tuple[int, int]:
    """First and one-past-last byte address of a 1-D or C-contiguous array's elements."""
    lo = np.intp(a.ctypes.data)  # signed, like the strides (uint64 + int64 would be a float)
    if a.ndim == 1:
        step = (a.shape[0] - 1) * a.strides[0]
        return (lo + step, lo + 8) if step < 0 else (lo, lo + step + 8)
    return lo, lo + 8 * a.size


@nb.njit(inline="always")
def _shares(q: FloatArray, a: FloatArray) -> bool:
    """Whether the byte ranges of q and a overlap (a written output would change q)."""
    q_lo, q_hi = _span(q)
    a_lo, a_hi = _span(a)
    return q_lo < a_hi and a_lo < q_hi


@nb.njit(inline="always")
def _packed_status(Fp: FloatArray, q: FloatArray, T: FloatArray, J: FloatArray, pose: bool, jac: bool) -> int:
    """0 when q (n,), T (4, 4) and J (6, n) fit the chain and the outputs do not overlap q,
    2 for a wrong shape, 3 for an overlap (only the flagged outputs are looked at)."""
    n = Fp.shape[0] - 1
    if q.shape[0] != n or (pose and (T.shape[0] != 4 or T.shape[1] != 4)):
        return 2
    if jac and (J.shape[0] != 6 or J.shape[1] != n):
        return 2
    return 3 if (pose and _shares(q, T)) or (jac and _shares(q, J)) else 0


def _fk_jac_packed(Fp: FloatArray, q: FloatArray, T: FloatArray, J: FloatArray) -> int:
    """:func:`~dlsik.model._kernels.fk_jac_tip` on a :func:`~dlsik.model._kernels.pack_chain`
    array, checking the arguments itself.

    Returns 0 (done), 1 (q not finite), 2 (q, T or J of the wrong shape) or 3 (T or J
    overlaps q); nothing is written unless 0 or 1. q may have any stride (it is compiled for
    any layout); T and J must be C-contiguous.
    """
    status = _packed_status(Fp, q, T, J, True, True)
    if status != 0:
        return status
    n = Fp.shape[0] - 1
    return 0 if _fk_jac_core(Fp, Fp[:n, 3, 0], q, (0.0, 0.0, 0.0), T, J, True, True) else 1


def _fk_packed(Fp: FloatArray, q: FloatArray, T: FloatArray) -> int:
    """The tip pose T (4, 4) only; status codes as :func:`fk_jac_packed`."""
    status = _packed_status(Fp, q, T, T, True, False)
    if status != 0:
        return status
    n = Fp.shape[0] - 1
    return 0 if _fk_jac_core(Fp, Fp[:n, 3, 0], q, (0.0, 0.0, 0.0), T, T, False, True) else 1


def _jac_packed(Fp: FloatArray, q: FloatArray, J: FloatArray) -> int:
    """The tip Jacobian J (6, n) only (the pose is not stored); status codes as :func:`fk_jac_packed`."""
    status = _packed_status(Fp, q, J, J, False, True)
    if status != 0:
        return status
    n = Fp.shape[0] - 1
    return 0 if _fk_jac_core(Fp, Fp[:n, 3, 0], q, (0.0, 0.0, 0.0), J, J, True, False) else 1


@nb.njit(inline="always")
def _tree_status(P: FloatArray, bodies: FloatArray, q: FloatArray, W: FloatArray, T: FloatArray, J: FloatArray,
                 jac: bool) -> int:
    """0 when q (n,), W (n, 3, 4), T (k, 4, 4) and J (6k, n) fit the packed tree P and the k
    bodies, 2 for a wrong shape, 3 when T or J overlaps q."""
    n = int(P[0, 3, 2])
    k = bodies.shape[0]
    if q.shape[0] != n or W.shape[0] != n or W.shape[1] != 3 or W.shape[2] != 4:
        return 2
    if T.shape[0] != k or T.shape[1] != 4 or T.shape[2] != 4:
        return 2
    if jac and (J.shape[0] != 6 * k or J.shape[1] != n):
        return 2
    return 3 if _shares(q, T) or (jac and _shares(q, J)) or _shares(q, W) else 0


def _tree_fk_jac_packed(P: FloatArray, bodies: FloatArray, q: FloatArray, W: FloatArray, T: FloatArray,
                        J: FloatArray) -> int:
    """:func:`dlsik.model._tree_kernels.bodies_fk_jac` at the bodies' origins, checking the
    arguments itself (status codes as :func:`fk_jac_packed`); W (n, 3, 4) is scratch."""
    status = _tree_status(P, bodies, q, W, T, J, True)
    if status != 0:
        return status
    return 0 if TK._bodies(TK.tree_view(P), q, bodies, (0.0, 0.0, 0.0), W, T, J) else 1


def _tree_fk_packed(P: FloatArray, bodies: FloatArray, q: FloatArray, W: FloatArray, T: FloatArray) -> int:
    """The bodies' poses T (k, 4, 4) only; status codes as :func:`fk_jac_packed`."""
    status = _tree_status(P, bodies, q, W, T, T, False)
    if status != 0:
        return status
    return 0 if TK._poses(TK.tree_view(P), q, bodies, W, T) else 1


fk_jac_packed = njit_uncounted(_fk_jac_packed)
fk_packed = njit_uncounted(_fk_packed)
jac_packed = njit_uncounted(_jac_packed)
tree_fk_jac_packed = njit_uncounted(_tree_fk_jac_packed)
tree_fk_packed = njit_uncounted(_tree_fk_packed)


def entry_point(dispatcher: Any, *args: Any) -> Callable[..., Any]:
    """The compiled overload of ``dispatcher`` for the numba types of ``args``.

    Calling it skips numba's type dispatch. The caller must then pass arguments of exactly
    these types (dtype, ndim, layout); nothing checks them. Falls back to the dispatcher
    itself when this numba keeps its overloads elsewhere.
    """
    dispatcher(*args)
    return overload_entry(dispatcher, *args)


def overload_entry(dispatcher: Any, *args: Any) -> Callable[..., Any]:
    """:func:`entry_point` after the caller's own call of ``dispatcher`` with ``args`` (its
    overload for their types is compiled or loaded then): the entry point, or the dispatcher."""
    signature = tuple(nb.typeof(a) for a in args)
    overload = getattr(dispatcher, "overloads", {}).get(signature)
    return getattr(overload, "entry_point", dispatcher)


def resolve(dispatcher: Any, *args: Any) -> Callable[..., Any]:
    """:func:`entry_point` of a :func:`njit_uncounted` kernel, or of the
    same Python function compiled with reference counting when this numba refuses ``_nrt=False``
    (numba reports an unknown option only when the kernel first compiles)."""
    try:
        return entry_point(dispatcher, *args)
    except (KeyError, TypeError, nb.core.errors.NumbaError):
        return entry_point(nb.njit(dispatcher.py_func), *args)


def _strided(q: FloatArray) -> FloatArray:
    """A non-contiguous 1-D float64 array: the overload compiled for it takes any 1-D layout.

    At least two entries whatever q's length: numpy calls an array of 0 or 1 entries
    contiguous, and an overload compiled for contiguous q (shared by robots of every size)
    would read a strided q of another robot wrongly. The values do not matter.
    """
    return np.zeros(2 * max(q.shape[0], 2))[::2]


def _bootstrap_fk_jac(Fp: FloatArray, q: FloatArray, T: FloatArray, J: FloatArray) -> int:
    global FK_JAC
    FK_JAC = resolve(fk_jac_packed, Fp, _strided(q), T, J)
    return int(FK_JAC(Fp, q, T, J))


_INTERPRETED_FK: list[bool] = []  # [True] once a robot.fk of this process has run interpreted


def _bootstrap_fk(Fp: FloatArray, q: FloatArray, T: FloatArray) -> int:
    """The first single-configuration ``robot.fk`` of a process: compiled when numba's cache
    holds :func:`fk_packed`'s overload (it loads in milliseconds), else run once by the
    interpreter (:func:`dlsik._compile.uncompiled`: the same operations, the same bits) instead
    of waiting seconds for the compilation, which the next call then does."""
    global FK
    if not _INTERPRETED_FK:
        _INTERPRETED_FK.append(True)
        signature = tuple(nb.typeof(a) for a in (Fp, _strided(q), T))
        if not in_cache(fk_packed, signature):
            try:
                with np.errstate(all="ignore"):  # non-finite q: status 1, as compiled
                    return int(uncompiled(fk_packed)(Fp, q, T))
            except Exception:  # noqa: BLE001 - an input the interpreter takes differently: compiled decides
                pass
    FK = resolve(fk_packed, Fp, _strided(q), T)
    return int(FK(Fp, q, T))


def _bootstrap_jac(Fp: FloatArray, q: FloatArray, J: FloatArray) -> int:
    global JAC
    JAC = resolve(jac_packed, Fp, _strided(q), J)
    return int(JAC(Fp, q, J))


def _bootstrap_tree_fk_jac(P: FloatArray, bodies: FloatArray, q: FloatArray, W: FloatArray, T: FloatArray,
                           J: FloatArray) -> int:
    global TREE_FK_JAC
    TREE_FK_JAC = resolve(tree_fk_jac_packed, P, bodies, _strided(q), W, T, J)
    return int(TREE_FK_JAC(P, bodies, q, W, T, J))


def _bootstrap_tree_fk(P: FloatArray, bodies: FloatArray, q: FloatArray, W: FloatArray, T: FloatArray) -> int:
    global TREE_FK
    TREE_FK = resolve(tree_fk_packed, P, bodies, _strided(q), W, T)
    return int(TREE_FK(P, bodies, q, W, T))


# (Fp, q, T, J) -> status, (Fp, q, T) -> status, (Fp, q, J) -> status; see the module docstring
FK_JAC: Any = _bootstrap_fk_jac
FK: Any = _bootstrap_fk
JAC: Any = _bootstrap_jac
# trees (dlsik.model.tree): (P, bodies, q, W, T, J) -> status, (P, bodies, q, W, T) -> status, with the
# read-only packed tree P and bodies of a TreeRobot, W (n, 3, 4), T (k, 4, 4), J (6k, n) C-contiguous
TREE_FK_JAC: Any = _bootstrap_tree_fk_jac
TREE_FK: Any = _bootstrap_tree_fk


def check_out(out: Any, t_shape: tuple[int, ...], j_shape: tuple[int, ...],
              q: FloatArray | None = None) -> tuple[FloatArray, FloatArray]:
    """``out = (T, J)``: float64, C-contiguous, writable, of shapes t_shape and j_shape,
    sharing no memory with each other or with the configuration q."""
    if type(out) is tuple and len(out) == 2:
        T, J = out
        if (type(T) is np.ndarray and type(J) is np.ndarray and T.dtype == np.float64
                and J.dtype == np.float64 and T.shape == t_shape and J.shape == j_shape
                and T.flags.carray and J.flags.carray):
            if np.may_share_memory(T, J):
                raise InputError("out: expected T and J that share no memory, got overlapping arrays")
            if q is not None and (np.may_share_memory(q, T) or np.may_share_memory(q, J)):
                raise InputError("out: expected arrays that share no memory with q, got an overlap "
                                 "(writing them would change q during the call)")
            return T, J
    got = [(type(a).__name__, getattr(a, "dtype", None), getattr(a, "shape", None)) for a in
           (out if isinstance(out, (tuple, list)) else (out,))]
    raise InputError(f"out: expected a tuple (T, J) of writable C-contiguous float64 arrays of shapes "
                     f"{t_shape} and {j_shape}, got {got}")
