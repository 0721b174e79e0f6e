"""``robot.fk_jacobian(q)``, ``fk(q)`` and ``jacobian(q)`` of one configuration as compiled built-ins.

The per-call path of :mod:`dlsik.model._fastpath` pays, around about 0.17 us of arithmetic
(Panda), the Python checks of q (about 0.12 us), two ``np.empty`` (about 0.29 us) and numba's
entry point (about 0.13 us: the argument tuple, unboxing four arrays, boxing the status). Here
each call is one C function, compiled by numba (:func:`numba.cfunc`) with the CPython signature
of a ``METH_FASTCALL`` built-in and made a Python callable by ``PyCFunction_NewEx`` (one per
robot and kind, bound to the robot's packed chain): it checks q by reading the array's header,
creates the outputs with numpy's own ``PyArray_New``, runs
:func:`dlsik.model._kernels._fk_jac_core` (the code of every other FK path: the same bits) and
returns them, new: ``(T, J)``, ``T`` or ``J``. It returns None when q is anything but one
aligned C-contiguous float64 ndarray (n,) of finite values; the caller then takes its other
paths (which compute, coerce or raise as before). Measured in one process (Panda, thread CPU
time, best of 40 loops of 4,000 calls, load about 3): the built-in alone 371 ns, against
933 ns for ``robot.fk_jacobian(q)`` through ``_fastpath``; ``robot.fk_jacobian(q)`` 535 ns,
``fk(q)`` 768 -> 480 ns, ``jacobian(q)`` 724 -> 436 ns (the rest is the Python method around it).

What it relies on, checked once per process by :func:`_abi_ok` against live objects (any
mismatch, or any failure to compile or to find a symbol, and :func:`native_function` returns
None: the caller keeps the ``_fastpath`` path):

* 64-bit pointers and CPython's object header (``ob_refcnt``, ``ob_type``) of a default build;
* numpy's ``PyArrayObject_fields``: data at byte 16, nd (int) at 24, dimensions at 32, descr
  at 56, flags (int) at 64; a tuple's first item at byte 24;
* ``PyArray_New`` at index 93 of numpy's C-API table (``_ARRAY_API``), as in numpy's
  ``__multiarray_api.h``;
* ``Py_IncRef``, ``Py_DecRef``, ``PyTuple_Pack`` and ``PyCFunction_NewEx`` of the running
  interpreter, found through :mod:`ctypes` (which makes the built-ins, and never calls them);
* :func:`numba.extending.intrinsic` and llvmlite's IR builder for the few operations numba has
  no word for: an int as a pointer, a load from an address, a call through an address.

The addresses of these functions and objects are read at run time from the context array the
built-in is bound to (nothing of one process is compiled in), so numba caches the code on disk
like every kernel (``dlsik warmup``). numba's cache tracks this file only: after editing
``model/_kernels.py`` or ``model/_trig.py``, delete the caches (docs/architecture.md).
"""

from __future__ import annotations

import contextlib
import ctypes
import threading
from collections.abc import Callable
from typing import Any

import numba as nb
import numpy as np
from llvmlite import ir
from numba import types
from numba.extending import intrinsic

from dlsik._compile import compiling, in_cache
from dlsik._typing import FloatArray
from dlsik.model._kernels import _fk_jac_core  # the one FK formula, inlined into each built-in
from dlsik.model._tree_kernels import _bodies, tree_view  # a tree's, compiled into its built-in

__all__ = ["native_function", "native_tree_function", "bound_function"]

_I8P = ir.IntType(8).as_pointer()
_I32 = ir.IntType(32)
_I64 = ir.IntType(64)

# byte offsets in the objects (checked by _abi_ok)
_OB_TYPE, _TUPLE_ITEM0 = 8, 24
_DATA, _NDIM, _DIMS, _DESCR, _FLAGS = 16, 24, 32, 56, 64
_C_ALIGNED = 0x0001 | 0x0100  # NPY_ARRAY_C_CONTIGUOUS | NPY_ARRAY_ALIGNED
_PYARRAY_NEW = 93  # index in numpy's C-API table

