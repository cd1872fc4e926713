<?xml version="1.0"?>
<!--
  mobman default robot: Mitsubishi RV-M1 (Movemaster EX) arm on a
  differential-drive platform, after Tables 1 and 2 of Mbede et al.
  Kinematics, inertias and geometry (boxes for the platform and the arm's
  base, cylinders for the arm's links, the housings their inertias are
  computed from, and for the wheels: for drawing; the mass properties are
  the <inertial> elements'); motors, gears, friction and the platform's
  rolling geometry are in rv_m1_actuation.yaml. Every value the paper does
  not give is listed with its reason in docs/robot-parameters.md.

  Frames: z up, x forward. The platform frame's origin is P0 (paper eq. 5):
  the midpoint of the drive-wheel axle, projected to the floor. The arm's
  zero configuration is straight up.
-->
<robot name="rv_m1_platform">

  <!-- Platform: 500 x 340 mm, 100 kg including drive wheels (Table 2).
       Chassis 97 kg + 2 x 1.5 kg wheels. Centre of mass at the geometric
       centre, d = 0.05 m ahead of the axle (eq. 5). -->
  <link name="platform">
    <inertial>
      <origin xyz="0.05 0 0.15" rpy="0 0 0"/>
      <mass value="97.0"/>
      <inertia ixx="1.4001" ixy="0" ixz="0" iyy="2.4863" iyz="0" izz="2.9553"/>
    </inertial>
    <collision>
      <origin xyz="0.05 0 0.18" rpy="0 0 0"/>
      <geometry><box size="0.50 0.34 0.24"/></geometry>
    </collision>
  </link>

  <link name="wheel_left">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.0026" ixy="0" ixz="0" iyy="0.0048" iyz="0" izz="0.0026"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.08" length="0.04"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.08" length="0.04"/></geometry>
    </collision>
  </link>
  <link name="wheel_right">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.0026" ixy="0" ixz="0" iyy="0.0048" iyz="0" izz="0.0026"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.08" length="0.04"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.08" length="0.04"/></geometry>
    </collision>
  </link>

  <joint name="wheel_left_joint" type="continuous">
    <parent link="platform"/>
    <child link="wheel_left"/>
    <origin xyz="0 0.16 0.08" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="12.0" velocity="10.0"/>
  </joint>
  <joint name="wheel_right_joint" type="continuous">
    <parent link="platform"/>
    <child link="wheel_right"/>
    <origin xyz="0 -0.16 0.08" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="12.0" velocity="10.0"/>
  </joint>

  <!-- RV-M1 base, 250 x 190 mm (Table 1), on the platform's top 0.10 m ahead
       of its centre. The arm weighs 19 kg in all (Table 1): base 6.0 kg,
       links 4.0, 4.0, 2.8, 1.2 and 1.0 kg. -->
  <link name="arm_base">
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <mass value="6.0"/>
      <inertia ixx="0.02305" ixy="0" ixz="0" iyy="0.03625" iyz="0" izz="0.0493"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><box size="0.25 0.19 0.10"/></geometry>
    </collision>
  </link>
  <joint name="arm_mount" type="fixed">
    <parent link="platform"/>
    <child link="arm_base"/>
    <origin xyz="0.15 0 0.30" rpy="0 0 0"/>
  </joint>

  <!-- Waist J1: 300 deg range, 120 deg/s, 300 mm to the shoulder axis. -->
  <link name="waist_link">
    <inertial>
      <origin xyz="0 0 0.12" rpy="0 0 0"/>
      <mass value="4.0"/>
      <inertia ixx="0.0256" ixy="0" ixz="0" iyy="0.0256" iyz="0" izz="0.0128"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.15" rpy="0 0 0"/>
      <geometry><cylinder radius="0.08" length="0.3"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.15" rpy="0 0 0"/>
      <geometry><cylinder radius="0.08" length="0.3"/></geometry>
    </collision>
  </link>
  <joint name="waist" type="revolute">
    <parent link="arm_base"/>
    <child link="waist_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6179939" upper="2.6179939" effort="26.0" velocity="2.0943951"/>
  </joint>

  <!-- Shoulder J2: 130 deg range (-30 to +100 deg from vertical), 72 deg/s,
       215 mm link. -->
  <link name="upper_arm">
    <inertial>
      <origin xyz="0.01 0 0.1075" rpy="0 0 0"/>
      <mass value="4.0"/>
      <inertia ixx="0.017908" ixy="0" ixz="0" iyy="0.017908" iyz="0" izz="0.005"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.1075" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.215"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.1075" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.215"/></geometry>
    </collision>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="waist_link"/>
    <child link="upper_arm"/>
    <origin xyz="0 0 0.300" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.5235988" upper="1.7453293" effort="76.0" velocity="1.2566371"/>
  </joint>

  <!-- Elbow J3: 110 deg range (0 to 110 deg), 109 deg/s, 250 mm link. -->
  <link name="forearm">
    <inertial>
      <origin xyz="0.005 0 0.125" rpy="0 0 0"/>
      <mass value="2.8"/>
      <inertia ixx="0.015703" ixy="0" ixz="0" iyy="0.015703" iyz="0" izz="0.00224"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.125" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.25"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.125" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.25"/></geometry>
    </collision>
  </link>
  <joint name="elbow" type="revolute">
    <parent link="upper_arm"/>
    <child link="forearm"/>
    <origin xyz="0 0 0.215" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.0" upper="1.9198622" effort="42.0" velocity="1.9024089"/>
  </joint>

  <!-- Wrist pitch J4: +-90 deg, 100 deg/s, 160 mm link. -->
  <link name="wrist_link">
    <inertial>
      <origin xyz="0 0.002 0.08" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.0029275" ixy="0" ixz="0" iyy="0.0029275" iyz="0" izz="0.000735"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.08" rpy="0 0 0"/>
      <geometry><cylinder radius="0.035" length="0.16"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.08" rpy="0 0 0"/>
      <geometry><cylinder radius="0.035" length="0.16"/></geometry>
    </collision>
  </link>
  <joint name="wrist_pitch" type="revolute">
    <parent link="forearm"/>
    <child link="wrist_link"/>
    <origin xyz="0 0 0.250" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5707963" upper="1.5707963" effort="21.6" velocity="1.7453293"/>
  </joint>

  <!-- Wrist roll J5: +-180 deg, 163 deg/s, 145 mm to the hand's tip. -->
  <link name="hand">
    <inertial>
      <origin xyz="0.003 0 0.0725" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.0019771" ixy="0" ixz="0" iyy="0.0019771" iyz="0" izz="0.00045"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.0725" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.145"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.0725" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.145"/></geometry>
    </collision>
  </link>
  <joint name="wrist_roll" type="revolute">
    <parent link="wrist_link"/>
    <child link="hand"/>
    <origin xyz="0 0 0.160" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.1415927" upper="3.1415927" effort="10.0" velocity="2.8448866"/>
  </joint>

</robot>
