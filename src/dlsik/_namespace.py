"""What ``dir()`` of a public module shows: its ``__all__``, its dunders and its loaded submodules.

A layer imports helpers (``np``, ``Any``, ``dataclass``, its own private functions) that are
not part of its interface. Each public module (``dlsik`` and its layers) sets
``__dir__ = public_dir(__name__)`` (PEP 562), so that ``dir(dlsik.tasks)``, tab completion
and similar listings show the public names only. The helpers stay importable as before;
``from module import *`` already follows ``__all__``.
"""

from __future__ import annotations

import sys
import types
from collections.abc import Callable

__all__ = ["public_dir"]


def public_dir(name: str) -> Callable[[], list[str]]:
    """A module-level ``__dir__`` for the module ``name``: ``__all__`` + dunders + loaded submodules."""

    def __dir__() -> list[str]:
        module = sys.modules[name]
        own = vars(module)
        shown = set(own.get("__all__", ()))
        shown.update(k for k in own if k.startswith("__") and k.endswith("__"))
        shown.update(k for k, v in own.items()
                     if isinstance(v, types.ModuleType) and v.__name__ == f"{name}.{k}")
        return sorted(shown)

    return __dir__
