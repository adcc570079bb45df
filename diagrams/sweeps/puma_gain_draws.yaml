# 50 seeded random draws of the PUMA 560's gains, each within +-20 % of the scenario's, and of its
# initial configuration (+-0.01 rad standard deviation per joint), over the whole free motion:
#   opspace sweep diagrams/sweeps/puma_gain_draws.yaml --out runs/puma_gain_draws
description: PUMA 560 free motion, gains within +-20 % and initial joints perturbed, 50 draws
scenarios: [puma_free_motion]
draws:
  count: 50
  seed: 1
  parameters:
  - {key: 'servo.tasks[0].kp', distribution: uniform, spread: 0.2}
  - {key: 'servo.tasks[0].kv', distribution: uniform, spread: 0.2}
  - {key: 'robots[0].initial_positions', distribution: normal, spread: 0.01, relative: false, per_element: true}
