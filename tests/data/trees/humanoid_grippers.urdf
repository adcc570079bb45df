<?xml version="1.0"?>
<!-- Test-only model; see make_mimic_models.py. -->
<robot name="humanoid_grippers">
  <link name="pelvis">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="8"/>
      <inertia ixx="0.08" iyy="0.08" izz="0.08" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="l_hip_yaw_link">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="2"/>
      <inertia ixx="0.02" iyy="0.02" izz="0.02" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="l_hip_yaw" type="revolute">
    <origin xyz="0 0.09 -0.05" rpy="0 0 0"/>
    <parent link="pelvis"/>
    <child link="l_hip_yaw_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="80.0" velocity="2.0"/>
  </joint>
  <link name="l_hip_roll_link">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="2"/>
      <inertia ixx="0.02" iyy="0.02" izz="0.02" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="l_hip_roll" type="revolute">
    <origin xyz="0 0 -0.06" rpy="0 0 0"/>
    <parent link="l_hip_yaw_link"/>
    <child link="l_hip_roll_link"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2.9" upper="2.9" effort="80.0" velocity="2.0"/>
  </joint>
  <link name="l_hip_pitch_link">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="2"/>
      <inertia ixx="0.02" iyy="0.02" izz="0.02" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="l_hip_pitch" type="revolute">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="l_hip_roll_link"/>
    <child link="l_hip_pitch_link"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.9" upper="2.9" effort="80.0" velocity="2.0"/>
  </joint>
  <link name="l_knee_link">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="2"/>
      <inertia ixx="0.02" iyy="0.02" izz="0.02" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="l_knee" type="revolute">
    <origin xyz="0 0 -0.38" rpy="0 0 0"/>
    <parent link="l_hip_pitch_link"/>
    <child link="l_knee_link"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.9" upper="2.9" effort="80.0" velocity="2.0"/>
  </joint>
  <link name="l_ankle_pitch_link">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="2"/>
      <inertia ixx="0.02" iyy="0.02" izz="0.02" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="l_ankle_pitch" type="revolute">
    <origin xyz="0 0 -0.36" rpy="0 0 0"/>
    <parent link="l_knee_link"/>
    <child link="l_ankle_pitch_link"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.9" upper="2.9" effort="80.0" velocity="2.0"/>
  </joint>
  <link name="l_ankle_roll_link">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="2"/>
      <inertia ixx="0.02" iyy="0.02" izz="0.02" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="l_ankle_roll" type="revolute">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="l_ankle_pitch_link"/>
    <child link="l_ankle_roll_link"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2.9" upper="2.9" effort="80.0" velocity="2.0"/>
  </joint>
  <link name="l_foot">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="0.8"/>
      <inertia ixx="0.008" iyy="0.008" izz="0.008" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="l_foot_joint" type="fixed">
    <origin xyz="0.04 0 -0.05" rpy="0 0 0"/>
    <parent link="l_ankle_roll_link"/>
    <child link="l_foot"/>
  </joint>
  <link name="r_hip_yaw_link">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="2"/>
      <inertia ixx="0.02" iyy="0.02" izz="0.02" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="r_hip_yaw" type="revolute">
    <origin xyz="0 -0.09 -0.05" rpy="0 0 0"/>
    <parent link="pelvis"/>
    <child link="r_hip_yaw_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="80.0" velocity="2.0"/>
  </joint>
  <link name="r_hip_roll_link">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="2"/>
      <inertia ixx="0.02" iyy="0.02" izz="0.02" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="r_hip_roll" type="revolute">
    <origin xyz="0 0 -0.06" rpy="0 0 0"/>
    <parent link="r_hip_yaw_link"/>
    <child link="r_hip_roll_link"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2.9" upper="2.9" effort="80.0" velocity="2.0"/>
  </joint>
  <link name="r_hip_pitch_link">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="2"/>
      <inertia ixx="0.02" iyy="0.02" izz="0.02" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="r_hip_pitch" type="revolute">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="r_hip_roll_link"/>
    <child link="r_hip_pitch_link"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.9" upper="2.9" effort="80.0" velocity="2.0"/>
  </joint>
  <link name="r_knee_link">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="2"/>
      <inertia ixx="0.02" iyy="0.02" izz="0.02" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="r_knee" type="revolute">
    <origin xyz="0 0 -0.38" rpy="0 0 0"/>
    <parent link="r_hip_pitch_link"/>
    <child link="r_knee_link"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.9" upper="2.9" effort="80.0" velocity="2.0"/>
  </joint>
  <link name="r_ankle_pitch_link">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="2"/>
      <inertia ixx="0.02" iyy="0.02" izz="0.02" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="r_ankle_pitch" type="revolute">
    <origin xyz="0 0 -0.36" rpy="0 0 0"/>
    <parent link="r_knee_link"/>
    <child link="r_ankle_pitch_link"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.9" upper="2.9" effort="80.0" velocity="2.0"/>
  </joint>
  <link name="r_ankle_roll_link">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="2"/>
      <inertia ixx="0.02" iyy="0.02" izz="0.02" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="r_ankle_roll" type="revolute">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="r_ankle_pitch_link"/>
    <child link="r_ankle_roll_link"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2.9" upper="2.9" effort="80.0" velocity="2.0"/>
  </joint>
  <link name="r_foot">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="0.8"/>
      <inertia ixx="0.008" iyy="0.008" izz="0.008" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="r_foot_joint" type="fixed">
    <origin xyz="0.04 0 -0.05" rpy="0 0 0"/>
    <parent link="r_ankle_roll_link"/>
    <child link="r_foot"/>
  </joint>
  <link name="waist_yaw_link">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="6"/>
      <inertia ixx="0.06" iyy="0.06" izz="0.06" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="waist_yaw" type="revolute">
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <parent link="pelvis"/>
    <child link="waist_yaw_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="80.0" velocity="2.0"/>
  </joint>
  <link name="waist_pitch_link">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="6"/>
      <inertia ixx="0.06" iyy="0.06" izz="0.06" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="waist_pitch" type="revolute">
    <origin xyz="0 0 0.12" rpy="0 0 0"/>
    <parent link="waist_yaw_link"/>
    <child link="waist_pitch_link"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.9" upper="2.9" effort="80.0" velocity="2.0"/>
  </joint>
  <link name="neck_yaw_link">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="0.8"/>
      <inertia ixx="0.008" iyy="0.008" izz="0.008" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="neck_yaw" type="revolute">
    <origin xyz="0 0 0.35" rpy="0 0 0"/>
    <parent link="waist_pitch_link"/>
    <child link="neck_yaw_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="80.0" velocity="2.0"/>
  </joint>
  <link name="neck_pitch_link">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="0.8"/>
      <inertia ixx="0.008" iyy="0.008" izz="0.008" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="neck_pitch" type="revolute">
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
    <parent link="neck_yaw_link"/>
    <child link="neck_pitch_link"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.9" upper="2.9" effort="80.0" velocity="2.0"/>
  </joint>
  <link name="head_camera"/>
  <joint name="head_camera_joint" type="fixed">
    <origin xyz="0.08 0 0.1" rpy="-1.5707963267948966 0 -1.5707963267948966"/>
    <parent link="neck_pitch_link"/>
    <child link="head_camera"/>
  </joint>
  <link name="l_shoulder_pitch_link">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="1.2"/>
      <inertia ixx="0.012" iyy="0.012" izz="0.012" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="l_shoulder_pitch" type="revolute">
    <origin xyz="0 0.2 0.3" rpy="0.2 0 0"/>
    <parent link="waist_pitch_link"/>
    <child link="l_shoulder_pitch_link"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.9" upper="2.9" effort="80.0" velocity="2.0"/>
  </joint>
  <link name="l_shoulder_roll_link">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="1.2"/>
      <inertia ixx="0.012" iyy="0.012" izz="0.012" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="l_shoulder_roll" type="revolute">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="l_shoulder_pitch_link"/>
    <child link="l_shoulder_roll_link"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2.9" upper="2.9" effort="80.0" velocity="2.0"/>
  </joint>
  <link name="l_shoulder_yaw_link">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="1.2"/>
      <inertia ixx="0.012" iyy="0.012" izz="0.012" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="l_shoulder_yaw" type="revolute">
    <origin xyz="0 0 -0.12" rpy="0 0 0"/>
    <parent link="l_shoulder_roll_link"/>
    <child link="l_shoulder_yaw_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="80.0" velocity="2.0"/>
  </joint>
  <link name="l_elbow_link">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="1.2"/>
      <inertia ixx="0.012" iyy="0.012" izz="0.012" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="l_elbow" type="revolute">
    <origin xyz="0 0 -0.16" rpy="0 0 0"/>
    <parent link="l_shoulder_yaw_link"/>
    <child link="l_elbow_link"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.9" upper="2.9" effort="80.0" velocity="2.0"/>
  </joint>
  <link name="l_wrist_yaw_link">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="1.2"/>
      <inertia ixx="0.012" iyy="0.012" izz="0.012" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="l_wrist_yaw" type="revolute">
    <origin xyz="0 0 -0.1" rpy="0 0 0"/>
    <parent link="l_elbow_link"/>
    <child link="l_wrist_yaw_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="80.0" velocity="2.0"/>
  </joint>
  <link name="l_wrist_pitch_link">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="1.2"/>
      <inertia ixx="0.012" iyy="0.012" izz="0.012" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="l_wrist_pitch" type="revolute">
    <origin xyz="0 0 -0.14" rpy="0 0 0"/>
    <parent link="l_wrist_yaw_link"/>
    <child link="l_wrist_pitch_link"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.9" upper="2.9" effort="80.0" velocity="2.0"/>
  </joint>
  <link name="l_wrist_roll_link">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="1.2"/>
      <inertia ixx="0.012" iyy="0.012" izz="0.012" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="l_wrist_roll" type="revolute">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="l_wrist_pitch_link"/>
    <child link="l_wrist_roll_link"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2.9" upper="2.9" effort="80.0" velocity="2.0"/>
  </joint>
  <link name="l_hand">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="0.4"/>
      <inertia ixx="0.004" iyy="0.004" izz="0.004" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="l_hand_joint" type="fixed">
    <origin xyz="0 0 -0.06" rpy="0 0 0"/>
    <parent link="l_wrist_roll_link"/>
    <child link="l_hand"/>
  </joint>
  <link name="r_shoulder_pitch_link">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="1.2"/>
      <inertia ixx="0.012" iyy="0.012" izz="0.012" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="r_shoulder_pitch" type="revolute">
    <origin xyz="0 -0.2 0.3" rpy="-0.2 0 0"/>
    <parent link="waist_pitch_link"/>
    <child link="r_shoulder_pitch_link"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.9" upper="2.9" effort="80.0" velocity="2.0"/>
  </joint>
  <link name="r_shoulder_roll_link">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="1.2"/>
      <inertia ixx="0.012" iyy="0.012" izz="0.012" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="r_shoulder_roll" type="revolute">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="r_shoulder_pitch_link"/>
    <child link="r_shoulder_roll_link"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2.9" upper="2.9" effort="80.0" velocity="2.0"/>
  </joint>
  <link name="r_shoulder_yaw_link">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="1.2"/>
      <inertia ixx="0.012" iyy="0.012" izz="0.012" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="r_shoulder_yaw" type="revolute">
    <origin xyz="0 0 -0.12" rpy="0 0 0"/>
    <parent link="r_shoulder_roll_link"/>
    <child link="r_shoulder_yaw_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="80.0" velocity="2.0"/>
  </joint>
  <link name="r_elbow_link">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="1.2"/>
      <inertia ixx="0.012" iyy="0.012" izz="0.012" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="r_elbow" type="revolute">
    <origin xyz="0 0 -0.16" rpy="0 0 0"/>
    <parent link="r_shoulder_yaw_link"/>
    <child link="r_elbow_link"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.9" upper="2.9" effort="80.0" velocity="2.0"/>
  </joint>
  <link name="r_wrist_yaw_link">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="1.2"/>
      <inertia ixx="0.012" iyy="0.012" izz="0.012" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="r_wrist_yaw" type="revolute">
    <origin xyz="0 0 -0.1" rpy="0 0 0"/>
    <parent link="r_elbow_link"/>
    <child link="r_wrist_yaw_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="80.0" velocity="2.0"/>
  </joint>
  <link name="r_wrist_pitch_link">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="1.2"/>
      <inertia ixx="0.012" iyy="0.012" izz="0.012" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="r_wrist_pitch" type="revolute">
    <origin xyz="0 0 -0.14" rpy="0 0 0"/>
    <parent link="r_wrist_yaw_link"/>
    <child link="r_wrist_pitch_link"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.9" upper="2.9" effort="80.0" velocity="2.0"/>
  </joint>
  <link name="r_wrist_roll_link">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="1.2"/>
      <inertia ixx="0.012" iyy="0.012" izz="0.012" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="r_wrist_roll" type="revolute">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="r_wrist_pitch_link"/>
    <child link="r_wrist_roll_link"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2.9" upper="2.9" effort="80.0" velocity="2.0"/>
  </joint>
  <link name="r_hand">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="0.4"/>
      <inertia ixx="0.004" iyy="0.004" izz="0.004" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="r_hand_joint" type="fixed">
    <origin xyz="0 0 -0.06" rpy="0 0 0"/>
    <parent link="r_wrist_roll_link"/>
    <child link="r_hand"/>
  </joint>
  <link name="l_finger_a_proximal">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="0.03"/>
      <inertia ixx="0.0003" iyy="0.0003" izz="0.0003" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="l_finger_a" type="revolute">
    <origin xyz="0 0.02 -0.05" rpy="0 0 0"/>
    <parent link="l_hand"/>
    <child link="l_finger_a_proximal"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.8" upper="0.8" effort="5" velocity="2.0"/>
  </joint>
  <link name="l_finger_a_distal">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="0.02"/>
      <inertia ixx="0.0002" iyy="0.0002" izz="0.0002" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="l_finger_a_distal_joint" type="revolute">
    <origin xyz="0 0 -0.04" rpy="0 0 0"/>
    <parent link="l_finger_a_proximal"/>
    <child link="l_finger_a_distal"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.8" upper="0.8" effort="5" velocity="2.0"/>
    <mimic joint="l_finger_a" multiplier="0.5" offset="0.05"/>
  </joint>
  <link name="l_finger_b_proximal">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="0.03"/>
      <inertia ixx="0.0003" iyy="0.0003" izz="0.0003" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="l_finger_b" type="revolute">
    <origin xyz="0 -0.02 -0.05" rpy="0 0 0"/>
    <parent link="l_hand"/>
    <child link="l_finger_b_proximal"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.8" upper="0.8" effort="5" velocity="2.0"/>
    <mimic joint="l_finger_a" multiplier="-1" offset="0"/>
  </joint>
  <link name="l_finger_b_distal">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="0.02"/>
      <inertia ixx="0.0002" iyy="0.0002" izz="0.0002" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="l_finger_b_distal_joint" type="revolute">
    <origin xyz="0 0 -0.04" rpy="0 0 0"/>
    <parent link="l_finger_b_proximal"/>
    <child link="l_finger_b_distal"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.8" upper="0.8" effort="5" velocity="2.0"/>
    <mimic joint="l_finger_b" multiplier="0.5" offset="0.05"/>
  </joint>
  <link name="r_finger_a">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="0.02"/>
      <inertia ixx="0.0002" iyy="0.0002" izz="0.0002" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="r_finger_a_joint" type="prismatic">
    <origin xyz="0 0 -0.05" rpy="0 0 0"/>
    <parent link="r_hand"/>
    <child link="r_finger_a"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.0" upper="0.04" effort="20" velocity="2.0"/>
  </joint>
  <link name="r_finger_b">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="0.02"/>
      <inertia ixx="0.0002" iyy="0.0002" izz="0.0002" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="r_finger_b_joint" type="prismatic">
    <origin xyz="0 0 -0.05" rpy="0 0 0"/>
    <parent link="r_hand"/>
    <child link="r_finger_b"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0.0" upper="0.04" effort="20" velocity="2.0"/>
    <mimic joint="r_finger_a_joint" multiplier="1" offset="0"/>
  </joint>
</robot>
