"""``dlsik ik`` and ``dlsik reach`` on arms of fewer than six joints, as a user runs them (in a
subprocess): position-only by default with a one-line notice naming ``--weights``; JSON leaves
out what was not asked for."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
from few_joint_arms import SO100_Q, al5d_urdf, so100, so100_urdf

from dlsik.cli import EXIT_FAILED, EXIT_OK, EXIT_USAGE

SRC = Path(__file__).resolve().parents[2] / "src"
AL5D = ["--urdf", al5d_urdf(), "--tip", "link4"]
NOTICE = ("warning: dlsik ik: AL5D has 4 joints (fewer than 6, so it cannot reach every orientation): the target is "
          "position-only by default (task weights 1 1 1 0 0 0); give --weights 1 1 1 W W W to weight the "
          "orientation too")


def _dlsik(*args: str) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "PYTHONPATH": str(SRC)}
    return subprocess.run([sys.executable, "-m", "dlsik.cli", *args], capture_output=True, text=True, env=env,
                          timeout=900, check=False)


def _notices(stderr: str) -> list[str]:
    return [line for line in stderr.splitlines() if "position-only by default" in line]


def test_ik_of_a_four_joint_arm_solves_the_position_with_one_notice() -> None:
    res = _dlsik("ik", *AL5D, "--xyz", "0.15", "0", "0.15")
    assert res.returncode == EXIT_OK, res.stderr  # before: exit 1 after 1000 restarts, no hint
    assert res.stdout.startswith("AL5D: solved in ")
    assert "orientation: free (position-only target)" in res.stdout and "rotation error" not in res.stdout
    assert _notices(res.stderr) == [NOTICE]


def test_ik_json_of_a_five_joint_arm_leaves_out_the_rotation() -> None:
    p = so100().fk(SO100_Q)[:3, 3]
    res = _dlsik("ik", "--urdf", so100_urdf(), "--base", "base", "--tip", "gripper",
                 "--xyz", *(repr(float(v)) for v in p), "--json")
    assert res.returncode == EXIT_OK, res.stderr
    data = json.loads(res.stdout)
    assert data["success"] is True and data["task"] == "position"
    assert "rotation_error" not in data and "rotation_error" not in data["units"]
    assert data["target"] == {"xyz": [float(v) for v in p]}  # no quaternion: it was not asked for
    assert np.linalg.norm(so100().fk(np.array(data["q"]))[:3, 3] - p) <= 1e-5
    assert len(_notices(res.stderr)) == 1 and "so_arm100 has 5 joints" in res.stderr


def test_ik_weights_ask_for_the_orientation() -> None:
    res = _dlsik("ik", *AL5D, "--xyz", "0.15", "0", "0.15", "--weights", "1", "1", "1", "1", "1", "1", "--json")
    assert res.returncode == EXIT_FAILED  # the identity orientation is out of the arm's reach
    data = json.loads(res.stdout)
    assert data["task"] == "pose" and data["rotation_error"] > 0.1 and "quat" in data["target"]
    assert _notices(res.stderr) == []


def test_ik_bad_weights_exit_2_naming_the_option() -> None:
    res = _dlsik("ik", *AL5D, "--xyz", "0.15", "0", "0.15", "--weights", "1", "1", "1", "-1", "0", "0")
    assert res.returncode == EXIT_USAGE
    assert res.stderr.strip().splitlines()[-1] == (
        "Error: Invalid value for --weights: expected 6 finite task weights >= 0, not all 0, got 1 1 1 -1 0 0; "
        "try 'python -m dlsik.cli ik --help'")
    both = _dlsik("ik", "ur5", "--xyz", "0.4", "0", "0.3", "--weights", "1", "1", "1", "0", "0", "0", "--position-only")
    assert both.returncode == EXIT_USAGE and "give --weights or --position-only, not both" in both.stderr


def test_reach_of_a_four_joint_arm_maps_positions(tmp_path: Path) -> None:
    res = _dlsik("reach", *AL5D, "--resolution", "0.08", "--attempts", "2", "--chunk", "4", "--no-progress",
                 "--no-figures", "--out", str(tmp_path))
    assert res.returncode == EXIT_OK, res.stderr
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["settings"]["task"] == "position" and summary["voxels_reached"] > 10  # before: 0
    notices = _notices(res.stderr)
    assert len(notices) == 1 and notices[0].startswith("warning: dlsik.reach.compute: robot 'AL5D' has 4 joints")
    assert "pass task='pose' (CLI: --task pose)" in notices[0]
