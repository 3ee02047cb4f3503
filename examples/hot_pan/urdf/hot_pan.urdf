<?xml version="1.0"?>
<!--
  hot_pan: hand-made frying pan for GDDL examples (metres, kg). z up, origin = centre of the
  bottom, handle along +x. Collision = visual, primitives only. See examples/URDF_NOTES.md.
-->
<robot name="hot_pan">
  <material name="metal"><color rgba="0.3 0.3 0.3 1"/></material>
  <material name="handle"><color rgba="0.15 0.1 0.05 1"/></material>

  <!-- pan body: flat cylinder standing on the origin -->
  <link name="base_link">
    <visual>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <geometry><cylinder radius="0.12" length="0.05"/></geometry>
      <material name="metal"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <geometry><cylinder radius="0.12" length="0.05"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="3.0467e-03" ixy="0" ixz="0" iyy="3.0467e-03" iyz="0" izz="5.7600e-03"/>
    </inertial>
  </link>
  <!-- handle_link frame = point of the rim at +x, mid height -->
  <joint name="handle_joint" type="fixed">
    <parent link="base_link"/>
    <child link="handle_link"/>
    <origin xyz="0.12 0 0.025" rpy="0 0 0"/>
  </joint>
  <!-- handle: box extending along +x from the rim -->
  <link name="handle_link">
    <visual>
      <origin xyz="0.09 0 0" rpy="0 0 0"/>
      <geometry><box size="0.18 0.03 0.02"/></geometry>
      <material name="handle"/>
    </visual>
    <collision>
      <origin xyz="0.09 0 0" rpy="0 0 0"/>
      <geometry><box size="0.18 0.03 0.02"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0.09 0 0" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="2.1667e-05" ixy="0" ixz="0" iyy="5.4667e-04" iyz="0" izz="5.5500e-04"/>
    </inertial>
  </link>
</robot>
