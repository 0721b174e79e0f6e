"""Trees from every loader: MJCF (through MuJoCo) and xacro give the same tree as their chains
and their expanded URDF (docs/trees.md)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import dlsik
from dlsik.errors import ModelInputError

MJCF = """<mujoco model="two_fingers">
  <compiler angle="radian"/>
  <worldbody>
    <body name="palm" pos="0 0 0.1">
      <joint name="wrist" type="hinge" axis="0 0 1" range="-2 2"/><geom size="0.02"/>
      <body name="a1" pos="0.05 0 0.05" euler="0 0.3 0">
        <joint name="a1j" type="hinge" axis="0 1 0" range="-1.5 1.5"/><geom size="0.01"/>
        <body name="a2" pos="0 0 0.04"><joint name="a2j" type="hinge" axis="0 1 0" range="-1.5 1.5"/><geom size="0.01"/>
          <site name="a_tip" pos="0 0 0.03"/></body>
      </body>
      <body name="b1" pos="-0.05 0 0.05">
        <joint name="b1j" type="slide" axis="1 0 0" range="-0.02 0.02"/><geom size="0.01"/>
        <body name="b2" pos="0 0 0.04"><joint name="b2j" type="hinge" axis="1 0 0" range="-1.5 1.5"/>
          <geom size="0.01"/></body>
      </body>
    </body>
  </worldbody>
</mujoco>
"""

XACRO = """<?xml version="1.0"?>
<robot name="xtree" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:macro name="arm" params="side y">
    <link name="${side}_1"/><link name="${side}_tip"/>
    <joint name="${side}_j1" type="revolute"><parent link="torso"/><child link="${side}_1"/>
      <origin xyz="0 ${y} 0.3"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="1" effort="1"/></joint>
    <joint name="${side}_j2" type="revolute"><parent link="${side}_1"/><child link="${side}_tip"/>
      <origin xyz="0.3 0 0"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="1" effort="1"/></joint>
  </xacro:macro>
  <link name="base"/><link name="torso"/>
  <joint name="yaw" type="revolute"><parent link="base"/><child link="torso"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" velocity="1" effort="1"/></joint>
  <xacro:arm side="left" y="0.2"/>
  <xacro:arm side="right" y="-0.2"/>
</robot>
"""


def test_an_mjcf_tree_equals_its_chains(tmp_path: Path) -> None:
    pytest.importorskip("mujoco", reason="mujoco is not installed")
    path = tmp_path / "fingers.xml"
    path.write_text(MJCF)
    tree = dlsik.Robot.from_mjcf(path, tip=("a_tip", "b2"))
    assert tree.joint_names == ("wrist", "a1j", "a2j", "b1j", "b2j") and tree.parents == (-1, 0, 1, 0, 3)
    for t, tip in enumerate(tree.tips):
        chain = dlsik.Robot.from_mjcf(path, tip=tip)
        cols = [tree.joint_names.index(n) for n in chain.joint_names]
        for q in tree.random_configurations(4, seed=t):
            T, J = tree.fk_jacobian(q)
            Tc, Jc = chain.fk_jacobian(q[cols])
            assert np.array_equal(T[t], Tc) and np.array_equal(J[6 * t:6 * t + 6, cols], Jc)
    with pytest.raises(ModelInputError, match=r"tip: 'a1' lies on the path from the base to 'a_tip'"):
        dlsik.Robot.from_mjcf(path, tip=("a1", "a_tip"))


def test_a_xacro_tree_equals_the_tree_of_its_expanded_urdf(tmp_path: Path) -> None:
    pytest.importorskip("xacro", reason="xacro is not installed")
    from dlsik.model.xacro import expand_xacro

    path = tmp_path / "xtree.urdf.xacro"
    path.write_text(XACRO)
    tips = ("right_tip", "left_tip")
    tree = dlsik.Robot.from_xacro(path, tip=tips)
    same = dlsik.Robot.from_urdf_string(expand_xacro(path), tip=tips)
    assert tree.joint_names == ("yaw", "right_j1", "right_j2", "left_j1", "left_j2") == same.joint_names
    q = tree.random_configurations(1, seed=2)[0]
    assert np.array_equal(tree.jacobian(q), same.jacobian(q))
    assert type(dlsik.Robot.from_urdf(path, tip=tips)) is type(tree)  # a .xacro path through from_urdf
