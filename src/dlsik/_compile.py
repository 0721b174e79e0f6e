"""First use of the compiled kernels: compile lazily, say so once, and keep clocks honest.

Nothing is compiled when ``dlsik`` is imported: every kernel is a lazy numba dispatcher,
compiled (or loaded from numba's on-disk cache) the first time a call needs it. This module

- listens to numba's compile events for dlsik's own kernels: the first real compilation in a
  process prints one line on stderr ("dlsik: compiling kernels (first use only; ...)")
  followed by one dot per compiled kernel as progress, then the time it took. In a library
  call, like other progress output, it is shown when stderr is a terminal; the ``dlsik``
  command shows it whatever stderr is (:func:`announce`; ``--quiet`` silences it), so that a
  cold first command is never silent for long: on a terminal with its dots and times, else
  as one whole line, once per process (a log or a pipe reads it as it is). ``DLSIK_COMPILE_NOTICE=1`` shows it always,
  ``=0`` never (so that programs reading a merged stdout + stderr are not disturbed);
- accumulates the seconds spent compiling (and loading from the cache, see :func:`ensure`),
  so that wall-clock budgets (``solve_ik``'s ``timeout``) can leave them out
  (:func:`compile_seconds`);
- :func:`ensure` compiles a dispatcher for exactly one signature and then forbids further
  specialisations: the Python boundary normalises its input (C-contiguous, writable float64)
  so the kernel never needs another, and any other layout raises ``TypeError`` at once
  (caught by the caller, which coerces) instead of compiling in the middle of a loop.

- :func:`uncompiled` gives a kernel's own Python function, calling the Python functions of the
  kernels it calls: for one-off work on a few numbers (loading a robot) that should not pay
  a compilation.

``dlsik warmup`` (:mod:`dlsik.warmup`) runs every kernel once so that they are all cached.
"""

from __future__ import annotations

import os
import sys
import threading
import time
import types
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

__all__ = [
    "announce", "compile_seconds", "compiled_count", "compiling", "ensure", "in_cache", "install_listener", "quiet",
    "uncompiled"]

_LOCK = threading.Lock()
_state = {"seconds": 0.0, "announced": False, "depth": 0, "t0": 0.0, "quiet": False, "count": 0, "loud": False,
          "always": False}


def compile_seconds() -> float:
    """Seconds this process has spent compiling or loading dlsik kernels so far."""
    return float(_state["seconds"])


def compiled_count() -> int:
    """How many dlsik kernels this process has compiled (not counting loads from the cache)."""
    return int(_state["count"])


def _notice_mode() -> str:
    """``"progress"`` (the line with dots and times), ``"line"`` (the first line only) or ``""``."""
    flag = os.environ.get("DLSIK_COMPILE_NOTICE", "")
    if flag in ("0", "1"):
        return "progress" if flag == "1" else ""
    try:
        terminal = sys.stderr.isatty()
    except (AttributeError, ValueError):  # replaced or closed stderr
        terminal = False
    return "progress" if terminal else "line" if _state["always"] else ""


def quiet(value: bool = True) -> None:
    """Silence (or restore) the stderr notice; ``dlsik warmup`` shows its own progress bar."""
    _state["quiet"] = value


@contextmanager
def announce(always: bool = True) -> Iterator[None]:
    """Within the block, show the notice whatever stderr is (the command line's rule), unless
    :func:`quiet` or ``DLSIK_COMPILE_NOTICE=0``; the previous rule and quietness come back after."""
    saved = _state["always"], _state["quiet"]
    _state["always"] = always
    try:
        yield
    finally:
        _state["always"], _state["quiet"] = saved


def _is_ours(data: Any) -> bool:
    disp = data.get("dispatcher") if isinstance(data, dict) else None
    module = getattr(getattr(disp, "py_func", None), "__module__", "") or ""
    return module.startswith("dlsik")


