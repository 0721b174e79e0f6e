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


def _run(benchmark: str, figures: dict) -> dict:
    return {"benchmark": benchmark, "quick": False, "date": "2026-12-18T10:00:00+00:00",
            "machine": {"cpu": "CPU", "cpus": 2, "python": "3.11.7", "platform": "Linux"},
            "versions": {"numpy": "2.4.6"}, "load": {"start": [1.0, 1.0, 1.0], "end": [1.5, 1.0, 1.0]},
            "figures": figures, "checks": {}, "skipped": []}


def test_the_trees_table_gives_the_ratios_of_the_figures() -> None:
    row = {"tree": "dual_panda", "dof": 16, "fk_jacobian_us": 2.0, "two_chains_us": 2.5, "rate": 0.9995,
           "median": 2.5e-4, "p99": 3e-3, "first": 0.04, "rate_own": 1.0, "rate_cpu": 1.0, "p99_cpu": 1e-3}
    peers = {"tree": "dual_panda", "dof": 16, "targets": 500,
             "solvers": {"dlsik": {"rate": 1.0, "median_s": 2e-4}, "pink": {"rate": 0.8, "median_s": 4e-3},
                         "placo": {"rate": 0.9, "median_s": 1e-3}}}
    text = render("trees", _run("trees", {"targets": 2000, "rows": [row], "peers": [peers]}))
    assert "| dual Panda (test URDF) | 16 | 2.00 µs | 2.50 µs | 0.80 | 99.95 | 0.250 | 3.00 | 40.0 | 100.00 |" in text
    assert "| dual Panda (test URDF) | **dlsik** | 100.0 | 0.200 | 0.20 |" in text  # / placo's 1 ms, the best
    assert "| dual Panda (test URDF) | placo | 90.0 | 1.00 |  |" in text


def _step(us: float, err: float = 0.01) -> dict:
    return {"median_us": us, "max_pos_err_mm": err, "position_violations": 0, "speed_violations": 0}


def test_the_tree_servo_table_names_the_robot_and_line_of_each_key() -> None:
    fig = {"feasible": {"dlsik": _step(10.0), "pink": _step(200.0)},
           "baxter.fast": {"dlsik": _step(12.0), "pink": _step(150.0), "placo": _step(24.0)}}
    text = render("tree_servo", _run("tree_servo", fig))
    assert "| dual Panda (test URDF), feasible | 10.0 µs | 200 µs | - | 0.050 | - |" in text
    assert "| Baxter, fast | 12.0 µs | 150 µs | 24.0 µs | 0.080 | 0.500 |" in text


def test_the_collision_table_gives_dlsik_over_each_solver() -> None:
    def row(us: float, below: int = 0) -> dict:
        return {"median_us": us, "min_distance_mm": 10.1, "penetrations": below, "free_error_mm": 0.0035,
                "max_error_mm": 250.0, "position_violations": 0, "speed_violations": 0}

    fig = {"min_distance": 0.01, "influence": 0.1,
           "arms": {"panda": {"dlsik": row(18.0), "dlsik_free": row(10.0, 300), "placo": row(150.0)}}}
    text = render("collision", _run("collision", fig))
    assert "| Panda | **dlsik** | 18.0 µs |  | 10.1 | 0 |" in text
    assert "| Panda | dlsik without collision | 10.0 µs | 1.800 | 10.1 | 300 |" in text
    assert "| Panda | placo | 150 µs | 0.120 |" in text
