<?xml version="1.0"?>
<!-- humanoid_limits: a Talos-like free-floating humanoid upper body, no meshes, every number
     invented (Talos-like sizes, not PAL Robotics data; provenance: models/README.md, examples/).
     The torso is the free-floating base; a 2-joint head (pan, tilt) and two 7-joint arms with a
     1-joint gripper each hang from it. Fairly tight, real-looking position, velocity and effort
     limits. Zero pose: arms hanging straight down, head level. x forward, y left, z up.
     The right arm is the mirror image of the left (y -> -y): its x and z axes are negated, so
     equal joint values give mirrored poses and both arms have the same limits.
     Inertias: solid cylinders and boxes about the CoM (recipe in each link's comment).
     Under the default per-arm angular RNS the head is a block of 2 joints with coupling rank 2:
     it has no reaction null space and stays still (frozen); each arm (8 joints) has 5 free
     directions. Used by bench/limit_avoidance.sh (docs/results.md, "Joint limits in the null
     space"). -->
<robot name="humanoid_limits">
  <!-- torso: box 0.30 x 0.42 x 0.55 m, 48 kg, frame at the box centre, CoM low and back -->
  <link name="torso">
    <visual><geometry><box size="0.30 0.42 0.55"/></geometry></visual>
    <inertial>
      <origin xyz="-0.02 0 -0.04" rpy="0 0 0"/>
      <mass value="48.0"/>
      <inertia ixx="1.9156000000000002" ixy="0" ixz="0" iyy="1.5700000000000003" iyz="0" izz="1.0655999999999999"/>
    </inertial>
  </link>
  <joint name="head_pan_joint" type="revolute">
    <parent link="torso"/>
    <child link="head_pan_link"/>
    <origin xyz="0 0 0.3" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.3" upper="1.3" effort="6.0" velocity="3.0"/>
  </joint>
  <!-- neck; inertia: solid cylinder r 0.04, h 0.06 along z -->
  <link name="head_pan_link">
    <inertial>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <mass value="0.7"/>
      <inertia ixx="0.00048999999999999988" ixy="0" ixz="0" iyy="0.00048999999999999988" iyz="0" izz="0.00055999999999999995"/>
    </inertial>
  </link>
  <joint name="head_tilt_joint" type="revolute">
    <parent link="head_pan_link"/>
    <child link="head_tilt_link"/>
    <origin xyz="0 0 0.07" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.3" upper="0.8" effort="6.0" velocity="3.0"/>
  </joint>
  <!-- head with cameras; inertia: solid box 0.14 x 0.16 x 0.14 -->
  <link name="head_tilt_link">
    <inertial>
      <origin xyz="0.02 0 0.07" rpy="0 0 0"/>
      <mass value="1.9"/>
      <inertia ixx="0.0071566666666666662" ixy="0" ixz="0" iyy="0.0062066666666666668" iyz="0" izz="0.0071566666666666662"/>
    </inertial>
  </link>
  <joint name="arm_left_1_joint" type="revolute">
    <parent link="torso"/>
    <child link="arm_left_1_link"/>
    <origin xyz="0 0.23 0.2" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="1.0" effort="45.0" velocity="2.7"/>
  </joint>
  <!-- shoulder housing (pitch); inertia: solid cylinder r 0.05, h 0.08 along y -->
  <link name="arm_left_1_link">
    <inertial>
      <origin xyz="0 0.04 0" rpy="0 0 0"/>
      <mass value="1.6"/>
      <inertia ixx="0.0018533333333333338" ixy="0" ixz="0" iyy="0.0020000000000000005" iyz="0" izz="0.0018533333333333338"/>
    </inertial>
  </link>
  <joint name="arm_left_2_joint" type="revolute">
    <parent link="arm_left_1_link"/>
    <child link="arm_left_2_link"/>
    <origin xyz="0 0.08 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.25" upper="2.4" effort="45.0" velocity="2.7"/>
  </joint>
  <!-- shoulder (roll); inertia: solid cylinder r 0.05, h 0.12 along z -->
  <link name="arm_left_2_link">
    <inertial>
      <origin xyz="0 0 -0.06" rpy="0 0 0"/>
      <mass value="1.8"/>
      <inertia ixx="0.0032850000000000002" ixy="0" ixz="0" iyy="0.0032850000000000002" iyz="0" izz="0.0022500000000000003"/>
    </inertial>
  </link>
  <joint name="arm_left_3_joint" type="revolute">
    <parent link="arm_left_2_link"/>
    <child link="arm_left_3_link"/>
    <origin xyz="0 0 -0.12" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0" upper="2.0" effort="22.0" velocity="3.7"/>
  </joint>
  <!-- upper arm (yaw); inertia: solid cylinder r 0.05, h 0.18 along z -->
  <link name="arm_left_3_link">
    <inertial>
      <origin xyz="0.01 0 -0.09" rpy="0 0 0"/>
      <mass value="2.2"/>
      <inertia ixx="0.0073149999999999995" ixy="0" ixz="0" iyy="0.0073149999999999995" iyz="0" izz="0.0027500000000000007"/>
    </inertial>
  </link>
  <joint name="arm_left_4_joint" type="revolute">
    <parent link="arm_left_3_link"/>
    <child link="arm_left_4_link"/>
    <origin xyz="0.02 0 -0.18" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.4" upper="0.0" effort="22.0" velocity="3.7"/>
  </joint>
  <!-- elbow; inertia: solid cylinder r 0.045, h 0.1 along z -->
  <link name="arm_left_4_link">
    <inertial>
      <origin xyz="-0.01 0 -0.05" rpy="0 0 0"/>
      <mass value="1.3"/>
      <inertia ixx="0.0017414583333333336" ixy="0" ixz="0" iyy="0.0017414583333333336" iyz="0" izz="0.0013162499999999999"/>
    </inertial>
  </link>
  <joint name="arm_left_5_joint" type="revolute">
    <parent link="arm_left_4_link"/>
    <child link="arm_left_5_link"/>
    <origin xyz="-0.02 0 -0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.3" upper="2.3" effort="4.0" velocity="4.5"/>
  </joint>
  <!-- forearm (yaw); inertia: solid cylinder r 0.04, h 0.16 along z -->
  <link name="arm_left_5_link">
    <inertial>
      <origin xyz="0 0 -0.08" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.0038" ixy="0" ixz="0" iyy="0.0038" iyz="0" izz="0.0011999999999999999"/>
    </inertial>
  </link>
  <joint name="arm_left_6_joint" type="revolute">
    <parent link="arm_left_5_link"/>
    <child link="arm_left_6_link"/>
    <origin xyz="0 0 -0.16" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.4" upper="1.4" effort="4.0" velocity="4.5"/>
  </joint>
  <!-- wrist (pitch); inertia: solid cylinder r 0.035, h 0.04 along z -->
  <link name="arm_left_6_link">
    <inertial>
      <origin xyz="0 0 -0.02" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.00021979166666666672" ixy="0" ixz="0" iyy="0.00021979166666666672" iyz="0" izz="0.00030625000000000004"/>
    </inertial>
  </link>
  <joint name="arm_left_7_joint" type="revolute">
    <parent link="arm_left_6_link"/>
    <child link="arm_left_7_link"/>
    <origin xyz="0 0 -0.04" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.1" upper="1.1" effort="4.0" velocity="4.5"/>
  </joint>
  <!-- hand / gripper body (wrist roll); inertia: solid box 0.05 x 0.08 x 0.12 -->
  <link name="arm_left_7_link">
    <inertial>
      <origin xyz="0 0 -0.06" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.0013866666666666665" ixy="0" ixz="0" iyy="0.0011266666666666667" iyz="0" izz="0.00059333333333333341"/>
    </inertial>
  </link>
  <joint name="arm_left_gripper_joint" type="revolute">
    <parent link="arm_left_7_link"/>
    <child link="arm_left_gripper_link"/>
    <origin xyz="0 0.02 -0.1" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.0" upper="0.0" effort="1.5" velocity="1.0"/>
  </joint>
  <!-- gripper finger; inertia: solid box 0.02 x 0.02 x 0.08 -->
  <link name="arm_left_gripper_link">
    <inertial>
      <origin xyz="0 0 -0.04" rpy="0 0 0"/>
      <mass value="0.15"/>
      <inertia ixx="8.5000000000000006e-05" ixy="0" ixz="0" iyy="8.5000000000000006e-05" iyz="0" izz="1.0000000000000001e-05"/>
    </inertial>
  </link>
  <joint name="arm_right_1_joint" type="revolute">
    <parent link="torso"/>
    <child link="arm_right_1_link"/>
    <origin xyz="0 -0.23 0.2" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="1.0" effort="45.0" velocity="2.7"/>
  </joint>
  <!-- shoulder housing (pitch); inertia: solid cylinder r 0.05, h 0.08 along y -->
  <link name="arm_right_1_link">
    <inertial>
      <origin xyz="0 -0.04 0" rpy="0 0 0"/>
      <mass value="1.6"/>
      <inertia ixx="0.0018533333333333338" ixy="0" ixz="0" iyy="0.0020000000000000005" iyz="0" izz="0.0018533333333333338"/>
    </inertial>
  </link>
  <joint name="arm_right_2_joint" type="revolute">
    <parent link="arm_right_1_link"/>
    <child link="arm_right_2_link"/>
    <origin xyz="0 -0.08 0" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.25" upper="2.4" effort="45.0" velocity="2.7"/>
  </joint>
  <!-- shoulder (roll); inertia: solid cylinder r 0.05, h 0.12 along z -->
  <link name="arm_right_2_link">
    <inertial>
      <origin xyz="0 0 -0.06" rpy="0 0 0"/>
      <mass value="1.8"/>
      <inertia ixx="0.0032850000000000002" ixy="0" ixz="0" iyy="0.0032850000000000002" iyz="0" izz="0.0022500000000000003"/>
    </inertial>
  </link>
  <joint name="arm_right_3_joint" type="revolute">
    <parent link="arm_right_2_link"/>
    <child link="arm_right_3_link"/>
    <origin xyz="0 0 -0.12" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-2.0" upper="2.0" effort="22.0" velocity="3.7"/>
  </joint>
  <!-- upper arm (yaw); inertia: solid cylinder r 0.05, h 0.18 along z -->
  <link name="arm_right_3_link">
    <inertial>
      <origin xyz="0.01 0 -0.09" rpy="0 0 0"/>
      <mass value="2.2"/>
      <inertia ixx="0.0073149999999999995" ixy="0" ixz="0" iyy="0.0073149999999999995" iyz="0" izz="0.0027500000000000007"/>
    </inertial>
  </link>
  <joint name="arm_right_4_joint" type="revolute">
    <parent link="arm_right_3_link"/>
    <child link="arm_right_4_link"/>
    <origin xyz="0.02 0 -0.18" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.4" upper="0.0" effort="22.0" velocity="3.7"/>
  </joint>
  <!-- elbow; inertia: solid cylinder r 0.045, h 0.1 along z -->
  <link name="arm_right_4_link">
    <inertial>
      <origin xyz="-0.01 0 -0.05" rpy="0 0 0"/>
      <mass value="1.3"/>
      <inertia ixx="0.0017414583333333336" ixy="0" ixz="0" iyy="0.0017414583333333336" iyz="0" izz="0.0013162499999999999"/>
    </inertial>
  </link>
  <joint name="arm_right_5_joint" type="revolute">
    <parent link="arm_right_4_link"/>
    <child link="arm_right_5_link"/>
    <origin xyz="-0.02 0 -0.1" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-2.3" upper="2.3" effort="4.0" velocity="4.5"/>
  </joint>
  <!-- forearm (yaw); inertia: solid cylinder r 0.04, h 0.16 along z -->
  <link name="arm_right_5_link">
    <inertial>
      <origin xyz="0 0 -0.08" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.0038" ixy="0" ixz="0" iyy="0.0038" iyz="0" izz="0.0011999999999999999"/>
    </inertial>
  </link>
  <joint name="arm_right_6_joint" type="revolute">
    <parent link="arm_right_5_link"/>
    <child link="arm_right_6_link"/>
    <origin xyz="0 0 -0.16" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.4" upper="1.4" effort="4.0" velocity="4.5"/>
  </joint>
  <!-- wrist (pitch); inertia: solid cylinder r 0.035, h 0.04 along z -->
  <link name="arm_right_6_link">
    <inertial>
      <origin xyz="0 0 -0.02" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.00021979166666666672" ixy="0" ixz="0" iyy="0.00021979166666666672" iyz="0" izz="0.00030625000000000004"/>
    </inertial>
  </link>
  <joint name="arm_right_7_joint" type="revolute">
    <parent link="arm_right_6_link"/>
    <child link="arm_right_7_link"/>
    <origin xyz="0 0 -0.04" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-1.1" upper="1.1" effort="4.0" velocity="4.5"/>
  </joint>
  <!-- hand / gripper body (wrist roll); inertia: solid box 0.05 x 0.08 x 0.12 -->
  <link name="arm_right_7_link">
    <inertial>
      <origin xyz="0 0 -0.06" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.0013866666666666665" ixy="0" ixz="0" iyy="0.0011266666666666667" iyz="0" izz="0.00059333333333333341"/>
    </inertial>
  </link>
  <joint name="arm_right_gripper_joint" type="revolute">
    <parent link="arm_right_7_link"/>
    <child link="arm_right_gripper_link"/>
    <origin xyz="0 -0.02 -0.1" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-1.0" upper="0.0" effort="1.5" velocity="1.0"/>
  </joint>
  <!-- gripper finger; inertia: solid box 0.02 x 0.02 x 0.08 -->
  <link name="arm_right_gripper_link">
    <inertial>
      <origin xyz="0 0 -0.04" rpy="0 0 0"/>
      <mass value="0.15"/>
      <inertia ixx="8.5000000000000006e-05" ixy="0" ixz="0" iyy="8.5000000000000006e-05" iyz="0" izz="1.0000000000000001e-05"/>
    </inertial>
  </link>
</robot>
