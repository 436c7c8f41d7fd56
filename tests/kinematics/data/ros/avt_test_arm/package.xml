<?xml version="1.0"?>
<package format="3">
  <name>avt_test_arm</name>
  <version>0.1.0</version>
  <description>avteleop's test robot in a ROS package layout: package:// mesh URIs, COLLADA (Z_UP and Y_UP) and an STL with zero normals</description>
  <maintainer email="dev@avteleop.invalid">avteleop</maintainer>
  <license>Apache-2.0</license>
</package>
