<?xml version="1.0"?>
<!--
  Cart-pendulum of "Fuzzy Control of Inverter Pendulum Robot via Perturbed Time-Delay Affine T-S
  Fuzzy Models" (its eq. (1) and simulation section), the robot both loopsim plants read.

  cart: M = 1.378 kg on a prismatic rail along +x with viscous friction b = 12.98 N·s/m and an
        actuator force bound of 100 N (limit effort). The rail limits (±1000 m) are wide on
        purpose: rapier applies URDF position limits, the model has none.
  pole: m = 0.051 kg with its centre of mass l = 0.325 m above the hinge (axis +y, so positive
        θ tips the pole towards +x). The paper's pole is a point mass on a massless rod (J = 0);
        a physical body needs some inertia, so the bob is a solid sphere of radius 0.02 m:
        J = 2/5 m r² = 0.4 · 0.051 · 0.02² = 8.16e-6 kg·m² about its centre of mass, 0.15 % of
        m l² = 5.387e-3 kg·m². The analytic model reads the same J from here.
  Visual rods and the cart body carry no mass beyond what <inertial> says (colliders have
  zero density in the loader).
-->
<robot name="cart_pendulum">
  <link name="world"/>

  <link name="cart">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.378"/>
      <!-- solid box 0.3 x 0.2 x 0.1 m: I = M/12 (b² + c²) -->
      <inertia ixx="5.742e-3" ixy="0" ixz="0" iyy="1.1483e-2" iyz="0" izz="1.4928e-2"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://loopsim/assets/meshes/cart.stl"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.3 0.2 0.1"/></geometry>
    </collision>
  </link>

  <link name="pole">
    <inertial>
      <origin xyz="0 0 0.325" rpy="0 0 0"/>
      <mass value="0.051"/>
      <inertia ixx="8.16e-6" ixy="0" ixz="0" iyy="8.16e-6" iyz="0" izz="8.16e-6"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.1625" rpy="0 0 0"/>
      <geometry><cylinder radius="0.005" length="0.325"/></geometry>
    </visual>
    <visual>
      <origin xyz="0 0 0.325" rpy="0 0 0"/>
      <geometry><sphere radius="0.02"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.325" rpy="0 0 0"/>
      <geometry><sphere radius="0.02"/></geometry>
    </collision>
  </link>

  <joint name="cart_slider" type="prismatic">
    <parent link="world"/>
    <child link="cart"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1000" upper="1000" effort="100" velocity="100"/>
    <dynamics damping="12.98" friction="0"/>
  </joint>

  <joint name="pole_hinge" type="continuous">
    <parent link="cart"/>
    <child link="pole"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0" friction="0"/>
  </joint>
</robot>
