"""xacro from the command line: --xacro-arg, --package, --trust-xacro on every command with
--urdf; prefixed link names; the option's own name and "did you mean" in errors; warnings as
one line each."""

from __future__ import annotations

from pathlib import Path

import pytest
from click.testing import CliRunner

import dlsik
from dlsik.cli import main

pytest.importorskip("xacro", reason="the xacro package is not installed")

ARM = """<?xml version="1.0"?>
<robot xmlns:xacro="http://www.ros.org/wiki/xacro" name="toy">
  <xacro:arg name="robot_name" default=""/>
  <xacro:property name="p" value="$(arg robot_name)"/>
  <xacro:include filename="$(find toy_parts)/parts.xacro"/>
  <link name="${p}/base_link"/><link name="${p}/l1"/><link name="${p}/ee_arm_link"/>
  <joint name="j1" type="revolute"><parent link="${p}/base_link"/><child link="${p}/l1"/><axis xyz="0 0 1"/>
    <origin xyz="0 0 0.1"/><limit lower="-2" upper="2" velocity="1" effort="1"/></joint>
  <joint name="j2" type="revolute"><parent link="${p}/l1"/><child link="${p}/ee_arm_link"/><axis xyz="0 1 0"/>
    <origin xyz="${L} 0 0"/><limit lower="-2" upper="2" velocity="1" effort="1"/></joint>
</robot>
"""
PARTS = '<robot xmlns:xacro="http://www.ros.org/wiki/xacro"><xacro:property name="L" value="0.3"/></robot>'


@pytest.fixture()
def arm(tmp_path: Path) -> Path:
    (tmp_path / "parts").mkdir()
    (tmp_path / "parts" / "parts.xacro").write_text(PARTS)
    path = tmp_path / "a" / "b" / "c" / "d" / "toy.urdf.xacro"
    path.parent.mkdir(parents=True)
    path.write_text(ARM)
    return path


def run(*args: str):
    return CliRunner().invoke(main, list(args), prog_name="dlsik")


def test_xacro_arg_and_package_load_the_arm(arm: Path, tmp_path: Path) -> None:
    result = run("robots", "--urdf", str(arm), "--tip", "wx/ee_arm_link", "--xacro-arg", "robot_name:=wx",
                 "--package", f"toy_parts={tmp_path / 'parts'}", "--json")
    assert result.exit_code == 0, result.output
    assert '"joints"' in result.stdout and "wx/ee_arm_link" not in result.stderr


def test_a_missing_package_names_the_cli_option(arm: Path) -> None:
    result = run("robots", "--urdf", str(arm), "--tip", "ee_arm_link")
    assert result.exit_code == 2
    assert "Error: --urdf: xacro: cannot find ROS package 'toy_parts'" in result.stderr
    assert "(CLI: --package toy_parts=/path/to/toy_parts)" in result.stderr


def test_a_tip_without_the_prefix_finds_the_prefixed_link_with_one_warning_line(arm: Path, tmp_path: Path) -> None:
    result = run("robots", "--urdf", str(arm), "--tip", "ee_arm_link", "--xacro-arg", "robot_name:=wx",
                 "--package", f"toy_parts={tmp_path / 'parts'}")
    assert result.exit_code == 0, result.output
    warnings = [line for line in result.stderr.splitlines() if line]
    assert warnings == [f"warning: tip: link 'ee_arm_link' is not in {arm}; taking 'wx/ee_arm_link' (the same name "
                        "after a prefix, e.g. a xacro's robot_name)"]


def test_a_wrong_tip_names_tip_with_did_you_mean(arm: Path, tmp_path: Path) -> None:
    result = run("ik", "--urdf", str(arm), "--tip", "ee_arm_lnk", "--xyz", "0.3", "0", "0.1", "--position-only",
                 "--package", f"toy_parts={tmp_path / 'parts'}", "--xacro-arg", "robot_name:=wx")
    assert result.exit_code == 2
    assert result.stderr.startswith("Error: --tip: unknown link 'ee_arm_lnk' in ")
    assert "; did you mean 'wx/ee_arm_link'?; links: wx/base_link, wx/l1, wx/ee_arm_link" in result.stderr
    assert "Invalid value for --urdf" not in result.stderr


