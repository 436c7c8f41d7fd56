<?xml version="1.0"?>
<!-- Two prismatic axes and a revolute wrist, with non-unit and tilted axes: exercises the
     prismatic columns of the Jacobians. -->
<robot name="gantry">
  <link name="base"/><link name="carriage"/><link name="slide"/><link name="wrist"/><link name="tip"/>
  <joint name="x" type="prismatic"><parent link="base"/><child link="carriage"/>
    <origin xyz="0.1 0.2 1.0" rpy="0 0 0.2"/><axis xyz="2 0 0"/>
    <limit lower="-0.5" upper="0.5" velocity="0.5" effort="100"/></joint>
  <joint name="z" type="prismatic"><parent link="carriage"/><child link="slide"/>
    <origin xyz="0 0.1 0" rpy="0.1 0 0"/><axis xyz="0 0.2 -1"/>
    <limit lower="0" upper="0.6" velocity="0.5" effort="100"/></joint>
  <joint name="w" type="revolute"><parent link="slide"/><child link="wrist"/>
    <origin xyz="0 0 -0.1" rpy="0 0.4 0"/><axis xyz="1 1 0"/>
    <limit lower="-3" upper="3" velocity="1.0" effort="10"/></joint>
  <joint name="tcp" type="fixed"><parent link="wrist"/><child link="tip"/>
    <origin xyz="0.05 0 -0.2" rpy="0 0 0"/></joint>
</robot>