# the context array (int64) a built-in is bound to, by byte offset of its words
_C_FP, _C_N, _C_TSHAPE, _C_JSHAPE, _C_NDARRAY, _C_F64, _C_TYPENUM = 0, 8, 16, 32, 48, 56, 64
_C_NEW, _C_PACK, _C_DECREF, _C_INCREF, _C_NONE = 72, 80, 88, 96, 104
_CTX_WORDS = 14
# a tree's context: the chain's words (_C_FP: the packed tree P, _C_N: n), then k, the shape of T
# (k, 4, 4), that of J (6k, n), P's rows, the bodies' indices (k,) and the scratch W (n, 3, 4)
_T_K, _T_TSHAPE, _T_JSHAPE, _T_ROWS, _T_BODIES, _T_W = 112, 120, 144, 160, 168, 176
_TREE_WORDS = 23


@intrinsic
def _ptr(typingctx: Any, addr: Any) -> Any:
    """The address ``addr`` (int) as a void pointer (for :func:`numba.carray`)."""
    def codegen(context: Any, builder: Any, sig: Any, args: Any) -> Any:
        return builder.inttoptr(args[0], _I8P)
    return types.voidptr(types.intp), codegen


@intrinsic
def _word(typingctx: Any, addr: Any) -> Any:
    """The 64-bit word at the address ``addr``."""
    def codegen(context: Any, builder: Any, sig: Any, args: Any) -> Any:
        return builder.load(builder.inttoptr(args[0], _I64.as_pointer()))
    return types.intp(types.intp), codegen


@intrinsic
def _int32(typingctx: Any, addr: Any) -> Any:
    """The C int at the address ``addr``."""
    def codegen(context: Any, builder: Any, sig: Any, args: Any) -> Any:
        return builder.sext(builder.load(builder.inttoptr(args[0], _I32.as_pointer())), _I64)
    return types.intp(types.intp), codegen


@intrinsic
def _call1(typingctx: Any, fn: Any, obj: Any) -> Any:
    """``fn(obj)`` for ``void fn(PyObject *)`` at the address fn (``Py_IncRef``, ``Py_DecRef``)."""
    def codegen(context: Any, builder: Any, sig: Any, args: Any) -> Any:
        f = builder.inttoptr(args[0], ir.FunctionType(ir.VoidType(), [_I8P]).as_pointer())
        builder.call(f, [builder.inttoptr(args[1], _I8P)])
        return context.get_dummy_value()
    return types.none(types.intp, types.intp), codegen


@intrinsic
def _pack2(typingctx: Any, fn: Any, a: Any, b: Any) -> Any:
    """``PyTuple_Pack(2, a, b)`` (a new reference, 0 on failure) through its address fn."""
    def codegen(context: Any, builder: Any, sig: Any, args: Any) -> Any:
        f = builder.inttoptr(args[0], ir.FunctionType(_I8P, [_I64], var_arg=True).as_pointer())
        r = builder.call(f, [ir.Constant(_I64, 2), builder.inttoptr(args[1], _I8P), builder.inttoptr(args[2], _I8P)])
        return builder.ptrtoint(r, _I64)
    return types.intp(types.intp, types.intp, types.intp), codegen


@intrinsic
def _pack3(typingctx: Any, fn: Any, a: Any, b: Any, c: Any) -> Any:
    """``PyTuple_Pack(3, a, b, c)`` (a new reference, 0 on failure) through its address fn."""
    def codegen(context: Any, builder: Any, sig: Any, args: Any) -> Any:
        f = builder.inttoptr(args[0], ir.FunctionType(_I8P, [_I64], var_arg=True).as_pointer())
        r = builder.call(f, [ir.Constant(_I64, 3)] + [builder.inttoptr(x, _I8P) for x in args[1:]])
        return builder.ptrtoint(r, _I64)
    return types.intp(types.intp, types.intp, types.intp, types.intp), codegen


