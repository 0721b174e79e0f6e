"""Shared test configuration: every test is offline and seeded."""

from __future__ import annotations

import os

os.environ.setdefault("MPLBACKEND", "Agg")
# the command line's first-use compile notice ("dlsik: compiling kernels ...") depends on the
# state of numba's cache, not on the code under test: off unless a test asks for it
# (tests/unit/test_first_use.py sets it per subprocess)
os.environ.setdefault("DLSIK_COMPILE_NOTICE", "0")


# the longest test files (whole reproductions), started first so that the suite's workers
# (pytest-xdist, a file to a worker) run them side by side instead of ending on one of them
_FIRST = ("tests/unit/test_reproduce_full.py", "tests/unit/test_reproduce.py", "tests/viewer/test_reproduce_view.py")


def pytest_collection_modifyitems(config, items) -> None:  # type: ignore[no-untyped-def]
    """Put the items of the _FIRST files first, in that order; the rest keep theirs."""
    rank = {name: i for i, name in enumerate(_FIRST)}

    def key(item):  # type: ignore[no-untyped-def]
        path = item.nodeid.split("::", 1)[0]
        return rank.get(path, len(_FIRST))

    items.sort(key=key)  # a stable sort: the order within each group is kept
