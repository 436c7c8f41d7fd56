<?xml version="1.0"?>
<!-- avteleop's 6R test cobot, as a ROS user has a robot: package:// meshes (COLLADA Z_UP and Y_UP,
     an STL with zero normals), a continuous last joint, tool0 with z out of the flange and a
     polishing tool 0.15 m beyond it. Its own numbers, in the proportions of a 0.85 m-reach cobot
     (tests/kinematics/data/ros/README.md). At zero every link frame is aligned with B. -->
<robot name="avt_test_cobot">
  <material name="grey"><color rgba="0.55 0.55 0.58 1"/></material>
  <material name="teal"><color rgba="0.10 0.55 0.60 1"/></material>
  <material name="dark"><color rgba="0.20 0.20 0.22 1"/></material>
  <link name="base_link">
    <visual><geometry><mesh filename="package://avt_test_cobot/meshes/base.stl"/></geometry><material name="grey"/></visual>
  </link>
  <link name="shoulder_link">
    <visual><geometry><mesh filename="package://avt_test_cobot/meshes/shoulder.dae"/></geometry><material name="teal"/></visual>
  </link>
  <link name="upper_arm_link">
    <visual><geometry><mesh filename="package://avt_test_cobot/meshes/upper_arm.dae"/></geometry><material name="grey"/></visual>
  </link>
  <link name="forearm_link">
    <visual><geometry><mesh filename="package://avt_test_cobot/meshes/forearm.dae"/></geometry><material name="grey"/></visual>
  </link>
  <link name="wrist_1_link">
    <visual><geometry><mesh filename="package://avt_test_cobot/meshes/wrist_1.dae"/></geometry><material name="teal"/></visual>
  </link>
  <link name="wrist_2_link">
    <visual><geometry><mesh filename="package://avt_test_cobot/meshes/wrist_2.dae"/></geometry><material name="teal"/></visual>
  </link>
  <link name="wrist_3_link">
    <visual><geometry><mesh filename="package://avt_test_cobot/meshes/wrist_3.dae"/></geometry><material name="dark"/></visual>
  </link>
  <link name="tool0">
    <visual><geometry><mesh filename="package://avt_test_cobot/meshes/polisher.dae"/></geometry><material name="dark"/></visual>
  </link>
  <link name="polisher_tcp"/>
  <joint name="shoulder_pan" type="revolute">
    <parent link="base_link"/><child link="shoulder_link"/>
    <origin xyz="0 0 0.15" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.1" upper="3.1" effort="150" velocity="2.0"/>
  </joint>
  <joint name="shoulder_lift" type="revolute">
    <parent link="shoulder_link"/><child link="upper_arm_link"/>
    <origin xyz="0 0.12 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-3.1" upper="3.1" effort="150" velocity="2.0"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="upper_arm_link"/><child link="forearm_link"/>
    <origin xyz="0 -0.10 0.40" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.8" upper="2.8" effort="150" velocity="2.5"/>
  </joint>
  <joint name="wrist_1" type="revolute">
    <parent link="forearm_link"/><child link="wrist_1_link"/>
    <origin xyz="0 0 0.36" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-3.1" upper="3.1" effort="28" velocity="3.0"/>
  </joint>
  <joint name="wrist_2" type="revolute">
    <parent link="wrist_1_link"/><child link="wrist_2_link"/>
    <origin xyz="0 0.09 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.1" upper="3.1" effort="28" velocity="3.0"/>
  </joint>
  <joint name="wrist_3" type="continuous">
    <parent link="wrist_2_link"/><child link="wrist_3_link"/>
    <origin xyz="0 0 0.09" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit effort="28" velocity="3.0"/>
  </joint>
  <!-- tool0: z out of the flange, along wrist_3's axis -->
  <joint name="flange_tool0" type="fixed">
    <parent link="wrist_3_link"/><child link="tool0"/>
    <origin xyz="0 0.08 0" rpy="-1.5707963267948966 0 0"/>
  </joint>
  <joint name="tool0_tcp" type="fixed">
    <parent link="tool0"/><child link="polisher_tcp"/>
    <origin xyz="0 0 0.15" rpy="0 0 0"/>
  </joint>
</robot>
