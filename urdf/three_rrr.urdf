<?xml version="1.0"?>
<!--
  The 3-RRR planar parallel robot of Salas et al. 2019 (Int. J. Advanced Robotic Systems, its
  Table 2 and Figure 5) in the horizontal plane (joint axes +z).
  URDF holds trees only: each leg is a chain world → proximal_i (base joint q_i, actuated, at A_i)
  → distal_i (elbow joint, relative angle β_i − q_i); the platform hangs from leg 1's distal end by
  the joint `platform_1` (relative angle φ − β_1). Legs 2 and 3 close on the platform through the
  <loop_closure> elements below, an extension that standard URDF parsers ignore (urdf-rs keeps only
  link, joint and material): each names a revolute joint between a point of `parent` and a point of
  `child` (xyz in each link's frame) with its axis in the parent frame.

  Geometry: A1 = (0, 0), A2 = (0.62, 0), A3 = (0.31, 0.5369); l1 = l2 = 0.265 m; platform
  circumradius ρ = L/√3 = 0.288675 m (side L = 0.5); vertex i at P − ρ e(φ + αᵢ), α = (π/6, 5π/6,
  3π/2). The platform frame sits at vertex 1 with its x axis at the platform angle φ, so its centre
  is at ρ e(α₁) and vertex i at ρ (e(α₁) − e(αᵢ)) in that frame.
  Dynamics (Table 2): m1 = 2.1992, m2 = 2.0485, mp = 5.8579 kg; I1 = 0.0264, I2 = 0.0228,
  Ip = 0.2504 kg·m² about the centres of mass; lc1 = 0.1365, lc2 = 0.1463 m. Motors: 4 N·m.
-->
<robot name="three_rrr">
  <link name="world"/>

  <link name="proximal_1">
    <inertial>
      <origin xyz="0.1365 0 0" rpy="0 0 0"/>
      <mass value="2.1992"/>
      <inertia ixx="1e-4" ixy="0" ixz="0" iyy="0.0264" iyz="0" izz="0.0264"/>
    </inertial>
    <visual>
      <origin xyz="0.1325 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://loopsim/assets/meshes/rrr_link.stl"/></geometry>
    </visual>
  </link>

  <link name="distal_1">
    <inertial>
      <origin xyz="0.1463 0 0" rpy="0 0 0"/>
      <mass value="2.0485"/>
      <inertia ixx="1e-4" ixy="0" ixz="0" iyy="0.0228" iyz="0" izz="0.0228"/>
    </inertial>
    <visual>
      <origin xyz="0.1325 0 0.03" rpy="0 0 0"/>
      <geometry><mesh filename="package://loopsim/assets/meshes/rrr_link.stl"/></geometry>
    </visual>
  </link>

  <joint name="base_1" type="continuous">
    <parent link="world"/>
    <child link="proximal_1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="4" velocity="50"/>
  </joint>

  <joint name="elbow_1" type="continuous">
    <parent link="proximal_1"/>
    <child link="distal_1"/>
    <origin xyz="0.265 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="0" velocity="50"/>
  </joint>

  <link name="proximal_2">
    <inertial>
      <origin xyz="0.1365 0 0" rpy="0 0 0"/>
      <mass value="2.1992"/>
      <inertia ixx="1e-4" ixy="0" ixz="0" iyy="0.0264" iyz="0" izz="0.0264"/>
    </inertial>
    <visual>
      <origin xyz="0.1325 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://loopsim/assets/meshes/rrr_link.stl"/></geometry>
    </visual>
  </link>

  <link name="distal_2">
    <inertial>
      <origin xyz="0.1463 0 0" rpy="0 0 0"/>
      <mass value="2.0485"/>
      <inertia ixx="1e-4" ixy="0" ixz="0" iyy="0.0228" iyz="0" izz="0.0228"/>
    </inertial>
    <visual>
      <origin xyz="0.1325 0 0.03" rpy="0 0 0"/>
      <geometry><mesh filename="package://loopsim/assets/meshes/rrr_link.stl"/></geometry>
    </visual>
  </link>

  <joint name="base_2" type="continuous">
    <parent link="world"/>
    <child link="proximal_2"/>
    <origin xyz="0.62 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="4" velocity="50"/>
  </joint>

  <joint name="elbow_2" type="continuous">
    <parent link="proximal_2"/>
    <child link="distal_2"/>
    <origin xyz="0.265 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="0" velocity="50"/>
  </joint>

  <link name="proximal_3">
    <inertial>
      <origin xyz="0.1365 0 0" rpy="0 0 0"/>
      <mass value="2.1992"/>
      <inertia ixx="1e-4" ixy="0" ixz="0" iyy="0.0264" iyz="0" izz="0.0264"/>
    </inertial>
    <visual>
      <origin xyz="0.1325 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://loopsim/assets/meshes/rrr_link.stl"/></geometry>
    </visual>
  </link>

  <link name="distal_3">
    <inertial>
      <origin xyz="0.1463 0 0" rpy="0 0 0"/>
      <mass value="2.0485"/>
      <inertia ixx="1e-4" ixy="0" ixz="0" iyy="0.0228" iyz="0" izz="0.0228"/>
    </inertial>
    <visual>
      <origin xyz="0.1325 0 0.03" rpy="0 0 0"/>
      <geometry><mesh filename="package://loopsim/assets/meshes/rrr_link.stl"/></geometry>
    </visual>
  </link>

  <joint name="base_3" type="continuous">
    <parent link="world"/>
    <child link="proximal_3"/>
    <origin xyz="0.31 0.5369 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="4" velocity="50"/>
  </joint>

  <joint name="elbow_3" type="continuous">
    <parent link="proximal_3"/>
    <child link="distal_3"/>
    <origin xyz="0.265 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="0" velocity="50"/>
  </joint>

  <link name="platform">
    <inertial>
      <origin xyz="0.25 0.144338 0.06" rpy="0 0 0"/>
      <mass value="5.8579"/>
      <inertia ixx="0.13" ixy="0" ixz="0" iyy="0.13" iyz="0" izz="0.2504"/>
    </inertial>
    <visual>
      <origin xyz="0.25 0.144338 0.06" rpy="0 0 0"/>
      <geometry><cylinder radius="0.288675" length="0.01"/></geometry>
    </visual>
  </link>

  <joint name="platform_1" type="continuous">
    <parent link="distal_1"/>
    <child link="platform"/>
    <origin xyz="0.265 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="0" velocity="50"/>
  </joint>

  <loop_closure name="platform_2" type="revolute">
    <parent link="distal_2" xyz="0.265 0 0"/>
    <child link="platform" xyz="0.5 0 0"/>
    <axis xyz="0 0 1"/>
  </loop_closure>

  <loop_closure name="platform_3" type="revolute">
    <parent link="distal_3" xyz="0.265 0 0"/>
    <child link="platform" xyz="0.25 0.433013 0"/>
    <axis xyz="0 0 1"/>
  </loop_closure>
</robot>
