<?xml version="1.0"?>
<robot name="cup">
  <link name="base_link">
    <collision><geometry><cylinder radius="0.04" length="0.1"/></geometry></collision>
  </link>
</robot>
