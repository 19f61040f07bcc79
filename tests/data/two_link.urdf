<?xml version="1.0"?>
<!-- A two-link planar arm turning about z, for the closed-form checks of
     tests/rigid_body.rs: link 1 (1 kg, 1 m, centre at 0.5 m), link 2 (2 kg,
     0.8 m, centre at 0.4 m) and a 0.5 kg tool welded at its end by a fixed
     joint (merged into link 2). -->
<robot name="two_link">
  <link name="base"/>
  <link name="link1">
    <inertial>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.0843" iyz="0" izz="0.0833"/>
    </inertial>
  </link>
  <link name="link2">
    <inertial>
      <origin xyz="0.4 0 0" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.11" iyz="0" izz="0.1"/>
    </inertial>
  </link>
  <link name="tool">
    <inertial>
      <!-- Turned about z only: the arm's dynamics see izz alone. -->
      <origin xyz="0 0 0" rpy="0 0 0.7"/>
      <mass value="0.5"/>
      <inertia ixx="0.003" ixy="0.0005" ixz="0" iyy="0.002" iyz="0" izz="0.001"/>
    </inertial>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.2" upper="3.2" effort="100" velocity="10"/>
  </joint>
  <joint name="elbow" type="continuous">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="1.0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="tool_mount" type="fixed">
    <parent link="link2"/>
    <child link="tool"/>
    <origin xyz="0.8 0 0" rpy="0 0 0"/>
  </joint>
</robot>
