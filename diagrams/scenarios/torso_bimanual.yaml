# A torso (waist yaw, torso pitch) carrying two 7-DoF iiwa arms, n = 16: both tool tips track
# their own 6-D pose trajectories at once, in one stacked operational space (m = 12) coupled
# through the shared waist and torso joints; a posture task in the 4-D null space (eq. 10, 13)
# keeps the arms away from their joint limits.
description: torso with two arms, two effectors tracked at once through the shared trunk (tree)
duration: 6.0
plant:
  time_step: 0.001
  discrete_contact_approximation: sap
robots:
- name: torso
  file: package://opspace_models/tree/torso_bimanual.urdf
  initial_positions: [0.0, 0.0, -0.212, 1.5923, 0.6327, -1.6459, -0.1833, -1.537, 0.932,
                      0.212, 1.5923, -0.6327, -1.6459, 0.1833, -1.537, -0.932]
operational_frames:
- frame: left_tool_tip
- frame: right_tool_tip
estimator:
  rate: 100.0
servo:
  rate: 1000.0
  tasks:
  - kp: [400.0]
    kv: [40.0]
  null_space_damping: 5.0  # eq. (10): damps the whole null space
# A posture task in the null space (eq. 13 with every joint): it keeps the redundant arms near
# their initial posture and away from their joint limits while the tool tips move.
dextrous:
  joints: []
  center: [0.0, 0.0, -0.212, 1.5923, 0.6327, -1.6459, -0.1833, -1.537, 0.932, 0.212, 1.5923, -0.6327, -1.6459, 0.1833, -1.537, -0.932]
  k_d: 20.0
  joint_limit_gain: 0.01
  joint_limit_distance: 0.3
trajectories:
- key_poses:  # left tool tip
  - {time: 1.5, xyz: [0.55, 0.40, 1.20], rpy: null}
  - {time: 3.0, xyz: [0.70, 0.15, 0.90], rpy: null}
  - {time: 4.5, xyz: [0.65, 0.25, 1.05], rpy: null}
- key_poses:  # right tool tip: a different path at the same time
  - {time: 1.2, xyz: [0.70, -0.20, 0.95], rpy: null}
  - {time: 2.8, xyz: [0.50, -0.45, 1.15], rpy: null}
  - {time: 4.5, xyz: [0.65, -0.25, 1.05], rpy: null}
