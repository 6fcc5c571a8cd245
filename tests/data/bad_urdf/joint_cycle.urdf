<?xml version="1.0"?>
<!-- expect: joint_cycle.urdf: error: not a valid URDF -->
<!-- expect: The robot xml is not a valid tree -->
<!-- Every link is some joint's child (a -> b -> a), so there is no root. urdfdom refuses it, and leaks the
     refused tree (tools/lsan.supp). -->
<robot name="joint_cycle">
  <link name="a">
    <collision><geometry><box size="0.3 0.2 0.1"/></geometry></collision>
    <inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <link name="b">
    <collision><geometry><cylinder radius="0.05" length="0.02"/></geometry></collision>
    <inertial><mass value="0.1"/><inertia ixx="0.001" iyy="0.001" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="a_to_b" type="continuous">
    <parent link="a"/><child link="b"/><origin xyz="0 0.1 0"/><axis xyz="0 1 0"/>
  </joint>
  <joint name="b_to_a" type="fixed">
    <parent link="b"/><child link="a"/>
  </joint>
</robot>
