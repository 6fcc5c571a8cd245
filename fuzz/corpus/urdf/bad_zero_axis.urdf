<?xml version="1.0"?>
<!-- expect: zero_axis.urdf:9:3: error: joint 'left_wheel_joint' has a zero <axis> -->
<robot name="zero_axis">
  <link name="base_link">
    <collision><geometry><box size="0.3 0.2 0.1"/></geometry></collision>
    <inertial><mass value="2"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <link name="left_wheel"/>
  <joint name="left_wheel_joint" type="continuous">
    <parent link="base_link"/><child link="left_wheel"/>
    <origin xyz="0 0.15 0"/><axis xyz="0 0 0"/>
  </joint>
</robot>
