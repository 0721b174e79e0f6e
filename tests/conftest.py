"""Shared test configuration: every test is offline and seeded."""

from __future__ import annotations

import os

os.environ.setdefault("MPLBACKEND", "Agg")
# the command line's first-use compile notice ("dlsik: compiling kernels ...") depends on the
# state of numba's cache, not on the code under test: off unless a test asks for it
# (tests/unit/test_first_use.py sets it per subprocess)
os.environ.setdefault("DLSIK_COMPILE_NOTICE", "0")
