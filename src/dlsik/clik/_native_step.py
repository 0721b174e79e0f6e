"""``Clik.step``'s per-cycle path for a chain as one compiled built-in: ``f(q, T_des, twist_des) -> raw``.

The compiled step (:func:`dlsik.clik._servo.servo_step`) costs a few microseconds of arithmetic;
around it, the Python path pays numba's entry point (the argument tuple, unboxing each of ten
arrays), the lock of the controller, ``out[:k].copy()`` and the making of the ``ClikStep``
(an earlier shim took the state packed in two arrays: five to unbox). Here the whole call is one C function, made as
:mod:`dlsik.model._native` makes ``robot.fk_jacobian``'s (a :func:`numba.cfunc` with the
CPython ``METH_FASTCALL`` signature, bound by ``PyCFunction_NewEx`` to a context array): it
checks the three arguments by reading their headers, runs the step on the controller's own
arrays (their addresses and lengths are in the context, the arrays are kept by the built-in)
and returns the new ``ClikStep``: made as ``object.__new__`` makes it, with ``dq`` and ``raw``
in its ``__dict__`` (new copies of the step's results ``out[:n]`` and ``out[:k]``; the other
fields are made from ``raw`` on first read, as on the Python path).

It returns None, and writes why into the controller's word array ``flags`` (``flags[F_STATUS]``),
when:

* an argument is not an aligned C-contiguous float64 ndarray of the shape the step takes
  (q (n,), T_des (4, 4), twist_des (6,)): status :data:`LAYOUT`, nothing written; the caller
  takes its validating path, which coerces or raises;
* another thread is inside the controller's Python path (``flags[F_BUSY]`` set, under its
  lock): status :data:`BUSY`; the caller raises ConcurrentUseError. The built-in itself holds
  the GIL from start to end, so no two of its calls can overlap;
* the step returns a status (a non-finite q, a pose that is not rigid, an overflow): that
  status; the caller raises as before.

Nothing else runs in the call: no lock, no numba typing. ``flags`` is the only array the
built-in writes besides the step's own state. Where :mod:`dlsik.model._native`'s assumptions
do not hold, and under numba's bounds checking (``NUMBA_BOUNDSCHECK=1``, where an index
error must raise through numba's dispatcher), :func:`native_step` returns None and the
controller keeps its other paths.

numba caches the built-in's code on disk with the servo step compiled into it, under this
file's content hash only: after editing any of the step's kernel files (``clik/_servo.py``,
``_lower.py``, ``_sns.py``, ...), delete the caches (docs/architecture.md), or the built-in
runs the step as it was.
"""

from __future__ import annotations

import ctypes
from typing import Any

import numba as nb
import numpy as np

from dlsik._typing import FloatArray, IntArray
from dlsik.clik._servo import servo_step, tree_servo_step
from dlsik.model._native import (_C_ALIGNED, _DATA, _DESCR, _DIMS, _FLAGS, _NDIM, _OB_TYPE, _TUPLE_ITEM0, _call1,
                                 _call2, _call_double, _int32, _new_array, _pack3, _ptr, _set_item, _word,
                                 bound_function)

__all__ = ["native_step", "NativeCollision", "LAYOUT", "BUSY", "SYNC", "F_STATUS", "F_BUSY", "CONCURRENT"]

LAYOUT = -1  # an argument of another type, shape or layout (the caller validates and copies)
BUSY = -2  # another thread is inside the controller's Python path
SYNC = -3  # the scene changed since its obstacles were copied into the state (the caller syncs, calls again)
F_STATUS, F_BUSY = 0, 1  # the words of the controller's flags array (int64 (2,))
# the ConcurrentUseError of a chain's and a tree's step, on either path
CONCURRENT = ("Clik.step: called from two threads at once; a Clik holds one run's state (warm starts, the "
              "previous dq, the inverse's memory), use one Clik per thread")