@intrinsic
def _call_double(typingctx: Any, fn: Any, x: Any) -> Any:
    """``fn(x)`` for ``PyObject *fn(double)`` at the address fn, as an int (``PyFloat_FromDouble``)."""
    def codegen(context: Any, builder: Any, sig: Any, args: Any) -> Any:
        f = builder.inttoptr(args[0], ir.FunctionType(_I8P, [ir.DoubleType()]).as_pointer())
        return builder.ptrtoint(builder.call(f, [args[1]]), _I64)
    return types.intp(types.intp, types.float64), codegen


@intrinsic
def _new_array(typingctx: Any, fn: Any, subtype: Any, nd: Any, dims: Any, typenum: Any) -> Any:
    """``PyArray_New(subtype, nd, dims, typenum, NULL, NULL, 0, 0, NULL)``: a new C-contiguous
    uninitialised array (0 on failure, with the exception set) through its address fn."""
    def codegen(context: Any, builder: Any, sig: Any, args: Any) -> Any:
        fnty = ir.FunctionType(_I8P, [_I8P, _I32, _I8P, _I32, _I8P, _I8P, _I32, _I32, _I8P])
        f = builder.inttoptr(args[0], fnty.as_pointer())
        null = ir.Constant(_I8P, None)
        zero = ir.Constant(_I32, 0)
        r = builder.call(f, [builder.inttoptr(args[1], _I8P), builder.trunc(args[2], _I32),
                             builder.inttoptr(args[3], _I8P), builder.trunc(args[4], _I32), null, null, zero, zero,
                             null])
        return builder.ptrtoint(r, _I64)
    return types.intp(types.intp, types.intp, types.intp, types.intp, types.intp), codegen


@intrinsic
def _call2(typingctx: Any, fn: Any, a: Any, b: Any) -> Any:
    """``fn(a, b)`` for ``PyObject *fn(PyObject *, <pointer-sized>)`` at the address fn, as an int
    (``PyType_GenericAlloc(type, 0)``, ``PyObject_GenericGetDict(obj, NULL)``)."""
    def codegen(context: Any, builder: Any, sig: Any, args: Any) -> Any:
        f = builder.inttoptr(args[0], ir.FunctionType(_I8P, [_I8P, _I8P]).as_pointer())
        r = builder.call(f, [builder.inttoptr(args[1], _I8P), builder.inttoptr(args[2], _I8P)])
        return builder.ptrtoint(r, ir.IntType(64))
    return types.intp(types.intp, types.intp, types.intp), codegen


@intrinsic
def _set_item(typingctx: Any, fn: Any, d: Any, key: Any, value: Any) -> Any:
    """``PyDict_SetItem(d, key, value)`` (0, or -1 with the exception set) through its address fn."""
    def codegen(context: Any, builder: Any, sig: Any, args: Any) -> Any:
        f = builder.inttoptr(args[0], ir.FunctionType(ir.IntType(32), [_I8P, _I8P, _I8P]).as_pointer())
        r = builder.call(f, [builder.inttoptr(a, _I8P) for a in args[1:]])
        return builder.sext(r, ir.IntType(64))
    return types.intp(types.intp, types.intp, types.intp, types.intp), codegen


@nb.njit(inline="always")
def _fitting_q(ctx: int, args: int, nargs: int) -> int:
    """The address of the one argument when it is an aligned C-contiguous float64 ndarray (n,)
    (the chain's n), else 0."""
    if nargs != 1:
        return 0
    q = _word(args)
    if (_word(q + _OB_TYPE) == _word(ctx + _C_NDARRAY) and _int32(q + _NDIM) == 1
            and _word(q + _DESCR) == _word(ctx + _C_F64) and (_int32(q + _FLAGS) & _C_ALIGNED) == _C_ALIGNED
            and _word(_word(q + _DIMS)) == _word(ctx + _C_N)):
        return q
    return 0


