# fig8 cut to under 2 minutes on 2 cores: n in {6, 10}, 3 seeds, a 10 s budget.
defaults:
  - base_experiment

name: fig8_small
description: MCHS, Split and Greedy over D at rho = 0.5, small
overrides: [executor=kinematic, planner.time_limit=10]
grid:
  planner: [mchs, split, greedy]
  instance:
    overlap: [0.5]
    density: [0.2, 0.3, 0.4]
    n: [6, 10]
    seed: range(0, 3)
