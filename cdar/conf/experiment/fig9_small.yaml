# fig9 cut to under 2 minutes on 2 cores.
defaults:
  - base_experiment

name: fig9_small
description: MCHS over rho at D = 0.3, small
overrides: [executor=kinematic, planner.time_limit=10]
grid:
  planner: [mchs]
  instance:
    overlap: [0.2, 0.5, 0.8]
    density: [0.3]
    n: [6, 10]
    seed: range(0, 3)
