<?xml version="1.0"?>
<!--
  Universal Robots UR5e, without meshes, written from Universal Robots'
  published e-Series DH table ("DH parameters for calculations of kinematics and dynamics"):
    d = (0.1625, 0, 0, 0.1333, 0.0997, 0.0996) m, a = (0, -0.425, -0.3922, 0, 0, 0) m,
    alpha = (90, 0, 0, 90, -90, 0) deg, standard DH.
  Each joint rotates about its own z axis. The origin of joint i is the fixed part of DH row i-1,
  Tz(d) Tx(a) Rx(alpha), i.e. xyz = "a 0 d" and rpy = "alpha 0 0"; the fixed joint to tool0 carries
  the fixed part of row 6. base_link is the DH base frame and tool0 the DH flange frame, so this
  file gives the same forward kinematics as the `ur5e` preset (tested).
  Inertials: the `ur5e` preset's bodies (Universal Robots' physical_parameters.yaml, see ur5e.toml),
  written in by scripts/urdf-inertials.py: each <inertial> origin is the DH frame's post-motion
  transform applied to the centre of mass, rpy = (alpha_i, 0, 0), the tensor in the DH frame's axes.
  Limits: +/-360 deg on every joint (UR5e technical specifications); effort: max joint torques (N m).
-->
<robot name="ur5e">
  <link name="base_link"/>
  <link name="shoulder_link">
    <inertial>
      <origin xyz="0.0 -0.00193 0.13689" rpy="1.570796326794897 0 0"/>
      <mass value="3.761"/>
      <inertia ixx="0.0102675" iyy="0.00666" izz="0.0102675" ixy="0.0" ixz="0.0" iyz="0.0"/>
    </inertial>
  </link>
  <link name="upper_arm_link">
    <inertial>
      <origin xyz="-0.2125 0.0 0.11336" rpy="0.0 0 0"/>
      <mass value="8.058"/>
      <inertia ixx="0.0151074" iyy="0.133885835417" izz="0.133885835417" ixy="0.0" ixz="0.0" iyz="0.0"/>
    </inertial>
  </link>
  <link name="forearm_link">
    <inertial>
      <origin xyz="-0.2422 0.0 0.0265" rpy="0.0 0 0"/>
      <mass value="2.846"/>
      <inertia ixx="0.004095" iyy="0.031209367583" izz="0.031209367583" ixy="0.0" ixz="0.0" iyz="0.0"/>
    </inertial>
  </link>
  <link name="wrist_1_link">
    <inertial>
      <origin xyz="0.0 -0.01634 0.1315" rpy="1.570796326794897 0 0"/>
      <mass value="1.37"/>
      <inertia ixx="0.0025599" iyy="0.0021942" izz="0.0025599" ixy="0.0" ixz="0.0" iyz="0.0"/>
    </inertial>
  </link>
  <link name="wrist_2_link">
    <inertial>
      <origin xyz="0.0 0.01634 0.0979" rpy="-1.570796326794897 0 0"/>
      <mass value="1.3"/>
      <inertia ixx="0.0025599" iyy="0.0021942" izz="0.0025599" ixy="0.0" ixz="0.0" iyz="0.0"/>
    </inertial>
  </link>
  <link name="wrist_3_link">
    <inertial>
      <origin xyz="0.0 0.0 0.098441" rpy="0.0 0 0"/>
      <mass value="0.365"/>
      <inertia ixx="9.890414e-05" iyy="9.890414e-05" izz="0.000132117187" ixy="0.0" ixz="0.0" iyz="0.0"/>
    </inertial>
  </link>
  <link name="tool0"/>
  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link"/>
    <child link="shoulder_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.14"/>
  </joint>
  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/>
    <child link="upper_arm_link"/>
    <origin xyz="0 0 0.1625" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.14"/>
  </joint>
  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/>
    <child link="forearm_link"/>
    <origin xyz="-0.425 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.14"/>
  </joint>
  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/>
    <child link="wrist_1_link"/>
    <origin xyz="-0.3922 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.14"/>
  </joint>
  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/>
    <child link="wrist_2_link"/>
    <origin xyz="0 0 0.1333" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.14"/>
  </joint>
  <joint name="wrist_3_joint" type="revolute">
    <parent link="wrist_2_link"/>
    <child link="wrist_3_link"/>
    <origin xyz="0 0 0.0997" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.14"/>
  </joint>
  <joint name="flange_fixed_joint" type="fixed">
    <parent link="wrist_3_link"/>
    <child link="tool0"/>
    <origin xyz="0 0 0.0996" rpy="0 0 0"/>
  </joint>
</robot>
