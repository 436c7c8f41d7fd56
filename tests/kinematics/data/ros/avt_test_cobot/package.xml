<?xml version="1.0"?>
<package format="3">
  <name>avt_test_cobot</name>
  <version>0.1.0</version>
  <description>avteleop test robot: a 6R cobot (its own numbers, UR-like proportions), box meshes</description>
  <maintainer email="dev@avteleop.invalid">avteleop</maintainer>
  <license>Apache-2.0</license>
</package>
