"""Where dlsik leans on numba beyond its documented API, checked on the installed numba.

docs/compat.md lists the places: the compile events (``numba.core.event``, used by
``dlsik._compile`` to announce and time first use) and the overload lookup of
``dlsik.model._fastpath.entry_point`` (``dispatcher.overloads[...].entry_point``, used by the
single-configuration FK fast path), that path's ``_nrt=False`` option, and the intrinsics of
``dlsik.model._native``. The first is exercised by tests/unit/test_first_use.py, the option by
tests/unit/test_fastpath.py, the intrinsics by tests/unit/test_native.py;
this file checks the overload lookup, and that no new import of numba's submodules appears unseen.
"""

from __future__ import annotations

import ast
from pathlib import Path

import numba as nb
import numpy as np

from dlsik.model._fastpath import entry_point

SRC = Path(__file__).resolve().parents[2] / "src" / "dlsik"
# (file under src/dlsik, numba submodule imported): each is covered by a test on the installed numba
KNOWN = {("_compile.py", "numba.core"), ("model/_native.py", "numba.extending")}  # the second: test_native.py


def _numba_submodule_imports() -> set[tuple[str, str]]:
    found = set()
    for path in SRC.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else \
                [node.module or ""] if isinstance(node, ast.ImportFrom) else []
            found |= {(path.relative_to(SRC).as_posix(), n) for n in names if n.startswith("numba.")}
    return found


def test_no_unlisted_import_of_numba_internals() -> None:
    found = _numba_submodule_imports()
    assert found == KNOWN, (f"numba submodule imports {sorted(found - KNOWN)} are new: list each in KNOWN and in "
                            f"docs/compat.md, with a test on the installed numba; {sorted(KNOWN - found)} are gone")


@nb.njit(cache=False)
def _axpy(a: float, x: np.ndarray, y: np.ndarray) -> None:
    for i in range(x.shape[0]):
        y[i] += a * x[i]


def test_entry_point_finds_the_compiled_overload() -> None:
    x, y = np.arange(3.0), np.ones(3)
    fast = entry_point(_axpy, 2.0, x, y)  # compiles for these types and calls once
    assert fast is not _axpy  # the overload was found, not the dispatcher fallback
    fast(2.0, x, y)
    np.testing.assert_array_equal(y, 1.0 + 4.0 * x)
