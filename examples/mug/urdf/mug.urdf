<?xml version="1.0"?>
<!--
  mug: hand-made mug for GDDL examples (metres, kg). z up, origin = centre of the bottom,
  handle on the +x side. Collision = visual, primitives only. See examples/URDF_NOTES.md.
-->
<robot name="mug">
  <material name="mug"><color rgba="0.95 0.95 0.9 1"/></material>

  <!-- mug body (cylinder on the origin) + handle on +x made of 3 boxes -->
  <link name="base_link">
    <visual name="body">
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.1"/></geometry>
      <material name="mug"/>
    </visual>
    <collision name="body">
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.1"/></geometry>
    </collision>
    <visual name="handle_upper">
      <origin xyz="0.054 0 0.08" rpy="0 0 0"/>
      <geometry><box size="0.036 0.012 0.01"/></geometry>
      <material name="mug"/>
    </visual>
    <collision name="handle_upper">
      <origin xyz="0.054 0 0.08" rpy="0 0 0"/>
      <geometry><box size="0.036 0.012 0.01"/></geometry>
    </collision>
    <visual name="handle_lower">
      <origin xyz="0.054 0 0.02" rpy="0 0 0"/>
      <geometry><box size="0.036 0.012 0.01"/></geometry>
      <material name="mug"/>
    </visual>
    <collision name="handle_lower">
      <origin xyz="0.054 0 0.02" rpy="0 0 0"/>
      <geometry><box size="0.036 0.012 0.01"/></geometry>
    </collision>
    <visual name="handle_grip">
      <origin xyz="0.077 0 0.05" rpy="0 0 0"/>
      <geometry><box size="0.01 0.012 0.07"/></geometry>
      <material name="mug"/>
    </visual>
    <collision name="handle_grip">
      <origin xyz="0.077 0 0.05" rpy="0 0 0"/>
      <geometry><box size="0.01 0.012 0.07"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0.00541714 0 0.05" rpy="0 0 0"/>
      <mass value="0.35"/>
      <inertia ixx="4.1628e-04" ixy="0" ixz="0" iyy="5.3133e-04" iyz="0" izz="3.7177e-04"/>
    </inertial>
  </link>
</robot>
