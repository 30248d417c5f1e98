<?xml version="1.0"?>
<robot name="arm">
  <link name="base">
    <inertial>
      <mass value="10"/>
      <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/>
    </inertial>
  </link>
  <link name="arm">
    <inertial>
      <origin xyz="0 0 0.25" rpy="0.1 0.2 0.3"/>
      <mass value="1"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.001"/>
    </inertial>
  </link>
  <link name="tcp"/>
  <joint name="hinge" type="revolute">
    <parent link="base"/>
    <child link="arm"/>
    <origin xyz="0 0 0.5"/>
    <axis xyz="0 1 0"/>
    <limit lower="1" upper="-1" velocity="2" effort="30"/>
  </joint>
  <joint name="tcp_joint" type="fixed">
    <parent link="arm"/>
    <child link="tcp"/>
    <origin xyz="0 0 0.6"/>
  </joint>
</robot>
