<?xml version="1.0"?>
<!--
  KUKA LBR iiwa 14 with a two-finger gripper, written the way vendors ship URDFs:
  a `world` link with a fixed joint to the base, no <transmission> elements (opspace adds
  one actuator per joint with the joint's effort limit), and a <mimic> finger.

  The arm (links, joints, inertias, limits, geometry) is models/iiwa14/iiwa14.urdf
  verbatim (see its header for sources), without its probe tool. The gripper is invented
  (numbers of the order of Franka's hand): a 0.73 kg hand on the flange, two 15 g
  prismatic fingers opening 0 to 40 mm each, the right finger mimicking the left, and a
  massless tool centre point `tcp` 0.1034 m out of the flange, between the fingertips.
  Used by the scenario dual_arm_gripper_object.
-->
<robot name="iiwa14_gripper" xmlns:drake="http://drake.mit.edu">

  <material name="iiwa_grey"><color rgba="0.4 0.4 0.4 1.0"/></material>
  <material name="iiwa_orange"><color rgba="1.0 0.423529411765 0.0392156862745 1.0"/></material>
  <material name="iiwa_silver"><color rgba="0.6 0.6 0.6 1.0"/></material>
  <material name="tip_red"><color rgba="0.85 0.1 0.1 1"/></material>

  <!-- ================================================================== -->
  <!-- Links. Inertials: [DRK] verbatim. Collision/visual: [DRKC]          -->
  <!-- cylinders for links 0-5, rough shapes (not sourced) for links 6, 7. -->
  <!-- ================================================================== -->
  <link name="iiwa_link_0">
    <inertial>
      <origin rpy="0 0 0" xyz="-0.1 0 0.07"/>
      <mass value="5"/>
      <inertia ixx="0.05" ixy="0" ixz="0" iyy="0.06" iyz="0" izz="0.03"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="-0.015 0 0.07"/>
      <geometry><cylinder length="0.17" radius="0.139"/></geometry>
      <material name="iiwa_grey"/>
    </visual>
    <collision name="iiwa_link_0_collision">
      <origin rpy="0 0 0" xyz="-0.015 0 0.07"/>
      <geometry><cylinder length="0.17" radius="0.139"/></geometry>
    </collision>
  </link>

  <link name="iiwa_link_1">
    <inertial>
      <origin rpy="0 0 0" xyz="0 -0.03 0.12"/>
      <mass value="5.76"/>
      <inertia ixx="0.033" ixy="0" ixz="0" iyy="0.0333" iyz="0" izz="0.0123"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 -0.014 0.14"/>
      <geometry><cylinder length="0.29" radius="0.101"/></geometry>
      <material name="iiwa_grey"/>
    </visual>
    <collision name="iiwa_link_1_collision">
      <origin rpy="0 0 0" xyz="0 -0.014 0.14"/>
      <geometry><cylinder length="0.29" radius="0.101"/></geometry>
    </collision>
  </link>

  <link name="iiwa_link_2">
    <inertial>
      <origin rpy="0 0 0" xyz="0.0003 0.059 0.042"/>
      <mass value="6.35"/>
      <inertia ixx="0.0305" ixy="0" ixz="0" iyy="0.0304" iyz="0" izz="0.011"/>
    </inertial>
    <visual>
      <origin rpy="1.570796326794897 0 0" xyz="0 0.056 0.035"/>
      <geometry><cylinder length="0.29" radius="0.101"/></geometry>
      <material name="iiwa_orange"/>
    </visual>
    <collision name="iiwa_link_2_collision">
      <origin rpy="1.570796326794897 0 0" xyz="0 0.056 0.035"/>
      <geometry><cylinder length="0.29" radius="0.101"/></geometry>
    </collision>
  </link>

  <link name="iiwa_link_3">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0.03 0.13"/>
      <mass value="3.5"/>
      <inertia ixx="0.025" ixy="0" ixz="0" iyy="0.0238" iyz="0" izz="0.0076"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0.025 0.137"/>
      <geometry><cylinder length="0.29" radius="0.092"/></geometry>
      <material name="iiwa_grey"/>
    </visual>
    <collision name="iiwa_link_3_collision">
      <origin rpy="0 0 0" xyz="0 0.025 0.137"/>
      <geometry><cylinder length="0.29" radius="0.092"/></geometry>
    </collision>
  </link>

  <link name="iiwa_link_4">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0.067 0.034"/>
      <mass value="3.5"/>
      <inertia ixx="0.017" ixy="0" ixz="0" iyy="0.0164" iyz="0" izz="0.006"/>
    </inertial>
    <visual>
      <origin rpy="1.570796326794897 0 0" xyz="0 0.056 0.025"/>
      <geometry><cylinder length="0.25" radius="0.092"/></geometry>
      <material name="iiwa_orange"/>
    </visual>
    <collision name="iiwa_link_4_collision">
      <origin rpy="1.570796326794897 0 0" xyz="0 0.056 0.025"/>
      <geometry><cylinder length="0.25" radius="0.092"/></geometry>
    </collision>
  </link>

  <link name="iiwa_link_5">
    <inertial>
      <origin rpy="0 0 0" xyz="0.0001 0.021 0.076"/>
      <mass value="3.5"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.0087" iyz="0" izz="0.00449"/>
    </inertial>
    <visual>
      <origin rpy="-0.3 0 0" xyz="0 0.03 0.13"/>
      <geometry><cylinder length="0.29" radius="0.07"/></geometry>
      <material name="iiwa_grey"/>
    </visual>
    <collision name="iiwa_link_5_collision">
      <origin rpy="-0.3 0 0" xyz="0 0.03 0.13"/>
      <geometry><cylinder length="0.29" radius="0.07"/></geometry>
    </collision>
  </link>

  <!-- Link 6: wrist housing around the joint-6 axis (z here) reaching up   -->
  <!-- to link 7 along +y. Rough shapes, not sourced.                        -->
  <link name="iiwa_link_6">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0.0006 0.0004"/>
      <mass value="1.8"/>
      <inertia ixx="0.0049" ixy="0" ixz="0" iyy="0.0047" iyz="0" izz="0.0036"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry><cylinder length="0.14" radius="0.07"/></geometry>
      <material name="iiwa_orange"/>
    </visual>
    <visual>
      <origin rpy="1.570796326794897 0 0" xyz="0 0.04 0"/>
      <geometry><cylinder length="0.08" radius="0.06"/></geometry>
      <material name="iiwa_orange"/>
    </visual>
    <collision name="iiwa_link_6_housing">
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry><cylinder length="0.14" radius="0.07"/></geometry>
    </collision>
    <collision name="iiwa_link_6_neck">
      <origin rpy="1.570796326794897 0 0" xyz="0 0.04 0"/>
      <geometry><cylinder length="0.08" radius="0.06"/></geometry>
    </collision>
  </link>

  <!-- Link 7: flange disc from 0.02 m below its frame to the flange face   -->
  <!-- at z = 0.045. Rough shape, not sourced.                               -->
  <link name="iiwa_link_7">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0.02"/>
      <mass value="1.2"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0.0125"/>
      <geometry><cylinder length="0.065" radius="0.05"/></geometry>
      <material name="iiwa_silver"/>
    </visual>
    <collision name="iiwa_link_7_flange">
      <origin rpy="0 0 0" xyz="0 0 0.0125"/>
      <geometry><cylinder length="0.065" radius="0.05"/></geometry>
    </collision>
  </link>

  <!-- Flange link of [DRK] (massless; x axis out of the flange). -->
  <link name="iiwa_link_ee"/>

  <!-- Operational point: massless probe tip, 0.10 m beyond the flange. The   -->
  <!-- probe stem is drawn/collided from the flange face to the tip sphere.   -->

  <!-- ================================================================== -->
  <!-- Joints: origins and axes [DRK] verbatim. Limits [KUKA] via [DRK]:   -->
  <!-- lower/upper = +-170, +-120, +-170, +-120, +-170, +-120, +-175 deg;  -->
  <!-- velocity = 85, 85, 100, 75, 130, 135, 135 deg/s; effort = 320, 320, -->
  <!-- 176, 176, 110, 40, 40 N m; drake:acceleration [LAR19] (rad/s^2).    -->
  <!-- ================================================================== -->
  <joint name="iiwa_joint_1" type="revolute">
    <parent link="iiwa_link_0"/>
    <child link="iiwa_link_1"/>
    <origin rpy="0 0 0" xyz="0 0 0.1575"/>
    <axis xyz="0 0 1"/>
    <limit drake:acceleration="8.57" effort="320" lower="-2.96705972839" upper="2.96705972839" velocity="1.4835298641951802"/>
  </joint>

  <joint name="iiwa_joint_2" type="revolute">
    <parent link="iiwa_link_1"/>
    <child link="iiwa_link_2"/>
    <origin rpy="1.570796326794897 0 3.141592653589793" xyz="0 0 0.2025"/>
    <axis xyz="0 0 1"/>
    <limit drake:acceleration="8.57" effort="320" lower="-2.09439510239" upper="2.09439510239" velocity="1.4835298641951802"/>
  </joint>

  <joint name="iiwa_joint_3" type="revolute">
    <parent link="iiwa_link_2"/>
    <child link="iiwa_link_3"/>
    <origin rpy="1.570796326794897 0 3.141592653589793" xyz="0 0.2045 0"/>
    <axis xyz="0 0 1"/>
    <limit drake:acceleration="8.74" effort="176" lower="-2.96705972839" upper="2.96705972839" velocity="1.7453292519943295"/>
  </joint>

  <joint name="iiwa_joint_4" type="revolute">
    <parent link="iiwa_link_3"/>
    <child link="iiwa_link_4"/>
    <origin rpy="1.570796326794897 0 0" xyz="0 0 0.2155"/>
    <axis xyz="0 0 1"/>
    <limit drake:acceleration="11.36" effort="176" lower="-2.09439510239" upper="2.09439510239" velocity="1.3089969389957472"/>
  </joint>

  <joint name="iiwa_joint_5" type="revolute">
    <parent link="iiwa_link_4"/>
    <child link="iiwa_link_5"/>
    <origin rpy="-1.570796326794897 3.141592653589793 0" xyz="0 0.1845 0"/>
    <axis xyz="0 0 1"/>
    <limit drake:acceleration="12.23" effort="110" lower="-2.96705972839" upper="2.96705972839" velocity="2.2689280275926285"/>
  </joint>

  <joint name="iiwa_joint_6" type="revolute">
    <parent link="iiwa_link_5"/>
    <child link="iiwa_link_6"/>
    <origin rpy="1.570796326794897 0 0" xyz="0 0 0.2155"/>
    <axis xyz="0 0 1"/>
    <limit drake:acceleration="15.72" effort="40" lower="-2.09439510239" upper="2.09439510239" velocity="2.356194490192345"/>
  </joint>

  <joint name="iiwa_joint_7" type="revolute">
    <parent link="iiwa_link_6"/>
    <child link="iiwa_link_7"/>
    <origin rpy="-1.570796326794897 3.141592653589793 0" xyz="0 0.081 0"/>
    <axis xyz="0 0 1"/>
    <limit drake:acceleration="15.72" effort="40" lower="-3.05432619099" upper="3.05432619099" velocity="2.356194490192345"/>
  </joint>

  <!-- [DRK] tool0_joint, renamed: the flange link. -->
  <joint name="iiwa_joint_ee" type="fixed">
    <parent link="iiwa_link_7"/>
    <child link="iiwa_link_ee"/>
    <origin rpy="0 -1.570796326794897 0" xyz="0 0 0.045"/>
  </joint>

  <!-- ================================================================== -->
  <!-- Actuators: one per joint, B = I, input = joint torque (N m). No     -->
  <!-- rotor inertia / gear ratio: KUKA publishes none.                    -->
  <!-- ================================================================== -->

  <!-- ================================================================== -->
  <!-- Self-collision filter: no pair of this arm's bodies is checked;     -->
  <!-- every shape still collides with other models.                       -->
  <!-- ================================================================== -->
  <drake:collision_filter_group name="iiwa14_all_links">
    <drake:member link="iiwa_link_0"/>
    <drake:member link="iiwa_link_1"/>
    <drake:member link="iiwa_link_2"/>
    <drake:member link="iiwa_link_3"/>
    <drake:member link="iiwa_link_4"/>
    <drake:member link="iiwa_link_5"/>
    <drake:member link="iiwa_link_6"/>
    <drake:member link="iiwa_link_7"/>
    <drake:member link="iiwa_link_ee"/>
    <drake:member link="hand"/>
    <drake:member link="left_finger"/>
    <drake:member link="right_finger"/>
    <drake:ignored_collision_filter_group name="iiwa14_all_links"/>
  </drake:collision_filter_group>

  <!-- ================================================================== -->
  <!-- Drake frames (URDF <frame> extension).                              -->
  <!-- ================================================================== -->
  <frame name="flange" link="iiwa_link_7" xyz="0 0 0.045" rpy="0 0 0"/>
  <frame name="iiwa_frame_ee" link="iiwa_link_ee" xyz="0.09 0 0" rpy="3.141592653589793 0 1.570796326794897"/>

  <!-- ================================================================== -->
  <!-- Two-finger parallel gripper (invented, Franka-hand-like numbers):   -->
  <!-- the hand on the flange, two prismatic fingers, the right one a     -->
  <!-- <mimic> of the left (Drake: a coupler constraint), and a tool       -->
  <!-- centre point link between the fingertips.                           -->
  <!-- ================================================================== -->
  <joint name="hand_joint" type="fixed">
    <parent link="iiwa_link_7"/><child link="hand"/><origin xyz="0 0 0.045" rpy="0 0 0"/>
  </joint>
  <link name="hand">
    <inertial><origin xyz="0 0 0.04" rpy="0 0 0"/><mass value="0.73"/><inertia ixx="0.0025" ixy="0" ixz="0" iyy="0.0006" iyz="0" izz="0.0024"/></inertial>
    <visual><origin xyz="0 0 0.04"/><geometry><box size="0.04 0.20 0.07"/></geometry><material name="iiwa_silver"/></visual>
  </link>
  <joint name="left_finger_joint" type="prismatic">
    <parent link="hand"/><child link="left_finger"/><origin xyz="0 0 0.0584" rpy="0 0 0"/>
    <axis xyz="0 1 0"/><limit lower="0.0" upper="0.04" effort="100" velocity="0.2"/>
  </joint>
  <link name="left_finger">
    <inertial><origin xyz="0 0.01 0.03" rpy="0 0 0"/><mass value="0.015"/><inertia ixx="2.4e-06" ixy="0" ixz="0" iyy="2.4e-06" iyz="0" izz="1e-06"/></inertial>
    <visual><origin xyz="0 0.01 0.03"/><geometry><box size="0.02 0.02 0.05"/></geometry><material name="iiwa_grey"/></visual>
  </link>
  <joint name="right_finger_joint" type="prismatic">
    <parent link="hand"/><child link="right_finger"/><origin xyz="0 0 0.0584" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/><limit lower="0.0" upper="0.04" effort="100" velocity="0.2"/>
    <mimic joint="left_finger_joint" multiplier="1" offset="0"/>
  </joint>
  <link name="right_finger">
    <inertial><origin xyz="0 -0.01 0.03" rpy="0 0 0"/><mass value="0.015"/><inertia ixx="2.4e-06" ixy="0" ixz="0" iyy="2.4e-06" iyz="0" izz="1e-06"/></inertial>
    <visual><origin xyz="0 -0.01 0.03"/><geometry><box size="0.02 0.02 0.05"/></geometry><material name="iiwa_grey"/></visual>
  </link>
  <joint name="tcp_joint" type="fixed">
    <parent link="hand"/><child link="tcp"/><origin xyz="0 0 0.1034" rpy="0 0 0"/>
  </joint>
  <link name="tcp"/>
  <link name="world"/>
  <joint name="world_joint" type="fixed">
    <parent link="world"/><child link="iiwa_link_0"/><origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

</robot>
