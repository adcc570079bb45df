# A 7-DoF KUKA iiwa 14 tracks a 6-D tool-tip pose trajectory (m = 6 < n = 7) while a posture task
# in the dynamically consistent null space (eq. 9, 13) swings its elbow to a chosen posture, and
# null-space damping (eq. 10) makes the whole arm, not only the effector, settle.
description: iiwa 14 redundant effector tracking with a null-space posture task (eq. 7-10, 13)
duration: 6.0
plant:
  time_step: 0.001
  discrete_contact_approximation: sap
robots:
- name: iiwa
  file: package://opspace_models/iiwa14/iiwa14.urdf
  initial_positions: [0.0, 0.6, 0.0, -1.2, 0.0, 0.9, 0.0]
operational_frames:
- frame: tool_tip
estimator:
  rate: 100.0
servo:
  rate: 1000.0
  tasks:
  - kp: [400.0]
    kv: [40.0]
  null_space_damping: 8.0  # eq. (10): damps the whole null space
dextrous:
  joints: []  # every joint: a posture task
  center: [0.6, 0.6, -0.6, -1.2, 0.0, 0.9, 0.0]
  k_d: 20.0
  joint_limit_gain: 0.01
  joint_limit_distance: 0.15
trajectories:
- key_poses:
  - {time: 1.5, xyz: [0.65, 0.20, 0.55], rpy: null}
  - {time: 3.0, xyz: [0.60, -0.20, 0.35], rpy: null}
  - {time: 4.5, xyz: [0.723, 0.0, 0.411], rpy: null}
