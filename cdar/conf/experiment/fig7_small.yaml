# fig7 cut to under 2 minutes on 2 cores: fewer objects, 3 seeds, a 10 s budget.
defaults:
  - base_experiment

name: fig7_small
description: FCHS vs MCHS, rho = 0.5, D = 0.3, small
overrides: [executor=kinematic, planner.time_limit=10]
grid:
  planner: [fchs, mchs]
  instance:
    overlap: [0.5]
    density: [0.3]
    n: [4, 6, 8]
    seed: range(0, 3)