# the context array (int64), by byte offset of its words: the state arrays' addresses and
# lengths, the flags' address, the raw length k (also the new array's one dimension), then
# the interpreter's addresses (dlsik.model._native._setup) in their order
_S_F, _S_N, _S_JT, _S_WS, _S_WSN, _S_CI, _S_CIN, _S_CFG, _S_CFGN, _S_ST, _S_STN, _S_OUT, _S_OUTN = range(0, 104, 8)
_S_FLAGS, _S_K = 104, 112
_S_NDARRAY, _S_F64, _S_TYPENUM, _S_NEW, _S_PACK, _S_DECREF, _S_INCREF, _S_NONE = range(120, 184, 8)
# the result's class and its two keys, and CPython's functions that make it (found by ctypes)
_S_CLASS, _S_KEY_DQ, _S_KEY_RAW, _S_ALLOC, _S_GETDICT, _S_SETITEM = range(184, 232, 8)
# a tree's: its K frame slots (T_des (K, 4, 4), twist_des (K, 6)), the packed tree's rows, and
# the result's third field, ``frames`` (the slots' names), with its key
_S_SLOTS, _S_ROWS, _S_KEY_FRAMES, _S_FRAMES = range(232, 264, 8)
# with collision avoidance (1 in _S_COL): the scene's version word and the one last copied (0: no
# scene), the smallest distance's and the R row flags' indices in ``out``, the address of the rows'
# pairs (int64, in ci), R, the packed collision, the keys, PyFloat_FromDouble, int64's type number
(_S_COL, _S_SCENE_V, _S_SYNCED, _S_DMIN, _S_RFLAGS, _S_PAIRS, _S_R, _S_PC, _S_KEY_MIN, _S_KEY_HELD, _S_FLOAT,
 _S_I64) = range(264, 360, 8)
_STEP_WORDS = 45

@nb.njit(inline="always")
def _fits(ctx: int, a: int, ndim: int, d0: int, d1: int, d2: int) -> bool:
    """Whether the object at ``a`` is an aligned C-contiguous float64 ndarray of shape (d0,),
    (d0, d1) or (d0, d1, d2) (``ndim``)."""
    if (_word(a + _OB_TYPE) != _word(ctx + _S_NDARRAY) or _int32(a + _NDIM) != ndim
            or _word(a + _DESCR) != _word(ctx + _S_F64) or (_int32(a + _FLAGS) & _C_ALIGNED) != _C_ALIGNED):
        return False
    dims = _word(a + _DIMS)
    return (_word(dims) == d0 and (ndim < 2 or _word(dims + 8) == d1)
            and (ndim < 3 or _word(dims + 16) == d2))


@nb.njit(inline="always")
def _none(ctx: int, flags: IntArray, status: int) -> int:
    """A new reference to None, with ``status`` written to the flags."""
    flags[F_STATUS] = status
    none = _word(ctx + _S_NONE)
    _call1(_word(ctx + _S_INCREF), none)
    return none


def _servo_native(bound: int, args: int, nargs: int) -> int:
    """``PyObject *f(PyObject *self, PyObject *const *args, Py_ssize_t nargs)`` (METH_FASTCALL),
    every pointer as an int; ``self`` is the tuple (context array, the arrays it points at, ...).
    Returns a new reference: the ClikStep, None (status in the flags; see the module
    docstring), or 0 (NULL) when CPython or numpy cannot allocate (the exception is set; the
    step ran)."""
    return _run(bound, args, nargs, False)


def _tree_servo_native(bound: int, args: int, nargs: int) -> int:
    """:func:`_servo_native` for a kinematic tree: T_des (K, 4, 4) and twist_des (K, 6) of its
    K frame slots, :func:`dlsik.clik._servo.tree_servo_step` on the packed tree."""
    return _run(bound, args, nargs, True)


