<?xml version="1.0"?>
<!--
  spray_bottle: hand-made model for GDDL examples (metres, kilograms, radians).
  z up, x forward (the nozzle points along +x), origin = centre of the bottle's bottom.
  Collision = visual, primitives only. See examples/URDF_NOTES.md for the coordinates.
-->
<robot name="spray_bottle">
  <material name="bottle"><color rgba="0.85 0.9 1.0 1"/></material>
  <material name="head"><color rgba="0.2 0.4 0.9 1"/></material>
  <material name="nozzle"><color rgba="0.9 0.9 0.9 1"/></material>

  <!-- bottle body (cylinder on the origin) + neck/handle (the part a hand wraps) -->
  <link name="base_link">
    <visual name="body">
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.2"/></geometry>
      <material name="bottle"/>
    </visual>
    <collision name="body">
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.2"/></geometry>
    </collision>
    <visual name="neck">
      <origin xyz="0 0 0.2475" rpy="0 0 0"/>
      <geometry><cylinder radius="0.018" length="0.095"/></geometry>
      <material name="bottle"/>
    </visual>
    <collision name="neck">
      <origin xyz="0 0 0.2475" rpy="0 0 0"/>
      <geometry><cylinder radius="0.018" length="0.095"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.112292" rpy="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="3.1506e-03" ixy="0" ixz="0" iyy="3.1506e-03" iyz="0" izz="5.6498e-04"/>
    </inertial>
  </link>
  <!-- head_link frame = centre of the top of the neck -->
  <joint name="head_joint" type="fixed">
    <parent link="base_link"/>
    <child link="head_link"/>
    <origin xyz="0 0 0.295" rpy="0 0 0"/>
  </joint>
  <!-- spray head: box on top of the neck, overhanging forward (+x) -->
  <link name="head_link">
    <visual>
      <origin xyz="0.02 0 0.02" rpy="0 0 0"/>
      <geometry><box size="0.09 0.04 0.04"/></geometry>
      <material name="head"/>
    </visual>
    <collision>
      <origin xyz="0.02 0 0.02" rpy="0 0 0"/>
      <geometry><box size="0.09 0.04 0.04"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0.02 0 0.02" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="1.3333e-05" ixy="0" ixz="0" iyy="4.0417e-05" iyz="0" izz="4.0417e-05"/>
    </inertial>
  </link>
  <!-- nozzle_link frame = centre of the head's front face; the nozzle points along +x -->
  <joint name="nozzle_joint" type="fixed">
    <parent link="head_link"/>
    <child link="nozzle_link"/>
    <origin xyz="0.065 0 0.02" rpy="0 0 0"/>
  </joint>
  <!-- nozzle: cylinder along +x (rpy rotates the cylinder's z axis onto x); tip at local x=0.015 -->
  <link name="nozzle_link">
    <visual>
      <origin xyz="0.0075 0 0" rpy="0 1.570796327 0"/>
      <geometry><cylinder radius="0.006" length="0.015"/></geometry>
      <material name="nozzle"/>
    </visual>
    <collision>
      <origin xyz="0.0075 0 0" rpy="0 1.570796327 0"/>
      <geometry><cylinder radius="0.006" length="0.015"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0.0075 0 0" rpy="0 0 0"/>
      <mass value="0.005"/>
      <inertia ixx="9.0000e-08" ixy="0" ixz="0" iyy="1.3875e-07" iyz="0" izz="1.3875e-07"/>
    </inertial>
  </link>
  <!-- trigger pivot just under the head; +rotation about +y swings the trigger's lower end toward -x (toward the neck) = pulling -->
  <joint name="trigger_joint" type="revolute">
    <parent link="head_link"/>
    <child link="trigger_link"/>
    <origin xyz="0.045 0 -0.0025" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.35" effort="5" velocity="1"/>
  </joint>
  <!-- trigger: thin box hanging below the front of the head, in front of the neck -->
  <link name="trigger_link">
    <visual>
      <origin xyz="0 0 -0.03" rpy="0 0 0"/>
      <geometry><box size="0.01 0.025 0.06"/></geometry>
      <material name="nozzle"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.03" rpy="0 0 0"/>
      <geometry><box size="0.01 0.025 0.06"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 -0.03" rpy="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="3.5208e-06" ixy="0" ixz="0" iyy="3.0833e-06" iyz="0" izz="6.0417e-07"/>
    </inertial>
  </link>
</robot>
