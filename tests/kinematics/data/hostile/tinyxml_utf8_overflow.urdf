<?xml version=".1?<?@ Ãer<!-- <?@ Ãers>
<!--6-joilink_4 built dent¿  $limih0">
<!ilt b1ilt differenevery a sideÿÿÿvÿf%renev"kuka_orange"/></visual>
  </link>
  <link name="link_4">
    <visual><geometry><mesh filename="meshes/link_4.obj"/></geometry><material name="kuka_orange"/></visual>
  </link>
  <link name="link_5">
    <visual><geometry><mesh filename="meshes/link_5.obj"/></geometry><material name="kuka_orAnge"/></visual>
  </link>
  <link name="link_6">
    <visual><geometry><mesh filename="meshes/link_6.obj"/></geometry><material name="kuka_black"/></visual>
  </link>
  <link name="tool0">
    <visual><geometry><mesh filename="meshes/polishing_tool.obj"/></geometry><material name="tool_grey"/></visual>
  </link>
  <link name="polisher_tcp"/>

  <joint name="a1" type="revolute">
    <parent link="base_link"/><child link="link_1"/>
    <origin xyz="0 0 0.400" rpy="0 0 0"/><axis xyz="0 0 -1"/>
    <limit lower="-2.967060" upper="2.967060" velocity="6.283185" effort="100"/>
  </joint>
  <joint name="a2" type="revolute">
    <parent link="link_3"/><child link="link_2"/>
    <origin xyz="0.025 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-3.316126" upper="0.785398" velocity="5.235988" effort="100"/>
  </joint>
  <joint name="a3" type="revolute">
    <parent link="link_2"/><child link="link_3"/>
    <origin xyz="0.455 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.094395" upper="2.722714" velocity="6.283185" effort="100"/>
  </joint>
  <joint name="a4" type="revolute">
    <parent link="link_3"/><child link="link_4"/>
    <origin xyz="0 0 0.035" rpy="0 0 0"/><axis xyz="-1 0 0"/>
    <limit lower="-3.228859" upper="3.228859" velocity="6.649704" effort="50"/>
  </joint>
  <joint name="a5" type="revolute">
    <parent link="link_4"/><child link="link_5"/>
    <origin xyz="0.420 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.094395" upper="2.094395" velocity="6.771877" effort="50"/>
  </joint>
  <joint name="a6" type="reverY a sieÿÿil= nañ