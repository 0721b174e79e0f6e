"""``dlsik robots``: the built-in robots with limits and sigma_min at their named configurations."""

from __future__ import annotations

import json

from click.testing import CliRunner

import dlsik
from dlsik.cli import main


def test_lists_every_robot_with_limits_and_sigma_min() -> None:
    result = CliRunner().invoke(main, ["robots", "--deg"])
    assert result.exit_code == 0, result.output
    for name in dlsik.list_robots():
        assert f"\n{name}: " in result.output
    assert "shoulder_singular" in result.output and "sigma_min" in result.output
    assert "q5                     revolute     -120.0    120.0    360.0" in result.output  # irb2000


def test_json_is_strict_and_matches_the_models() -> None:
    result = CliRunner().invoke(main, ["robots", "irb2000", "puma560", "--json"])
    assert result.exit_code == 0, result.output
    infos = json.loads(result.output)
    assert [i["name"] for i in infos] == ["irb2000", "puma560"]
    irb = infos[0]
    assert irb["dof"] == 6 and irb["wrist_offset"] == [0.0, 0.0, -0.15]
    assert max(abs(a - b) for a, b in zip(irb["configurations"]["zero"]["tip_position"], [1.0, 0.0, 1.615])) < 1e-15
    assert irb["configurations"]["shoulder_singular"]["sigma_min"] < 1e-9
    assert irb["configurations"]["home"]["sigma_min"] > 0.1
    assert infos[1]["joints"][0]["velocity_limit"] is None  # unknown speed limit


def test_unknown_name_lists_the_robots() -> None:
    result = CliRunner().invoke(main, ["robots", "ur10"])
    assert result.exit_code == 2
    assert "unknown robot 'ur10'; robots: irb2000, puma560, irb140, ur5, panda" in result.output
