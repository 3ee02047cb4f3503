<?xml version="1.0"?>
<!-- A parallel gripper whose jaws have only visual geometry (as the Franka hand ships). -->
<robot name="bare_jaws">
  <link name="palm">
    <visual><geometry><box size="0.04 0.08 0.02"/></geometry></visual>
  </link>
  <link name="left_jaw">
    <visual><geometry><box size="0.01 0.01 0.04"/></geometry></visual>
  </link>
  <link name="left_pad"/>
  <joint name="left_slide" type="prismatic">
    <parent link="palm"/>
    <child link="left_jaw"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.04" effort="1" velocity="1"/>
  </joint>
  <joint name="left_pad_weld" type="fixed">
    <parent link="left_jaw"/>
    <child link="left_pad"/>
  </joint>
</robot>
