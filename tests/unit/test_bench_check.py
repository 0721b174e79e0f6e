"""The floors of `make bench-check` and its verdicts (no benchmark runs here: nothing is timed)."""

from __future__ import annotations

import importlib.util
import tomllib
from pathlib import Path
from types import ModuleType

import pytest

ROOT = Path(__file__).resolve().parents[2]
FIELDS = {"floor", "band", "better", "unit", "peer", "what", "machine", "date", "load", "note"}


@pytest.fixture(scope="module")
def check() -> ModuleType:
    spec = importlib.util.spec_from_file_location("bench_check", ROOT / "benchmarks" / "check.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_every_floor_says_its_value_band_direction_machine_date_and_load(check: ModuleType) -> None:
    floors = tomllib.loads((ROOT / "benchmarks" / "floors.toml").read_text())
    assert set(floors) <= set(check.BENCHMARKS) and floors
    for name, entries in floors.items():
        for key, f in entries.items():
            assert FIELDS <= set(f), f"{name}.{key}: missing {FIELDS - set(f)}"
            assert f["better"] in ("lower", "higher") and f["band"] >= 0, f"{name}.{key}"
            assert f["date"][:4].isdigit() and f["load"] and f["machine"], f"{name}.{key}"


@pytest.mark.parametrize(
    ("value", "better", "want"),
    [(1.49, "lower", "ok"), (1.51, "lower", "WORSE"), (0.3, "lower", "better"),
     (0.51, "higher", "ok"), (0.49, "higher", "WORSE"), (1.6, "higher", "better")],
)
def test_a_check_fails_only_beyond_its_band(check: ModuleType, value: float, better: str, want: str) -> None:
    assert check.verdict(value, {"floor": 1.0, "band": 0.5, "better": better}) == want


def test_a_zero_band_allows_nothing_above_a_zero_floor(check: ModuleType) -> None:
    floor = {"floor": 0.0, "band": 0.0, "better": "lower"}
    assert check.verdict(0.0, floor) == "ok" and check.verdict(1.0, floor) == "WORSE"
