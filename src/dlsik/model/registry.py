"""The registry of built-in robots: ``list_robots()`` and ``load_robot(name)``."""

from __future__ import annotations

import difflib
import functools
import importlib

from dlsik.errors import InputError, UnknownNameError
from dlsik.model.robot import Robot

__all__ = ["list_robots", "load_robot"]


def list_robots() -> list[str]:
    """Names of the built-in robots (``"irb2000"``, ``"puma560"``, ``"irb140"``, ``"ur5"``, ``"panda"``)."""
    from dlsik.robots import BUILDERS

    return list(BUILDERS)


@functools.lru_cache(maxsize=None)
def _load(name: str) -> Robot:
    from dlsik.robots import BUILDERS

    module = importlib.import_module(BUILDERS[name])
    return module.build()


def load_robot(name: str) -> Robot:
    """The built-in robot ``name`` (immutable, so the same object is returned every time).

    Raises:
        UnknownNameError: ``name`` is not a built-in robot (the message lists them).
    """
    if not isinstance(name, str):
        raise InputError(f"name: expected a robot name (str), got {type(name).__name__} {name!r}")
    names = list_robots()
    if name not in names:
        close = difflib.get_close_matches(name, names, n=3, cutoff=0.7)
        hint = f"; did you mean {', '.join(repr(c) for c in close)}?" if close else ""
        raise UnknownNameError(f"unknown robot {name!r}{hint}; robots: {', '.join(names)}")
    return _load(name)
