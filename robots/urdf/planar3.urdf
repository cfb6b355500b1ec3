<?xml version="1.0"?>
<!-- Planar arm with 3 unit links rotating about z, as in the paper (section 3). -->
<robot name="planar3">
  <material name="base"><color rgba="0.3 0.3 0.3 1"/></material>
  <material name="link1"><color rgba="0.8 0.3 0.2 1"/></material>
  <material name="link2"><color rgba="0.2 0.5 0.8 1"/></material>
  <material name="link3"><color rgba="0.3 0.7 0.3 1"/></material>
  <link name="base">
    <visual><origin xyz="0 0 -0.05"/><geometry><cylinder radius="0.12" length="0.1"/></geometry><material name="base"/></visual>
  </link>
  <link name="link1">
    <visual><origin xyz="0.5 0 0"/><geometry><box size="1.0 0.08 0.08"/></geometry><material name="link1"/></visual>
    <collision><origin xyz="0.5 0 0"/><geometry><box size="1.0 0.08 0.08"/></geometry></collision>
    <inertial><origin xyz="0.5 0 0"/><mass value="1"/><inertia ixx="0.001" iyy="0.083" izz="0.083" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="joint1" type="revolute">
    <parent link="base"/><child link="link1"/>
    <origin xyz="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.14159" upper="3.14159" effort="10" velocity="2"/>
  </joint>
  <link name="link2">
    <visual><origin xyz="0.5 0 0"/><geometry><box size="1.0 0.08 0.08"/></geometry><material name="link2"/></visual>
    <collision><origin xyz="0.5 0 0"/><geometry><box size="1.0 0.08 0.08"/></geometry></collision>
    <inertial><origin xyz="0.5 0 0"/><mass value="1"/><inertia ixx="0.001" iyy="0.083" izz="0.083" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="link1"/><child link="link2"/>
    <origin xyz="1.0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.14159" upper="3.14159" effort="10" velocity="2"/>
  </joint>
  <link name="link3">
    <visual><origin xyz="0.5 0 0"/><geometry><box size="1.0 0.08 0.08"/></geometry><material name="link3"/></visual>
    <collision><origin xyz="0.5 0 0"/><geometry><box size="1.0 0.08 0.08"/></geometry></collision>
    <inertial><origin xyz="0.5 0 0"/><mass value="1"/><inertia ixx="0.001" iyy="0.083" izz="0.083" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="joint3" type="revolute">
    <parent link="link2"/><child link="link3"/>
    <origin xyz="1.0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.14159" upper="3.14159" effort="10" velocity="2"/>
  </joint>
  <link name="hand">
    <visual><geometry><sphere radius="0.06"/></geometry><material name="base"/></visual>
  </link>
  <joint name="hand_joint" type="fixed">
    <parent link="link3"/><child link="hand"/><origin xyz="1.0 0 0"/>
  </joint>
</robot>
