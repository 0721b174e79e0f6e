"""The IK benchmark's pieces that need no peer: URDF cleaning, the verdict, the command's help."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from click.testing import CliRunner

import dlsik
from dlsik.bench.arms import ARMS, clean_urdf, find_urdf
from dlsik.bench.ik import BatchRow, Report, Row, format_report, verdict
from dlsik.cli import main

URDF = """<?xml version="1.0"?>
<robot name="two">
  <link name="base"><visual><geometry><mesh filename="package://nowhere/base.stl"/></geometry></visual></link>
  <link name="l1"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <link name="tip"/>
  <link name="finger"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/><safety_controller k_velocity="1" soft_lower_limit="-0.5"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="tip"/><origin xyz="0.5 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
  <joint name="jf" type="prismatic"><parent link="l1"/><child link="finger"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="0.1" effort="1" velocity="1"/></joint>
  <transmission name="t1"><joint name="j1"/></transmission>
</robot>
"""


def test_clean_urdf_keeps_the_chain_and_its_kinematics(tmp_path: Path) -> None:
    source = tmp_path / "two.urdf"
    source.write_text(URDF)
    out = clean_urdf(source, tmp_path / "clean", base="base", tip="tip")
    text = out.read_text()
    for dropped in ("visual", "inertial", "safety_controller", "transmission", "finger", "jf"):
        assert dropped not in text
    a = dlsik.Robot.from_urdf(source, tip="tip")
    b = dlsik.Robot.from_urdf(out, tip="tip")
    assert b.joint_names == ("j1", "j2")
    np.testing.assert_array_equal(a.lower, b.lower)
    np.testing.assert_allclose(a.fk([0.3, -0.7]), b.fk([0.3, -0.7]), atol=1e-15)


def test_benchmark_arms_are_installed_with_the_test_extras() -> None:
    for arm in ARMS:
        assert find_urdf(arm) is not None, arm.label
    assert any(arm.position_only for arm in ARMS)


def _row(arm: str, solver: str, success: float, ratio: float | None) -> Row:
    return Row(arm, 6, solver, success, success, 0.1, 0.2, ratio)


def test_verdict_reports_pass_and_fail() -> None:
    good = Report(rows=[_row("ur5", "dlsik", 100.0, 0.3), _row("ur5", "rtb ik_LM", 100.0, 1.0)],
                  batch=[BatchRow("ur5", 6, 1000, 0.01, 100_000.0, 50_000.0, 100.0, 2)])
    assert [line.split(":")[1].split()[0] for line in verdict(good)] == ["PASS", "PASS", "PASS"]
    bad = Report(rows=[_row("ur5", "dlsik", 99.0, 0.8)], batch=[BatchRow("ur5", 6, 1000, 0.1, 10_000.0, 5_000.0, 100.0, 2)])
    assert [line.split(":")[1].split()[0] for line in verdict(bad)] == ["FAIL", "FAIL", "FAIL"]
    text = format_report(good, 500)
    assert "| ur5 | 6 | dlsik | 100.0 | 100.0 | 0.1000 | 0.2000 | 0.30 |" in text and "machine: " in text


def test_bench_command_help() -> None:
    result = CliRunner().invoke(main, ["bench", "--help"])
    assert result.exit_code == 0 and "--quick" in result.output
    result = CliRunner().invoke(main, ["bench", "--configs", "3"])
    assert result.exit_code == 2 and "Invalid value for '--configs'" in result.output
