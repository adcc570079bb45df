# Three planar 3R arms (models/planar_arm/planar_3r.urdf), their bases 120 degrees apart on a
# 0.9 m circle around a 1.5 kg plate (models/objects/plate.sdf, radius 0.15 m), hold the plate's
# rim rigidly with their tool tips (one weld constraint each) and carry it in the horizontal
# plane: N = 3 effectors, m = 3 object directions (wz, vx, vy), n = 9. The plate is controlled as
# the augmented object of Theorem 2: Lambda_plus = Lambda_L + Lambda_a + Lambda_b + Lambda_c at
# its centre O (eq. 14).
#
# Layout (world z up, the plane of motion z = 0.3 m; gravity -z loads no joint):
#   robot  base X_WB (x, y; yaw)          grasp on the rim (plate angle)   X_FO
#   a      (-0.90,  0.0000;    0 deg)     180 deg                         Tx(0.15)
#   b      ( 0.45, -0.7794;  120 deg)     300 deg                         Tx(0.15) Rz(-120 deg)
#   c      ( 0.45,  0.7794; -120 deg)      60 deg                         Tx(0.15) Rz(120 deg)
# Each base faces the plate's centre; each tool points at it (tool_tip x axis radial, inwards),
# so O = tool_tip * Tx(0.15) and R_WO = I at the start.
#
# Initial configuration: the same for the three arms by symmetry, q = (-0.7585094617,
# 1.6433599905, -0.8848505288) rad, the exact two-link solution (elbow angle +94.2 deg) for the
# tool tip on the rim with the tool radial; Drake's InverseKinematics (SNOPT, two position
# constraints on the tool_tip frame) finds the same angles to 2.4e-7 rad (scratch script).
#
# Trajectory of O (x, y in m; theta_z in rad), rest-to-rest minimum-jerk moves:
#   1.5 s ( 0.12,  0.00),  0.40    0.12 m, +0.40 rad
#   3.0 s (-0.06,  0.10), -0.35    0.21 m, -0.75 rad
#   4.5 s ( 0.00, -0.08),  0.20    0.19 m, +0.55 rad
#   6.0 s ( 0.00,  0.00),  0.00    0.08 m, -0.20 rad; then holds until 6.5 s
# Over the whole box |x|, |y| <= 0.13 m, |theta_z| <= 0.45 rad (scratch grid, 125 poses): every
# joint stays >= 0.46 rad from its limits, |sin q2| >= 0.57 (away from the elbow singularities),
# and the arms' links keep >= 0.32 m apart (centre lines).
#
# Measured (Drake 1.51.1): O (through the first grasp) within 0.037 mm (rms 0.018 mm) and
# 0.085 mrad of its trajectory; the simulated plate body itself within 0.038 mm, each weld
# constraint open by at most 0.8 um; |tau| <= 4.7 % of the effort limits (2.8 of 60 N m at a
# joint 1); every joint >= 0.78 rad from its limits, |sin q2| >= 0.87; no contact anywhere.
description: three planar 3R arms carrying a plate, augmented object control (Theorem 2, eq. 14, N = 3)
duration: 6.5
plant:
  time_step: 0.001
  discrete_contact_approximation: sap
robots:
- name: a
  file: package://opspace_models/planar_arm/planar_3r.urdf
  X_WB:
    translation: [-0.9, 0.0, 0.3]
    rotation: !Rpy {deg: [0.0, 0.0, 0.0]}
  initial_positions: [-0.7585094617, 1.6433599905, -0.8848505288]
  sensor_joint: ft_sensor
- name: b
  file: package://opspace_models/planar_arm/planar_3r.urdf
  X_WB:
    translation: [0.45, -0.7794228634, 0.3]
    rotation: !Rpy {deg: [0.0, 0.0, 120.0]}
  initial_positions: [-0.7585094617, 1.6433599905, -0.8848505288]
  sensor_joint: ft_sensor
- name: c
  file: package://opspace_models/planar_arm/planar_3r.urdf
  X_WB:
    translation: [0.45, 0.7794228634, 0.3]
    rotation: !Rpy {deg: [0.0, 0.0, -120.0]}
  initial_positions: [-0.7585094617, 1.6433599905, -0.8848505288]
  sensor_joint: ft_sensor
object:
  name: plate
  file: package://opspace_models/objects/plate.sdf
  directions: [wz, vx, vy]
  grasps:
  - robot: a
    frame: tool_tip
    X_FO:
      translation: [0.15, 0.0, 0.0]
      rotation: !Rpy {deg: [0.0, 0.0, 0.0]}
  - robot: b
    frame: tool_tip
    X_FO:
      translation: [0.15, 0.0, 0.0]
      rotation: !Rpy {deg: [0.0, 0.0, -120.0]}
  - robot: c
    frame: tool_tip
    X_FO:
      translation: [0.15, 0.0, 0.0]
      rotation: !Rpy {deg: [0.0, 0.0, 120.0]}
estimator:
  rate: 100.0
servo:
  rate: 1000.0
  tasks:
  - kp: [400.0]
    kv: [40.0]
trajectories:
- key_poses:
  - {time: 1.5, xyz: [0.12, 0.0, 0.3], rpy: [0.0, 0.0, 0.40]}
  - {time: 3.0, xyz: [-0.06, 0.10, 0.3], rpy: [0.0, 0.0, -0.35]}
  - {time: 4.5, xyz: [0.0, -0.08, 0.3], rpy: [0.0, 0.0, 0.20]}
  - {time: 6.0, xyz: [0.0, 0.0, 0.3], rpy: [0.0, 0.0, 0.0]}
# The minimum-effort split of F⊕ among the three arms (a QP, OSQP), with every joint's effort
# limit and the squeeze between consecutive tool tips (a-b, b-c) kept within 5 ± 3 N (compression).
allocator:
  internal_setpoint: [5.0, 5.0]
  internal_bound: [3.0]
