# Dextrous dynamic coordination (eq. 11-13) of the planar macro/micro manipulator
# (models/macro_micro/planar_macro_micro.urdf: a 38 kg 3R macro carrying a 0.75 kg 3R micro,
# n = 6, m = 3), treated as one redundant arm. The tip follows a large-range pose trajectory:
# 0.74 m of travel in three rest-to-rest moves that also turn it 0.3, 0.6 and 0.3 rad about z.
# From mid-range, the micro alone (macro locked) reaches 0.041-0.174 m with the orientation held
# (models/README.md), so every move needs the macro.
#
# Initial configuration: macro (0.5, -1.2, -0.5) rad, micro at mid-range (0, 0.5, 0); the tip is
# at (1.6213, -0.6293) m, theta_z = 0.1 rad. Key poses (tip x, y; theta_z):
#   1.2 s (1.80, -0.55), 0.4 rad    0.196 m, +0.3 rad
#   2.4 s (1.60, -0.30), -0.2 rad   0.320 m, -0.6 rad
#   3.6 s (1.50, -0.50), 0.1 rad    0.224 m, +0.3 rad; then holds until 4.5 s
#
# Dextrous section: V = k_d sum (q_i - mid_i)^2 over the three micro joints (eq. 11), k_d = 20
# N m/rad^2, projected by N_T (eq. 13); the joint-limit potential (eta = 1e-3 N m rad, within
# rho_0 = 0.15 rad of a limit) is a backstop that this run never engages. The servo's null-space
# damping (eq. 10) is 12 1/s: the default 10 plus 2. Tuning (scratch runs, damping 12): k_d = 10 lets a micro
# joint come within 0.16 rad of a limit (80 % of its half range from mid-range), k_d = 20 keeps
# 0.59 rad (40 %), k_d = 30 0.68 rad (25 %). Damping slows the macro's following: at k_d = 20 the
# band is 34 % of the half range with damping 10, 40 % with 12, 48 % with 15; 12 is kept to damp the
# two fast self-motion modes (17 and 37 rad/s at the start posture) a little more (damping ratios
# 0.30 and 0.14 with 10, 0.36 and 0.16 with 12).
#
# Measured (Drake 1.51.1), with it on: micro joints >= 0.59 rad from their limits, within 40 % of
# the half range of mid-range, tip error <= 0.07 mm and 1.3 mrad, |tau| <= 31 % of the effort
# limits. With `--set dextrous=null` (plain minimum-kinetic-energy redundancy, eq. 9-10): the light
# micro takes the motion, all three micro joints run onto their limits (the first at 0.49 s) and
# stay there 6-73 % of the run, held by SAP's limit constraint; the tip error grows to 115 mm and
# 1.6 rad.
description: Planar macro/micro manipulator, 0.74 m pose trajectory, dextrous dynamic coordination keeps the micro near mid-range (eq. 11-13)
duration: 4.5
plant:
  time_step: 0.001
  discrete_contact_approximation: sap
robots:
- name: planar_macro_micro
  file: package://opspace_models/macro_micro/planar_macro_micro.urdf
  initial_positions: [0.5, -1.2, -0.5, 0.0, 0.5, 0.0]
operational_frames:
- frame: tool_tip
  directions: [wz, vx, vy]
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
  k_d: 20.0
  joint_limit_gain: 0.001
  joint_limit_distance: 0.15
trajectories:
- key_poses:
  - {time: 1.2, xyz: [1.80, -0.55, 0.0], rpy: [0.0, 0.0, 0.4]}
  - {time: 2.4, xyz: [1.60, -0.30, 0.0], rpy: [0.0, 0.0, -0.2]}
  - {time: 3.6, xyz: [1.50, -0.50, 0.0], rpy: [0.0, 0.0, 0.1]}