@nb.njit(inline="always")
def _run(bound: int, args: int, nargs: int, tree: bool) -> int:
    """The built-ins' body; ``tree`` is a constant of each caller."""
    ctx = _word(_word(bound + _TUPLE_ITEM0) + _DATA)
    flags = nb.carray(_ptr(_word(ctx + _S_FLAGS)), 2, np.int64)
    n = _word(ctx + _S_N)
    if nargs != 3:
        return _none(ctx, flags, LAYOUT)
    qo, To, vo = _word(args), _word(args + 8), _word(args + 16)
    K = _word(ctx + _S_SLOTS)
    if tree:
        fit = _fits(ctx, To, 3, K, 4, 4) and _fits(ctx, vo, 2, K, 6, 0)
    else:
        fit = _fits(ctx, To, 2, 4, 4, 0) and _fits(ctx, vo, 1, 6, 0, 0)
    if not (fit and _fits(ctx, qo, 1, n, 0, 0)):
        return _none(ctx, flags, LAYOUT)
    if flags[F_BUSY] != 0:
        return _none(ctx, flags, BUSY)
    sv_ = _word(ctx + _S_SCENE_V)
    if sv_ != 0 and _word(sv_) != _word(_word(ctx + _S_SYNCED)):
        return _none(ctx, flags, SYNC)
    F = nb.carray(_ptr(_word(ctx + _S_F)), (_word(ctx + _S_ROWS), 4, 4), np.float64)
    jtype = nb.carray(_ptr(_word(ctx + _S_JT)), n, np.int64)
    ws = nb.carray(_ptr(_word(ctx + _S_WS)), _word(ctx + _S_WSN), np.float64)
    ci = nb.carray(_ptr(_word(ctx + _S_CI)), _word(ctx + _S_CIN), np.int64)
    cfg = nb.carray(_ptr(_word(ctx + _S_CFG)), _word(ctx + _S_CFGN), np.float64)
    st = nb.carray(_ptr(_word(ctx + _S_ST)), _word(ctx + _S_STN), np.float64)
    out = nb.carray(_ptr(_word(ctx + _S_OUT)), _word(ctx + _S_OUTN), np.float64)
    q = nb.carray(_ptr(_word(qo + _DATA)), n, np.float64)
    if tree:
        status = tree_servo_step(F, jtype, q, nb.carray(_ptr(_word(To + _DATA)), (K, 4, 4), np.float64),
                                 nb.carray(_ptr(_word(vo + _DATA)), (K, 6), np.float64), ws, ci, cfg, st, out)
    else:
        status = servo_step(F, jtype, q, nb.carray(_ptr(_word(To + _DATA)), (4, 4), np.float64),
                            nb.carray(_ptr(_word(vo + _DATA)), 6, np.float64), ws, ci, cfg, st, out)
    if status != 0:
        return _none(ctx, flags, status)
    flags[F_STATUS] = 0
    return _result(ctx, out, n, tree)


@nb.njit(inline="always")
def _result(ctx: int, out: FloatArray, n: int, tree: bool) -> int:
    """A new result: an instance of the class at ``_S_CLASS`` (made as ``object.__new__`` makes
    it) whose ``__dict__`` holds ``dq`` (n,) and ``raw`` (k,), new copies of ``out``'s first
    entries, and for a tree ``frames``; 0 with the exception set if CPython or numpy cannot
    allocate."""
    decref = _word(ctx + _S_DECREF)
    new, ndarray, typenum = _word(ctx + _S_NEW), _word(ctx + _S_NDARRAY), _word(ctx + _S_TYPENUM)
    raw = _new_array(new, ndarray, 1, ctx + _S_K, typenum)
    if raw == 0:
        return 0
    dq = _new_array(new, ndarray, 1, ctx + _S_N, typenum)
    if dq == 0:
        _call1(decref, raw)
        return 0
    k = _word(ctx + _S_K)
    dst = nb.carray(_ptr(_word(raw + _DATA)), k, np.float64)
    for i in range(k):
        dst[i] = out[i]
    dst = nb.carray(_ptr(_word(dq + _DATA)), n, np.float64)
    for i in range(n):
        dst[i] = out[i]
    step = _call2(_word(ctx + _S_ALLOC), _word(ctx + _S_CLASS), 0)
    d = 0 if step == 0 else _call2(_word(ctx + _S_GETDICT), step, 0)
    ok = d != 0
    if ok:
        setitem = _word(ctx + _S_SETITEM)
        ok = _set_item(setitem, d, _word(ctx + _S_KEY_DQ), dq) == 0 and _set_item(
            setitem, d, _word(ctx + _S_KEY_RAW), raw) == 0
        if tree and ok:
            ok = _set_item(setitem, d, _word(ctx + _S_KEY_FRAMES), _word(ctx + _S_FRAMES)) == 0
        if ok and _word(ctx + _S_COL) != 0:
            ok = _collision_fields(ctx, out, d)
        _call1(decref, d)
    _call1(decref, raw)  # the dict holds them now (or nobody: a failure)
    _call1(decref, dq)
    if ok:
        return step
    if step != 0:
        _call1(decref, step)
    return 0


