<robot name="arm">
  <link name="base">
    <inertial>
      <mass value="10"/>
      <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/>
    </inertial>
  </link>
  <link name="arm">
    <inertial>
      <origin xyz="0 0 0.25" rpy="0 1.5707963267948966 0"/>
      <mass value="1"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/>
    </inertial>
  </link>
  <link name="tcp">
    <inertial>
      <origin xyz="0 0 0.1"/>
      <mass value="0.2"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/>
    </inertial>
  </link>
  <link name="wheel">
    <inertial>
      <mass value="0.5"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
  </link>
  <link name="pad">
    <inertial>
      <mass value="0.1"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/>
    </inertial>
  </link>
  <joint name="hinge" type="revolute">
    <parent link="base"/>
    <child link="arm"/>
    <origin xyz="0 0 0.5"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1" upper="1.5" velocity="2" effort="30"/>
  </joint>
  <joint name="tcp_joint" type="fixed">
    <parent link="arm"/>
    <child link="tcp"/>
    <origin xyz="0 0 0.6"/>
  </joint>
  <joint name="roll" type="continuous">
    <parent link="tcp"/>
    <child link="wheel"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-3" upper="3" velocity="5" effort="4"/>
  </joint>
  <joint name="slide" type="prismatic">
    <parent link="base"/>
    <child link="pad"/>
    <axis xyz="1 1 0"/>
    <mimic joint="hinge" multiplier="0.5"/>
  </joint>
</robot>