def _notify(event: Any) -> None:
    """The stderr notice, progress dots and the compile-time account, per numba compile event."""
    if not _is_ours(event.data):
        return
    with _LOCK:
        if event.is_start:
            if _state["depth"] == 0:
                _state["t0"] = time.perf_counter()
                mode = "" if _state["quiet"] else _notice_mode()
                _state["loud"] = mode == "progress"
                first = "kernels (first use only; `dlsik warmup` caches them all)"
                if mode == "progress":
                    what = "more kernels (first use only)" if _state["announced"] else first
                    sys.stderr.write(f"dlsik: compiling {what} ")
                elif mode == "line" and not _state["announced"]:
                    # not a terminal (a log, a pipe): one whole line, once, that nothing interleaves
                    sys.stderr.write(f"dlsik: compiling {first} ...\n")
                if mode:
                    _state["announced"] = True
                    sys.stderr.flush()
            _state["depth"] += 1
            return
        _state["depth"] -= 1
        _state["count"] += 1
        loud = _state["loud"]
        if loud:
            sys.stderr.write(".")
            sys.stderr.flush()
        if _state["depth"] == 0:
            dt = time.perf_counter() - _state["t0"]
            _state["seconds"] += dt
            if loud:
                sys.stderr.write(f" {dt:.1f} s\n")
                sys.stderr.flush()


@contextmanager
def compiling(py_func: Callable[..., Any]) -> Iterator[None]:
    """Announce and time the block as the compilation of a kernel of ``py_func`` (for what
    numba reports no compile event for: a :func:`numba.cfunc`, see ``dlsik.model._native``)."""
    data = {"dispatcher": types.SimpleNamespace(py_func=py_func)}
    _notify(types.SimpleNamespace(data=data, is_start=True))
    try:
        yield
    finally:
        _notify(types.SimpleNamespace(data=data, is_start=False))


_UNCOMPILED: dict[int, Callable[..., Any]] = {}


def uncompiled(dispatcher: Any) -> Callable[..., Any]:
    """The Python function of the numba kernel ``dispatcher``, run by the interpreter.

    The kernels it calls through its module's globals are replaced, recursively, by their own
    uncompiled functions, so that a call compiles nothing: the same operations in the same
    order on float64 (the same bits, numba applying no fast-math), at interpreter speed. For
    one-off work on a few numbers, such as the rotations of a robot being loaded.
    """
    hit = _UNCOMPILED.get(id(dispatcher))
    if hit is not None:
        return hit
    func = dispatcher.py_func
    scope = dict(func.__globals__)
    fresh = types.FunctionType(func.__code__, scope, func.__name__, func.__defaults__, func.__closure__)
    _UNCOMPILED[id(dispatcher)] = fresh  # before the callees: a recursive kernel finds itself
    for name in func.__code__.co_names:
        value = scope.get(name)
        if hasattr(value, "py_func") and hasattr(value, "targetoptions"):  # a numba dispatcher
            scope[name] = uncompiled(value)
    return fresh


_installed: list[Any] = []


def in_cache(dispatcher: Any, signature: tuple[Any, ...]) -> bool:
    """Whether numba's cache on disk holds ``dispatcher``'s overload for ``signature`` (a tuple of
    numba types), by a look at the cache's index: nothing is loaded or compiled. Any failure to
    read the index (another numba's internals, an unreadable folder) counts as not cached."""
    try:
        cache = dispatcher._cache
        key = cache._index_key(signature, dispatcher.targetctx.codegen())
        return key in cache._cache_file._load_index()
    except Exception:  # noqa: BLE001 - "not cached" is the safe answer: the caller interprets
        return False


def install_listener() -> None:
    """Install the compile listener once (cheap: imports numba's event module, compiles nothing)."""
    if _installed:
        return
    from numba.core import event

    class _Listener(event.Listener):
        def on_start(self, ev: Any) -> None:
            _notify(ev)

        def on_end(self, ev: Any) -> None:
            _notify(ev)

    listener = _Listener()
    event.register("numba:compile", listener)
    _installed.append(listener)


_ENSURED: set[int] = set()


def ensure(dispatcher: Any, signature: Any, *, exclusive: bool = True) -> None:
    """Compile (or load from the cache) ``dispatcher`` for ``signature``, once per process.

    With ``exclusive`` the dispatcher then accepts exactly that signature (numba's
    ``disable_compile``): a call with another layout raises ``TypeError`` instead of
    compiling a new specialisation. The time taken counts in :func:`compile_seconds`
    (loading from the cache included), so clocks started before can leave it out.
    """
    if id(dispatcher) in _ENSURED:
        return
    install_listener()
    t0 = time.perf_counter()
    before = _state["seconds"]
    dispatcher.compile(signature)
    if exclusive:
        dispatcher.disable_compile()
    dt = time.perf_counter() - t0
    with _LOCK:
        _ENSURED.add(id(dispatcher))
        counted = _state["seconds"] - before  # a real compilation, already counted by the listener
        _state["seconds"] += max(dt - counted, 0.0)


install_listener()
