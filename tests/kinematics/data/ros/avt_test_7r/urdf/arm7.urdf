<?xml version="1.0"?>
<!-- avteleop's 7R test arm, as a ROS user has a robot: package:// meshes (COLLADA Z_UP and Y_UP,
     an STL with zero normals), a redundant joint, an elbow that only bends one way (j4 > 0), a
     polishing tool 0.15 m beyond tool0. Its own numbers, in the layout of a 0.85 m-reach 7R arm
     (tests/kinematics/data/ros/README.md). At zero every link frame is aligned with B. -->
<robot name="avt_test_7r">
  <material name="white"><color rgba="0.85 0.85 0.85 1"/></material>
  <material name="dark"><color rgba="0.20 0.20 0.22 1"/></material>
  <link name="base_link">
    <visual><geometry><mesh filename="package://avt_test_7r/meshes/base.dae"/></geometry><material name="white"/></visual>
  </link>
  <link name="link1">
    <visual><geometry><mesh filename="package://avt_test_7r/meshes/link1.dae"/></geometry><material name="white"/></visual>
  </link>
  <link name="link2">
    <visual><geometry><mesh filename="package://avt_test_7r/meshes/link2.dae"/></geometry><material name="white"/></visual>
  </link>
  <link name="link3">
    <visual><geometry><mesh filename="package://avt_test_7r/meshes/link3.dae"/></geometry><material name="white"/></visual>
  </link>
  <link name="link4">
    <visual><geometry><mesh filename="package://avt_test_7r/meshes/link4.dae"/></geometry><material name="white"/></visual>
  </link>
  <link name="link5">
    <visual><geometry><mesh filename="package://avt_test_7r/meshes/link5.stl"/></geometry><material name="white"/></visual>
  </link>
  <link name="link6">
    <visual><geometry><mesh filename="package://avt_test_7r/meshes/link6.dae"/></geometry><material name="white"/></visual>
  </link>
  <link name="link7">
    <visual><geometry><mesh filename="package://avt_test_7r/meshes/link7.dae"/></geometry><material name="dark"/></visual>
  </link>
  <link name="tool0">
    <visual><geometry><mesh filename="package://avt_test_7r/meshes/polisher.dae"/></geometry><material name="dark"/></visual>
  </link>
  <link name="polisher_tcp"/>
  <joint name="j1" type="revolute">
    <parent link="base_link"/><child link="link1"/>
    <origin xyz="0 0 0.33" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="87" velocity="2.1"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="link1"/><child link="link2"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1.76" upper="1.76" effort="87" velocity="2.1"/>
  </joint>
  <joint name="j3" type="revolute">
    <parent link="link2"/><child link="link3"/>
    <origin xyz="0 0 0.32" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="87" velocity="2.1"/>
  </joint>
  <joint name="j4" type="revolute">
    <parent link="link3"/><child link="link4"/>
    <origin xyz="0.08 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="0.07" upper="3.07" effort="87" velocity="2.1"/>
  </joint>
  <joint name="j5" type="revolute">
    <parent link="link4"/><child link="link5"/>
    <origin xyz="-0.08 0 0.38" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="12" velocity="2.6"/>
  </joint>
  <joint name="j6" type="revolute">
    <parent link="link5"/><child link="link6"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-0.02" upper="3.75" effort="12" velocity="2.6"/>
  </joint>
  <joint name="j7" type="revolute">
    <parent link="link6"/><child link="link7"/>
    <origin xyz="0 0 0.09" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="12" velocity="2.6"/>
  </joint>
  <joint name="link7_tool0" type="fixed">
    <parent link="link7"/><child link="tool0"/>
    <origin xyz="0 0 0.10" rpy="0 0 0"/>
  </joint>
  <joint name="tool0_tcp" type="fixed">
    <parent link="tool0"/><child link="polisher_tcp"/>
    <origin xyz="0 0 0.15" rpy="0 0 0"/>
  </joint>
</robot>
