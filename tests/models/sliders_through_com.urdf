<?xml version="1.0"?>
<!--
  sliders_through_com.urdf - test model: two prismatic sliders on the x axis through the system
  centre of mass. Every body's centre of mass stays on the x axis whatever the slider positions,
  and the sliders translate along it, so no joint motion makes angular momentum about the system
  centre of mass: the angular coupling Ht_bm is zero, every RNS block has rank 0 and the
  projection leaves the desired rates as they are (theta' = zeta'). The full (6-row) coupling has
  rank 1 per slider. Invented numbers.
-->
<robot name="sliders_through_com">
  <link name="base">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="100"/>
      <inertia ixx="10" ixy="0" ixz="0" iyy="12" iyz="0" izz="14"/>
    </inertial>
  </link>
  <joint name="left_slide" type="prismatic">
    <parent link="base"/>
    <child link="left_carriage"/>
    <origin xyz="0.5 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.4" upper="0.4" effort="100" velocity="1"/>
  </joint>
  <link name="left_carriage">
    <inertial>
      <origin xyz="0.1 0 0" rpy="0 0 0"/>
      <mass value="5"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.3"/>
    </inertial>
  </link>
  <joint name="right_slide" type="prismatic">
    <parent link="base"/>
    <child link="right_carriage"/>
    <origin xyz="-0.5 0 0" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.4" upper="0.4" effort="100" velocity="1"/>
  </joint>
  <link name="right_carriage">
    <inertial>
      <origin xyz="-0.1 0 0" rpy="0 0 0"/>
      <mass value="3"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.3"/>
    </inertial>
  </link>
</robot>
