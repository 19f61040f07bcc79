<?xml version="1.0"?>
<!-- A box on two wheels (a differential-drive base) with a lift, an arm joint, a
     fixed caster and a third wheel whose axis is tilted: the bad-input cases of
     a [plant.base] (tests/test_bad_inputs.py). -->
<robot name="two_wheels">
  <link name="footprint"/>
  <link name="body">
    <inertial><mass value="20"/><inertia ixx="0.5" ixy="0" ixz="0" iyy="0.6" iyz="0" izz="0.8"/></inertial>
  </link>
  <link name="wheel_left_link">
    <inertial><mass value="1"/><inertia ixx="0.003" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.003"/></inertial>
    <collision><origin rpy="1.5707963267948966 0 0"/><geometry><cylinder length="0.04" radius="0.1"/></geometry></collision>
  </link>
  <link name="wheel_right_link">
    <inertial><mass value="1"/><inertia ixx="0.003" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.003"/></inertial>
    <collision><origin rpy="1.5707963267948966 0 0"/><geometry><cylinder length="0.04" radius="0.1"/></geometry></collision>
  </link>
  <link name="tilted_wheel_link">
    <inertial><mass value="1"/><inertia ixx="0.003" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.003"/></inertial>
  </link>
  <link name="caster_link">
    <inertial><mass value="0.5"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
  </link>
  <link name="lift_link">
    <inertial><mass value="2"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial>
  </link>
  <link name="arm_link">
    <inertial><origin xyz="0.2 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <joint name="body_joint" type="fixed"><parent link="footprint"/><child link="body"/><origin xyz="0 0 0.1"/></joint>
  <joint name="wheel_left" type="continuous"><parent link="body"/><child link="wheel_left_link"/>
    <origin xyz="0 0.2 0"/><axis xyz="0 1 0"/></joint>
  <joint name="wheel_right" type="continuous"><parent link="body"/><child link="wheel_right_link"/>
    <origin xyz="0 -0.2 0"/><axis xyz="0 1 0"/></joint>
  <joint name="tilted_wheel" type="continuous"><parent link="body"/><child link="tilted_wheel_link"/>
    <origin xyz="0.1 -0.2 0"/><axis xyz="0.1 1 0"/></joint>
  <joint name="caster_joint" type="fixed"><parent link="body"/><child link="caster_link"/><origin xyz="0.25 0 -0.05"/></joint>
  <joint name="lift" type="prismatic"><parent link="body"/><child link="lift_link"/>
    <origin xyz="0 0 0.3"/><axis xyz="0 0 1"/><limit lower="0" upper="0.3" effort="100" velocity="0.1"/></joint>
  <joint name="arm" type="revolute"><parent link="lift_link"/><child link="arm_link"/>
    <axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="10" velocity="1"/></joint>
</robot>
