"""Shared test configuration: every test is offline and seeded."""

from __future__ import annotations

import math
import os

os.environ.setdefault("MPLBACKEND", "Agg")
# the command line's first-use compile notice ("dlsik: compiling kernels ...") depends on the
# state of numba's cache, not on the code under test: off unless a test asks for it
# (tests/unit/test_first_use.py sets it per subprocess)
os.environ.setdefault("DLSIK_COMPILE_NOTICE", "0")
# the mesh fits a test makes are kept in a folder of the test session, not in the user's cache
# (dlsik.model._mesh_cache): each session fits its meshes afresh
if "DLSIK_CACHE_DIR" not in os.environ:
    import tempfile

    os.environ["DLSIK_CACHE_DIR"] = tempfile.mkdtemp(prefix="dlsik-tests-")


# the longest test files (whole reproductions), started first so that the suite's workers
# (pytest-xdist, a file to a worker) run them side by side instead of ending on one of them
_FIRST = ("tests/unit/test_reproduce_full.py", "tests/unit/test_reproduce.py", "tests/viewer/test_reproduce_view.py")


# hypothesis examples: CI (which sets CI) runs each property and fuzz test with the example count
# its file gives, DLSIK_FUZZ=long with the long counts of its file; otherwise (`make test`, a
# developer's pytest) a quarter of that count, at least EXAMPLES_MIN (the same derandomized
# examples from run to run)
EXAMPLES_SHARE = 4
EXAMPLES_MIN = 5


def full_examples() -> bool:
    """Whether the hypothesis tests run their files' own example counts (CI, or DLSIK_FUZZ=long)."""
    return os.environ.get("CI", "") not in ("", "0", "false") or os.environ.get("DLSIK_FUZZ", "") == "long"


def fewer_examples(count: int) -> int:
    """The example count of a test whose file gives ``count``, outside CI."""
    return min(count, max(EXAMPLES_MIN, math.ceil(count / EXAMPLES_SHARE)))


def _scale_examples(items) -> None:  # type: ignore[no-untyped-def]
    """Give each hypothesis test ``fewer_examples`` of its count (once per test function)."""
    from hypothesis import settings

    for item in items:
        test = getattr(item, "obj", None)
        current = getattr(test, "_hypothesis_internal_use_settings", None)
        if current is None or getattr(test, "_dlsik_examples_scaled", False):
            continue
        test._hypothesis_internal_use_settings = settings(current, max_examples=fewer_examples(current.max_examples))
        test._dlsik_examples_scaled = True


def pytest_collection_modifyitems(config, items) -> None:  # type: ignore[no-untyped-def]
    """Put the items of the _FIRST files first, in that order; the rest keep theirs; outside CI,
    fewer hypothesis examples (``fewer_examples``)."""
    if not full_examples():
        _scale_examples(items)
    rank = {name: i for i, name in enumerate(_FIRST)}

    def key(item):  # type: ignore[no-untyped-def]
        path = item.nodeid.split("::", 1)[0]
        return rank.get(path, len(_FIRST))

    items.sort(key=key)  # a stable sort: the order within each group is kept
