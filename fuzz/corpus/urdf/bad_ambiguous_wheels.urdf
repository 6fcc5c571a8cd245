<?xml version="1.0"?>
<!-- expect: error: ambiguous drive in -->
<!-- expect: differ in radius or height; name the drive joints in the world file (robots[].wheels.left / .right) -->
<robot name="ambiguous">
  <link name="base_link">
    <collision><geometry><box size="0.4 0.3 0.1"/></geometry></collision>
    <inertial><mass value="3"/><inertia ixx="0.03" ixy="0" ixz="0" iyy="0.04" iyz="0" izz="0.06"/></inertial>
  </link>
  <link name="left_wheel"><collision><geometry><sphere radius="0.05"/></geometry></collision>
    <inertial><mass value="0.1"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial></link>
  <joint name="left_wheel_joint" type="continuous"><parent link="base_link"/><child link="left_wheel"/>
    <origin xyz="0 0.18 0"/><axis xyz="0 1 0"/></joint>
  <!-- a second lateral continuous joint on the left: a small idler roller, not a drive wheel -->
  <link name="left_roller"><collision><geometry><sphere radius="0.02"/></geometry></collision>
    <inertial><mass value="0.02"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial></link>
  <joint name="left_roller_joint" type="continuous"><parent link="base_link"/><child link="left_roller"/>
    <origin xyz="0.15 0.12 -0.03"/><axis xyz="0 1 0"/></joint>
  <link name="right_wheel"><collision><geometry><sphere radius="0.05"/></geometry></collision>
    <inertial><mass value="0.1"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial></link>
  <joint name="right_wheel_joint" type="continuous"><parent link="base_link"/><child link="right_wheel"/>
    <origin xyz="0 -0.18 0"/><axis xyz="0 1 0"/></joint>
</robot>