@nb.njit(inline="always")
def _new_none(ctx: int) -> int:
    """A new reference to None."""
    none = _word(ctx + _C_NONE)
    _call1(_word(ctx + _C_INCREF), none)
    return none


@nb.njit(inline="always")
def _new_float64(ctx: int, shape: int) -> int:
    """A new uninitialised C-contiguous float64 array of the 2-D shape at ctx + shape (0 on failure)."""
    return _new_array(_word(ctx + _C_NEW), _word(ctx + _C_NDARRAY), 2, ctx + shape, _word(ctx + _C_TYPENUM))


@nb.njit(inline="always")
def _as_array(obj: int, shape: Any) -> Any:
    """The float64 data of the ndarray at address obj as a C-contiguous array of that shape."""
    return nb.carray(_ptr(_word(obj + _DATA)), shape, np.float64)


def _fk_jacobian_native(bound: int, args: int, nargs: int) -> int:
    """``PyObject *f(PyObject *self, PyObject *const *args, Py_ssize_t nargs)`` (METH_FASTCALL),
    every pointer as an int; ``self`` is the tuple (context array, Fp, ...). Returns a new reference:
    the tuple (T, J), None when q does not fit (see the module docstring), or 0 (NULL) when numpy
    cannot allocate (its exception is set)."""
    ctx = _word(_word(bound + _TUPLE_ITEM0) + _DATA)
    q = _fitting_q(ctx, args, nargs)
    if q == 0:
        return _new_none(ctx)
    decref = _word(ctx + _C_DECREF)
    T = _new_float64(ctx, _C_TSHAPE)
    if T == 0:
        return 0
    J = _new_float64(ctx, _C_JSHAPE)
    if J == 0:
        _call1(decref, T)
        return 0
    n = _word(ctx + _C_N)
    Fp = nb.carray(_ptr(_word(ctx + _C_FP)), (n + 1, 4, 4), np.float64)
    done = _fk_jac_core(Fp, Fp[:n, 3, 0], _as_array(q, n), (0.0, 0.0, 0.0), _as_array(T, (4, 4)),
                        _as_array(J, (6, n)), True, True)
    result = _pack2(_word(ctx + _C_PACK), T, J) if done else 0
    _call1(decref, T)  # the tuple holds them now (or nobody: q was not finite)
    _call1(decref, J)
    if done:
        return result  # 0 if the tuple could not be made: its exception is set
    return _new_none(ctx)


@nb.njit(inline="always")
def _one_output(ctx: int, out: int, done: bool) -> int:
    """The new array at ``out`` when the kinematics ran (``done``), else None (and ``out`` released)."""
    if done:
        return out
    _call1(_word(ctx + _C_DECREF), out)
    return _new_none(ctx)


@nb.njit(inline="always")
def _one_native(bound: int, args: int, nargs: int, jacobian: bool) -> int:
    """``robot.jacobian(q)`` (``jacobian``) or ``robot.fk(q)``: a new J (6, n) or T (4, 4), None or
    0 (as :func:`_fk_jacobian_native`); ``jacobian`` is a constant of each caller."""
    ctx = _word(_word(bound + _TUPLE_ITEM0) + _DATA)
    q = _fitting_q(ctx, args, nargs)
    if q == 0:
        return _new_none(ctx)
    out = _new_float64(ctx, _C_JSHAPE if jacobian else _C_TSHAPE)
    if out == 0:
        return 0
    n = _word(ctx + _C_N)
    Fp = nb.carray(_ptr(_word(ctx + _C_FP)), (n + 1, 4, 4), np.float64)
    A = _as_array(out, (6, n) if jacobian else (4, 4))
    return _one_output(ctx, out, _fk_jac_core(Fp, Fp[:n, 3, 0], _as_array(q, n), (0.0, 0.0, 0.0), A, A, jacobian,
                                              not jacobian))


