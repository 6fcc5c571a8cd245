<?xml version="1.0"?>
<!-- expect: joint_to_missing_link.urdf:10:3: error: not a valid URDF -->
<!-- expect: child link [left_wheel] of joint [left_wheel_joint] not found -->
<!-- urdfdom names the joint but gives no line; formsim locates <joint name="left_wheel_joint">. -->
<robot name="joint_to_missing_link">
  <link name="base_link">
    <collision><geometry><box size="0.3 0.2 0.1"/></geometry></collision>
    <inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="left_wheel_joint" type="continuous">
    <parent link="base_link"/><child link="left_wheel"/><origin xyz="0 0.1 0"/><axis xyz="0 1 0"/>
  </joint>
</robot>
