"""robot_descriptions loader: the clear error when it cannot download, and the routing to the loaders (offline)."""

from __future__ import annotations

import sys
import types
from pathlib import Path

import pytest

import dlsik
from dlsik.errors import InputError, ModelError, UnknownNameError

rd = pytest.importorskip("robot_descriptions", reason="robot_descriptions (the dlsik[descriptions] extra) is not installed")

URDF = ('<robot name="two"><link name="b"/><link name="a"/><joint name="j" type="revolute"><parent link="b"/>'
        '<child link="a"/><limit lower="-1" upper="1" velocity="1" effort="1"/></joint></robot>')


def test_a_failed_download_is_a_clear_model_error(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """git may not use https here (GIT_ALLOW_PROTOCOL=file), so the clone fails offline, everywhere."""
    monkeypatch.setenv("ROBOT_DESCRIPTIONS_CACHE", str(tmp_path / "cache"))
    monkeypatch.setenv("GIT_ALLOW_PROTOCOL", "file")
    monkeypatch.delitem(sys.modules, "robot_descriptions.ur10e_description", raising=False)
    with pytest.raises(ModelError, match=r"descriptions: cannot fetch 'ur10e_description': robot_descriptions clones "
                                         r"Universal_Robots_ROS2_Description on first use and the clone failed \(no network\?\)"):
        dlsik.Robot.from_description("ur10e_description", tip="tool0")


def test_unknown_description_suggests_close_names() -> None:
    with pytest.raises(UnknownNameError, match=r"name: unknown robot description 'ur10e_descriptoin' \(\d+ known; close: ur10e_description"):
        dlsik.Robot.from_description("ur10e_descriptoin", tip="tool0")
    with pytest.raises(InputError, match=r"name: expected a description module name \(str\), got int 3"):
        dlsik.Robot.from_description(3, tip="tool0")  # type: ignore[arg-type]


def test_a_fetched_description_loads_its_urdf(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    path = tmp_path / "two.urdf"
    path.write_text(URDF)
    module = types.ModuleType("robot_descriptions.two_description")
    module.URDF_PATH = str(path)  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, "robot_descriptions.two_description", module)
    monkeypatch.setitem(rd.DESCRIPTIONS, "two_description", rd.DESCRIPTIONS["ur10e_description"])
    robot = dlsik.Robot.from_description("two_description", tip="a")
    assert robot.joint_names == ("j",) and robot.name == "two" and robot.source == str(path)
