<?xml version="1.0"?>
<robot name="odd_two_arms">
  <!-- a new user's test robot: a massless bracket on an rpy mount, a continuous joint, a
       prismatic joint starting at its lower limit, a non-unit axis, a mimic joint -->
  <link name="bus">
    <inertial><origin xyz="0.02 -0.01 0.03" rpy="0 0 0"/><mass value="150"/>
      <inertia ixx="20" ixy="0.5" ixz="0" iyy="25" iyz="0.3" izz="18"/></inertial>
  </link>
  <!-- left arm: fixed mount with rpy, massless bracket link -->
  <link name="l_bracket"/>
  <joint name="l_mount" type="fixed"><parent link="bus"/><child link="l_bracket"/>
    <origin xyz="0 0.6 0.1" rpy="0.3 -0.2 0.5"/></joint>
  <link name="l_link1"><inertial><origin xyz="0 0 0.15"/><mass value="4"/>
    <inertia ixx="0.04" ixy="0" ixz="0" iyy="0.04" iyz="0" izz="0.01"/></inertial></link>
  <joint name="l_j1" type="revolute"><parent link="l_bracket"/><child link="l_link1"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" velocity="1.5" effort="50"/></joint>
  <link name="l_link2"><inertial><origin xyz="0.2 0 0"/><mass value="3"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.05"/></inertial></link>
  <joint name="l_j2" type="continuous"><parent link="l_link1"/><child link="l_link2"/>
    <origin xyz="0 0 0.3" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit velocity="2.0" effort="40"/></joint>
  <link name="l_link3"><inertial><origin xyz="0.1 0 0"/><mass value="2"/>
    <inertia ixx="0.005" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial></link>
  <joint name="l_j3" type="prismatic"><parent link="l_link2"/><child link="l_link3"/>
    <origin xyz="0.4 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0.0" upper="0.3" velocity="0.2" effort="100"/></joint>
  <link name="l_tool"/>
  <joint name="l_tool_joint" type="fixed"><parent link="l_link3"/><child link="l_tool"/>
    <origin xyz="0.2 0 0" rpy="0 0.4 0"/></joint>
  <!-- right arm: revolute x3 with non-unit axis, then a mimic joint -->
  <link name="r_link1"><inertial><origin xyz="0 0 0.1"/><mass value="5"/>
    <inertia ixx="0.05" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.02"/></inertial></link>
  <joint name="r_j1" type="revolute"><parent link="bus"/><child link="r_link1"/>
    <origin xyz="0 -0.6 0.1" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" velocity="1.0" effort="60"/></joint>
  <link name="r_link2"><inertial><origin xyz="0.2 0 0"/><mass value="3"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.05"/></inertial></link>
  <joint name="r_j2" type="revolute"><parent link="r_link1"/><child link="r_link2"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" velocity="1.0" effort="60"/></joint>
  <link name="r_link3"><inertial><origin xyz="0.15 0 0"/><mass value="2"/>
    <inertia ixx="0.005" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial></link>
  <joint name="r_j3" type="revolute"><parent link="r_link2"/><child link="r_link3"/>
    <origin xyz="0.4 0 0" rpy="0 0 0"/><axis xyz="0 1 1"/>
    <limit lower="-2" upper="2" velocity="1.0" effort="60"/></joint>
  <link name="r_link4"><inertial><origin xyz="0.05 0 0"/><mass value="0.5"/>
    <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>
  <joint name="r_j4" type="revolute"><parent link="r_link3"/><child link="r_link4"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" velocity="1.0" effort="60"/>
    <mimic joint="r_j3" multiplier="-0.5" offset="0.1"/></joint>
</robot>
