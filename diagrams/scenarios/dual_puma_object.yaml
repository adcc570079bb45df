# Two PUMA 560s, facing each other 1.5 m apart, hold a 3 kg box between their tool tips (rigid
# grasps: one weld constraint each) and carry it through a spatial pose trajectory. The object is
# controlled as the augmented object of Theorem 2: Λ⊕ = Λ_L + Λ_1 + Λ_2 at its centre (eq. 14).
description: two PUMA 560s carrying a box, augmented object control (Theorem 2, eq. 14)
duration: 6.0
plant:
  time_step: 0.001
  discrete_contact_approximation: sap
robots:
- name: left
  file: package://opspace_models/puma560/puma560.urdf
  initial_positions: [0.34494073, 0.88889285, -3.64031383, 0.37055624, 1.2047323, -0.13817598]
  sensor_joint: ft_sensor
- name: right
  file: package://opspace_models/puma560/puma560.urdf
  X_WB:
    translation: [1.5, 0.0, 0.0]
    rotation: !Rpy {deg: [0.0, 0.0, 180.0]}
  initial_positions: [0.34494001, 0.88889209, -3.64031369, 0.3705561, 1.2047348, -3.27976708]
  sensor_joint: ft_sensor
object:
  name: box
  file: package://opspace_models/objects/box.sdf
  grasps:
  - robot: left
    frame: tool_tip
    X_FO:
      translation: [0.0, 0.0, 0.15]
      rotation: !Rpy {deg: [0.0, -90.0, 0.0]}
  - robot: right
    frame: tool_tip
    X_FO:
      translation: [0.0, 0.0, 0.15]
      rotation: !Rpy {deg: [0.0, 90.0, 0.0]}
estimator:
  rate: 100.0
servo:
  rate: 1000.0
  tasks:
  - kp: [400.0]
    kv: [40.0]
trajectories:
- key_poses:
  - {time: 1.5, xyz: [0.75, 0.15, 0.70], rpy: [0.25, 0.0, 0.0]}
  - {time: 3.0, xyz: [0.75, -0.15, 0.52], rpy: [-0.2, 0.15, 0.2]}
  - {time: 4.5, xyz: [0.75, 0.0, 0.60], rpy: [0.0, 0.0, 0.0]}
# The minimum-effort split of F⊕ between the two arms (a QP, OSQP): effort ‖Γ‖²_W (for two separate
# arms Σ Γ_iᵀ W Γ_i) with
# W = diag(1/τ_limit²), every joint's effort limit, and the squeeze between the tool tips kept within
# 10 ± 5 N (compression) and the twist about the grasp line within 0 ± 1 N·m (the least effort
# sits on the band's lower edge).
allocator:
  internal_setpoint: [10.0, 0.0]
  internal_bound: [5.0, 1.0]
