"""The suite's hypothesis example counts: the files' own outside ``make test``'s quick profile.

CI (which sets CI) and ``DLSIK_FUZZ=long`` run every property and fuzz test with the count its
file gives; a plain ``make test`` or pytest runs a quarter of it, at least 5
(tests/conftest.py).
"""

from __future__ import annotations

import os

from hypothesis import given, settings
from hypothesis import strategies as st

PROBE_EXAMPLES = 40


@settings(max_examples=PROBE_EXAMPLES, derandomize=True, deadline=None, database=None)
@given(st.integers(0, 10))
def test_probe_of_the_example_count(x: int) -> None:
    assert 0 <= x <= 10


def test_the_example_count_follows_the_profile() -> None:
    full = os.environ.get("CI", "") not in ("", "0", "false") or os.environ.get("DLSIK_FUZZ", "") == "long"
    got = test_probe_of_the_example_count._hypothesis_internal_use_settings.max_examples
    assert got == (PROBE_EXAMPLES if full else PROBE_EXAMPLES // 4)
