# The controller's model of the PUMA 560 wrong by up to +-20 %: every link's mass and rotational
# inertia drawn uniformly in [0.8, 1.2] of the file's (controller_model.random_error), 50 seeds,
# over the whole free motion; the simulated robot is the file as written:
#   opspace sweep diagrams/sweeps/puma_mass_draws.yaml --out runs/puma_mass_draws
description: PUMA 560 free motion, the controller's link masses and inertias wrong by up to +-20 %, 50 draws
scenarios: [puma_free_motion]
overrides: [controller_model.random_error=0.2]
grid:
- key: controller_model.seed
  values: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21, 22, 23, 24, 25,
           26, 27, 28, 29, 30, 31, 32, 33, 34, 35, 36, 37, 38, 39, 40, 41, 42, 43, 44, 45, 46, 47, 48, 49, 50]
