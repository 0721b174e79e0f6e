"""The benchmark tables of README.md and docs/benchmarks.md are what the committed results render.

No benchmark runs here: the tables are rendered from benchmarks/results/*.json (dlsik.bench.render).
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from dlsik.bench.render import RENDERERS, load_results, render, render_text
from dlsik.errors import InputError

ROOT = Path(__file__).resolve().parents[2]
RESULTS = ROOT / "benchmarks" / "results"


@pytest.mark.parametrize("doc", ["README.md", "docs/benchmarks.md"])
def test_committed_tables_equal_what_the_committed_json_renders(doc: str) -> None:
    text = (ROOT / doc).read_text(encoding="utf-8")
    regions = [name for name in RENDERERS if f"<!-- bench:{name} -->" in text]
    assert len(regions) == len(RENDERERS), f"{doc}: marked regions {regions}, expected {sorted(RENDERERS)}"
    assert render_text(text, load_results(RESULTS)) == text, f"{doc} is stale: run make bench-docs"


def test_a_stale_region_is_rewritten_from_the_json() -> None:
    data = json.loads((RESULTS / "clik.json").read_text())
    stale = "before\n<!-- bench:clik -->\n| old | table |\n<!-- /bench:clik -->\nafter\n"
    new = render_text(stale, {"clik": data})
    assert "| old | table |" not in new and new.startswith("before\n") and new.endswith("after\n")
    assert render("clik", data) in new and "| dlsik, on-line two-value estimate | " in new
    assert render_text(new, {"clik": data}) == new  # rendering twice changes nothing


def test_a_region_without_results_names_the_file_it_needs() -> None:
    with pytest.raises(InputError, match=r"'clik': no results for it.*benchmarks/results/clik.json"):
        render_text("<!-- bench:clik -->\n<!-- /bench:clik -->\n", {})


def test_an_unknown_benchmark_name_lists_the_known_ones() -> None:
    with pytest.raises(InputError, match=r"'nosuch': no table for it; expected one of \['clik'"):
        render("nosuch", {})
