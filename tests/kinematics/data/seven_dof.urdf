<?xml version="1.0"?>
<!-- A 7-joint arm built differently from the KR6: every joint turns about its own z, the frames are
     rotated by rpy in the joint origins, one joint is continuous, a fixed joint sits in the middle
     of the chain, a side branch (a camera) hangs off link_2, and the tip is rotated about z.
     At q = 0 the tip is at (0.09, 0, 0.88) pointing down. -->
<robot name="seven_dof">
  <link name="world"/>
  <link name="base"/>
  <link name="link_1"/><link name="link_2"/><link name="link_3"/><link name="link_3b"/>
  <link name="link_4"/><link name="link_5"/><link name="link_6"/><link name="link_7"/>
  <link name="tool"/><link name="camera"/>
  <joint name="mount" type="fixed"><parent link="world"/><child link="base"/>
    <origin xyz="0 0 0" rpy="0 0 0"/></joint>
  <joint name="j1" type="revolute"><parent link="base"/><child link="link_1"/>
    <origin xyz="0 0 0.30" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" velocity="2.0" effort="80"/></joint>
  <joint name="j2" type="revolute"><parent link="link_1"/><child link="link_2"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1.8" upper="1.8" velocity="2.0" effort="80"/></joint>
  <joint name="camera_mount" type="fixed"><parent link="link_2"/><child link="camera"/>
    <origin xyz="0.05 0 0.1" rpy="0 0.3 0"/></joint>
  <joint name="j3" type="continuous"><parent link="link_2"/><child link="link_3"/>
    <origin xyz="0 -0.30 0" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit velocity="2.5" effort="80"/></joint>
  <joint name="spacer" type="fixed"><parent link="link_3"/><child link="link_3b"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/></joint>
  <joint name="j4" type="revolute"><parent link="link_3b"/><child link="link_4"/>
    <origin xyz="0.08 0 0" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.0" upper="3.0" velocity="2.5" effort="80"/></joint>
  <joint name="j5" type="revolute"><parent link="link_4"/><child link="link_5"/>
    <origin xyz="-0.08 0.35 0" rpy="-1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" velocity="3.0" effort="12"/></joint>
  <joint name="j6" type="revolute"><parent link="link_5"/><child link="link_6"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-0.1" upper="3.7" velocity="3.0" effort="12"/></joint>
  <joint name="j7" type="revolute"><parent link="link_6"/><child link="link_7"/>
    <origin xyz="0.09 0 0" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" velocity="3.0" effort="12"/></joint>
  <joint name="flange" type="fixed"><parent link="link_7"/><child link="tool"/>
    <origin xyz="0 0 0.12" rpy="0 0 -0.7853981633974483"/></joint>
</robot>