def _fk_native(bound: int, args: int, nargs: int) -> int:
    """``robot.fk(q)``: a new T (4, 4), None or 0 (as :func:`_fk_jacobian_native`)."""
    return _one_native(bound, args, nargs, False)


def _jacobian_native(bound: int, args: int, nargs: int) -> int:
    """``robot.jacobian(q)``: a new J (6, n), None or 0 (as :func:`_fk_jacobian_native`)."""
    return _one_native(bound, args, nargs, True)


@nb.njit(cache=True, _nrt=False)
def _tree_kinematics(P: FloatArray, q: FloatArray, bodies: Any, W: FloatArray, T: FloatArray, J: FloatArray) -> bool:
    """:func:`dlsik.model._tree_kernels._bodies` at the bodies' origins, compiled without reference
    counting (the tree's views would each count one: about 0.8 us per call on a 16-joint tree),
    as the tree's per-call kernel of :mod:`dlsik.model._fastpath` is."""
    return _bodies(tree_view(P), q, bodies, (0.0, 0.0, 0.0), W, T, J)


def _tree_fk_jacobian_native(bound: int, args: int, nargs: int) -> int:
    """A tree's ``fk_jacobian(q)``: the tips' poses T (k, 4, 4) and stacked J (6k, n), new, in a
    tuple; None or 0 as :func:`_fk_jacobian_native`. The scratch W is the built-in's own: it
    runs holding the GIL, start to end, so no other call can be inside it."""
    ctx = _word(_word(bound + _TUPLE_ITEM0) + _DATA)
    q = _fitting_q(ctx, args, nargs)
    if q == 0:
        return _new_none(ctx)
    decref = _word(ctx + _C_DECREF)
    T = _new_array(_word(ctx + _C_NEW), _word(ctx + _C_NDARRAY), 3, ctx + _T_TSHAPE, _word(ctx + _C_TYPENUM))
    if T == 0:
        return 0
    J = _new_array(_word(ctx + _C_NEW), _word(ctx + _C_NDARRAY), 2, ctx + _T_JSHAPE, _word(ctx + _C_TYPENUM))
    if J == 0:
        _call1(decref, T)
        return 0
    n = _word(ctx + _C_N)
    k = _word(ctx + _T_K)
    P = nb.carray(_ptr(_word(ctx + _C_FP)), (_word(ctx + _T_ROWS), 4, 4), np.float64)
    bodies = nb.carray(_ptr(_word(ctx + _T_BODIES)), k, np.int64)
    W = nb.carray(_ptr(_word(ctx + _T_W)), (n, 3, 4), np.float64)
    done = _tree_kinematics(P, _as_array(q, n), bodies, W, _as_array(T, (k, 4, 4)), _as_array(J, (6 * k, n)))
    result = _pack2(_word(ctx + _C_PACK), T, J) if done else 0
    _call1(decref, T)
    _call1(decref, J)
    if done:
        return result
    return _new_none(ctx)


_FUNCTIONS = {"fk_jacobian": _fk_jacobian_native, "fk": _fk_native, "jacobian": _jacobian_native,
              "tree_fk_jacobian": _tree_fk_jacobian_native}


class _MethodDef(ctypes.Structure):
    """CPython's ``PyMethodDef``."""

    _fields_ = [("ml_name", ctypes.c_char_p), ("ml_meth", ctypes.c_void_p), ("ml_flags", ctypes.c_int),
                ("ml_doc", ctypes.c_char_p)]


_METH_FASTCALL = 0x0080
_LOCK = threading.Lock()
_state: dict[str, Any] = {}  # "ready": the method definition and addresses, or None once found unusable


def _address(fn: Any) -> int:
    return int(ctypes.cast(fn, ctypes.c_void_p).value or 0)


