<?xml version="1.0"?>
<!-- A 7-joint tree with every supported joint kind, for the property checks
     of tests/rigid_body.rs and the comparison with Pinocchio in
     tests/test_rigid_body.py: a 5-joint arm (revolute, prismatic, continuous
     joints, tilted axes and frames, inertias with products) with a tool
     welded at its end, and a 2-joint branch (a slider and a continuous joint)
     on its second link. The branch's joints are written first but named
     after the arm's: Pinocchio numbers a link's children by joint name. -->
<robot name="seven_joint">
  <link name="base">
    <inertial>
      <origin xyz="0 0 0.05"/>
      <mass value="5.0"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.03"/>
    </inertial>
  </link>
  <link name="link1">
    <inertial>
      <origin xyz="0.01 -0.02 0.08" rpy="0.1 0 0"/>
      <mass value="3.2"/>
      <inertia ixx="0.021" ixy="0.001" ixz="-0.002" iyy="0.019" iyz="0.0015" izz="0.012"/>
    </inertial>
  </link>
  <link name="link2">
    <inertial>
      <origin xyz="0.14 0.01 0.0" rpy="0 0.2 -0.1"/>
      <mass value="2.4"/>
      <inertia ixx="0.006" ixy="-0.0004" ixz="0.0007" iyy="0.031" iyz="0.0002" izz="0.029"/>
    </inertial>
  </link>
  <link name="branch1">
    <inertial>
      <origin xyz="0.0 0.03 0.02"/>
      <mass value="0.7"/>
      <inertia ixx="0.0011" ixy="0.0001" ixz="0" iyy="0.0013" iyz="-0.0001" izz="0.0009"/>
    </inertial>
  </link>
  <link name="branch2">
    <inertial>
      <origin xyz="0.05 0 0.01" rpy="0.3 0.1 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.0004" ixy="0" ixz="0.00005" iyy="0.0007" iyz="0" izz="0.0006"/>
    </inertial>
  </link>
  <link name="link3">
    <inertial>
      <origin xyz="0.12 0 0.015"/>
      <mass value="1.6"/>
      <inertia ixx="0.004" ixy="0.0002" ixz="-0.0003" iyy="0.012" iyz="0.0001" izz="0.011"/>
    </inertial>
  </link>
  <link name="link4">
    <inertial>
      <origin xyz="0.04 0.005 0" rpy="0 0 0.4"/>
      <mass value="0.9"/>
      <inertia ixx="0.0012" ixy="0" ixz="0" iyy="0.0021" iyz="0.0001" izz="0.0019"/>
    </inertial>
  </link>
  <link name="link5">
    <inertial>
      <origin xyz="0.02 0 0.03"/>
      <mass value="0.5"/>
      <inertia ixx="0.0005" ixy="0.00002" ixz="0" iyy="0.0006" iyz="0" izz="0.0004"/>
    </inertial>
  </link>
  <link name="tool">
    <inertial>
      <origin xyz="0.03 0 0" rpy="0.2 0.4 0.6"/>
      <mass value="0.3"/>
      <inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.0003" iyz="0" izz="0.00025"/>
    </inertial>
  </link>
  <link name="tool_tip"/>

  <joint name="shoulder_yaw" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0 0 0.3" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.2" upper="3.2" effort="100" velocity="5"/>
  </joint>
  <joint name="shoulder_pitch" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.05 0 0.1" rpy="0.1 0.2 0.3"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.2" upper="3.2" effort="100" velocity="5"/>
  </joint>
  <joint name="z_branch_slide" type="prismatic">
    <parent link="link2"/>
    <child link="branch1"/>
    <origin xyz="0 0.1 0.2" rpy="0 0 0.5"/>
    <axis xyz="0.6 0 0.8"/>
    <limit lower="-0.5" upper="0.5" effort="100" velocity="1"/>
  </joint>
  <joint name="z_branch_twist" type="continuous">
    <parent link="branch1"/>
    <child link="branch2"/>
    <origin xyz="0.1 0 0" rpy="0 0.3 0"/>
    <axis xyz="1 0 0"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.3 0 0" rpy="0 -0.4 0.2"/>
    <axis xyz="0 0.6 0.8"/>
    <limit lower="-3.2" upper="3.2" effort="100" velocity="5"/>
  </joint>
  <joint name="forearm_slide" type="prismatic">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0.25 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.1" upper="0.1" effort="100" velocity="1"/>
  </joint>
  <joint name="wrist" type="continuous">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="0.1 0.02 0" rpy="0.5 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="tool_mount" type="fixed">
    <parent link="link5"/>
    <child link="tool"/>
    <origin xyz="0.08 0 0.01" rpy="0 0.3 0"/>
  </joint>
  <joint name="tool_tip_mount" type="fixed">
    <parent link="tool"/>
    <child link="tool_tip"/>
    <origin xyz="0.06 0.01 0" rpy="0.2 0 0"/>
  </joint>
</robot>
