<?xml version="1.0"?>
<!--
  A pendulum with Coulomb friction at its hinge: a fixed base and one link about +y, a 1 kg
  point-like bob 0.3 m below the hinge (a 0.02 m sphere's inertia, 1.6e-4 kg·m², about its
  centre), <dynamics friction="0.5"> N·m and no damping. Released from 0.6 rad it swings with
  a falling amplitude (each half swing loses 2 F |Δθ| of energy) and sticks where the gravity
  torque m g l sin θ no longer exceeds F: |θ| < asin(0.5 / 2.943) = 0.171 rad. rapier holds the
  stuck joint still (a velocity constraint bounded by F); the twin's regularised law creeps
  (docs/robots.md).
-->
<robot name="friction_pendulum">
  <material name="grey"><color rgba="0.35 0.35 0.35 1"/></material>
  <material name="orange"><color rgba="0.95 0.55 0.1 1"/></material>
  <link name="base">
    <visual><geometry><box size="0.05 0.05 0.05"/></geometry><material name="grey"/></visual>
  </link>
  <link name="bob">
    <inertial>
      <origin xyz="0 0 -0.3"/>
      <mass value="1.0"/>
      <inertia ixx="1.6e-4" ixy="0" ixz="0" iyy="1.6e-4" iyz="0" izz="1.6e-4"/>
    </inertial>
    <visual><origin xyz="0 0 -0.15"/><geometry><cylinder radius="0.005" length="0.3"/></geometry><material name="grey"/></visual>
    <visual><origin xyz="0 0 -0.3"/><geometry><sphere radius="0.02"/></geometry><material name="orange"/></visual>
  </link>
  <joint name="hinge" type="continuous">
    <parent link="base"/><child link="bob"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0" friction="0.5"/>
  </joint>
</robot>
