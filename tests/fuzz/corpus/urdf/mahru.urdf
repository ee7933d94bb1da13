<?xml version="1.0"?>
<!-- Mahru-like humanoid (KIST, 2004) for Counterpoise: about 1.5 m tall, 62.7 kg, 27 moving joints.
     Mahru's own mass properties are not public: these are plausible values for a humanoid of its
     size and era (see docs/model.md). Every inertia is that of the solid box or cylinder named in
     the comment, about its centre (box: I_xx = m (b^2 + c^2) / 12; cylinder along z:
     I_xx = I_yy = m (3 r^2 + h^2) / 12, I_zz = m r^2 / 2). No meshes: dynamics only.
     Frames: x forward, y left, z up; pitch joints turn about y, roll about x, yaw about z. -->
<robot name="mahru">
  <link name="pelvis">
    <!-- box 0.20 x 0.26 x 0.14 -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="9.0"/>
      <inertia ixx="0.0654" ixy="0" ixz="0" iyy="0.0447" iyz="0" izz="0.0807"/>
    </inertial>
  </link>
  <joint name="l_hip_yaw" type="revolute">
    <parent link="pelvis"/>
    <child link="l_hip_yaw_link"/>
    <origin xyz="0 0.1 -0.07" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.8" upper="0.8" effort="120" velocity="6"/>
  </joint>
  <link name="l_hip_yaw_link">
    <!-- cylinder r 0.045, h 0.06 -->
    <inertial>
      <origin xyz="0 0 -0.03" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.00080625" ixy="0" ixz="0" iyy="0.00080625" iyz="0" izz="0.0010125"/>
    </inertial>
  </link>
  <joint name="l_hip_roll" type="revolute">
    <parent link="l_hip_yaw_link"/>
    <child link="l_hip_roll_link"/>
    <origin xyz="0 0 -0.06" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.35" upper="0.6" effort="180" velocity="6"/>
  </joint>
  <link name="l_hip_roll_link">
    <!-- box 0.10 x 0.08 x 0.08 -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.00128" ixy="0" ixz="0" iyy="0.00164" iyz="0" izz="0.00164"/>
    </inertial>
  </link>
  <joint name="l_hip_pitch" type="revolute">
    <parent link="l_hip_roll_link"/>
    <child link="l_thigh"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.8" upper="0.6" effort="200" velocity="6"/>
  </joint>
  <link name="l_thigh">
    <!-- box 0.11 x 0.11 x 0.32 -->
    <inertial>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <mass value="5.0"/>
      <inertia ixx="0.0477083" ixy="0" ixz="0" iyy="0.0477083" iyz="0" izz="0.0100833"/>
    </inertial>
  </link>
  <joint name="l_knee" type="revolute">
    <parent link="l_thigh"/>
    <child link="l_shank"/>
    <origin xyz="0 0 -0.32" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.0" upper="2.4" effort="200" velocity="7"/>
  </joint>
  <link name="l_shank">
    <!-- box 0.10 x 0.10 x 0.32 -->
    <inertial>
      <origin xyz="0 0 -0.14" rpy="0 0 0"/>
      <mass value="3.0"/>
      <inertia ixx="0.0281" ixy="0" ixz="0" iyy="0.0281" iyz="0" izz="0.005"/>
    </inertial>
  </link>
  <joint name="l_ankle_pitch" type="revolute">
    <parent link="l_shank"/>
    <child link="l_ankle_link"/>
    <origin xyz="0 0 -0.32" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.2" upper="0.8" effort="160" velocity="6"/>
  </joint>
  <link name="l_ankle_link">
    <!-- box 0.06 x 0.06 x 0.06 -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.00036" ixy="0" ixz="0" iyy="0.00036" iyz="0" izz="0.00036"/>
    </inertial>
  </link>
  <joint name="l_ankle_roll" type="revolute">
    <parent link="l_ankle_link"/>
    <child link="l_foot"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.4" upper="0.4" effort="120" velocity="6"/>
  </joint>
  <link name="l_foot">
    <!-- box 0.22 x 0.12 x 0.05, sole at z = -0.08 -->
    <inertial>
      <origin xyz="0.02 0 -0.055" rpy="0 0 0"/>
      <mass value="1.4"/>
      <inertia ixx="0.00197167" ixy="0" ixz="0" iyy="0.00593833" iyz="0" izz="0.00732667"/>
    </inertial>
  </link>
  <joint name="r_hip_yaw" type="revolute">
    <parent link="pelvis"/>
    <child link="r_hip_yaw_link"/>
    <origin xyz="0 -0.1 -0.07" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.8" upper="0.8" effort="120" velocity="6"/>
  </joint>
  <link name="r_hip_yaw_link">
    <!-- cylinder r 0.045, h 0.06 -->
    <inertial>
      <origin xyz="0 0 -0.03" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.00080625" ixy="0" ixz="0" iyy="0.00080625" iyz="0" izz="0.0010125"/>
    </inertial>
  </link>
  <joint name="r_hip_roll" type="revolute">
    <parent link="r_hip_yaw_link"/>
    <child link="r_hip_roll_link"/>
    <origin xyz="0 0 -0.06" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.35" effort="180" velocity="6"/>
  </joint>
  <link name="r_hip_roll_link">
    <!-- box 0.10 x 0.08 x 0.08 -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.00128" ixy="0" ixz="0" iyy="0.00164" iyz="0" izz="0.00164"/>
    </inertial>
  </link>
  <joint name="r_hip_pitch" type="revolute">
    <parent link="r_hip_roll_link"/>
    <child link="r_thigh"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.8" upper="0.6" effort="200" velocity="6"/>
  </joint>
  <link name="r_thigh">
    <!-- box 0.11 x 0.11 x 0.32 -->
    <inertial>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <mass value="5.0"/>
      <inertia ixx="0.0477083" ixy="0" ixz="0" iyy="0.0477083" iyz="0" izz="0.0100833"/>
    </inertial>
  </link>
  <joint name="r_knee" type="revolute">
    <parent link="r_thigh"/>
    <child link="r_shank"/>
    <origin xyz="0 0 -0.32" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.0" upper="2.4" effort="200" velocity="7"/>
  </joint>
  <link name="r_shank">
    <!-- box 0.10 x 0.10 x 0.32 -->
    <inertial>
      <origin xyz="0 0 -0.14" rpy="0 0 0"/>
      <mass value="3.0"/>
      <inertia ixx="0.0281" ixy="0" ixz="0" iyy="0.0281" iyz="0" izz="0.005"/>
    </inertial>
  </link>
  <joint name="r_ankle_pitch" type="revolute">
    <parent link="r_shank"/>
    <child link="r_ankle_link"/>
    <origin xyz="0 0 -0.32" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.2" upper="0.8" effort="160" velocity="6"/>
  </joint>
  <link name="r_ankle_link">
    <!-- box 0.06 x 0.06 x 0.06 -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.00036" ixy="0" ixz="0" iyy="0.00036" iyz="0" izz="0.00036"/>
    </inertial>
  </link>
  <joint name="r_ankle_roll" type="revolute">
    <parent link="r_ankle_link"/>
    <child link="r_foot"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.4" upper="0.4" effort="120" velocity="6"/>
  </joint>
  <link name="r_foot">
    <!-- box 0.22 x 0.12 x 0.05, sole at z = -0.08 -->
    <inertial>
      <origin xyz="0.02 0 -0.055" rpy="0 0 0"/>
      <mass value="1.4"/>
      <inertia ixx="0.00197167" ixy="0" ixz="0" iyy="0.00593833" iyz="0" izz="0.00732667"/>
    </inertial>
  </link>
  <joint name="waist_yaw" type="revolute">
    <parent link="pelvis"/>
    <child link="torso"/>
    <origin xyz="0 0 0.07" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.0" upper="1.0" effort="150" velocity="4"/>
  </joint>
  <link name="torso">
    <!-- box 0.22 x 0.34 x 0.36 -->
    <inertial>
      <origin xyz="-0.01 0 0.18" rpy="0 0 0"/>
      <mass value="16.0"/>
      <inertia ixx="0.326933" ixy="0" ixz="0" iyy="0.237333" iyz="0" izz="0.218667"/>
    </inertial>
  </link>
  <joint name="neck_yaw" type="revolute">
    <parent link="torso"/>
    <child link="neck_link"/>
    <origin xyz="0 0 0.36" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.4" upper="1.4" effort="10" velocity="5"/>
  </joint>
  <link name="neck_link">
    <!-- cylinder r 0.03, h 0.03 -->
    <inertial>
      <origin xyz="0 0 0.015" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.00012" ixy="0" ixz="0" iyy="0.00012" iyz="0" izz="0.00018"/>
    </inertial>
  </link>
  <joint name="neck_pitch" type="revolute">
    <parent link="neck_link"/>
    <child link="head"/>
    <origin xyz="0 0 0.03" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.6" upper="0.8" effort="10" velocity="5"/>
  </joint>
  <link name="head">
    <!-- box 0.16 x 0.16 x 0.20 -->
    <inertial>
      <origin xyz="0.01 0 0.1" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.0109333" ixy="0" ixz="0" iyy="0.0109333" iyz="0" izz="0.00853333"/>
    </inertial>
  </link>
  <joint name="head_top_joint" type="fixed">
    <parent link="head"/>
    <child link="head_top"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
  </joint>
  <!-- crown of the head: a massless reference frame for the robot's height -->
  <link name="head_top"/>
  <joint name="l_shoulder_pitch" type="revolute">
    <parent link="torso"/>
    <child link="l_shoulder_pitch_link"/>
    <origin xyz="0 0.21 0.3" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.0" upper="1.0" effort="80" velocity="5"/>
  </joint>
  <link name="l_shoulder_pitch_link">
    <!-- cylinder r 0.04, h 0.06 -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.00056" ixy="0" ixz="0" iyy="0.00056" iyz="0" izz="0.00064"/>
    </inertial>
  </link>
  <joint name="l_shoulder_roll" type="revolute">
    <parent link="l_shoulder_pitch_link"/>
    <child link="l_shoulder_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.2" upper="1.6" effort="80" velocity="5"/>
  </joint>
  <link name="l_shoulder_roll_link">
    <!-- cylinder r 0.04, h 0.06 -->
    <inertial>
      <origin xyz="0 0 -0.03" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.00056" ixy="0" ixz="0" iyy="0.00056" iyz="0" izz="0.00064"/>
    </inertial>
  </link>
  <joint name="l_shoulder_yaw" type="revolute">
    <parent link="l_shoulder_roll_link"/>
    <child link="l_upper_arm"/>
    <origin xyz="0 0 -0.05" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.6" upper="1.6" effort="50" velocity="5"/>
  </joint>
  <link name="l_upper_arm">
    <!-- cylinder r 0.045, h 0.20 -->
    <inertial>
      <origin xyz="0 0 -0.1" rpy="0 0 0"/>
      <mass value="1.6"/>
      <inertia ixx="0.00614333" ixy="0" ixz="0" iyy="0.00614333" iyz="0" izz="0.00162"/>
    </inertial>
  </link>
  <joint name="l_elbow" type="revolute">
    <parent link="l_upper_arm"/>
    <child link="l_forearm"/>
    <origin xyz="0 0 -0.2" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.4" upper="0.0" effort="50" velocity="5"/>
  </joint>
  <link name="l_forearm">
    <!-- cylinder r 0.04, h 0.20 -->
    <inertial>
      <origin xyz="0 0 -0.1" rpy="0 0 0"/>
      <mass value="1.1"/>
      <inertia ixx="0.00410667" ixy="0" ixz="0" iyy="0.00410667" iyz="0" izz="0.00088"/>
    </inertial>
  </link>
  <joint name="l_wrist_yaw" type="revolute">
    <parent link="l_forearm"/>
    <child link="l_wrist_link"/>
    <origin xyz="0 0 -0.22" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.6" upper="1.6" effort="15" velocity="6"/>
  </joint>
  <link name="l_wrist_link">
    <!-- cylinder r 0.035, h 0.03 -->
    <inertial>
      <origin xyz="0 0 -0.015" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.0001525" ixy="0" ixz="0" iyy="0.0001525" iyz="0" izz="0.000245"/>
    </inertial>
  </link>
  <joint name="l_wrist_pitch" type="revolute">
    <parent link="l_wrist_link"/>
    <child link="l_hand"/>
    <origin xyz="0 0 -0.03" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.2" upper="1.2" effort="15" velocity="6"/>
  </joint>
  <link name="l_hand">
    <!-- box 0.08 x 0.05 x 0.12 -->
    <inertial>
      <origin xyz="0 0 -0.06" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.000704167" ixy="0" ixz="0" iyy="0.000866667" iyz="0" izz="0.000370833"/>
    </inertial>
  </link>
  <joint name="r_shoulder_pitch" type="revolute">
    <parent link="torso"/>
    <child link="r_shoulder_pitch_link"/>
    <origin xyz="0 -0.21 0.3" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.0" upper="1.0" effort="80" velocity="5"/>
  </joint>
  <link name="r_shoulder_pitch_link">
    <!-- cylinder r 0.04, h 0.06 -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.00056" ixy="0" ixz="0" iyy="0.00056" iyz="0" izz="0.00064"/>
    </inertial>
  </link>
  <joint name="r_shoulder_roll" type="revolute">
    <parent link="r_shoulder_pitch_link"/>
    <child link="r_shoulder_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.6" upper="0.2" effort="80" velocity="5"/>
  </joint>
  <link name="r_shoulder_roll_link">
    <!-- cylinder r 0.04, h 0.06 -->
    <inertial>
      <origin xyz="0 0 -0.03" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.00056" ixy="0" ixz="0" iyy="0.00056" iyz="0" izz="0.00064"/>
    </inertial>
  </link>
  <joint name="r_shoulder_yaw" type="revolute">
    <parent link="r_shoulder_roll_link"/>
    <child link="r_upper_arm"/>
    <origin xyz="0 0 -0.05" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.6" upper="1.6" effort="50" velocity="5"/>
  </joint>
  <link name="r_upper_arm">
    <!-- cylinder r 0.045, h 0.20 -->
    <inertial>
      <origin xyz="0 0 -0.1" rpy="0 0 0"/>
      <mass value="1.6"/>
      <inertia ixx="0.00614333" ixy="0" ixz="0" iyy="0.00614333" iyz="0" izz="0.00162"/>
    </inertial>
  </link>
  <joint name="r_elbow" type="revolute">
    <parent link="r_upper_arm"/>
    <child link="r_forearm"/>
    <origin xyz="0 0 -0.2" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.4" upper="0.0" effort="50" velocity="5"/>
  </joint>
  <link name="r_forearm">
    <!-- cylinder r 0.04, h 0.20 -->
    <inertial>
      <origin xyz="0 0 -0.1" rpy="0 0 0"/>
      <mass value="1.1"/>
      <inertia ixx="0.00410667" ixy="0" ixz="0" iyy="0.00410667" iyz="0" izz="0.00088"/>
    </inertial>
  </link>
  <joint name="r_wrist_yaw" type="revolute">
    <parent link="r_forearm"/>
    <child link="r_wrist_link"/>
    <origin xyz="0 0 -0.22" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.6" upper="1.6" effort="15" velocity="6"/>
  </joint>
  <link name="r_wrist_link">
    <!-- cylinder r 0.035, h 0.03 -->
    <inertial>
      <origin xyz="0 0 -0.015" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.0001525" ixy="0" ixz="0" iyy="0.0001525" iyz="0" izz="0.000245"/>
    </inertial>
  </link>
  <joint name="r_wrist_pitch" type="revolute">
    <parent link="r_wrist_link"/>
    <child link="r_hand"/>
    <origin xyz="0 0 -0.03" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.2" upper="1.2" effort="15" velocity="6"/>
  </joint>
  <link name="r_hand">
    <!-- box 0.08 x 0.05 x 0.12 -->
    <inertial>
      <origin xyz="0 0 -0.06" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.000704167" ixy="0" ixz="0" iyy="0.000866667" iyz="0" izz="0.000370833"/>
    </inertial>
  </link>
  <joint name="basket_joint" type="fixed">
    <parent link="r_hand"/>
    <child link="basket"/>
    <origin xyz="0 -0.03 -0.17" rpy="0 0 0"/>
  </joint>
  <link name="basket">
    <!-- box 0.24 x 0.18 x 0.12 (woven basket, thin walls) -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.00195" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.00375"/>
    </inertial>
  </link>
</robot>
