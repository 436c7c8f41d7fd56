<?xml version="1.0"?>
<package format="3">
  <name>avt_test_7r</name>
  <version>0.1.0</version>
  <description>avteleop test robot: a 7R arm (its own numbers, Panda-like layout), box meshes</description>
  <maintainer email="dev@avteleop.invalid">avteleop</maintainer>
  <license>Apache-2.0</license>
</package>
