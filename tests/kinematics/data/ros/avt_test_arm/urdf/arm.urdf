<?xml version="1.0"?>
<!-- avteleop's test robot as a ROS user has one: meshes through package://, COLLADA Z_UP and Y_UP,
     an STL whose facet normals are all zero, a continuous joint. Three revolute joints and a
     continuous wrist: tests/kinematics/data/ros/README.md -->
<robot name="avt_test_arm">
  <link name="base_link">
    <visual>
      <geometry><mesh filename="package://avt_test_arm/meshes/base_zero_normals.stl"/></geometry>
      <material name="grey"><color rgba="0.6 0.6 0.6 1"/></material>
    </visual>
  </link>
  <link name="shoulder"/>
  <link name="upper">
    <visual>
      <geometry><mesh filename="package://avt_test_arm/meshes/upper_z_up.dae"/></geometry>
      <material name="orange"><color rgba="0.95 0.45 0.05 1"/></material>
    </visual>
  </link>
  <link name="forearm">
    <visual>
      <geometry><mesh filename="package://avt_test_arm/meshes/forearm.dae"/></geometry>
      <material name="blue"><color rgba="0.1 0.3 0.9 1"/></material>
    </visual>
  </link>
  <link name="tool0"/>
  <joint name="j1" type="revolute">
    <parent link="base_link"/><child link="shoulder"/>
    <origin xyz="0 0 0.10" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.0" upper="3.0" effort="50" velocity="2.0"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="shoulder"/><child link="upper"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.0" upper="2.0" effort="50" velocity="2.0"/>
  </joint>
  <joint name="j3" type="revolute">
    <parent link="upper"/><child link="forearm"/>
    <origin xyz="0 0 0.30" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="2.5" effort="30" velocity="2.0"/>
  </joint>
  <joint name="j4" type="continuous">
    <parent link="forearm"/><child link="tool0"/>
    <origin xyz="0 0 0.25" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit effort="10" velocity="3.0"/>
  </joint>
</robot>
