<?xml version="1.0"?>
<!--
  PAL TIAGo, torso lift + 7-DoF arm, fixed base: the bundled model of taskc.

  Written for taskc. The numbers (link offsets, joint axes, position limits, masses, centres of
  mass, inertias, joint damping and friction) are taken from MuJoCo Menagerie's `pal_tiago`
  model (tiago.xml, Apache-2.0; itself derived from PAL Robotics' tiago_description). Body
  orientations given there as quaternions are written here as roll-pitch-yaw; the conversion is
  exact to 1e-16.

  Velocity limits (`<limit velocity>`) and efforts (`<limit effort>`) are PAL Robotics' joint data
  for TIAGo (tiago_description, tiago_arm / tiago_torso URDF): torso 0.07 m/s, 2000 N;
  arm joints 1-2 1.95 rad/s, 43 N·m; 3-4 2.35 rad/s, 26 N·m; 5 1.95 rad/s, 3 N·m;
  6-7 1.76 rad/s, 6.6 N·m. The torso value was checked against a public copy of PAL's URDF; the
  wrist efforts (3, 6.6, 6.6) agree with Menagerie's force ranges; the arm velocities are PAL's
  values as recorded here and have not been re-checked against a copy of tiago_description.
  Newer TIAGo variants publish other (higher) arm velocities.
  Acceleration limits (`<limit acceleration>`, defined by URDF 1.2, hence version="1.2"):
  PAL publishes none for TIAGo. These are taskc's choice: the velocity limit is
  reached in 0.5 s (a_max = 2 v_max). Read them as a conservative default, not a datasheet value.

  Head and gripper are present as fixed parts (head at 0 rad, fingers at 0.04 m, open).
  Collision shapes are primitives (cylinders, boxes, capsules, spheres) sized to the
  Menagerie meshes; no mesh is used.

  Extra frames:
    wrist_ft_link           the wrist force/torque sensor's measuring frame, 46 mm past the
                            axis of arm_7_joint, where the sensor disc begins. It carries the
                            gripper, so MuJoCo's force/torque sensors on it measure everything
                            beyond the wrist.
    ee_link                 the end-effector (grasp) frame: 225.7 mm along arm_7's z axis,
                            at the depth of the fingers' centres of mass; axes as arm_7_link
                            (z points out of the gripper).

  Inertia split at the wrist: Menagerie fuses the last arm link and the gripper into one body
  (1.00276 kg). Here 0.01 kg of it stays on arm_7_link and 0.99276 kg goes to wrist_ft_link,
  both at the same centre of mass with the inertia scaled by the mass fraction, so the compound
  inertia is exactly Menagerie's.
-->
<robot name="tiago" version="1.2">

  <mujoco>
    <compiler fusestatic="false" discardvisual="true" strippath="false" angle="radian" inertiafromgeom="false"/>
  </mujoco>

  <!-- ============================ base ============================ -->
  <link name="base_link">
    <inertial>
      <origin xyz="-0.01 -0.002 0.131" rpy="0 0 0"/>
      <mass value="47.112"/>
      <inertia ixx="2.074" ixy="0" ixz="0" iyy="2.245" iyz="0" izz="0.897"/>
    </inertial>
    <collision name="base_body">
      <origin xyz="0 0 0.165" rpy="0 0 0"/>
      <geometry><cylinder radius="0.265" length="0.27"/></geometry>
    </collision>
    <collision name="torso_fixed_column">
      <origin xyz="-0.062 0 0.5685" rpy="0 0 0"/>
      <geometry><box size="0.18 0.2 0.55"/></geometry>
    </collision>
  </link>

  <!-- ============================ torso ============================ -->
  <joint name="torso_lift_joint" type="prismatic">
    <parent link="base_link"/>
    <child link="torso_lift_link"/>
    <origin xyz="-0.062 0 0.8885" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="0.35" effort="2000" velocity="0.07" acceleration="0.14"/>
    <dynamics damping="2000" friction="0"/>
  </joint>
  <link name="torso_lift_link">
    <inertial>
      <origin xyz="0.031711 -0.001004 -0.187315" rpy="0 0 0"/>
      <mass value="6.281737"/>
      <inertia ixx="0.230972" ixy="0" ixz="0" iyy="0.235034" iyz="0" izz="0.080705"/>
    </inertial>
    <collision name="torso_lift_column">
      <origin xyz="0 0 -0.2" rpy="0 0 0"/>
      <geometry><box size="0.2 0.22 0.34"/></geometry>
    </collision>
    <collision name="shoulder_housing">
      <origin xyz="0.13 0.0 -0.15" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.12"/></geometry>
    </collision>
  </link>

  <!-- ============================ head (fixed) ============================ -->
  <joint name="head_1_joint" type="fixed">
    <parent link="torso_lift_link"/>
    <child link="head_1_link"/>
    <origin xyz="0.182 0 0" rpy="0 0 0"/>
  </joint>
  <link name="head_1_link">
    <inertial>
      <origin xyz="-0.00508 0.00237 0.07229" rpy="0 0 0"/>
      <mass value="0.6222"/>
      <inertia ixx="0.00140223" ixy="0" ixz="0" iyy="0.00121968" iyz="0" izz="0.000861083"/>
    </inertial>
    <collision name="neck">
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.1"/></geometry>
    </collision>
  </link>
  <joint name="head_2_joint" type="fixed">
    <parent link="head_1_link"/>
    <child link="head_2_link"/>
    <origin xyz="0.005 0 0.098" rpy="1.5707963267948966 0 0"/>
  </joint>
  <link name="head_2_link">
    <inertial>
      <origin xyz="0.0558274 0.0609987 1.58542e-05" rpy="0 0 0"/>
      <mass value="0.88693"/>
      <inertia ixx="0.00554181" ixy="0" ixz="0" iyy="0.00436261" iyz="0" izz="0.00347586"/>
    </inertial>
    <collision name="head">
      <origin xyz="0.04 0.07 0" rpy="0 0 0"/>
      <geometry><box size="0.18 0.16 0.24"/></geometry>
    </collision>
  </link>

  <!-- ============================ arm ============================ -->
  <joint name="arm_1_joint" type="revolute">
    <parent link="torso_lift_link"/>
    <child link="arm_1_link"/>
    <origin xyz="0.15505 0.014 -0.151" rpy="0 0 -1.5707963267948966"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="2.74889" effort="43" velocity="1.95" acceleration="3.9"/>
    <dynamics damping="10" friction="1"/>
  </joint>
  <link name="arm_1_link">
    <inertial>
      <origin xyz="0.061191 -0.022397 -0.012835" rpy="0 0 0"/>
      <mass value="1.56343"/>
      <inertia ixx="0.00510233" ixy="0" ixz="0" iyy="0.00510233" iyz="0" izz="0.00510233"/>
    </inertial>
    <collision name="arm_1">
      <origin xyz="0.0625 0.00975 -0.0155" rpy="0 1.5707963267948966 0"/>
      <geometry><capsule radius="0.05" length="0.09"/></geometry>
    </collision>
  </link>

  <joint name="arm_2_joint" type="revolute">
    <parent link="arm_1_link"/>
    <child link="arm_2_link"/>
    <origin xyz="0.125 0.0195 -0.031" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5708" upper="1.09083" effort="43" velocity="1.95" acceleration="3.9"/>
    <dynamics damping="10" friction="1"/>
  </joint>
  <link name="arm_2_link">
    <inertial>
      <origin xyz="0.030432 0.000229 -0.005942" rpy="0 0 0"/>
      <mass value="1.8004"/>
      <inertia ixx="0.00437229" ixy="0" ixz="0" iyy="0.00432701" iyz="0" izz="0.0017837"/>
    </inertial>
    <collision name="arm_2">
      <origin xyz="0.045 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><capsule radius="0.05" length="0.05"/></geometry>
    </collision>
  </link>

  <joint name="arm_3_joint" type="revolute">
    <parent link="arm_2_link"/>
    <child link="arm_3_link"/>
    <origin xyz="0.0895 0 -0.0015" rpy="-1.5707963267948966 0 1.5707963267948966"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.53429" upper="1.5708" effort="26" velocity="2.35" acceleration="4.7"/>
    <dynamics damping="10" friction="1"/>
  </joint>
  <link name="arm_3_link">
    <inertial>
      <origin xyz="0.007418 -0.004361 -0.134194" rpy="0 0 0"/>
      <mass value="1.8"/>
      <inertia ixx="0.0200771" ixy="0" ixz="0" iyy="0.0196154" iyz="0" izz="0.00264853"/>
    </inertial>
    <collision name="arm_3">
      <origin xyz="0 0 -0.11" rpy="0 0 0"/>
      <geometry><capsule radius="0.05" length="0.13"/></geometry>
    </collision>
  </link>

  <joint name="arm_4_joint" type="revolute">
    <parent link="arm_3_link"/>
    <child link="arm_4_link"/>
    <origin xyz="-0.02 -0.027 -0.222" rpy="0 -1.5707963267948966 -1.5707963267948966"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.392699" upper="2.35619" effort="26" velocity="2.35" acceleration="4.7"/>
    <dynamics damping="10" friction="1"/>
  </joint>
  <link name="arm_4_link">
    <inertial>
      <origin xyz="-0.095658 0.014666 0.018133" rpy="0 0 0"/>
      <mass value="1.4327"/>
      <inertia ixx="0.002040" ixy="0" ixz="0" iyy="0.008424" iyz="0" izz="0.008686"/>
    </inertial>
    <collision name="arm_4">
      <origin xyz="-0.09 0.01 0.0135" rpy="0 1.5707963267948966 0"/>
      <geometry><capsule radius="0.045" length="0.1"/></geometry>
    </collision>
  </link>

  <joint name="arm_5_joint" type="revolute">
    <parent link="arm_4_link"/>
    <child link="arm_5_link"/>
    <origin xyz="-0.162 0.02 0.027" rpy="0 -1.5707963267948966 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0944" upper="2.0944" effort="3" velocity="1.95" acceleration="3.9"/>
    <dynamics damping="1" friction="1"/>
  </joint>
  <link name="arm_5_link">
    <inertial>
      <origin xyz="0.001078 -0.000151 -0.077173" rpy="0 0 0"/>
      <mass value="0.935914"/>
      <inertia ixx="0.00103619" ixy="0" ixz="0" iyy="0.000794527" iyz="0" izz="0.000439824"/>
    </inertial>
    <collision name="arm_5">
      <origin xyz="0 0 0.07" rpy="0 0 0"/>
      <geometry><capsule radius="0.04" length="0.09"/></geometry>
    </collision>
  </link>

  <joint name="arm_6_joint" type="revolute">
    <parent link="arm_5_link"/>
    <child link="arm_6_link"/>
    <origin xyz="0 0 0.15" rpy="0 -1.5707963267948966 -1.5707963267948966"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.41372" upper="1.41372" effort="6.6" velocity="1.76" acceleration="3.52"/>
    <dynamics damping="1" friction="1"/>
  </joint>
  <link name="arm_6_link">
    <inertial>
      <origin xyz="-0.000153 -0.003122 0.000183" rpy="0 0 0"/>
      <mass value="0.302758"/>
      <inertia ixx="3.85419e-05" ixy="0" ixz="0" iyy="3.33205e-05" iyz="0" izz="3.29226e-05"/>
    </inertial>
    <collision name="arm_6">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.04"/></geometry>
    </collision>
  </link>

  <joint name="arm_7_joint" type="revolute">
    <parent link="arm_6_link"/>
    <child link="arm_7_link"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 1.5707963267948966"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0944" upper="2.0944" effort="6.6" velocity="1.76" acceleration="3.52"/>
    <dynamics damping="1" friction="1"/>
  </joint>
  <link name="arm_7_link">
    <inertial>
      <origin xyz="-0.000173894 0.000176395 0.0817355" rpy="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="2.57698751e-05" ixy="0" ixz="0" iyy="2.25058838e-05" iyz="0" izz="7.44379513e-06"/>
    </inertial>
    <collision name="wrist_flange">
      <origin xyz="0 0 0.0225" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.045"/></geometry>
    </collision>
  </link>

  <!-- ============================ wrist F/T sensor and gripper (fixed) ============================ -->
  <joint name="wrist_ft_joint" type="fixed">
    <parent link="arm_7_link"/>
    <child link="wrist_ft_link"/>
    <origin xyz="0 0 0.046" rpy="0 0 0"/>
  </joint>
  <link name="wrist_ft_link">
    <inertial>
      <origin xyz="-0.000173894 0.000176395 0.0357355" rpy="0 0 0"/>
      <mass value="0.99276"/>
      <inertia ixx="0.00255833012" ixy="0" ixz="0" iyy="0.00223429412" iyz="0" izz="0.000738990205"/>
    </inertial>
    <collision name="ft_sensor">
      <origin xyz="0 0 0.01555" rpy="0 0 0"/>
      <geometry><cylinder radius="0.025" length="0.0311"/></geometry>
    </collision>
  </link>

  <joint name="gripper_joint" type="fixed">
    <parent link="wrist_ft_link"/>
    <child link="gripper_link"/>
    <origin xyz="0 0 0.030575" rpy="3.1415926535897931 0 -1.5707963267948966"/>
  </joint>
  <link name="gripper_link">
    <collision name="gripper_body">
      <origin xyz="0 0 -0.045" rpy="0 0 0"/>
      <geometry><box size="0.11 0.07 0.09"/></geometry>
    </collision>
  </link>

  <joint name="gripper_right_finger_joint" type="fixed">
    <parent link="gripper_link"/>
    <child link="gripper_right_finger_link"/>
    <origin xyz="0.04 0 0" rpy="0 0 0"/>
  </joint>
  <link name="gripper_right_finger_link">
    <inertial>
      <origin xyz="0.008658 0.019724 -0.149125" rpy="0 0 0"/>
      <mass value="0.107001"/>
      <inertia ixx="0.000242" ixy="0" ixz="0" iyy="0.000236" iyz="0" izz="0.000018"/>
    </inertial>
    <collision name="right_finger">
      <origin xyz="0.006 0.0 -0.14" rpy="0 0 0"/>
      <geometry><box size="0.012 0.035 0.1"/></geometry>
    </collision>
  </link>

  <joint name="gripper_left_finger_joint" type="fixed">
    <parent link="gripper_link"/>
    <child link="gripper_left_finger_link"/>
    <origin xyz="-0.04 0 0" rpy="0 0 0"/>
  </joint>
  <link name="gripper_left_finger_link">
    <inertial>
      <origin xyz="-0.008658 -0.019724 -0.149125" rpy="0 0 0"/>
      <mass value="0.107001"/>
      <inertia ixx="0.000242" ixy="0" ixz="0" iyy="0.000236" iyz="0" izz="0.000018"/>
    </inertial>
    <collision name="left_finger">
      <origin xyz="-0.006 0.0 -0.14" rpy="0 0 0"/>
      <geometry><box size="0.012 0.035 0.1"/></geometry>
    </collision>
  </link>

  <!-- ============================ end-effector frame ============================ -->
  <joint name="ee_joint" type="fixed">
    <parent link="arm_7_link"/>
    <child link="ee_link"/>
    <origin xyz="0 0 0.2257" rpy="0 0 0"/>
  </joint>
  <link name="ee_link"/>

</robot>
