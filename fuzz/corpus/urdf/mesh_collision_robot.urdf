<?xml version="1.0"?>
<!-- A test robot whose wheels collide as convex hulls of the Husky's wheel.stl, found through the model
     path (the test passes models/thirdparty/husky_bullet3 as a model path). Its COM is 0.1 m
     behind the axle, so it rests on the wheels and the rear caster. -->
<robot name="mesh_collision_robot">
  <link name="base_link">
    <collision><origin xyz="0 0 0.25"/><geometry><box size="0.8 0.5 0.2"/></geometry></collision>
    <inertial><origin xyz="-0.1 0 0.25"/><mass value="30"/><inertia ixx="0.7" ixy="0" ixz="0" iyy="1.7" iyz="0" izz="2.2"/></inertial>
  </link>
  <link name="left_wheel">
    <collision><geometry><mesh filename="meshes/wheel.stl"/></geometry></collision>
    <inertial><mass value="2.6"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.04" iyz="0" izz="0.02"/></inertial>
  </link>
  <joint name="left_wheel_joint" type="continuous">
    <parent link="base_link"/><child link="left_wheel"/>
    <origin xyz="0 0.3 0.17775"/><axis xyz="0 1 0"/>
  </joint>
  <link name="right_wheel">
    <collision><geometry><mesh filename="package://husky_description/meshes/wheel.stl"/></geometry></collision>
    <inertial><mass value="2.6"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.04" iyz="0" izz="0.02"/></inertial>
  </link>
  <joint name="right_wheel_joint" type="continuous">
    <parent link="base_link"/><child link="right_wheel"/>
    <origin xyz="0 -0.3 0.17775"/><axis xyz="0 1 0"/>
  </joint>
  <link name="caster">
    <collision><origin xyz="-0.35 0 0.05"/><geometry><sphere radius="0.05"/></geometry></collision>
    <inertial><mass value="0.1"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial>
  </link>
  <joint name="caster_joint" type="fixed"><parent link="base_link"/><child link="caster"/></joint>
</robot>
