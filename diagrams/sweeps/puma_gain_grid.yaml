# A 3 x 3 grid of the PUMA 560's task-space gains over the free motion's first move (9 runs):
#   opspace sweep diagrams/sweeps/puma_gain_grid.yaml --out runs/puma_gain_grid
description: PUMA 560 free motion (first move), a 3 x 3 grid of position and velocity gains
scenarios: [puma_free_motion]
overrides: [duration=1.5]
grid:
- key: servo.tasks[0].kp
  values: [[100.0], [400.0], [1600.0]]
- key: servo.tasks[0].kv
  values: [[20.0], [40.0], [80.0]]
