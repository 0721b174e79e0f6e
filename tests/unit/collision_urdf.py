"""A small URDF with every kind of <collision> geometry, for the collision model's tests."""

from __future__ import annotations

ARM = """<?xml version="1.0"?>
<robot name="toy">
  <link name="base"><collision><geometry><box size="0.4 0.4 0.1"/></geometry></collision></link>
  <link name="l1"><collision><origin xyz="0 0 0.25"/><geometry><cylinder radius="0.05" length="0.5"/></geometry></collision></link>
  <link name="l2"><collision><origin xyz="0.2 0 0" rpy="0 1.5707963267948966 0"/><geometry><capsule radius="0.04" length="0.4"/></geometry></collision></link>
  <link name="l3"><collision><origin xyz="0.15 0 0"/><geometry><sphere radius="0.06"/></geometry></collision></link>
  <link name="bare"/>
  <link name="tool"><collision><origin xyz="0 0 0.02"/><geometry><box size="0.05 0.05 0.04"/></geometry></collision></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><origin xyz="0 0 0.05"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0.5"/>
    <axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="1"/></joint>
  <joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/><origin xyz="0.4 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-2.5" upper="2.5" velocity="1"/></joint>
  <joint name="j4" type="revolute"><parent link="l3"/><child link="bare"/><origin xyz="0.3 0 0"/>
    <axis xyz="1 0 0"/><limit lower="-3" upper="3" velocity="1"/></joint>
  <joint name="fix" type="fixed"><parent link="bare"/><child link="tool"/><origin xyz="0.05 0 0"/></joint>
</robot>
"""

MESH_LINK = """<?xml version="1.0"?>
<robot name="m">
  <link name="a"/>
  <link name="b"><collision><geometry><mesh filename="{filename}"/></geometry></collision></link>
  <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" velocity="1"/></joint>
</robot>
"""

# base's ball and l2's ball both lie on the z axis of j1 and j2, 5 mm apart whatever q; l3's
# ball swings about y, well clear of the base at some configurations
NEAR = """<?xml version="1.0"?>
<robot name="near">
  <link name="base"><collision><geometry><sphere radius="0.05"/></geometry></collision></link>
  <link name="l1"/>
  <link name="l2"><collision><geometry><sphere radius="0.05"/></geometry></collision></link>
  <link name="l3"><collision><origin xyz="0.3 0 0"/><geometry><sphere radius="0.03"/></geometry></collision></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><origin xyz="0 0 0.055"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0.05"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" velocity="1"/></joint>
  <joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/><origin xyz="0 0 0.05"/>
    <axis xyz="0 1 0"/><limit lower="-3" upper="3" velocity="1"/></joint>
</robot>
"""