def _abi_ok() -> bool:
    """Whether the layouts this module reads (see the module docstring) are those of live objects."""
    if ctypes.sizeof(ctypes.c_void_p) != 8 or np.dtype(np.intp).itemsize != 8:
        return False
    word = ctypes.c_int64.from_address
    cint = ctypes.c_int.from_address
    for a in (np.zeros(3), np.zeros((2, 5)), np.zeros(4)[::2]):
        dims = word(id(a) + _DIMS).value
        if (word(id(a) + _OB_TYPE).value != id(np.ndarray) or word(id(a) + _DATA).value != a.ctypes.data
                or cint(id(a) + _NDIM).value != a.ndim or word(dims).value != a.shape[0]
                or word(id(a) + _DESCR).value != id(a.dtype)
                or bool(cint(id(a) + _FLAGS).value & 1) != a.flags.c_contiguous
                or bool(cint(id(a) + _FLAGS).value & 0x100) != a.flags.aligned):
            return False
    pair = (np.zeros(1), None)
    return word(id(pair) + _TUPLE_ITEM0).value == id(pair[0]) and word(id(pair) + _OB_TYPE).value == id(tuple)


def _setup() -> dict[str, Any] | None:
    """Find the addresses the built-ins need, once per process; None if unusable."""
    if not _abi_ok():
        return None
    api = ctypes.pythonapi
    get_pointer = api.PyCapsule_GetPointer
    get_pointer.restype, get_pointer.argtypes = ctypes.c_void_p, [ctypes.py_object, ctypes.c_char_p]
    from numpy._core import _multiarray_umath

    table = get_pointer(_multiarray_umath._ARRAY_API, None)
    new_function = api.PyCFunction_NewEx
    new_function.restype = ctypes.py_object
    new_function.argtypes = [ctypes.c_void_p, ctypes.py_object, ctypes.py_object]
    addresses = [id(np.ndarray), id(np.dtype(np.float64)), np.dtype(np.float64).num,
                 ctypes.c_void_p.from_address(table + 8 * _PYARRAY_NEW).value, _address(api.PyTuple_Pack),
                 _address(api.Py_DecRef), _address(api.Py_IncRef), id(None)]
    if not all(addresses):
        return None
    return {"new": new_function, "addresses": addresses}


def _compile_cfunc(py_func: Callable[..., Any]) -> Any:
    """``py_func`` compiled as a cfunc of the built-in's signature, or loaded from numba's cache;
    a compilation is announced and timed as a kernel's (numba reports none for a cfunc)."""
    signature = types.intp(types.intp, types.intp, types.intp)
    cached = in_cache(nb.njit(cache=True)(py_func), signature)  # the same cache index as the cfunc's
    with contextlib.nullcontext() if cached else compiling(py_func):
        return nb.cfunc(signature, cache=True)(py_func)


def _method(ready: dict[str, Any], kind: str) -> tuple[Any, Any]:
    """``(PyMethodDef, compiled cfunc)`` of one kind of built-in, compiled (or loaded from
    numba's cache) on first use; one per process and kind (under a lock: every built-in made
    from them keeps both alive, see :func:`native_function`)."""
    with _LOCK:
        method = ready.get(kind)
        if method is None:
            compiled = _compile_cfunc(_FUNCTIONS[kind])
            method = ready[kind] = (_MethodDef(kind.encode(), compiled.address, _METH_FASTCALL, None), compiled)
        return method  # type: ignore[no-any-return]


def _ready() -> dict[str, Any] | None:
    """The addresses of :func:`_setup`, found once per process; None where they do not hold."""
    if "ready" not in _state:
        try:
            _state["ready"] = _setup()
        except Exception:  # noqa: BLE001 - no native path (another numpy or interpreter): the caller's paths
            _state["ready"] = None
    return _state["ready"]  # type: ignore[no-any-return]


