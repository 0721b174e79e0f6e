"""``dlsik reach``: the files it writes, resuming, and its refusals."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from dlsik import reach
from dlsik.cli import main

ARGS = ["reach", "ur5", "--resolution", "0.3", "--orientations", "4", "--attempts", "2", "--chunk", "3",
        "--no-progress"]


def test_writes_the_map_summary_and_figures(tmp_path: Path) -> None:
    res = CliRunner().invoke(main, [*ARGS, "--out", str(tmp_path)])
    assert res.exit_code == 0, res.output
    m = reach.load(tmp_path / "map.zarr")
    assert m.complete and m.settings.orientations == 4
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["voxels"] == m.reachability.size and summary["run"]["blocks"] == 27
    assert summary["voxels_reached"] == int((m.solutions > 0).sum()) > 0
    assert (tmp_path / "reachability.png").stat().st_size > 1000 and (tmp_path / "sigma_min.png").exists()
    assert "mean reachability" in res.output


def test_second_run_resumes_and_other_settings_are_refused(tmp_path: Path) -> None:
    runner = CliRunner()
    assert runner.invoke(main, [*ARGS, "--out", str(tmp_path), "--no-figures"]).exit_code == 0
    again = runner.invoke(main, [*ARGS, "--out", str(tmp_path), "--no-figures"])
    assert again.exit_code == 0 and "0 blocks computed, 27 already stored" in again.output
    other = runner.invoke(main, [*ARGS, "--out", str(tmp_path), "--eps", "0.1"])
    assert other.exit_code == 2 and "settings.eps: stored 0.04, asked 0.1" in other.output


def test_planar_position_map_of_a_urdf_arm(tmp_path: Path) -> None:
    urdf = tmp_path / "two_link.urdf"
    urdf.write_text("""<robot name="two_link">
  <link name="base"/><link name="l1"/><link name="l2"/><link name="tip"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
    <limit lower="-3.14159" upper="3.14159" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="1 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.14159" upper="3.14159" effort="1" velocity="1"/></joint>
  <joint name="tool" type="fixed"><parent link="l2"/><child link="tip"/><origin xyz="0.6 0 0"/></joint>
</robot>""")
    res = CliRunner().invoke(main, ["reach", "--urdf", str(urdf), "--tip", "tip", "--task", "position", "--plane",
                                    "0", "--resolution", "0.2", "--out", str(tmp_path / "o"), "--no-progress"])
    assert res.exit_code == 0, res.output
    m = reach.load(tmp_path / "o" / "map.zarr")
    assert m.shape[2] == 1 and m.settings.task == "position"
    X, Y = np.meshgrid(m.x, m.y, indexing="ij")
    r = np.hypot(X, Y)
    assert np.array_equal(m.reachability[:, :, 0] == 1.0, (r > 0.4) & (r < 1.6))  # no centre within 1e-3 of a circle


def test_bad_arguments_exit_2(tmp_path: Path) -> None:
    runner = CliRunner()
    both = runner.invoke(main, [*ARGS, "--out", str(tmp_path), "--workers", "2", "--scheduler", "tcp://127.0.0.1:1"])
    assert both.exit_code == 2 and "not both" in both.output
    fine = runner.invoke(main, [*ARGS[:3], "0.0001", *ARGS[4:], "--out", str(tmp_path)])
    assert fine.exit_code == 2 and "would need" in fine.output and "GiB" in fine.output
    far = runner.invoke(main, [*ARGS, "--bounds", "5", "6", "5", "6", "5", "6", "--out", str(tmp_path)])
    assert far.exit_code == 2 and "meets the arm's reach" in far.output


def test_the_system_refusing_out_exits_3(tmp_path: Path) -> None:
    runner = CliRunner()
    blocker = tmp_path / "file"
    blocker.write_text("x")
    unwritable = runner.invoke(main, [*ARGS, "--out", str(blocker / "sub")])
    assert unwritable.exit_code == 3 and "Error: --out: cannot create" in unwritable.output
    if Path("/sys/kernel").is_dir():  # sysfs: the kernel refuses a new folder there, even to root
        sysfs = runner.invoke(main, [*ARGS, "--out", "/sys/dlsik_reach_test"])
        assert sysfs.exit_code == 3 and "cannot create '/sys/dlsik_reach_test'" in sysfs.output


@pytest.mark.parametrize("value", ["nan", "inf"])
def test_a_memory_limit_that_is_not_finite_exits_2(tmp_path: Path, value: str) -> None:
    res = CliRunner().invoke(main, [*ARGS, "--memory-limit", value, "--out", str(tmp_path)])
    assert res.exit_code == 2 and "--memory-limit" in res.output and "expected a finite number of GiB" in res.output


def test_a_malformed_scheduler_address_exits_2(tmp_path: Path) -> None:
    res = CliRunner().invoke(main, [*ARGS, "--scheduler", "not a url", "--out", str(tmp_path)])
    assert res.exit_code == 2, res.output
    assert "--scheduler" in res.output and "expected a Dask scheduler address such as tcp://HOST:PORT, got " \
        "'not a url'" in res.output


def test_an_unreachable_scheduler_says_what_and_where(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from dlsik.cli import reach as reach_cli

    monkeypatch.setattr(reach_cli, "SCHEDULER_TIMEOUT_S", 1.0)
    res = CliRunner().invoke(main, [*ARGS, "--scheduler", "tcp://127.0.0.1:1", "--out", str(tmp_path)])
    assert res.exit_code == 3, res.output
    assert "cannot reach the Dask scheduler at 'tcp://127.0.0.1:1' within 1 s" in res.output


def test_summary_is_strict_json_for_unbounded_joints(tmp_path: Path) -> None:
    urdf = tmp_path / "free.urdf"
    urdf.write_text("""<robot name="free">
  <link name="base"/><link name="l1"/><link name="l2"/><link name="tip"/>
  <joint name="j1" type="continuous"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/></joint>
  <joint name="j2" type="continuous"><parent link="l1"/><child link="l2"/><origin xyz="1 0 0"/><axis xyz="0 0 1"/>
  </joint>
  <joint name="tool" type="fixed"><parent link="l2"/><child link="tip"/><origin xyz="0.6 0 0"/></joint>
</robot>""")
    res = CliRunner().invoke(main, ["reach", "--urdf", str(urdf), "--tip", "tip", "--task", "position", "--plane", "0",
                                    "--resolution", "0.4", "--attempts", "2", "--out", str(tmp_path / "o"),
                                    "--no-progress", "--no-figures"])
    assert res.exit_code == 0, res.output

    def refuse(name: str) -> object:
        raise ValueError(f"{name} in JSON")

    summary = json.loads((tmp_path / "o" / "summary.json").read_text(), parse_constant=refuse)
    assert summary["robot"]["lower"] == [None, None] and summary["robot"]["upper"] == [None, None]
    json.loads((tmp_path / "o" / "map.zarr" / "zarr.json").read_text(), parse_constant=refuse)
