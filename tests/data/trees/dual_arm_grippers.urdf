<?xml version="1.0"?>
<!-- Test-only model; see make_mimic_models.py. -->
<robot name="dual_arm_grippers">
  <link name="world"/>
  <link name="body">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="15"/>
      <inertia ixx="0.15" iyy="0.15" izz="0.15" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="world_joint" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="world"/>
    <child link="body"/>
  </joint>
  <link name="link_1_l">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="1.5"/>
      <inertia ixx="0.015" iyy="0.015" izz="0.015" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="joint_1_l" type="revolute">
    <origin xyz="0.05355 0.0725 0.41492" rpy="-0.9795 -0.5682 -2.3155"/>
    <parent link="body"/>
    <child link="link_1_l"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="36" velocity="2.0"/>
  </joint>
  <link name="link_2_l">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="1.5"/>
      <inertia ixx="0.015" iyy="0.015" izz="0.015" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="joint_2_l" type="revolute">
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <parent link="link_1_l"/>
    <child link="link_2_l"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="36" velocity="2.0"/>
  </joint>
  <link name="link_3_l">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="1.5"/>
      <inertia ixx="0.015" iyy="0.015" izz="0.015" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="joint_3_l" type="revolute">
    <origin xyz="0.03 0 0.1" rpy="1.5707963267948966 0 0"/>
    <parent link="link_2_l"/>
    <child link="link_3_l"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="36" velocity="2.0"/>
  </joint>
  <link name="link_4_l">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="1.5"/>
      <inertia ixx="0.015" iyy="0.015" izz="0.015" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="joint_4_l" type="revolute">
    <origin xyz="-0.03 0.17283 0" rpy="-1.5707963267948966 0 0"/>
    <parent link="link_3_l"/>
    <child link="link_4_l"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="36" velocity="2.0"/>
  </joint>
  <link name="link_5_l">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="1.5"/>
      <inertia ixx="0.015" iyy="0.015" izz="0.015" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="joint_5_l" type="revolute">
    <origin xyz="-0.04188 0 0.07873" rpy="1.5707963267948966 -1.5707963267948966 0"/>
    <parent link="link_4_l"/>
    <child link="link_5_l"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="36" velocity="2.0"/>
  </joint>
  <link name="link_6_l">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="1.5"/>
      <inertia ixx="0.015" iyy="0.015" izz="0.015" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="joint_6_l" type="revolute">
    <origin xyz="0.0405 0.16461 0" rpy="-1.5707963267948966 0 0"/>
    <parent link="link_5_l"/>
    <child link="link_6_l"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="36" velocity="2.0"/>
  </joint>
  <link name="link_7_l">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="1.5"/>
      <inertia ixx="0.015" iyy="0.015" izz="0.015" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="joint_7_l" type="revolute">
    <origin xyz="-0.027 0 0.10039" rpy="1.5707963267948966 0 0"/>
    <parent link="link_6_l"/>
    <child link="link_7_l"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="36" velocity="2.0"/>
  </joint>
  <link name="gripper_l_base">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="0.2"/>
      <inertia ixx="0.002" iyy="0.002" izz="0.002" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="gripper_l_base_joint" type="fixed">
    <origin xyz="0 0 0.007" rpy="0 0 3.141592653589793"/>
    <parent link="link_7_l"/>
    <child link="gripper_l_base"/>
  </joint>
  <link name="gripper_l_finger_r">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="0.01"/>
      <inertia ixx="0.0001" iyy="0.0001" izz="0.0001" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="gripper_l_finger_l">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="0.01"/>
      <inertia ixx="0.0001" iyy="0.0001" izz="0.0001" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="gripper_l_joint" type="prismatic">
    <origin xyz="0 -0.0065 0.0837" rpy="0 0 0"/>
    <parent link="gripper_l_base"/>
    <child link="gripper_l_finger_r"/>
    <axis xyz="-1 0 0"/>
    <limit lower="0.0" upper="0.025" effort="20" velocity="2.0"/>
  </joint>
  <joint name="gripper_l_joint_m" type="prismatic">
    <origin xyz="0 0.0065 0.0837" rpy="0 0 3.141592653589793"/>
    <parent link="gripper_l_base"/>
    <child link="gripper_l_finger_l"/>
    <axis xyz="-1 0 0"/>
    <limit lower="0.0" upper="0.025" effort="20" velocity="2.0"/>
    <mimic joint="gripper_l_joint" multiplier="1" offset="0"/>
  </joint>
  <link name="link_1_r">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="1.5"/>
      <inertia ixx="0.015" iyy="0.015" izz="0.015" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="joint_1_r" type="revolute">
    <origin xyz="0.05355 -0.0725 0.41492" rpy="0.9795 -0.5682 2.3155"/>
    <parent link="body"/>
    <child link="link_1_r"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="36" velocity="2.0"/>
  </joint>
  <link name="link_2_r">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="1.5"/>
      <inertia ixx="0.015" iyy="0.015" izz="0.015" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="joint_2_r" type="revolute">
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <parent link="link_1_r"/>
    <child link="link_2_r"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="36" velocity="2.0"/>
  </joint>
  <link name="link_3_r">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="1.5"/>
      <inertia ixx="0.015" iyy="0.015" izz="0.015" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="joint_3_r" type="revolute">
    <origin xyz="0.03 0 0.1" rpy="1.5707963267948966 0 0"/>
    <parent link="link_2_r"/>
    <child link="link_3_r"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="36" velocity="2.0"/>
  </joint>
  <link name="link_4_r">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="1.5"/>
      <inertia ixx="0.015" iyy="0.015" izz="0.015" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="joint_4_r" type="revolute">
    <origin xyz="-0.03 0.17283 0" rpy="-1.5707963267948966 0 0"/>
    <parent link="link_3_r"/>
    <child link="link_4_r"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="36" velocity="2.0"/>
  </joint>
  <link name="link_5_r">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="1.5"/>
      <inertia ixx="0.015" iyy="0.015" izz="0.015" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="joint_5_r" type="revolute">
    <origin xyz="-0.04188 0 0.07873" rpy="1.5707963267948966 -1.5707963267948966 0"/>
    <parent link="link_4_r"/>
    <child link="link_5_r"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="36" velocity="2.0"/>
  </joint>
  <link name="link_6_r">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="1.5"/>
      <inertia ixx="0.015" iyy="0.015" izz="0.015" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="joint_6_r" type="revolute">
    <origin xyz="0.0405 0.16461 0" rpy="-1.5707963267948966 0 0"/>
    <parent link="link_5_r"/>
    <child link="link_6_r"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="36" velocity="2.0"/>
  </joint>
  <link name="link_7_r">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="1.5"/>
      <inertia ixx="0.015" iyy="0.015" izz="0.015" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="joint_7_r" type="revolute">
    <origin xyz="-0.027 0 0.10039" rpy="1.5707963267948966 0 0"/>
    <parent link="link_6_r"/>
    <child link="link_7_r"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="36" velocity="2.0"/>
  </joint>
  <link name="gripper_r_base">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="0.2"/>
      <inertia ixx="0.002" iyy="0.002" izz="0.002" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="gripper_r_base_joint" type="fixed">
    <origin xyz="0 0 0.007" rpy="0 0 3.141592653589793"/>
    <parent link="link_7_r"/>
    <child link="gripper_r_base"/>
  </joint>
  <link name="gripper_r_finger_r">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="0.01"/>
      <inertia ixx="0.0001" iyy="0.0001" izz="0.0001" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="gripper_r_finger_l">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="0.01"/>
      <inertia ixx="0.0001" iyy="0.0001" izz="0.0001" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="gripper_r_joint" type="prismatic">
    <origin xyz="0 -0.0065 0.0837" rpy="0 0 0"/>
    <parent link="gripper_r_base"/>
    <child link="gripper_r_finger_r"/>
    <axis xyz="-1 0 0"/>
    <limit lower="0.0" upper="0.025" effort="20" velocity="2.0"/>
  </joint>
  <joint name="gripper_r_joint_m" type="prismatic">
    <origin xyz="0 0.0065 0.0837" rpy="0 0 3.141592653589793"/>
    <parent link="gripper_r_base"/>
    <child link="gripper_r_finger_l"/>
    <axis xyz="-1 0 0"/>
    <limit lower="0.0" upper="0.025" effort="20" velocity="2.0"/>
    <mimic joint="gripper_r_joint" multiplier="1" offset="0"/>
  </joint>
</robot>