@nb.njit(inline="always")
def _collision_fields(ctx: int, out: FloatArray, d: int) -> bool:
    """``min_distance`` and, when a row was held, ``held`` into the result's ``__dict__`` d, as
    :meth:`dlsik.clik.servo.Servo.collision_fields` writes them (held: the packed collision and
    new copies of the R row flags and the rows' pairs); False with the exception set if CPython
    or numpy cannot allocate."""
    decref, setitem = _word(ctx + _S_DECREF), _word(ctx + _S_SETITEM)
    o = _word(ctx + _S_DMIN)
    dmin = _call_double(_word(ctx + _S_FLOAT), out[o])
    if dmin == 0:
        return False
    ok = _set_item(setitem, d, _word(ctx + _S_KEY_MIN), dmin) == 0
    _call1(decref, dmin)
    if not ok or out[o + 1] == 0.0:
        return ok
    new, ndarray, R = _word(ctx + _S_NEW), _word(ctx + _S_NDARRAY), _word(ctx + _S_R)
    flags = _new_array(new, ndarray, 1, ctx + _S_R, _word(ctx + _S_TYPENUM))
    pairs = 0 if flags == 0 else _new_array(new, ndarray, 1, ctx + _S_R, _word(ctx + _S_I64))
    held = 0
    if pairs != 0:
        dst = nb.carray(_ptr(_word(flags + _DATA)), R, np.float64)
        f0 = _word(ctx + _S_RFLAGS)
        for i in range(R):
            dst[i] = out[f0 + i]
        src = nb.carray(_ptr(_word(ctx + _S_PAIRS)), R, np.int64)
        dsti = nb.carray(_ptr(_word(pairs + _DATA)), R, np.int64)
        for i in range(R):
            dsti[i] = src[i]
        held = _pack3(_word(ctx + _S_PACK), _word(ctx + _S_PC), flags, pairs)
    ok = held != 0 and _set_item(setitem, d, _word(ctx + _S_KEY_HELD), held) == 0
    for obj in (held, flags, pairs):  # the tuple and the dict hold them now (or nobody: a failure)
        if obj != 0:
            _call1(decref, obj)
    return ok


class NativeCollision:
    """What the built-in needs of a controller with collision avoidance: the scene's version word
    and the one last synced (None: no scene), the indices in ``out`` of the smallest distance
    (then the count of held rows) and of the R row flags, the rows' pairs (int64 (R,), a view of
    ci) and the packed collision that ``ClikStep.held`` names them by."""

    __slots__ = ("scene_version", "synced", "dmin_at", "flags_at", "pairs", "packed")

    def __init__(self, scene_version: IntArray | None, synced: IntArray, dmin_at: int, flags_at: int,
                 pairs: IntArray, packed: Any) -> None:
        self.scene_version, self.synced = scene_version, synced
        self.dmin_at, self.flags_at, self.pairs, self.packed = dmin_at, flags_at, pairs, packed

    def words(self) -> list[int]:
        v = self.scene_version
        return [1, 0 if v is None else v.ctypes.data, self.synced.ctypes.data, self.dmin_at, self.flags_at,
                self.pairs.ctypes.data, self.pairs.size, id(self.packed), id("min_distance"), id("held"),
                ctypes.cast(ctypes.pythonapi.PyFloat_FromDouble, ctypes.c_void_p).value or 0,
                np.dtype(np.int64).num]

    def keep(self) -> tuple[Any, ...]:
        return (self.scene_version, self.synced, self.pairs, self.packed, "min_distance", "held")

    def fits(self, out: FloatArray) -> bool:
        v = self.scene_version
        arrays = (self.synced, self.pairs) + (() if v is None else (v,))
        return (all(isinstance(a, np.ndarray) and a.dtype == np.int64 and a.flags.c_contiguous for a in arrays)
                and self.synced.size == 1 and (v is None or v.size == 1) and self.pairs.size >= 1
                and 0 <= self.flags_at and self.flags_at + self.pairs.size <= out.size
                and 0 <= self.dmin_at and self.dmin_at + 2 <= out.size)


