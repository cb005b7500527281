<?xml version="1.0"?>
<!-- Written by hand, independently of the composer: what models/examples/satellite_two_ur5.yaml
     describes, as one URDF. The satellite is a 200 kg solid 1 m cube (200/12 (1 + 1) kg m^2
     about each axis); each UR5-like arm (models/examples/ur5_like.urdf with its names prefixed
     left_ or right_) hangs from it on a fixed mount joint. tests/unit/compose_test.cpp loads both
     and compares joint order, mass matrices, mass, centre of mass and a plan. -->
<robot name="satellite_two_ur5">
  <link name="satellite">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="200"/>
      <inertia ixx="33.333333333333336" ixy="0" ixz="0" iyy="33.333333333333336" iyz="0" izz="33.333333333333336"/>
    </inertial>
  </link>

  <!-- left arm: +y face, roll -pi/2 turns the arm's z onto +y -->
  <joint name="left_mount_joint" type="fixed">
    <parent link="satellite"/>
    <child link="left_base_link"/>
    <origin xyz="0 0.5 0" rpy="-1.5707963267948966 0 0"/>
  </joint>
  <link name="left_base_link">
    <inertial>
      <origin xyz="0 0 0.0445795" rpy="0 0 0"/>
      <mass value="4.0"/>
      <inertia ixx="0.004433333333333333" ixy="0" ixz="0" iyy="0.004433333333333333" iyz="0" izz="0.0072"/>
    </inertial>
  </link>
  <joint name="left_shoulder_pan_joint" type="revolute">
    <parent link="left_base_link"/>
    <child link="left_shoulder_link"/>
    <origin xyz="0 0 0.089159" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.15"/>
  </joint>
  <link name="left_shoulder_link">
    <inertial>
      <origin xyz="0 0.067925 0" rpy="0 0 0"/>
      <mass value="3.7"/>
      <inertia ixx="0.010267499999999999" ixy="0" ixz="0" iyy="0.010267499999999999" iyz="0" izz="0.00666"/>
    </inertial>
  </link>
  <joint name="left_shoulder_lift_joint" type="revolute">
    <parent link="left_shoulder_link"/>
    <child link="left_upper_arm_link"/>
    <origin xyz="0 0.13585 0" rpy="0 1.5707963267948966 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.15"/>
  </joint>
  <link name="left_upper_arm_link">
    <inertial>
      <origin xyz="0 -0.05985 0.2125" rpy="0 0 0"/>
      <mass value="8.393"/>
      <inertia ixx="0.13388583541666668" ixy="0" ixz="0" iyy="0.13388583541666668" iyz="0" izz="0.0151074"/>
    </inertial>
  </link>
  <joint name="left_elbow_joint" type="revolute">
    <parent link="left_upper_arm_link"/>
    <child link="left_forearm_link"/>
    <origin xyz="0 -0.1197 0.425" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="150" velocity="3.15"/>
  </joint>
  <link name="left_forearm_link">
    <inertial>
      <origin xyz="0 0 0.196125" rpy="0 0 0"/>
      <mass value="2.275"/>
      <inertia ixx="0.031216803515624992" ixy="0" ixz="0" iyy="0.031216803515624992" iyz="0" izz="0.004095"/>
    </inertial>
  </link>
  <joint name="left_wrist_1_joint" type="revolute">
    <parent link="left_forearm_link"/>
    <child link="left_wrist_1_link"/>
    <origin xyz="0 0 0.39225" rpy="0 1.5707963267948966 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.2"/>
  </joint>
  <link name="left_wrist_1_link">
    <inertial>
      <origin xyz="0 0.0465 0" rpy="0 0 0"/>
      <mass value="1.219"/>
      <inertia ixx="0.0025599" ixy="0" ixz="0" iyy="0.0025599" iyz="0" izz="0.0021942"/>
    </inertial>
  </link>
  <joint name="left_wrist_2_joint" type="revolute">
    <parent link="left_wrist_1_link"/>
    <child link="left_wrist_2_link"/>
    <origin xyz="0 0.093 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.2"/>
  </joint>
  <link name="left_wrist_2_link">
    <inertial>
      <origin xyz="0 0 0.047325" rpy="0 0 0"/>
      <mass value="1.219"/>
      <inertia ixx="0.0025599" ixy="0" ixz="0" iyy="0.0025599" iyz="0" izz="0.0021942"/>
    </inertial>
  </link>
  <joint name="left_wrist_3_joint" type="revolute">
    <parent link="left_wrist_2_link"/>
    <child link="left_wrist_3_link"/>
    <origin xyz="0 0 0.09465" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.2"/>
  </joint>
  <link name="left_wrist_3_link">
    <inertial>
      <origin xyz="0 0.04115 0" rpy="0 0 0"/>
      <mass value="0.1879"/>
      <inertia ixx="8.4695925e-05" ixy="0" ixz="0" iyy="0.0001321171875" iyz="0" izz="8.4695925e-05"/>
    </inertial>
  </link>
  <joint name="left_ee_fixed_joint" type="fixed">
    <parent link="left_wrist_3_link"/>
    <child link="left_ee_link"/>
    <origin xyz="0 0.0823 0" rpy="0 0 1.5707963267948966"/>
  </joint>
  <link name="left_ee_link"/>

  <!-- right arm: -y face, roll +pi/2 turns the arm's z onto -y -->
  <joint name="right_mount_joint" type="fixed">
    <parent link="satellite"/>
    <child link="right_base_link"/>
    <origin xyz="0 -0.5 0" rpy="1.5707963267948966 0 0"/>
  </joint>
  <link name="right_base_link">
    <inertial>
      <origin xyz="0 0 0.0445795" rpy="0 0 0"/>
      <mass value="4.0"/>
      <inertia ixx="0.004433333333333333" ixy="0" ixz="0" iyy="0.004433333333333333" iyz="0" izz="0.0072"/>
    </inertial>
  </link>
  <joint name="right_shoulder_pan_joint" type="revolute">
    <parent link="right_base_link"/>
    <child link="right_shoulder_link"/>
    <origin xyz="0 0 0.089159" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.15"/>
  </joint>
  <link name="right_shoulder_link">
    <inertial>
      <origin xyz="0 0.067925 0" rpy="0 0 0"/>
      <mass value="3.7"/>
      <inertia ixx="0.010267499999999999" ixy="0" ixz="0" iyy="0.010267499999999999" iyz="0" izz="0.00666"/>
    </inertial>
  </link>
  <joint name="right_shoulder_lift_joint" type="revolute">
    <parent link="right_shoulder_link"/>
    <child link="right_upper_arm_link"/>
    <origin xyz="0 0.13585 0" rpy="0 1.5707963267948966 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.15"/>
  </joint>
  <link name="right_upper_arm_link">
    <inertial>
      <origin xyz="0 -0.05985 0.2125" rpy="0 0 0"/>
      <mass value="8.393"/>
      <inertia ixx="0.13388583541666668" ixy="0" ixz="0" iyy="0.13388583541666668" iyz="0" izz="0.0151074"/>
    </inertial>
  </link>
  <joint name="right_elbow_joint" type="revolute">
    <parent link="right_upper_arm_link"/>
    <child link="right_forearm_link"/>
    <origin xyz="0 -0.1197 0.425" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="150" velocity="3.15"/>
  </joint>
  <link name="right_forearm_link">
    <inertial>
      <origin xyz="0 0 0.196125" rpy="0 0 0"/>
      <mass value="2.275"/>
      <inertia ixx="0.031216803515624992" ixy="0" ixz="0" iyy="0.031216803515624992" iyz="0" izz="0.004095"/>
    </inertial>
  </link>
  <joint name="right_wrist_1_joint" type="revolute">
    <parent link="right_forearm_link"/>
    <child link="right_wrist_1_link"/>
    <origin xyz="0 0 0.39225" rpy="0 1.5707963267948966 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.2"/>
  </joint>
  <link name="right_wrist_1_link">
    <inertial>
      <origin xyz="0 0.0465 0" rpy="0 0 0"/>
      <mass value="1.219"/>
      <inertia ixx="0.0025599" ixy="0" ixz="0" iyy="0.0025599" iyz="0" izz="0.0021942"/>
    </inertial>
  </link>
  <joint name="right_wrist_2_joint" type="revolute">
    <parent link="right_wrist_1_link"/>
    <child link="right_wrist_2_link"/>
    <origin xyz="0 0.093 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.2"/>
  </joint>
  <link name="right_wrist_2_link">
    <inertial>
      <origin xyz="0 0 0.047325" rpy="0 0 0"/>
      <mass value="1.219"/>
      <inertia ixx="0.0025599" ixy="0" ixz="0" iyy="0.0025599" iyz="0" izz="0.0021942"/>
    </inertial>
  </link>
  <joint name="right_wrist_3_joint" type="revolute">
    <parent link="right_wrist_2_link"/>
    <child link="right_wrist_3_link"/>
    <origin xyz="0 0 0.09465" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.2"/>
  </joint>
  <link name="right_wrist_3_link">
    <inertial>
      <origin xyz="0 0.04115 0" rpy="0 0 0"/>
      <mass value="0.1879"/>
      <inertia ixx="8.4695925e-05" ixy="0" ixz="0" iyy="0.0001321171875" iyz="0" izz="8.4695925e-05"/>
    </inertial>
  </link>
  <joint name="right_ee_fixed_joint" type="fixed">
    <parent link="right_wrist_3_link"/>
    <child link="right_ee_link"/>
    <origin xyz="0 0.0823 0" rpy="0 0 1.5707963267948966"/>
  </joint>
  <link name="right_ee_link"/>
</robot>
