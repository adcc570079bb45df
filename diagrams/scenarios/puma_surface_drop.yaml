# `puma_surface_force` where the surface drops away: the table the tip presses on ends at
# y = -0.15 m, and beyond its edge a second table is 5 cm lower. The force loop, asked for 10 N
# along z, finds no surface under the tip once it slides over the edge. The speed guard of the
# force-controlled directions (servo.force_speed_limit, 0.1 m/s) bounds how fast the tip follows
# the missing surface down; the servo's status reports "contact lost" (bit 3) meanwhile; the tip
# meets the lower table at that speed, so the impact is bounded, and the force loop holds 10 N
# there again.
#
# Upper table: top at z = 0.40 m, centred at (0.60, -0.75) (x 0.2..1.0, y -1.35..-0.15).
# Lower table: top at z = 0.35 m, centred at (0.60, 0.45) (x 0.2..1.0, y -0.15..1.05).
# The tip sphere (r = 15 mm) touches a top when `tool_tip` is 15 mm above it.
#
# Timeline: 0.0-0.4 s normal force ramped 0 -> 10 N (contact at ~0.12 s), held;
#           1.0-2.5 s slide 0.25 m in +y (the tip's centre passes the edge at ~1.8 s),
#           2.5-4.0 s hold on the lower table.
# Initial configuration, gains and contact model: those of `puma_surface_force`.
description: PUMA 560 pressing on a table whose surface drops away by 5 cm (force-direction speed guard)
duration: 4.0
plant:
  time_step: 0.001
  discrete_contact_approximation: lagged
  contact_model: point
robots:
- name: puma
  file: package://opspace_models/puma560/puma560.urdf
  initial_positions: [-0.2903028, 0.6978785, -3.272092, 0.0, -0.5673791535897932, -0.2903028]
  sensor_joint: ft_sensor
directives:
- add_model:
    name: table
    file: package://opspace_models/table/table.sdf
- add_weld:
    parent: world
    child: table::top_surface
    X_PC:
      translation: [0.60, -0.75, 0.40]
- add_model:
    name: lower_table
    file: package://opspace_models/table/table.sdf
- add_weld:
    parent: world
    child: lower_table::top_surface
    X_PC:
      translation: [0.60, 0.45, 0.35]
operational_frames:
- frame: tool_tip
estimator:
  rate: 100.0
servo:
  rate: 1000.0
  force_speed_limit: 0.1
  tasks:
  - kp: [900.0]
    kv: [60.0]
    kf: [14.0]
    kvf: [80.0]
    force_directions: [vz]
trajectories:
- key_poses:
  - {time: 1.0, xyz: [0.48, -0.30, 0.415], rpy: [0.0, 3.141592653589793, 0.0]}
  - {time: 2.5, xyz: [0.48, -0.05, 0.415]}
forces:
- setpoints:
  - {time: 0.0, wrench: [0, 0, 0, 0, 0, 0.0]}
  - {time: 0.4, wrench: [0, 0, 0, 0, 0, -10.0]}
metrics:
  force_settle_time: 0.05