def native_step(F: FloatArray, jtype: IntArray, ws: FloatArray, ci: IntArray, cfg: FloatArray, st: FloatArray,
                out: FloatArray, k: int, flags: IntArray, result: type, *,
                frames: tuple[str, ...] | None = None, collision: NativeCollision | None = None) -> Any:
    """The built-in ``f(q, T_des, twist_des) -> result | None`` of one controller's state
    (F (n + 1, 4, 4) of a chain, or with ``frames`` (the K slots' names) the packed tree P
    (rows, 4, 4) and T_des (K, 4, 4), twist_des (K, 6); jtype (n,), ws, ci, cfg, st, out:
    C-contiguous, float64 or int64 as
    the step takes them, kept by the built-in and read and written at every call; ``flags``
    int64 (2,): the status word it writes and the busy word it reads). ``result`` is the class
    of what it returns (``ClikStep``, made without its ``__init__``, with ``dq`` and ``raw``
    (k,), new copies of ``out[:n]`` and ``out[:k]``, in its ``__dict__``), or None where
    :mod:`dlsik.model._native`'s assumptions do not hold (the caller keeps its other paths).
    ``collision`` (a controller with collision avoidance): the result also gets ``min_distance``
    and ``held``, and a changed scene makes the built-in return None with status :data:`SYNC`."""
    if nb.config.BOUNDSCHECK:  # checked runs: an index error must raise, which a C function cannot
        return None
    arrays = (F, jtype, ws, ci, cfg, st, out, flags)
    if not all(isinstance(a, np.ndarray) and a.flags.c_contiguous for a in arrays) or not all(
            a.flags.writeable for a in arrays[2:]):  # the chain (F, jtype) is only read
        return None
    if (F.dtype != np.float64 or F.ndim != 3 or F.shape[1:] != (4, 4) or jtype.dtype != np.int64
            or ci.dtype != np.int64 or flags.dtype != np.int64 or flags.shape != (2,)
            or not all(a.dtype == np.float64 for a in (ws, cfg, st, out)) or not 0 < k <= out.size
            or (frames is None and F.shape[0] != jtype.size + 1)
            or (frames is not None and not (isinstance(frames, tuple) and len(frames) > 0))):
        return None
    words = [F.ctypes.data, jtype.size, jtype.ctypes.data]
    for a in (ws, ci, cfg, st, out):
        words += [a.ctypes.data, a.size]
    words += [flags.ctypes.data, k]
    keys = (result, "dq", "raw")
    tail = [len(frames) if frames else 1, F.shape[0], id("frames"), id(frames)]
    api = ctypes.pythonapi
    functions = [ctypes.cast(f, ctypes.c_void_p).value or 0 for f in (
        api.PyType_GenericAlloc, api.PyObject_GenericGetDict, api.PyDict_SetItem)]
    if not (isinstance(result, type) and result.__dictoffset__ != 0 and all(functions)):
        return None
    if collision is not None and not collision.fits(out):
        return None
    extra = [0] * 12 if collision is None else collision.words()
    kept = () if collision is None else collision.keep()
    if not all(extra[2:]) and collision is not None:  # (extra[1]: 0 without a scene)
        return None

    def context(addresses: list[int]) -> Any:
        ctx = np.array(words + addresses + [id(x) for x in keys] + functions + tail + extra, dtype=np.int64)
        assert ctx.shape == (_STEP_WORDS,) and ctx[_S_K // 8] == k and ctx[_S_NONE // 8] == addresses[-1]
        return ctx

    if frames is None:
        return bound_function("servo_step", _servo_native, context, (*arrays, *keys, *kept))
    return bound_function("tree_servo_step", _tree_servo_native, context,
                          (*arrays, *keys, "frames", frames, *kept))