def test_trust_xacro_turns_on_full_xacro(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("DLSIK_CLI_XACRO", "0.25")
    path = tmp_path / "env.urdf.xacro"
    path.write_text('<robot xmlns:xacro="http://www.ros.org/wiki/xacro" name="e"><link name="b"/><link name="t"/>'
                    '<joint name="j" type="revolute"><parent link="b"/><child link="t"/>'
                    '<origin xyz="$(env DLSIK_CLI_XACRO) 0 0"/><limit lower="-1" upper="1" velocity="1"/></joint></robot>')
    refused = run("robots", "--urdf", str(path), "--tip", "t")
    assert refused.exit_code == 2 and "untrusted mode refuses $(env DLSIK_CLI_XACRO)" in refused.stderr
    assert "--trust-xacro" in refused.stderr
    trusted = run("robots", "--urdf", str(path), "--tip", "t", "--trust-xacro")
    assert trusted.exit_code == 0, trusted.output


@pytest.mark.parametrize("args, message", [
    (["--xacro-arg", "robot_name"], "Invalid value for --xacro-arg: expected NAME:=VALUE (a xacro argument), "
                                    "got 'robot_name'"),
    (["--package", "toy_parts"], "Invalid value for --package: expected NAME=PATH (a ROS package and its folder), "
                                 "got 'toy_parts'"),
])
def test_malformed_xacro_options_name_themselves(arm: Path, args: list[str], message: str) -> None:
    result = run("robots", "--urdf", str(arm), "--tip", "ee_arm_link", *args)
    assert result.exit_code == 2 and message in result.stderr


def test_xacro_options_need_a_xacro_file(tmp_path: Path) -> None:
    path = tmp_path / "plain.urdf"
    path.write_text('<robot name="p"><link name="b"/><link name="t"/><joint name="j" type="revolute">'
                    '<parent link="b"/><child link="t"/><limit lower="-1" upper="1" velocity="1"/></joint></robot>')
    result = run("robots", "--urdf", str(path), "--tip", "t", "--xacro-arg", "a:=1")
    assert result.exit_code == 2
    assert "--xacro-arg, --package and --trust-xacro go with a .xacro file as --urdf" in result.stderr


@pytest.mark.parametrize("command", ["robots", "ik", "view", "reach", "reproduce", "bench"])
def test_every_command_with_urdf_takes_the_xacro_options(command: str) -> None:
    result = run(command, "--help")
    assert result.exit_code == 0
    for option in ("--urdf", "--xacro-arg", "--package", "--trust-xacro"):
        assert option in result.stdout, (command, option)


def test_urdf_warnings_are_one_line_each(tmp_path: Path) -> None:
    path = tmp_path / "w.urdf"
    path.write_text('<robot name="w"><link name="b"/><link name="m"/><link name="t"/>'
                    '<joint name="j1" type="revolute"><parent link="b"/><child link="m"/><limit velocity="0"/></joint>'
                    '<joint name="j2" type="revolute"><parent link="m"/><child link="t"/><limit velocity="0"/></joint>'
                    '</robot>')
    result = run("robots", "--urdf", str(path), "--tip", "t")
    assert result.exit_code == 0, result.output
    lines = result.stderr.splitlines()
    assert len(lines) == 4 and all(line.startswith("warning: urdf: joint 'j") for line in lines), lines
    assert "warnings.warn" not in result.stderr and "UrdfWarning" not in result.stderr


def test_an_unknown_robot_gets_did_you_mean() -> None:
    result = run("robots", "ur55")
    assert result.exit_code == 2 and "unknown robot 'ur55'; did you mean 'ur5'?; robots: " in result.stderr
    with pytest.raises(dlsik.UnknownNameError, match=r"did you mean 'ur5'\?"):
        dlsik.load_robot("ur55")


def test_python_takes_mappings_and_packages_through_from_urdf(arm: Path, tmp_path: Path) -> None:
    robot = dlsik.Robot.from_urdf(arm, tip="wx/ee_arm_link", mappings={"robot_name": "wx"},
                                  packages={"toy_parts": tmp_path / "parts"})
    assert robot.dof == 2 and robot.frame_names[-1] == "wx/ee_arm_link"


def test_view_exports_a_xacro_arm(arm: Path, tmp_path: Path) -> None:
    """The viewer reads URDF (for meshes): it is given the expanded file, not the xacro text."""
    pytest.importorskip("meshcat", reason="the viewer extra is not installed")
    out = tmp_path / "arm.html"
    result = run("view", "--urdf", str(arm), "--tip", "wx/ee_arm_link", "--xacro-arg", "robot_name:=wx",
                 "--package", f"toy_parts={tmp_path / 'parts'}", "--export", str(out))
    assert result.exit_code == 0, result.output
    assert out.is_file() and '"j2"' in out.read_text(encoding="utf-8")
