<?xml version="1.0"?>
<!--
  A parallel gripper on a wrist, the shape of Panda's hand: a fixed base, a wrist joint about +z
  (continuous, actuated, 5 N·m), a palm, and two prismatic fingers along ±y, the second a
  <mimic> of the first (multiplier 1: both open together, as panda_finger_joint2 mimics
  panda_finger_joint1). Only `finger_left` is an input (20 N, as Panda's); `finger_right` is
  driven by the coupling and recorded as a signal. The palm hangs below the wrist; gravity acts
  along −z, across the fingers' axes, so the fingers move only under their input.

  wrist:  base → palm, continuous about +z. Palm: 0.5 kg box 0.08 × 0.2 × 0.04 m, centre
          0.05 m below the joint; I = m (b² + c²) / 12 etc.
  fingers: palm → finger_left along +y, palm → finger_right along −y (axis 0 −1 0, so a positive
          coordinate opens both), each 0.02 kg, 0.02 × 0.01 × 0.05 m, limits 0 … 0.04 m, damping
          1 N·s/m (Panda's fingers have none; some damping keeps the release tidy).
  No <collision>: the fingers would touch the palm at zero opening.
-->
<robot name="mimic_gripper">
  <material name="grey"><color rgba="0.35 0.35 0.35 1"/></material>
  <material name="white"><color rgba="0.9 0.9 0.9 1"/></material>
  <link name="base">
    <visual><geometry><cylinder radius="0.03" length="0.02"/></geometry><material name="grey"/></visual>
  </link>
  <link name="palm">
    <inertial>
      <origin xyz="0 0 -0.05"/>
      <mass value="0.5"/>
      <inertia ixx="1.7333333333333334e-3" ixy="0" ixz="0" iyy="3.333333333333333e-4" iyz="0" izz="1.9333333333333333e-3"/>
    </inertial>
    <visual><origin xyz="0 0 -0.05"/><geometry><box size="0.08 0.2 0.04"/></geometry><material name="white"/></visual>
  </link>
  <link name="left_finger">
    <inertial>
      <origin xyz="0 0 -0.025"/>
      <mass value="0.02"/>
      <inertia ixx="4.3333333333333335e-6" ixy="0" ixz="0" iyy="4.833333333333333e-6" iyz="0" izz="8.333333333333334e-7"/>
    </inertial>
    <visual><origin xyz="0 0 -0.025"/><geometry><box size="0.02 0.01 0.05"/></geometry><material name="grey"/></visual>
  </link>
  <link name="right_finger">
    <inertial>
      <origin xyz="0 0 -0.025"/>
      <mass value="0.02"/>
      <inertia ixx="4.3333333333333335e-6" ixy="0" ixz="0" iyy="4.833333333333333e-6" iyz="0" izz="8.333333333333334e-7"/>
    </inertial>
    <visual><origin xyz="0 0 -0.025"/><geometry><box size="0.02 0.01 0.05"/></geometry><material name="grey"/></visual>
  </link>
  <joint name="wrist" type="continuous">
    <parent link="base"/><child link="palm"/>
    <axis xyz="0 0 1"/>
    <limit effort="5" velocity="10"/>
  </joint>
  <joint name="finger_left" type="prismatic">
    <parent link="palm"/><child link="left_finger"/>
    <origin xyz="0 0.01 -0.07"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.04" effort="20" velocity="0.2"/>
    <dynamics damping="1.0"/>
  </joint>
  <joint name="finger_right" type="prismatic">
    <parent link="palm"/><child link="right_finger"/>
    <origin xyz="0 -0.01 -0.07"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.04" effort="20" velocity="0.2"/>
    <dynamics damping="1.0"/>
    <mimic joint="finger_left" multiplier="1" offset="0"/>
  </joint>
</robot>
