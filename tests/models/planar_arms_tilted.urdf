<?xml version="1.0"?>
<!--
  planar_arms_tilted.urdf - test model: planar_arms.urdf seen in other base axes (the base's
  inertial frame and both arm mounts rotated by rpy 0.3 0.2 0.1, positions rotated alike): the
  same robot, its arms moving in a plane that is not the base's xy-plane. Each arm's angular
  coupling still has rank 1 of 3, but its empty directions are no longer exact zeros in the
  base's axes: they carry rounding, which the rank count must not take for rank.
-->
<robot name="planar_arms_tilted">
  <link name="base">
    <inertial>
      <origin xyz="0.01987297667928257 -0.007607382958347212 -0.00686968139215638" rpy="0.3 0.2 0.1"/>
      <mass value="80"/>
      <inertia ixx="8" ixy="0" ixz="0" iyy="9" iyz="0" izz="10"/>
    </inertial>
  </link>
  <joint name="arm_a_joint1" type="revolute">
    <parent link="base"/>
    <child link="arm_a_link1"/>
    <origin xyz="0.2777682927506947 0.4119230528418697 0.05625099181168786" rpy="0.3 0.2 0.1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8" upper="2.8" effort="50" velocity="2"/>
  </joint>
  <link name="arm_a_link1">
    <inertial>
      <origin xyz="0.17 0.02 0" rpy="0 0 0"/>
      <mass value="3.2"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.049999999999999996"/>
    </inertial>
  </link>
  <joint name="arm_a_joint2" type="revolute">
    <parent link="arm_a_link1"/>
    <child link="arm_a_link2"/>
    <origin xyz="0.35 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8" upper="2.8" effort="50" velocity="2"/>
  </joint>
  <link name="arm_a_link2">
    <inertial>
      <origin xyz="0.17 0.02 0" rpy="0 0 0"/>
      <mass value="2.4"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.039999999999999994"/>
    </inertial>
  </link>
  <joint name="arm_a_joint3" type="revolute">
    <parent link="arm_a_link2"/>
    <child link="arm_a_link3"/>
    <origin xyz="0.35 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8" upper="2.8" effort="50" velocity="2"/>
  </joint>
  <link name="arm_a_link3">
    <inertial>
      <origin xyz="0.17 0.02 0" rpy="0 0 0"/>
      <mass value="1.5999999999999996"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.03"/>
    </inertial>
  </link>
  <joint name="arm_b_joint1" type="revolute">
    <parent link="base"/>
    <child link="arm_b_link1"/>
    <origin xyz="0.3073339035703948 -0.3532170158375163 -0.1754525902887246" rpy="0.3 0.2 0.1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8" upper="2.8" effort="50" velocity="2"/>
  </joint>
  <link name="arm_b_link1">
    <inertial>
      <origin xyz="0.17 -0.02 0" rpy="0 0 0"/>
      <mass value="3.5"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.049999999999999996"/>
    </inertial>
  </link>
  <joint name="arm_b_joint2" type="revolute">
    <parent link="arm_b_link1"/>
    <child link="arm_b_link2"/>
    <origin xyz="0.35 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8" upper="2.8" effort="50" velocity="2"/>
  </joint>
  <link name="arm_b_link2">
    <inertial>
      <origin xyz="0.17 -0.02 0" rpy="0 0 0"/>
      <mass value="2.6999999999999997"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.039999999999999994"/>
    </inertial>
  </link>
  <joint name="arm_b_joint3" type="revolute">
    <parent link="arm_b_link2"/>
    <child link="arm_b_link3"/>
    <origin xyz="0.35 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8" upper="2.8" effort="50" velocity="2"/>
  </joint>
  <link name="arm_b_link3">
    <inertial>
      <origin xyz="0.17 -0.02 0" rpy="0 0 0"/>
      <mass value="1.8999999999999997"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.03"/>
    </inertial>
  </link>
</robot>