def _made(ready: dict[str, Any], kind: str, ctx: Any, keep: tuple[Any, ...]) -> Callable[[Any], Any] | None:
    """The built-in of ``kind`` bound to (ctx, *keep, its method definition, its code), or None."""
    try:
        method, compiled = _method(ready, kind)
    except Exception:  # noqa: BLE001 - a numba that cannot compile it: the caller's paths, for this kind
        ready[kind] = (None, None)
        return None
    if method is None:
        return None
    ctx.setflags(write=False)
    return ready["new"](ctypes.addressof(method), (ctx, *keep, method, compiled), None)  # type: ignore[no-any-return]


def bound_function(kind: str, py_func: Callable[[int, int, int], int],
                   context: Callable[[list[int]], Any], keep: tuple[Any, ...]) -> Callable[..., Any] | None:
    """A built-in of another module: ``py_func`` (the signature of :func:`_fk_jacobian_native`,
    compiled once per process and ``kind``) bound to ``context(addresses)`` (an int64 array: the
    caller's words, then the interpreter's addresses of :func:`_setup` in their order) and to
    the objects ``keep`` it reads; None where this module's assumptions do not hold."""
    ready = _ready()
    if ready is None:
        return None
    with _LOCK:
        known = _FUNCTIONS.setdefault(kind, py_func)
    if known is not py_func:
        raise ValueError(f"a built-in kind {kind!r} is already made from another function")
    return _made(ready, kind, context(list(ready["addresses"])), keep)


def native_tree_function(P: FloatArray, bodies: Any, n: int) -> Callable[[Any], Any] | None:
    """A tree's built-in ``f(q) -> (T (k, 4, 4), J (6k, n))`` of the tips ``bodies`` (k,) (int64)
    of the packed tree P (read-only; kept and read at every call), None when q does not fit;
    None where this module's assumptions do not hold."""
    ready = _ready()
    if (ready is None or P.dtype != np.float64 or P.ndim != 3 or P.shape[1:] != (4, 4) or not P.flags.c_contiguous
            or bodies.dtype != np.int64 or bodies.ndim != 1 or not bodies.flags.c_contiguous or n < 1
            or bodies.shape[0] < 1):
        return None
    k = bodies.shape[0]
    W = np.zeros((n, 3, 4))
    ctx = np.array([P.ctypes.data, n, 0, 0, 0, 0, *ready["addresses"], k, k, 4, 4, 6 * k, n, P.shape[0],
                    bodies.ctypes.data, W.ctypes.data], dtype=np.int64)
    assert ctx.shape == (_TREE_WORDS,) and ctx[_T_K // 8] == k and ctx[_T_W // 8] == W.ctypes.data
    return _made(ready, "tree_fk_jacobian", ctx, (P, bodies, W))


def native_function(Fp: FloatArray, kind: str) -> Callable[[Any], Any] | None:
    """The built-in ``f(q)`` of the packed chain Fp (n + 1, 4, 4) (:func:`dlsik.model._kernels.pack_chain`,
    read-only: the built-in keeps a reference and reads it at every call) for ``kind``:
    ``"fk_jacobian"`` (q -> (T, J)), ``"fk"`` (q -> T) or ``"jacobian"`` (q -> J), each None
    when q does not fit; or None where this module's assumptions do not hold (then, and for
    every later call in this process)."""
    ready = _ready()
    if ready is None or Fp.dtype != np.float64 or Fp.ndim != 3 or Fp.shape[1:] != (4, 4) \
            or not Fp.flags.c_contiguous or Fp.shape[0] < 2:
        return None
    n = Fp.shape[0] - 1
    ctx = np.array([Fp.ctypes.data, n, 4, 4, 6, n, *ready["addresses"]], dtype=np.int64)
    assert ctx.shape == (_CTX_WORDS,)
    # bound to (ctx, Fp, the method definition, the compiled code): what it reads lives as long as it does
    return _made(ready, kind, ctx, (Fp,))
