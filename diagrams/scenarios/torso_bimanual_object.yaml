# The torso with two iiwa arms holds a 3 kg box between its tool tips (two rigid grasps on one
# tree) and carries it: the augmented object of Theorem 2 on a tree (the two effectors share the
# waist and torso joints), its force split by the minimum-effort QP.
description: torso with two arms holding one box with both hands (tree + augmented object)
duration: 6.0
plant:
  time_step: 0.001
  discrete_contact_approximation: sap
robots:
- name: torso
  file: package://opspace_models/tree/torso_bimanual.urdf
  initial_positions: [0.0, 0.0, 0.6081, 1.599, -0.8098, -1.0296, -1.9996, -0.9205, -0.2862,
                      -0.6079, 1.5988, 0.8093, -1.0296, 2.0002, -0.9203, 0.286]
object:
  name: box
  file: package://opspace_models/objects/box.sdf
  grasps:
  - robot: torso
    frame: left_tool_tip
    X_FO:
      translation: [0.0, 0.0, 0.10]
      rotation: !Rpy {deg: [-90.0, 0.0, 0.0]}
  - robot: torso
    frame: right_tool_tip
    X_FO:
      translation: [0.0, 0.0, 0.10]
      rotation: !Rpy {deg: [90.0, 0.0, 0.0]}
estimator:
  rate: 100.0
servo:
  rate: 1000.0
  tasks:
  - kp: [400.0]
    kv: [40.0]
  null_space_damping: 5.0  # eq. (10): damps the null space, with or without the posture task
# A posture task in the null space (eq. 13 with every joint): it keeps the redundant arms near
# their initial posture and away from their joint limits while the tool tips move.
dextrous:
  joints: []
  center: [0.0, 0.0, 0.6081, 1.599, -0.8098, -1.0296, -1.9996, -0.9205, -0.2862, -0.6079, 1.5988, 0.8093, -1.0296, 2.0002, -0.9203, 0.286]
  k_d: 20.0
  joint_limit_gain: 0.01
  joint_limit_distance: 0.3
allocator:
  internal_setpoint: [10.0, 0.0]
  internal_bound: [5.0, 1.0]
trajectories:
- key_poses:
  - {time: 1.5, xyz: [0.60, 0.10, 1.15], rpy: [0.0, 0.0, 0.3]}
  - {time: 3.0, xyz: [0.70, -0.10, 0.95], rpy: [0.2, -0.15, -0.2]}
  - {time: 4.5, xyz: [0.65, 0.0, 1.05], rpy: [0.0, 0.0, 0.0]}
