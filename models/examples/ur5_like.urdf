<?xml version="1.0"?>
<!-- A UR5-like 6-joint arm, no meshes: the UR5's DH link lengths, and the masses, joint limits,
     names and frames of ROS-Industrial's ur_description (provenance: models/README.md,
     examples/). Inertias are solid cylinders (not CAD data); each centre of mass is halfway to
     the next joint. As a file of its own it floats on its 4 kg base_link;
     models/examples/satellite_two_ur5.yaml mounts two of them on a satellite. -->
<robot name="ur5_like">
  <!-- cylinder r 0.06, h 0.05 along z; CoM halfway to the shoulder pan joint -->
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.0445795" rpy="0 0 0"/>
      <mass value="4.0"/>
      <inertia ixx="0.004433333333333333" ixy="0" ixz="0" iyy="0.004433333333333333" iyz="0" izz="0.0072"/>
    </inertial>
  </link>
  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link"/>
    <child link="shoulder_link"/>
    <origin xyz="0 0 0.089159" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.15"/>
  </joint>
  <!-- cylinder r 0.06, h 0.15 along z -->
  <link name="shoulder_link">
    <inertial>
      <origin xyz="0 0.067925 0" rpy="0 0 0"/>
      <mass value="3.7"/>
      <inertia ixx="0.010267499999999999" ixy="0" ixz="0" iyy="0.010267499999999999" iyz="0" izz="0.00666"/>
    </inertial>
  </link>
  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/>
    <child link="upper_arm_link"/>
    <origin xyz="0 0.13585 0" rpy="0 1.5707963267948966 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.15"/>
  </joint>
  <!-- cylinder r 0.06, h 0.425 (a2) along z -->
  <link name="upper_arm_link">
    <inertial>
      <origin xyz="0 -0.05985 0.2125" rpy="0 0 0"/>
      <mass value="8.393"/>
      <inertia ixx="0.13388583541666668" ixy="0" ixz="0" iyy="0.13388583541666668" iyz="0" izz="0.0151074"/>
    </inertial>
  </link>
  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/>
    <child link="forearm_link"/>
    <origin xyz="0 -0.1197 0.425" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="150" velocity="3.15"/>
  </joint>
  <!-- cylinder r 0.06, h 0.39225 (a3) along z -->
  <link name="forearm_link">
    <inertial>
      <origin xyz="0 0 0.196125" rpy="0 0 0"/>
      <mass value="2.275"/>
      <inertia ixx="0.031216803515624992" ixy="0" ixz="0" iyy="0.031216803515624992" iyz="0" izz="0.004095"/>
    </inertial>
  </link>
  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/>
    <child link="wrist_1_link"/>
    <origin xyz="0 0 0.39225" rpy="0 1.5707963267948966 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.2"/>
  </joint>
  <!-- cylinder r 0.06, h 0.12 along z -->
  <link name="wrist_1_link">
    <inertial>
      <origin xyz="0 0.0465 0" rpy="0 0 0"/>
      <mass value="1.219"/>
      <inertia ixx="0.0025599" ixy="0" ixz="0" iyy="0.0025599" iyz="0" izz="0.0021942"/>
    </inertial>
  </link>
  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/>
    <child link="wrist_2_link"/>
    <origin xyz="0 0.093 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.2"/>
  </joint>
  <!-- cylinder r 0.06, h 0.12 along z -->
  <link name="wrist_2_link">
    <inertial>
      <origin xyz="0 0 0.047325" rpy="0 0 0"/>
      <mass value="1.219"/>
      <inertia ixx="0.0025599" ixy="0" ixz="0" iyy="0.0025599" iyz="0" izz="0.0021942"/>
    </inertial>
  </link>
  <joint name="wrist_3_joint" type="revolute">
    <parent link="wrist_2_link"/>
    <child link="wrist_3_link"/>
    <origin xyz="0 0 0.09465" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.2"/>
  </joint>
  <!-- cylinder r 0.0375, h 0.0345 along y (the flange) -->
  <link name="wrist_3_link">
    <inertial>
      <origin xyz="0 0.04115 0" rpy="0 0 0"/>
      <mass value="0.1879"/>
      <inertia ixx="8.4695925e-05" ixy="0" ixz="0" iyy="0.0001321171875" iyz="0" izz="8.4695925e-05"/>
    </inertial>
  </link>
  <!-- the tool flange: a massless frame -->
  <joint name="ee_fixed_joint" type="fixed">
    <parent link="wrist_3_link"/>
    <child link="ee_link"/>
    <origin xyz="0 0.0823 0" rpy="0 0 1.5707963267948966"/>
  </joint>
  <link name="ee_link"/>
</robot>
