<?xml version="1.0"?>
<!--
  sdh: hand-made model of the Schunk Dextrous Hand SDH-2 (3 fingers, 8 revolute joints,
  one of them a mimic -> 7 DOF) for GDDL examples. Metres, kilograms, radians.
  base_link origin = centre of the wrist flange; +z = approach direction (palm normal);
  thumb at -x, finger 1 at (+x, +y), finger 2 at (+x, -y) on a circle of radius 0.038 m.
  All link frames are parallel to base_link at the zero configuration.
  Sign convention: every proximal/distal joint flexes its digit inward (toward the opposing digits)
  for positive values, extends it outward for negative values.
  Collision = visual, primitives only. See examples/URDF_NOTES.md.
-->
<robot name="sdh">
  <material name="dark"><color rgba="0.2 0.2 0.2 1"/></material>
  <material name="grey"><color rgba="0.6 0.6 0.65 1"/></material>
  <material name="tip"><color rgba="0.3 0.3 0.35 1"/></material>

  <!-- wrist flange (mounting side at z=0) -->
  <link name="base_link">
    <visual>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <geometry><cylinder radius="0.035" length="0.02"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <geometry><cylinder radius="0.035" length="0.02"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="3.3958e-05" ixy="0" ixz="0" iyy="3.3958e-05" iyz="0" izz="6.1250e-05"/>
    </inertial>
  </link>
  <!-- palm frame = bottom of the palm cylinder -->
  <joint name="sdh_palm_joint" type="fixed">
    <parent link="base_link"/>
    <child link="sdh_palm_link"/>
    <origin xyz="0 0 0.02" rpy="0 0 0"/>
  </joint>
  <!-- palm: cylinder; its top face (root z=0.09) is the palm surface, facing +z -->
  <link name="sdh_palm_link">
    <visual>
      <origin xyz="0 0 0.035" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.07"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.035" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.07"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.035" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="7.3167e-04" ixy="0" ixz="0" iyy="7.3167e-04" iyz="0" izz="8.1000e-04"/>
    </inertial>
  </link>
  <!-- thumb base on the palm circle, at -x, opposite the two fingers -->
  <joint name="sdh_thumb_1_joint" type="fixed">
    <parent link="sdh_palm_link"/>
    <child link="sdh_thumb_1_link"/>
    <origin xyz="-0.038 0 0.07" rpy="0 0 0"/>
  </joint>
  <!-- thumb base knuckle (fixed to the palm) -->
  <link name="sdh_thumb_1_link">
    <visual>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <geometry><cylinder radius="0.01" length="0.02"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <geometry><cylinder radius="0.01" length="0.02"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="2.9167e-06" ixy="0" ixz="0" iyy="2.9167e-06" iyz="0" izz="2.5000e-06"/>
    </inertial>
  </link>
  <!-- thumb proximal joint: + flexes toward the opposing digit(s) (inward, toward the palm centre line) -->
  <joint name="sdh_thumb_2_joint" type="revolute">
    <parent link="sdh_thumb_1_link"/>
    <child link="sdh_thumb_2_link"/>
    <origin xyz="0 0 0.02" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5708" upper="1.5708" effort="2.1" velocity="1"/>
  </joint>
  <!-- thumb proximal phalanx (0.0865 m) -->
  <link name="sdh_thumb_2_link">
    <visual>
      <origin xyz="0 0 0.04325" rpy="0 0 0"/>
      <geometry><box size="0.02 0.02 0.0865"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.04325" rpy="0 0 0"/>
      <geometry><box size="0.02 0.02 0.0865"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.04325" rpy="0 0 0"/>
      <mass value="0.18"/>
      <inertia ixx="1.1823e-04" ixy="0" ixz="0" iyy="1.1823e-04" iyz="0" izz="1.2000e-05"/>
    </inertial>
  </link>
  <!-- thumb distal joint: + flexes toward the opposing digit(s) (inward) -->
  <joint name="sdh_thumb_3_joint" type="revolute">
    <parent link="sdh_thumb_2_link"/>
    <child link="sdh_thumb_3_link"/>
    <origin xyz="0 0 0.0865" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5708" upper="1.5708" effort="1.4" velocity="1"/>
  </joint>
  <!-- thumb distal phalanx (0.0685 m); fingertip at local z=0.0685 -->
  <link name="sdh_thumb_3_link">
    <visual>
      <origin xyz="0 0 0.03425" rpy="0 0 0"/>
      <geometry><box size="0.02 0.02 0.0685"/></geometry>
      <material name="tip"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.03425" rpy="0 0 0"/>
      <geometry><box size="0.02 0.02 0.0685"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.03425" rpy="0 0 0"/>
      <mass value="0.12"/>
      <inertia ixx="5.0923e-05" ixy="0" ixz="0" iyy="5.0923e-05" iyz="0" izz="8.0000e-06"/>
    </inertial>
  </link>
  <!-- finger 1 base rotation about the palm normal: 0 = flexes toward the thumb (-x), pi/3 = toward the palm centre, pi/2 = toward finger 2 (-y) -->
  <joint name="sdh_knuckle_joint" type="revolute">
    <parent link="sdh_palm_link"/>
    <child link="sdh_finger_11_link"/>
    <origin xyz="0.0188 0.033 0.07" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="1.5708" effort="2.1" velocity="1"/>
  </joint>
  <!-- finger 1 base knuckle -->
  <link name="sdh_finger_11_link">
    <visual>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <geometry><cylinder radius="0.01" length="0.02"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <geometry><cylinder radius="0.01" length="0.02"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="2.9167e-06" ixy="0" ixz="0" iyy="2.9167e-06" iyz="0" izz="2.5000e-06"/>
    </inertial>
  </link>
  <!-- finger 1 proximal joint: + flexes toward the opposing digit(s) (inward, toward the palm centre line) -->
  <joint name="sdh_finger_12_joint" type="revolute">
    <parent link="sdh_finger_11_link"/>
    <child link="sdh_finger_12_link"/>
    <origin xyz="0 0 0.02" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.5708" upper="1.5708" effort="2.1" velocity="1"/>
  </joint>
  <!-- finger 1 proximal phalanx (0.0865 m) -->
  <link name="sdh_finger_12_link">
    <visual>
      <origin xyz="0 0 0.04325" rpy="0 0 0"/>
      <geometry><box size="0.02 0.02 0.0865"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.04325" rpy="0 0 0"/>
      <geometry><box size="0.02 0.02 0.0865"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.04325" rpy="0 0 0"/>
      <mass value="0.18"/>
      <inertia ixx="1.1823e-04" ixy="0" ixz="0" iyy="1.1823e-04" iyz="0" izz="1.2000e-05"/>
    </inertial>
  </link>
  <!-- finger 1 distal joint: + flexes toward the opposing digit(s) (inward) -->
  <joint name="sdh_finger_13_joint" type="revolute">
    <parent link="sdh_finger_12_link"/>
    <child link="sdh_finger_13_link"/>
    <origin xyz="0 0 0.0865" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.5708" upper="1.5708" effort="1.4" velocity="1"/>
  </joint>
  <!-- finger 1 distal phalanx (0.0685 m); fingertip at local z=0.0685 -->
  <link name="sdh_finger_13_link">
    <visual>
      <origin xyz="0 0 0.03425" rpy="0 0 0"/>
      <geometry><box size="0.02 0.02 0.0685"/></geometry>
      <material name="tip"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.03425" rpy="0 0 0"/>
      <geometry><box size="0.02 0.02 0.0685"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.03425" rpy="0 0 0"/>
      <mass value="0.12"/>
      <inertia ixx="5.0923e-05" ixy="0" ixz="0" iyy="5.0923e-05" iyz="0" izz="8.0000e-06"/>
    </inertial>
  </link>
  <!-- finger 2 base rotation, MIMIC of sdh_knuckle_joint (multiplier 1) about -z: mirror image of finger 1, so the two fingers rotate in opposite senses, as on the real SDH -->
  <joint name="sdh_finger_21_joint" type="revolute">
    <parent link="sdh_palm_link"/>
    <child link="sdh_finger_21_link"/>
    <origin xyz="0.0188 -0.033 0.07" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0" upper="1.5708" effort="2.1" velocity="1"/>
    <mimic joint="sdh_knuckle_joint" multiplier="1" offset="0"/>
  </joint>
  <!-- finger 2 base knuckle -->
  <link name="sdh_finger_21_link">
    <visual>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <geometry><cylinder radius="0.01" length="0.02"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <geometry><cylinder radius="0.01" length="0.02"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="2.9167e-06" ixy="0" ixz="0" iyy="2.9167e-06" iyz="0" izz="2.5000e-06"/>
    </inertial>
  </link>
  <!-- finger 2 proximal joint: + flexes toward the opposing digit(s) (inward, toward the palm centre line) -->
  <joint name="sdh_finger_22_joint" type="revolute">
    <parent link="sdh_finger_21_link"/>
    <child link="sdh_finger_22_link"/>
    <origin xyz="0 0 0.02" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.5708" upper="1.5708" effort="2.1" velocity="1"/>
  </joint>
  <!-- finger 2 proximal phalanx (0.0865 m) -->
  <link name="sdh_finger_22_link">
    <visual>
      <origin xyz="0 0 0.04325" rpy="0 0 0"/>
      <geometry><box size="0.02 0.02 0.0865"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.04325" rpy="0 0 0"/>
      <geometry><box size="0.02 0.02 0.0865"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.04325" rpy="0 0 0"/>
      <mass value="0.18"/>
      <inertia ixx="1.1823e-04" ixy="0" ixz="0" iyy="1.1823e-04" iyz="0" izz="1.2000e-05"/>
    </inertial>
  </link>
  <!-- finger 2 distal joint: + flexes toward the opposing digit(s) (inward) -->
  <joint name="sdh_finger_23_joint" type="revolute">
    <parent link="sdh_finger_22_link"/>
    <child link="sdh_finger_23_link"/>
    <origin xyz="0 0 0.0865" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.5708" upper="1.5708" effort="1.4" velocity="1"/>
  </joint>
  <!-- finger 2 distal phalanx (0.0685 m); fingertip at local z=0.0685 -->
  <link name="sdh_finger_23_link">
    <visual>
      <origin xyz="0 0 0.03425" rpy="0 0 0"/>
      <geometry><box size="0.02 0.02 0.0685"/></geometry>
      <material name="tip"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.03425" rpy="0 0 0"/>
      <geometry><box size="0.02 0.02 0.0685"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.03425" rpy="0 0 0"/>
      <mass value="0.12"/>
      <inertia ixx="5.0923e-05" ixy="0" ixz="0" iyy="5.0923e-05" iyz="0" izz="8.0000e-06"/>
    </inertial>
  </link>
</robot>
