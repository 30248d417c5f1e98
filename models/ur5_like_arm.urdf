<?xml version="1.0"?>
<!-- The UR5-like 6R arm of two_arm_spacecraft.toml as a URDF, for mounting
     (two_arm_spacecraft_mounted.toml): the same masses, inertias and offsets, each link frame
     on its joint's axis (Z), each <inertial> origin the link's CoM. The root link `mount` is
     the shoulder-pan joint's frame at zero and has no mass: it is meant to be mounted on a
     body ([[mount]], docs/models.md), and alone it is refused (a free-flying base needs mass).
     Limits: UR5 datasheet values (joint ranges, speeds, torques). -->
<robot name="ur5_like_arm">
  <link name="mount"/>
  <link name="shoulder">
    <inertial>
      <origin xyz="0 0 0.06"/>
      <mass value="3.7"/>
      <inertia ixx="0.010267" ixy="0" ixz="0" iyy="0.010267" iyz="0" izz="0.00666"/>
    </inertial>
  </link>
  <link name="upper_arm">
    <inertial>
      <origin xyz="-0.2125 0 -0.06"/>
      <mass value="8.393"/>
      <inertia ixx="0.0151074" ixy="0" ixz="0" iyy="0.226891" iyz="0" izz="0.226891"/>
    </inertial>
  </link>
  <link name="forearm">
    <inertial>
      <origin xyz="-0.196 0 0"/>
      <mass value="2.275"/>
      <inertia ixx="0.004095" ixy="0" ixz="0" iyy="0.049443" iyz="0" izz="0.049443"/>
    </inertial>
  </link>
  <link name="wrist_1">
    <inertial>
      <origin xyz="0 0 0.08"/>
      <mass value="1.219"/>
      <inertia ixx="0.0022" ixy="0" ixz="0" iyy="0.0022" iyz="0" izz="0.0021"/>
    </inertial>
  </link>
  <link name="wrist_2">
    <inertial>
      <origin xyz="0 0 0.085"/>
      <mass value="1.219"/>
      <inertia ixx="0.0022" ixy="0" ixz="0" iyy="0.0022" iyz="0" izz="0.0021"/>
    </inertial>
  </link>
  <link name="wrist_3">
    <inertial>
      <origin xyz="0 0 0.06"/>
      <mass value="0.1879"/>
      <inertia ixx="0.000132" ixy="0" ixz="0" iyy="0.000132" iyz="0" izz="0.000192"/>
    </inertial>
  </link>
  <!-- The flange, UR5's d6 = 0.0823 m beyond the wrist-3 axis's foot: a tool frame. -->
  <link name="tool0"/>
  <joint name="shoulder_pan" type="revolute">
    <parent link="mount"/>
    <child link="shoulder"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.15" effort="150"/>
  </joint>
  <joint name="shoulder_lift" type="revolute">
    <parent link="shoulder"/>
    <child link="upper_arm"/>
    <origin xyz="0.13585 0 0.089159" rpy="1.5707963267948966 0 1.5707963267948966"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.15" effort="150"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="upper_arm"/>
    <child link="forearm"/>
    <origin xyz="-0.425 0 -0.1197"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" velocity="3.15" effort="150"/>
  </joint>
  <joint name="wrist_1" type="revolute">
    <parent link="forearm"/>
    <child link="wrist_1"/>
    <origin xyz="-0.39225 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.2" effort="28"/>
  </joint>
  <joint name="wrist_2" type="revolute">
    <parent link="wrist_1"/>
    <child link="wrist_2"/>
    <origin xyz="0 0 0.093" rpy="-1.5707963267948966 -1.5707963267948966 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.2" effort="28"/>
  </joint>
  <joint name="wrist_3" type="revolute">
    <parent link="wrist_2"/>
    <child link="wrist_3"/>
    <origin xyz="0 0 0.09465" rpy="1.5707963267948966 0 1.5707963267948966"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.2" effort="28"/>
  </joint>
  <joint name="tool0_joint" type="fixed">
    <parent link="wrist_3"/>
    <child link="tool0"/>
    <origin xyz="0 0 0.0823"/>
  </joint>
</robot>
