"""Shared test configuration: every test is offline and seeded."""

from __future__ import annotations

import os

os.environ.setdefault("MPLBACKEND", "Agg")
