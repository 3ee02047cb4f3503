<?xml version="1.0"?>
<!--
  parallel_gripper: hand-made one-DOF parallel jaw gripper for GDDL examples (metres, kg).
  base_link origin = centre of the wrist flange; +z = approach direction; jaws close along y.
  Gap between the jaw inner faces = 0.10 - 2 * left_finger_joint (0.10 open, 0.01 at the limit).
  Collision = visual, primitives only. See examples/URDF_NOTES.md.
-->
<robot name="parallel_gripper">
  <material name="grey"><color rgba="0.6 0.6 0.65 1"/></material>
  <material name="dark"><color rgba="0.2 0.2 0.2 1"/></material>

  <!-- palm / gripper body; origin = centre of the wrist flange (bottom face) -->
  <link name="base_link">
    <visual>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <geometry><box size="0.04 0.13 0.05"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <geometry><box size="0.04 0.13 0.05"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="9.7000e-04" ixy="0" ixz="0" iyy="2.0500e-04" iyz="0" izz="9.2500e-04"/>
    </inertial>
  </link>
  <!-- value = closing travel of the left finger (0 = fully open); +value moves it toward -y -->
  <joint name="left_finger_joint" type="prismatic">
    <parent link="base_link"/>
    <child link="left_finger_link"/>
    <origin xyz="0 0.0575 0.05" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.045" effort="40" velocity="0.1"/>
  </joint>
  <!-- left jaw (+y side); frame at the jaw's bottom centre -->
  <link name="left_finger_link">
    <visual>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <geometry><box size="0.02 0.015 0.06"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <geometry><box size="0.02 0.015 0.06"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="1.5938e-05" ixy="0" ixz="0" iyy="1.6667e-05" iyz="0" izz="2.6042e-06"/>
    </inertial>
  </link>
  <!-- MIMIC of left_finger_joint: same closing travel, toward +y -->
  <joint name="right_finger_joint" type="prismatic">
    <parent link="base_link"/>
    <child link="right_finger_link"/>
    <origin xyz="0 -0.0575 0.05" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.045" effort="40" velocity="0.1"/>
    <mimic joint="left_finger_joint" multiplier="1" offset="0"/>
  </joint>
  <!-- right jaw (-y side) -->
  <link name="right_finger_link">
    <visual>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <geometry><box size="0.02 0.015 0.06"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <geometry><box size="0.02 0.015 0.06"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="1.5938e-05" ixy="0" ixz="0" iyy="1.6667e-05" iyz="0" izz="2.6042e-06"/>
    </inertial>
  </link>
</robot>
