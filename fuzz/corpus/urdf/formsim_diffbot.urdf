<?xml version="1.0"?>
<!-- formsim's own differential-drive robot. See models/README.md for its figures.
     Frames (REP-103): base_footprint on the ground at the axle midpoint, base_link 0.05 m above it. -->
<robot name="formsim_diffbot">
  <link name="base_footprint"/>

  <joint name="base_joint" type="fixed">
    <parent link="base_footprint"/>
    <child link="base_link"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
  </joint>

  <link name="base_link">
    <visual>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <geometry><box size="0.30 0.25 0.10"/></geometry>
      <material name="shell"><color rgba="0.85 0.85 0.85 1"/></material>
    </visual>
    <collision>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <geometry><box size="0.30 0.25 0.10"/></geometry>
    </collision>
    <inertial>
      <!-- 5.4 kg shell, battery and electronics; COM 0.01 m behind the axle so the rear caster carries ~8 % -->
      <origin xyz="-0.01 0 0.03" rpy="0 0 0"/>
      <mass value="5.4"/>
      <!-- box 0.30 x 0.25 x 0.10 m: m (b^2 + c^2) / 12 -->
      <inertia ixx="0.032625" ixy="0" ixz="0" iyy="0.045" iyz="0" izz="0.068625"/>
    </inertial>
  </link>

  <joint name="left_wheel_joint" type="continuous">
    <parent link="base_footprint"/>
    <child link="left_wheel_link"/>
    <origin xyz="0 0.15 0.05" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="2.0" velocity="100.0"/>
    <dynamics damping="0.0005" friction="0.005"/>
  </joint>
  <link name="left_wheel_link">
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.05" length="0.03"/></geometry>
      <material name="tyre"><color rgba="0.1 0.1 0.1 1"/></material>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.05" length="0.03"/></geometry>
    </collision>
    <inertial>
      <mass value="0.3"/>
      <!-- solid cylinder r 0.05 m, length 0.03 m: axial m r^2/2, transverse m (3 r^2 + l^2)/12 -->
      <inertia ixx="0.00021" ixy="0" ixz="0" iyy="0.000375" iyz="0" izz="0.00021"/>
    </inertial>
  </link>

  <joint name="right_wheel_joint" type="continuous">
    <parent link="base_footprint"/>
    <child link="right_wheel_link"/>
    <origin xyz="0 -0.15 0.05" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="2.0" velocity="100.0"/>
    <dynamics damping="0.0005" friction="0.005"/>
  </joint>
  <link name="right_wheel_link">
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.05" length="0.03"/></geometry>
      <material name="tyre"><color rgba="0.1 0.1 0.1 1"/></material>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.05" length="0.03"/></geometry>
    </collision>
    <inertial>
      <mass value="0.3"/>
      <!-- solid cylinder r 0.05 m, length 0.03 m: axial m r^2/2, transverse m (3 r^2 + l^2)/12 -->
      <inertia ixx="0.00021" ixy="0" ixz="0" iyy="0.000375" iyz="0" izz="0.00021"/>
    </inertial>
  </link>

  <joint name="caster_front_joint" type="fixed">
    <parent link="base_footprint"/>
    <child link="caster_front_link"/>
    <origin xyz="0.12 0 0.023" rpy="0 0 0"/>
  </joint>
  <link name="caster_front_link">
    <visual><geometry><sphere radius="0.02"/></geometry><material name="steel"><color rgba="0.75 0.75 0.78 1"/></material></visual>
    <collision><geometry><sphere radius="0.02"/></geometry></collision>
    <inertial><mass value="0.05"/><inertia ixx="8e-6" ixy="0" ixz="0" iyy="8e-6" iyz="0" izz="8e-6"/></inertial>
  </link>

  <joint name="caster_rear_joint" type="fixed">
    <parent link="base_footprint"/>
    <child link="caster_rear_link"/>
    <origin xyz="-0.12 0 0.02" rpy="0 0 0"/>
  </joint>
  <link name="caster_rear_link">
    <visual><geometry><sphere radius="0.02"/></geometry><material name="steel"><color rgba="0.75 0.75 0.78 1"/></material></visual>
    <collision><geometry><sphere radius="0.02"/></geometry></collision>
    <inertial><mass value="0.05"/><inertia ixx="8e-6" ixy="0" ixz="0" iyy="8e-6" iyz="0" izz="8e-6"/></inertial>
  </link>
</robot>
