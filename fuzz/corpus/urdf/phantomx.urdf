<?xml version="1.0"?>
<!--
  PhantomX AX-12 hexapod: the single robot description of this project.

  Sources and conventions (SI units throughout: m, kg, kg.m^2, rad, N.m, rad/s):
  * Kinematics: Table 1 of Beaber, Zaghloul, Kamel, Hussein, "Dynamic Modeling and Control of
    the Hexapod Robot Using Matlab SimMechanics", IMECE2018-88226 (modified DH, Craig), with
    coxa, femur, tibia lengths 0.052, 0.082, 0.140 m. Each URDF joint frame IS the DH frame of
    the link it moves: coxa frame 1 (axis z, up), femur frame 2 (alpha = +90 deg, a = coxa
    length; axis z2 is horizontal, +theta2 lifts the femur), tibia frame 3 (a = femur length),
    foot frame 4 (a = tibia length, fixed). The hip frame (frame 0) of leg k is the body frame
    turned by its mounting yaw gamma_k about z and moved to the coxa axis (the paper's Eq. 2).
  * Hip positions and mounting yaws: the published PhantomX description of the ROS package
    hexapod_ros by Kevin Ochs (github.com/KevinOchs/hexapod_ros,
    hexapod_description/params/phantomX.yaml: COXA_TO_CENTER_X/Y = +-0.120 / +-0.060 m for the
    corner legs, 0 / +-0.100 m for the middle legs, INIT_COXA_ANGLE +-45 deg), with the
    hips in the body's z = 0 plane.
  * Leg numbering (the paper's 1..6, tripods {1,3,5} and {2,4,6}, middle legs 2 and 5):
    1 LF (left front), 2 LM, 3 LR, 4 RR, 5 RM, 6 RF (right front), counter-clockwise seen
    from above. Body frame: ROS REP 103, x forward, y left, z up.
  * Inertials: Table 2 of the paper; its products of inertia are used as the tensor entries
    ixy, ixz, iyz as printed (the paper does not state their sign convention). Masses in kg; centres of gravity in m; inertia tensors
    about the centre of gravity, printed "10^-6 g.mm^2" in the paper but physically g.mm^2
    (see docs/paper-errata.md), so 1 g.mm^2 = 1e-9 kg.m^2 here. Table 2 gives the femur and
    tibia centre of gravity and inertia in a link frame with x along the link and z up at the
    zero pose (the servo bodies hang about 20 mm below the link axis). In the DH frames 2 and 3
    that frame is Rx(-90 deg): the inertial origin below carries rpy = (-pi/2, 0, 0) so that
    the Table 2 tensor entries appear unchanged, and its xyz is the Table 2 centre of gravity
    (x, y, z) written in the DH frame as (x, z, -y). The coxa's Table 2 frame is its DH frame.
  * Body: the paper's total weight of about 26 N (2.65 kg) less six legs of 0.215633 kg each
    leaves 1.356202 kg for the body; its inertia is that of a uniform 0.24 x 0.20 x 0.04 m
    box (an estimate: the paper gives none) with the centre of mass at the body origin.
  * Limits: Robotis AX-12A, 300 deg range (+-150 deg about the centre), stall torque 1.5 N.m
    at 12 V, no-load speed 59 rpm = 6.178 rad/s at 12 V.
  * Geometry: a box body, boxes along the links, and a sphere of radius 0.010 m centred on
    each foot frame legN_foot (the foot frame is the sphere's centre: on level ground it
    stands 0.010 m above the contact point).
-->
<robot name="phantomx_ax12">
  <material name="body_grey"><color rgba="0.25 0.25 0.28 1"/></material>
  <material name="servo_black"><color rgba="0.08 0.08 0.08 1"/></material>
  <material name="bracket_silver"><color rgba="0.75 0.75 0.78 1"/></material>
  <material name="foot_red"><color rgba="0.80 0.15 0.10 1"/></material>

  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.356202"/>
      <inertia ixx="0.00470150027" ixy="0" ixz="0" iyy="0.00669059653" iyz="0" izz="0.0110304429"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.24 0.20 0.04"/></geometry>
      <material name="body_grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.24 0.20 0.04"/></geometry>
    </collision>
  </link>

  <!-- ===== leg 1 (LF) ===== -->
  <joint name="leg1_coxa_joint" type="revolute">
    <parent link="base_link"/>
    <child link="leg1_coxa"/>
    <origin xyz="0.12 0.06 0" rpy="0 0 0.7853981633974483"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6179938779914944" upper="2.6179938779914944" effort="1.5" velocity="6.178465"/>
  </joint>
  <link name="leg1_coxa">
    <inertial>
      <origin xyz="0.0265 0.000001 0.000001" rpy="0 0 0"/>
      <mass value="0.021931"/>
      <inertia ixx="8.6336e-06" ixy="-4.0e-11" ixz="4.0e-11" iyy="9.4965e-06" iyz="0" izz="9.4965e-06"/>
    </inertial>
    <visual>
      <origin xyz="0.026 0 0" rpy="0 0 0"/>
      <geometry><box size="0.052 0.032 0.036"/></geometry>
      <material name="bracket_silver"/>
    </visual>
    <collision>
      <origin xyz="0.026 0 0" rpy="0 0 0"/>
      <geometry><box size="0.052 0.032 0.036"/></geometry>
    </collision>
  </link>
  <joint name="leg1_femur_joint" type="revolute">
    <parent link="leg1_coxa"/>
    <child link="leg1_femur"/>
    <origin xyz="0.052 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6179938779914944" upper="2.6179938779914944" effort="1.5" velocity="6.178465"/>
  </joint>
  <link name="leg1_femur">
    <inertial>
      <origin xyz="0.0415 -0.020076 0.000035" rpy="-1.5707963267948966 0 0"/>
      <mass value="0.120017"/>
      <inertia ixx="1.98195e-05" ixy="-1.937e-09" ixz="-2.94e-10" iyy="1.270283e-04" iyz="-7.34e-10" izz="1.208394e-04"/>
    </inertial>
    <visual>
      <origin xyz="0.041 0 0" rpy="0 0 0"/>
      <geometry><box size="0.082 0.024 0.032"/></geometry>
      <material name="servo_black"/>
    </visual>
    <collision>
      <origin xyz="0.041 0 0" rpy="0 0 0"/>
      <geometry><box size="0.082 0.024 0.032"/></geometry>
    </collision>
  </link>
  <joint name="leg1_tibia_joint" type="revolute">
    <parent link="leg1_femur"/>
    <child link="leg1_tibia"/>
    <origin xyz="0.082 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6179938779914944" upper="2.6179938779914944" effort="1.5" velocity="6.178465"/>
  </joint>
  <link name="leg1_tibia">
    <inertial>
      <origin xyz="0.075816 -0.021392 0.001747" rpy="-1.5707963267948966 0 0"/>
      <mass value="0.073685"/>
      <inertia ixx="3.10762e-05" ixy="-1.832e-09" ixz="2.54103e-07" iyy="2.33156e-04" iyz="-7.34e-10" izz="2.10833e-04"/>
    </inertial>
    <visual>
      <origin xyz="0.065 0 0" rpy="0 0 0"/>
      <geometry><box size="0.130 0.020 0.024"/></geometry>
      <material name="servo_black"/>
    </visual>
    <collision>
      <origin xyz="0.065 0 0" rpy="0 0 0"/>
      <geometry><box size="0.130 0.020 0.024"/></geometry>
    </collision>
  </link>
  <joint name="leg1_foot_joint" type="fixed">
    <parent link="leg1_tibia"/>
    <child link="leg1_foot"/>
    <origin xyz="0.14 0 0" rpy="0 0 0"/>
  </joint>
  <link name="leg1_foot">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.010"/></geometry>
      <material name="foot_red"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.010"/></geometry>
    </collision>
  </link>

  <!-- ===== leg 2 (LM) ===== -->
  <joint name="leg2_coxa_joint" type="revolute">
    <parent link="base_link"/>
    <child link="leg2_coxa"/>
    <origin xyz="0 0.1 0" rpy="0 0 1.5707963267948966"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6179938779914944" upper="2.6179938779914944" effort="1.5" velocity="6.178465"/>
  </joint>
  <link name="leg2_coxa">
    <inertial>
      <origin xyz="0.0265 0.000001 0.000001" rpy="0 0 0"/>
      <mass value="0.021931"/>
      <inertia ixx="8.6336e-06" ixy="-4.0e-11" ixz="4.0e-11" iyy="9.4965e-06" iyz="0" izz="9.4965e-06"/>
    </inertial>
    <visual>
      <origin xyz="0.026 0 0" rpy="0 0 0"/>
      <geometry><box size="0.052 0.032 0.036"/></geometry>
      <material name="bracket_silver"/>
    </visual>
    <collision>
      <origin xyz="0.026 0 0" rpy="0 0 0"/>
      <geometry><box size="0.052 0.032 0.036"/></geometry>
    </collision>
  </link>
  <joint name="leg2_femur_joint" type="revolute">
    <parent link="leg2_coxa"/>
    <child link="leg2_femur"/>
    <origin xyz="0.052 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6179938779914944" upper="2.6179938779914944" effort="1.5" velocity="6.178465"/>
  </joint>
  <link name="leg2_femur">
    <inertial>
      <origin xyz="0.0415 -0.020076 0.000035" rpy="-1.5707963267948966 0 0"/>
      <mass value="0.120017"/>
      <inertia ixx="1.98195e-05" ixy="-1.937e-09" ixz="-2.94e-10" iyy="1.270283e-04" iyz="-7.34e-10" izz="1.208394e-04"/>
    </inertial>
    <visual>
      <origin xyz="0.041 0 0" rpy="0 0 0"/>
      <geometry><box size="0.082 0.024 0.032"/></geometry>
      <material name="servo_black"/>
    </visual>
    <collision>
      <origin xyz="0.041 0 0" rpy="0 0 0"/>
      <geometry><box size="0.082 0.024 0.032"/></geometry>
    </collision>
  </link>
  <joint name="leg2_tibia_joint" type="revolute">
    <parent link="leg2_femur"/>
    <child link="leg2_tibia"/>
    <origin xyz="0.082 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6179938779914944" upper="2.6179938779914944" effort="1.5" velocity="6.178465"/>
  </joint>
  <link name="leg2_tibia">
    <inertial>
      <origin xyz="0.075816 -0.021392 0.001747" rpy="-1.5707963267948966 0 0"/>
      <mass value="0.073685"/>
      <inertia ixx="3.10762e-05" ixy="-1.832e-09" ixz="2.54103e-07" iyy="2.33156e-04" iyz="-7.34e-10" izz="2.10833e-04"/>
    </inertial>
    <visual>
      <origin xyz="0.065 0 0" rpy="0 0 0"/>
      <geometry><box size="0.130 0.020 0.024"/></geometry>
      <material name="servo_black"/>
    </visual>
    <collision>
      <origin xyz="0.065 0 0" rpy="0 0 0"/>
      <geometry><box size="0.130 0.020 0.024"/></geometry>
    </collision>
  </link>
  <joint name="leg2_foot_joint" type="fixed">
    <parent link="leg2_tibia"/>
    <child link="leg2_foot"/>
    <origin xyz="0.14 0 0" rpy="0 0 0"/>
  </joint>
  <link name="leg2_foot">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.010"/></geometry>
      <material name="foot_red"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.010"/></geometry>
    </collision>
  </link>

  <!-- ===== leg 3 (LR) ===== -->
  <joint name="leg3_coxa_joint" type="revolute">
    <parent link="base_link"/>
    <child link="leg3_coxa"/>
    <origin xyz="-0.12 0.06 0" rpy="0 0 2.356194490192345"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6179938779914944" upper="2.6179938779914944" effort="1.5" velocity="6.178465"/>
  </joint>
  <link name="leg3_coxa">
    <inertial>
      <origin xyz="0.0265 0.000001 0.000001" rpy="0 0 0"/>
      <mass value="0.021931"/>
      <inertia ixx="8.6336e-06" ixy="-4.0e-11" ixz="4.0e-11" iyy="9.4965e-06" iyz="0" izz="9.4965e-06"/>
    </inertial>
    <visual>
      <origin xyz="0.026 0 0" rpy="0 0 0"/>
      <geometry><box size="0.052 0.032 0.036"/></geometry>
      <material name="bracket_silver"/>
    </visual>
    <collision>
      <origin xyz="0.026 0 0" rpy="0 0 0"/>
      <geometry><box size="0.052 0.032 0.036"/></geometry>
    </collision>
  </link>
  <joint name="leg3_femur_joint" type="revolute">
    <parent link="leg3_coxa"/>
    <child link="leg3_femur"/>
    <origin xyz="0.052 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6179938779914944" upper="2.6179938779914944" effort="1.5" velocity="6.178465"/>
  </joint>
  <link name="leg3_femur">
    <inertial>
      <origin xyz="0.0415 -0.020076 0.000035" rpy="-1.5707963267948966 0 0"/>
      <mass value="0.120017"/>
      <inertia ixx="1.98195e-05" ixy="-1.937e-09" ixz="-2.94e-10" iyy="1.270283e-04" iyz="-7.34e-10" izz="1.208394e-04"/>
    </inertial>
    <visual>
      <origin xyz="0.041 0 0" rpy="0 0 0"/>
      <geometry><box size="0.082 0.024 0.032"/></geometry>
      <material name="servo_black"/>
    </visual>
    <collision>
      <origin xyz="0.041 0 0" rpy="0 0 0"/>
      <geometry><box size="0.082 0.024 0.032"/></geometry>
    </collision>
  </link>
  <joint name="leg3_tibia_joint" type="revolute">
    <parent link="leg3_femur"/>
    <child link="leg3_tibia"/>
    <origin xyz="0.082 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6179938779914944" upper="2.6179938779914944" effort="1.5" velocity="6.178465"/>
  </joint>
  <link name="leg3_tibia">
    <inertial>
      <origin xyz="0.075816 -0.021392 0.001747" rpy="-1.5707963267948966 0 0"/>
      <mass value="0.073685"/>
      <inertia ixx="3.10762e-05" ixy="-1.832e-09" ixz="2.54103e-07" iyy="2.33156e-04" iyz="-7.34e-10" izz="2.10833e-04"/>
    </inertial>
    <visual>
      <origin xyz="0.065 0 0" rpy="0 0 0"/>
      <geometry><box size="0.130 0.020 0.024"/></geometry>
      <material name="servo_black"/>
    </visual>
    <collision>
      <origin xyz="0.065 0 0" rpy="0 0 0"/>
      <geometry><box size="0.130 0.020 0.024"/></geometry>
    </collision>
  </link>
  <joint name="leg3_foot_joint" type="fixed">
    <parent link="leg3_tibia"/>
    <child link="leg3_foot"/>
    <origin xyz="0.14 0 0" rpy="0 0 0"/>
  </joint>
  <link name="leg3_foot">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.010"/></geometry>
      <material name="foot_red"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.010"/></geometry>
    </collision>
  </link>

  <!-- ===== leg 4 (RR) ===== -->
  <joint name="leg4_coxa_joint" type="revolute">
    <parent link="base_link"/>
    <child link="leg4_coxa"/>
    <origin xyz="-0.12 -0.06 0" rpy="0 0 -2.356194490192345"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6179938779914944" upper="2.6179938779914944" effort="1.5" velocity="6.178465"/>
  </joint>
  <link name="leg4_coxa">
    <inertial>
      <origin xyz="0.0265 0.000001 0.000001" rpy="0 0 0"/>
      <mass value="0.021931"/>
      <inertia ixx="8.6336e-06" ixy="-4.0e-11" ixz="4.0e-11" iyy="9.4965e-06" iyz="0" izz="9.4965e-06"/>
    </inertial>
    <visual>
      <origin xyz="0.026 0 0" rpy="0 0 0"/>
      <geometry><box size="0.052 0.032 0.036"/></geometry>
      <material name="bracket_silver"/>
    </visual>
    <collision>
      <origin xyz="0.026 0 0" rpy="0 0 0"/>
      <geometry><box size="0.052 0.032 0.036"/></geometry>
    </collision>
  </link>
  <joint name="leg4_femur_joint" type="revolute">
    <parent link="leg4_coxa"/>
    <child link="leg4_femur"/>
    <origin xyz="0.052 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6179938779914944" upper="2.6179938779914944" effort="1.5" velocity="6.178465"/>
  </joint>
  <link name="leg4_femur">
    <inertial>
      <origin xyz="0.0415 -0.020076 0.000035" rpy="-1.5707963267948966 0 0"/>
      <mass value="0.120017"/>
      <inertia ixx="1.98195e-05" ixy="-1.937e-09" ixz="-2.94e-10" iyy="1.270283e-04" iyz="-7.34e-10" izz="1.208394e-04"/>
    </inertial>
    <visual>
      <origin xyz="0.041 0 0" rpy="0 0 0"/>
      <geometry><box size="0.082 0.024 0.032"/></geometry>
      <material name="servo_black"/>
    </visual>
    <collision>
      <origin xyz="0.041 0 0" rpy="0 0 0"/>
      <geometry><box size="0.082 0.024 0.032"/></geometry>
    </collision>
  </link>
  <joint name="leg4_tibia_joint" type="revolute">
    <parent link="leg4_femur"/>
    <child link="leg4_tibia"/>
    <origin xyz="0.082 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6179938779914944" upper="2.6179938779914944" effort="1.5" velocity="6.178465"/>
  </joint>
  <link name="leg4_tibia">
    <inertial>
      <origin xyz="0.075816 -0.021392 0.001747" rpy="-1.5707963267948966 0 0"/>
      <mass value="0.073685"/>
      <inertia ixx="3.10762e-05" ixy="-1.832e-09" ixz="2.54103e-07" iyy="2.33156e-04" iyz="-7.34e-10" izz="2.10833e-04"/>
    </inertial>
    <visual>
      <origin xyz="0.065 0 0" rpy="0 0 0"/>
      <geometry><box size="0.130 0.020 0.024"/></geometry>
      <material name="servo_black"/>
    </visual>
    <collision>
      <origin xyz="0.065 0 0" rpy="0 0 0"/>
      <geometry><box size="0.130 0.020 0.024"/></geometry>
    </collision>
  </link>
  <joint name="leg4_foot_joint" type="fixed">
    <parent link="leg4_tibia"/>
    <child link="leg4_foot"/>
    <origin xyz="0.14 0 0" rpy="0 0 0"/>
  </joint>
  <link name="leg4_foot">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.010"/></geometry>
      <material name="foot_red"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.010"/></geometry>
    </collision>
  </link>

  <!-- ===== leg 5 (RM) ===== -->
  <joint name="leg5_coxa_joint" type="revolute">
    <parent link="base_link"/>
    <child link="leg5_coxa"/>
    <origin xyz="0 -0.1 0" rpy="0 0 -1.5707963267948966"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6179938779914944" upper="2.6179938779914944" effort="1.5" velocity="6.178465"/>
  </joint>
  <link name="leg5_coxa">
    <inertial>
      <origin xyz="0.0265 0.000001 0.000001" rpy="0 0 0"/>
      <mass value="0.021931"/>
      <inertia ixx="8.6336e-06" ixy="-4.0e-11" ixz="4.0e-11" iyy="9.4965e-06" iyz="0" izz="9.4965e-06"/>
    </inertial>
    <visual>
      <origin xyz="0.026 0 0" rpy="0 0 0"/>
      <geometry><box size="0.052 0.032 0.036"/></geometry>
      <material name="bracket_silver"/>
    </visual>
    <collision>
      <origin xyz="0.026 0 0" rpy="0 0 0"/>
      <geometry><box size="0.052 0.032 0.036"/></geometry>
    </collision>
  </link>
  <joint name="leg5_femur_joint" type="revolute">
    <parent link="leg5_coxa"/>
    <child link="leg5_femur"/>
    <origin xyz="0.052 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6179938779914944" upper="2.6179938779914944" effort="1.5" velocity="6.178465"/>
  </joint>
  <link name="leg5_femur">
    <inertial>
      <origin xyz="0.0415 -0.020076 0.000035" rpy="-1.5707963267948966 0 0"/>
      <mass value="0.120017"/>
      <inertia ixx="1.98195e-05" ixy="-1.937e-09" ixz="-2.94e-10" iyy="1.270283e-04" iyz="-7.34e-10" izz="1.208394e-04"/>
    </inertial>
    <visual>
      <origin xyz="0.041 0 0" rpy="0 0 0"/>
      <geometry><box size="0.082 0.024 0.032"/></geometry>
      <material name="servo_black"/>
    </visual>
    <collision>
      <origin xyz="0.041 0 0" rpy="0 0 0"/>
      <geometry><box size="0.082 0.024 0.032"/></geometry>
    </collision>
  </link>
  <joint name="leg5_tibia_joint" type="revolute">
    <parent link="leg5_femur"/>
    <child link="leg5_tibia"/>
    <origin xyz="0.082 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6179938779914944" upper="2.6179938779914944" effort="1.5" velocity="6.178465"/>
  </joint>
  <link name="leg5_tibia">
    <inertial>
      <origin xyz="0.075816 -0.021392 0.001747" rpy="-1.5707963267948966 0 0"/>
      <mass value="0.073685"/>
      <inertia ixx="3.10762e-05" ixy="-1.832e-09" ixz="2.54103e-07" iyy="2.33156e-04" iyz="-7.34e-10" izz="2.10833e-04"/>
    </inertial>
    <visual>
      <origin xyz="0.065 0 0" rpy="0 0 0"/>
      <geometry><box size="0.130 0.020 0.024"/></geometry>
      <material name="servo_black"/>
    </visual>
    <collision>
      <origin xyz="0.065 0 0" rpy="0 0 0"/>
      <geometry><box size="0.130 0.020 0.024"/></geometry>
    </collision>
  </link>
  <joint name="leg5_foot_joint" type="fixed">
    <parent link="leg5_tibia"/>
    <child link="leg5_foot"/>
    <origin xyz="0.14 0 0" rpy="0 0 0"/>
  </joint>
  <link name="leg5_foot">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.010"/></geometry>
      <material name="foot_red"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.010"/></geometry>
    </collision>
  </link>

  <!-- ===== leg 6 (RF) ===== -->
  <joint name="leg6_coxa_joint" type="revolute">
    <parent link="base_link"/>
    <child link="leg6_coxa"/>
    <origin xyz="0.12 -0.06 0" rpy="0 0 -0.7853981633974483"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6179938779914944" upper="2.6179938779914944" effort="1.5" velocity="6.178465"/>
  </joint>
  <link name="leg6_coxa">
    <inertial>
      <origin xyz="0.0265 0.000001 0.000001" rpy="0 0 0"/>
      <mass value="0.021931"/>
      <inertia ixx="8.6336e-06" ixy="-4.0e-11" ixz="4.0e-11" iyy="9.4965e-06" iyz="0" izz="9.4965e-06"/>
    </inertial>
    <visual>
      <origin xyz="0.026 0 0" rpy="0 0 0"/>
      <geometry><box size="0.052 0.032 0.036"/></geometry>
      <material name="bracket_silver"/>
    </visual>
    <collision>
      <origin xyz="0.026 0 0" rpy="0 0 0"/>
      <geometry><box size="0.052 0.032 0.036"/></geometry>
    </collision>
  </link>
  <joint name="leg6_femur_joint" type="revolute">
    <parent link="leg6_coxa"/>
    <child link="leg6_femur"/>
    <origin xyz="0.052 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6179938779914944" upper="2.6179938779914944" effort="1.5" velocity="6.178465"/>
  </joint>
  <link name="leg6_femur">
    <inertial>
      <origin xyz="0.0415 -0.020076 0.000035" rpy="-1.5707963267948966 0 0"/>
      <mass value="0.120017"/>
      <inertia ixx="1.98195e-05" ixy="-1.937e-09" ixz="-2.94e-10" iyy="1.270283e-04" iyz="-7.34e-10" izz="1.208394e-04"/>
    </inertial>
    <visual>
      <origin xyz="0.041 0 0" rpy="0 0 0"/>
      <geometry><box size="0.082 0.024 0.032"/></geometry>
      <material name="servo_black"/>
    </visual>
    <collision>
      <origin xyz="0.041 0 0" rpy="0 0 0"/>
      <geometry><box size="0.082 0.024 0.032"/></geometry>
    </collision>
  </link>
  <joint name="leg6_tibia_joint" type="revolute">
    <parent link="leg6_femur"/>
    <child link="leg6_tibia"/>
    <origin xyz="0.082 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6179938779914944" upper="2.6179938779914944" effort="1.5" velocity="6.178465"/>
  </joint>
  <link name="leg6_tibia">
    <inertial>
      <origin xyz="0.075816 -0.021392 0.001747" rpy="-1.5707963267948966 0 0"/>
      <mass value="0.073685"/>
      <inertia ixx="3.10762e-05" ixy="-1.832e-09" ixz="2.54103e-07" iyy="2.33156e-04" iyz="-7.34e-10" izz="2.10833e-04"/>
    </inertial>
    <visual>
      <origin xyz="0.065 0 0" rpy="0 0 0"/>
      <geometry><box size="0.130 0.020 0.024"/></geometry>
      <material name="servo_black"/>
    </visual>
    <collision>
      <origin xyz="0.065 0 0" rpy="0 0 0"/>
      <geometry><box size="0.130 0.020 0.024"/></geometry>
    </collision>
  </link>
  <joint name="leg6_foot_joint" type="fixed">
    <parent link="leg6_tibia"/>
    <child link="leg6_foot"/>
    <origin xyz="0.14 0 0" rpy="0 0 0"/>
  </joint>
  <link name="leg6_foot">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.010"/></geometry>
      <material name="foot_red"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.010"/></geometry>
    </collision>
  </link>
</robot>
