# Two arms whose files weld themselves to the world (a `world` link and a fixed joint, as vendors
# ship them), placed by X_WB: a UR5 (6 DoF) and a KUKA iiwa 14 with a two-finger gripper whose
# right finger is a <mimic> of the left (Drake: a coupler constraint), n = 6 + 9. The UR5's flange
# and the gripper's tool centre point hold a 3 kg box between them (rigid grasps: one weld
# constraint each) and carry it: the augmented object of Theorem 2 (eq. 14). Neither file is
# edited: the loader replaces each world joint by a weld at X_WB and gives every joint an actuator.
description: a UR5 and a redundant iiwa with a mimic-joint gripper, both world-joined files placed by X_WB, carrying one box
duration: 6.0
plant:
  time_step: 0.001
  discrete_contact_approximation: sap
robots:
- name: ur5
  file: package://opspace_models/vendor_style/ur5.urdf
  X_WB:
    translation: [0.0, 0.0, 0.0]
  initial_positions: [-0.30138693, -1.58860549, 2.00524914, -3.55822901, -1.26941105, -0.00000195]
- name: iiwa
  file: package://opspace_models/vendor_style/iiwa14_gripper.urdf
  X_WB:
    translation: [1.5, 0.0, 0.0]
    rotation: !Rpy {deg: [0.0, 0.0, 180.0]}
  initial_positions: [0.0, 0.55752557, 0.0, -1.74209571, 0.0, -0.72882202, 0.0, 0.02, 0.02]
object:
  name: box
  file: package://opspace_models/objects/box.sdf
  grasps:
  - robot: ur5
    frame: ee_link
    X_FO:
      translation: [0.15, 0.0, 0.0]
  - robot: iiwa
    frame: tcp
    X_FO:
      translation: [0.0, 0.0, 0.15]
      rotation: !Rpy {deg: [180.0, 90.0, 0.0]}
estimator:
  rate: 100.0
servo:
  rate: 1000.0
  tasks:
  - kp: [400.0]
    kv: [40.0]
  null_space_damping: 5.0  # eq. (10): damps the whole null space
# A posture task in the null space (eq. 13): the iiwa's redundant directions held near its initial
# posture and away from its joint limits. The fingers (in the null space too: the grasp frame is on
# the hand) get only the damping −k_vn A v: the joint-limit potential's distance is in radians.
dextrous:
  joints: [iiwa_joint_1, iiwa_joint_2, iiwa_joint_3, iiwa_joint_4, iiwa_joint_5, iiwa_joint_6, iiwa_joint_7]
  center: [0.0, 0.55752557, 0.0, -1.74209571, 0.0, -0.72882202, 0.0]
  k_d: 20.0
  joint_limit_gain: 0.01
  joint_limit_distance: 0.3
trajectories:
- key_poses:
  - {time: 1.5, xyz: [0.60, 0.12, 0.55], rpy: [0.2, 0.0, 0.0]}
  - {time: 3.0, xyz: [0.55, -0.10, 0.40], rpy: [-0.15, 0.1, 0.2]}
  - {time: 4.5, xyz: [0.60, 0.0, 0.45], rpy: [0.0, 0.0, 0.0]}
