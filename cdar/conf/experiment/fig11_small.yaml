# fig11 cut to under 2 minutes on 2 cores.
defaults:
  - base_experiment

name: fig11_small
description: rho = 1, dual-arm MCHS vs single-arm, small
overrides: [executor=kinematic, planner.time_limit=10]
grid:
  planner: [mchs, single]
  instance:
    overlap: [1.0]
    density: [0.3]
    n: [6, 10]
    seed: range(0, 3)
