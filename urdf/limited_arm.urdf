<?xml version="1.0"?>
<!--
  A two-link arm hanging from a fixed base, both joints about +y with position limits that a
  passive release reaches: the shoulder swings between −0.4 and 1.2 rad, the elbow between −0.6
  and 0.6 rad. Link 1: 1 kg, centre of mass 0.2 m below the shoulder, 5e-3 kg·m² about it;
  link 2 hinged 0.4 m below the shoulder: 0.5 kg, centre of mass 0.15 m below the elbow,
  2e-3 kg·m². Damping 0.01 N·m·s/rad on each joint. No <collision>: only the limits stop it.
  Both plants hold a limit as an inelastic stop (rapier's limit constraint; the twin's impulse,
  src/models/rigid/mod.rs).
-->
<robot name="limited_arm">
  <material name="grey"><color rgba="0.35 0.35 0.35 1"/></material>
  <material name="blue"><color rgba="0.2 0.4 0.8 1"/></material>
  <material name="orange"><color rgba="0.95 0.55 0.1 1"/></material>
  <link name="base">
    <visual><geometry><box size="0.06 0.06 0.06"/></geometry><material name="grey"/></visual>
  </link>
  <link name="upper">
    <inertial>
      <origin xyz="0 0 -0.2"/>
      <mass value="1.0"/>
      <inertia ixx="5e-3" ixy="0" ixz="0" iyy="5e-3" iyz="0" izz="1e-4"/>
    </inertial>
    <visual><origin xyz="0 0 -0.2"/><geometry><cylinder radius="0.015" length="0.4"/></geometry><material name="blue"/></visual>
  </link>
  <link name="lower">
    <inertial>
      <origin xyz="0 0 -0.15"/>
      <mass value="0.5"/>
      <inertia ixx="2e-3" ixy="0" ixz="0" iyy="2e-3" iyz="0" izz="5e-5"/>
    </inertial>
    <visual><origin xyz="0 0 -0.15"/><geometry><cylinder radius="0.012" length="0.3"/></geometry><material name="orange"/></visual>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="upper"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.4" upper="1.2" effort="0" velocity="10"/>
    <dynamics damping="0.01"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="upper"/><child link="lower"/>
    <origin xyz="0 0.03 -0.4"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.6" upper="0.6" effort="0" velocity="10"/>
    <dynamics damping="0.01"/>
  </joint>
</robot>
