<?xml version="1.0"?>
<!-- Test tree for dlsik (tests/data): two Franka Emika Panda arms on a torso with two joints
     (yaw, pitch) and a head (pan). The arms copy the kinematics of the panda.urdf of
     example-robot-data (joint origins, axes and limits; panda_link8, the hand at -pi/4 about
     z and the TCP 0.1034 m along z). The torso, mounts and head are made up for the tests.
     16 actuated joints on the paths to the two TCPs; 17 with the head. No meshes. -->
<robot name="dual_panda">
  <link name="base_link"/>
  <link name="torso_1_link"/>
  <link name="torso_2_link"/>
  <joint name="torso_yaw" type="revolute"><parent link="base_link"/><child link="torso_1_link"/>
    <origin xyz="0 0 0.4" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-1.5" upper="1.5" velocity="1.0" effort="100"/></joint>
  <joint name="torso_pitch" type="revolute"><parent link="torso_1_link"/><child link="torso_2_link"/>
    <origin xyz="0 0 0.3" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-0.3" upper="0.8" velocity="1.0" effort="100"/></joint>
  <link name="head_link"/>
  <link name="camera_link"/>
  <joint name="head_pan" type="revolute"><parent link="torso_2_link"/><child link="head_link"/>
    <origin xyz="0 0 0.35" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-1.2" upper="1.2" velocity="1.0" effort="10"/></joint>
  <joint name="camera_joint" type="fixed"><parent link="head_link"/><child link="camera_link"/>
    <origin xyz="0.1 0 0.05" rpy="0 0.3 0"/></joint>
  <link name="left_mount"/>
  <joint name="left_mount_joint" type="fixed"><parent link="torso_2_link"/><child link="left_mount"/>
    <origin xyz="0 0.22 0.2" rpy="-1.5707963267948966 0 0"/></joint>
  <link name="left_panda_link0"/>
  <joint name="left_base_joint" type="fixed"><parent link="left_mount"/><child link="left_panda_link0"/>
    <origin xyz="0 0 0" rpy="0 0 0"/></joint>
  <link name="left_panda_link1"/>
  <joint name="left_panda_joint1" type="revolute"><parent link="left_panda_link0"/><child link="left_panda_link1"/>
    <origin xyz="0 0 0.333" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-2.8973" upper="2.8973" velocity="2.175" effort="50"/></joint>
  <link name="left_panda_link2"/>
  <joint name="left_panda_joint2" type="revolute"><parent link="left_panda_link1"/><child link="left_panda_link2"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/><axis xyz="0 0 1"/><limit lower="-1.7628" upper="1.7628" velocity="2.175" effort="50"/></joint>
  <link name="left_panda_link3"/>
  <joint name="left_panda_joint3" type="revolute"><parent link="left_panda_link2"/><child link="left_panda_link3"/>
    <origin xyz="0 -0.316 0" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/><limit lower="-2.8973" upper="2.8973" velocity="2.175" effort="50"/></joint>
  <link name="left_panda_link4"/>
  <joint name="left_panda_joint4" type="revolute"><parent link="left_panda_link3"/><child link="left_panda_link4"/>
    <origin xyz="0.0825 0 0" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/><limit lower="-3.0718" upper="-0.0698" velocity="2.175" effort="50"/></joint>
  <link name="left_panda_link5"/>
  <joint name="left_panda_joint5" type="revolute"><parent link="left_panda_link4"/><child link="left_panda_link5"/>
    <origin xyz="-0.0825 0.384 0" rpy="-1.5707963267948966 0 0"/><axis xyz="0 0 1"/><limit lower="-2.8973" upper="2.8973" velocity="2.61" effort="50"/></joint>
  <link name="left_panda_link6"/>
  <joint name="left_panda_joint6" type="revolute"><parent link="left_panda_link5"/><child link="left_panda_link6"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/><limit lower="-0.0175" upper="3.7525" velocity="2.61" effort="50"/></joint>
  <link name="left_panda_link7"/>
  <joint name="left_panda_joint7" type="revolute"><parent link="left_panda_link6"/><child link="left_panda_link7"/>
    <origin xyz="0.088 0 0" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/><limit lower="-2.8973" upper="2.8973" velocity="2.61" effort="50"/></joint>
  <link name="left_panda_link8"/>
  <joint name="left_panda_link8_joint" type="fixed"><parent link="left_panda_link7"/><child link="left_panda_link8"/>
    <origin xyz="0 0 0.107" rpy="0 0 0"/></joint>
  <link name="left_panda_hand"/>
  <joint name="left_panda_hand_joint" type="fixed"><parent link="left_panda_link8"/><child link="left_panda_hand"/>
    <origin xyz="0 0 0" rpy="0 0 -0.7853981633974483"/></joint>
  <link name="left_panda_hand_tcp"/>
  <joint name="left_panda_hand_tcp_joint" type="fixed"><parent link="left_panda_hand"/><child link="left_panda_hand_tcp"/>
    <origin xyz="0 0 0.1034" rpy="0 0 0"/></joint>
  <link name="left_panda_finger"/>
  <joint name="left_panda_finger_joint" type="prismatic"><parent link="left_panda_hand"/><child link="left_panda_finger"/>
    <origin xyz="0 0 0.0584" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="0" upper="0.04" velocity="0.2" effort="20"/></joint>
  <link name="right_mount"/>
  <joint name="right_mount_joint" type="fixed"><parent link="torso_2_link"/><child link="right_mount"/>
    <origin xyz="0 -0.22 0.2" rpy="1.5707963267948966 0 0"/></joint>
  <link name="right_panda_link0"/>
  <joint name="right_base_joint" type="fixed"><parent link="right_mount"/><child link="right_panda_link0"/>
    <origin xyz="0 0 0" rpy="0 0 0"/></joint>
  <link name="right_panda_link1"/>
  <joint name="right_panda_joint1" type="revolute"><parent link="right_panda_link0"/><child link="right_panda_link1"/>
    <origin xyz="0 0 0.333" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-2.8973" upper="2.8973" velocity="2.175" effort="50"/></joint>
  <link name="right_panda_link2"/>
  <joint name="right_panda_joint2" type="revolute"><parent link="right_panda_link1"/><child link="right_panda_link2"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/><axis xyz="0 0 1"/><limit lower="-1.7628" upper="1.7628" velocity="2.175" effort="50"/></joint>
  <link name="right_panda_link3"/>
  <joint name="right_panda_joint3" type="revolute"><parent link="right_panda_link2"/><child link="right_panda_link3"/>
    <origin xyz="0 -0.316 0" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/><limit lower="-2.8973" upper="2.8973" velocity="2.175" effort="50"/></joint>
  <link name="right_panda_link4"/>
  <joint name="right_panda_joint4" type="revolute"><parent link="right_panda_link3"/><child link="right_panda_link4"/>
    <origin xyz="0.0825 0 0" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/><limit lower="-3.0718" upper="-0.0698" velocity="2.175" effort="50"/></joint>
  <link name="right_panda_link5"/>
  <joint name="right_panda_joint5" type="revolute"><parent link="right_panda_link4"/><child link="right_panda_link5"/>
    <origin xyz="-0.0825 0.384 0" rpy="-1.5707963267948966 0 0"/><axis xyz="0 0 1"/><limit lower="-2.8973" upper="2.8973" velocity="2.61" effort="50"/></joint>
  <link name="right_panda_link6"/>
  <joint name="right_panda_joint6" type="revolute"><parent link="right_panda_link5"/><child link="right_panda_link6"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/><limit lower="-0.0175" upper="3.7525" velocity="2.61" effort="50"/></joint>
  <link name="right_panda_link7"/>
  <joint name="right_panda_joint7" type="revolute"><parent link="right_panda_link6"/><child link="right_panda_link7"/>
    <origin xyz="0.088 0 0" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/><limit lower="-2.8973" upper="2.8973" velocity="2.61" effort="50"/></joint>
  <link name="right_panda_link8"/>
  <joint name="right_panda_link8_joint" type="fixed"><parent link="right_panda_link7"/><child link="right_panda_link8"/>
    <origin xyz="0 0 0.107" rpy="0 0 0"/></joint>
  <link name="right_panda_hand"/>
  <joint name="right_panda_hand_joint" type="fixed"><parent link="right_panda_link8"/><child link="right_panda_hand"/>
    <origin xyz="0 0 0" rpy="0 0 -0.7853981633974483"/></joint>
  <link name="right_panda_hand_tcp"/>
  <joint name="right_panda_hand_tcp_joint" type="fixed"><parent link="right_panda_hand"/><child link="right_panda_hand_tcp"/>
    <origin xyz="0 0 0.1034" rpy="0 0 0"/></joint>
  <link name="right_panda_finger"/>
  <joint name="right_panda_finger_joint" type="prismatic"><parent link="right_panda_hand"/><child link="right_panda_finger"/>
    <origin xyz="0 0 0.0584" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="0" upper="0.04" velocity="0.2" effort="20"/></joint>
</robot>
