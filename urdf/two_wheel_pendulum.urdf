<?xml version="1.0"?>
<!--
  Two-wheel inverted pendulum of Farooqui and Tiwari 2022 (its parameter table and eq. (11)), the
  robot both loopsim plants read.

  The paper's model is planar with one lumped wheel: its wheel mass M = 0.05304 kg and inertia
  J1 = 5.8111e-5 kg·m² are taken as both wheels together, so each wheel carries M/2 and J1/2.
  body: m = 0.39277 kg, centre of mass l = 0.0853 m above the axle (the paper's L), J2 = 3.1754e-4
        kg·m² about its centre of mass (pitch); the other two axes are those of a 0.06 × 0.1 ×
        0.17 m box of that mass (they do not enter the planar motion).
  wheels: radius r = 0.0331 m cylinders 0.015 m wide at y = ±0.06 m, each with a motor between
        the body and the wheel (continuous joint, effort bound 1 N·m each: an assumption, as
        the paper gives its input only in % of the motor command; 100 % = 2 N·m in total).
  Planar base: the body moves in the sagittal plane through two sliders (x forward, z vertical;
        1 g each, since rapier's impulse joints need mass on every moving body, and the analytic
        model counts it with the wheels) and a pitch hinge at the axle; nothing else holds it up. The wheels rest on
        the scene's floor (z = 0, friction from the scenario) and roll through rapier contacts.
        Colliders have zero density in the loader: only <inertial> carries mass.
-->
<robot name="two_wheel_pendulum">
  <link name="world"/>
  <link name="slider_x">
    <inertial>
      <mass value="0.001"/>
      <inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/>
    </inertial>
  </link>
  <link name="slider_z">
    <inertial>
      <mass value="0.001"/>
      <inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/>
    </inertial>
  </link>

  <link name="body">
    <inertial>
      <origin xyz="0 0 0.0853" rpy="0 0 0"/>
      <mass value="0.39277"/>
      <inertia ixx="1.2732e-3" ixy="0" ixz="0" iyy="3.1754e-4" iyz="0" izz="4.4514e-4"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.0853" rpy="0 0 0"/>
      <geometry><box size="0.06 0.1 0.17"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.0853" rpy="0 0 0"/>
      <geometry><box size="0.06 0.1 0.17"/></geometry>
    </collision>
  </link>

  <link name="wheel_left_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.02652"/>
      <inertia ixx="1.4528e-5" ixy="0" ixz="0" iyy="2.90555e-5" iyz="0" izz="1.4528e-5"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><mesh filename="package://loopsim/assets/meshes/wheel.stl"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.0331" length="0.015"/></geometry>
    </collision>
  </link>

  <link name="wheel_right_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.02652"/>
      <inertia ixx="1.4528e-5" ixy="0" ixz="0" iyy="2.90555e-5" iyz="0" izz="1.4528e-5"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><mesh filename="package://loopsim/assets/meshes/wheel.stl"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.0331" length="0.015"/></geometry>
    </collision>
  </link>

  <joint name="base_x" type="prismatic">
    <parent link="world"/>
    <child link="slider_x"/>
    <origin xyz="0 0 0.0331" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1000" upper="1000" effort="0" velocity="100"/>
  </joint>

  <joint name="base_z" type="prismatic">
    <parent link="slider_x"/>
    <child link="slider_z"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="0" velocity="100"/>
  </joint>

  <joint name="body_pitch" type="continuous">
    <parent link="slider_z"/>
    <child link="body"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>

  <joint name="wheel_left" type="continuous">
    <parent link="body"/>
    <child link="wheel_left_link"/>
    <origin xyz="0 0.06 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="1.0" velocity="100"/>
  </joint>

  <joint name="wheel_right" type="continuous">
    <parent link="body"/>
    <child link="wheel_right_link"/>
    <origin xyz="0 -0.06 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="1.0" velocity="100"/>
  </joint>
</robot>
