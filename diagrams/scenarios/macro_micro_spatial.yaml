# Dextrous dynamic coordination (eq. 11-13) of the spatial macro/micro manipulator
# (models/macro_micro/puma_micro.urdf: the PUMA 560 carrying a 0.77 kg 3R micro at its flange,
# n = 9, m = 3: the tip position), treated as one redundant arm. The tip follows a large-range
# trajectory: 0.75 m of travel in three rest-to-rest moves through the workspace, up and down by
# up to 0.17 m. From mid-range, the micro alone (PUMA locked) reaches 0.024-0.152 m
# (models/README.md), so every move needs the PUMA.
#
# Initial configuration: PUMA tool-down (0, pi/4, -pi, 0, -pi/4, 0), micro at mid-range
# (0, 0, 0.3); the tip is at (0.5963, -0.2975, 0.4724) m. Key poses (tip position):
#   1.2 s (0.60, -0.10, 0.55)   0.212 m
#   2.4 s (0.48,  0.02, 0.38)   0.240 m
#   3.6 s (0.62, -0.22, 0.47)   0.292 m; then holds until 4.5 s
# The orientation is not controlled (rows vx, vy, vz only).
#
# Dextrous section: V = k_d sum (q_i - mid_i)^2 over the three micro joints (eq. 11), k_d = 10
# N m/rad^2, projected by N_T (eq. 13); the joint-limit potential (eta = 1e-3 N m rad, within
# rho_0 = 0.15 rad of a limit) is a backstop that this run never engages. The servo's null-space
# damping (eq. 10) is 12 1/s: the default 10 plus 2. Tuning (scratch runs, damping 12): k_d = 5 keeps 0.37 rad
# from the limits and a band of 46 % of the half range, k_d = 10 0.46 rad and 34 %, k_d = 20
# 0.56 rad and 20 %; 10 keeps the micro in the middle half of its ranges and 3 rho_0 from its
# limits.
#
# Measured (Drake 1.51.1), with it on: micro joints >= 0.46 rad from their limits, within 34 % of
# the half range of mid-range, tip error <= 0.22 mm, |tau| <= 21 % of the effort limits. With
# `--set dextrous=null` (plain minimum-kinetic-energy redundancy, eq. 9-10): the light micro takes
# the motion, all three micro joints run onto their limits (the first at 0.41 s) and stay there
# 26-69 % of the run, held by SAP's limit constraint; the tip error grows to 141 mm.
description: PUMA 560 + micro, 0.75 m tip trajectory, dextrous dynamic coordination keeps the micro near mid-range (eq. 11-13)
duration: 4.5
plant:
  time_step: 0.001
  discrete_contact_approximation: sap
robots:
- name: puma_micro
  file: package://opspace_models/macro_micro/puma_micro.urdf
  initial_positions: [0.0, 0.7853981633974483, -3.141592653589793, 0.0, -0.7853981633974483, 0.0, 0.0, 0.0, 0.3]
operational_frames:
- frame: tool_tip
  directions: [vx, vy, vz]
estimator:
  rate: 100.0
servo:
  rate: 1000.0
  null_space_damping: 12.0  # eq. (10): damps the whole null space
  tasks:
  - kp: [400.0]
    kv: [40.0]
dextrous:
  joints: [micro_joint1, micro_joint2, micro_joint3]
  k_d: 10.0
  joint_limit_gain: 0.001
  joint_limit_distance: 0.15
trajectories:
- key_poses:
  - {time: 1.2, xyz: [0.60, -0.10, 0.55]}
  - {time: 2.4, xyz: [0.48, 0.02, 0.38]}
  - {time: 3.6, xyz: [0.62, -0.22, 0.47]}
