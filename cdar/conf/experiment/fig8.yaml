# Paper Fig. 8 (Sec. VI): MCHS vs Single-MCHS-Split vs Greedy at rho = 0.5 over density D.
# 20 instances per point as in the paper. The paper's budget is 300 s per instance;
# 60 s here (so the grid runs in under 30 min on 2 cores): planner.time_limit=300 restores it.
defaults:
  - base_experiment

name: fig8
description: MCHS, Split and Greedy over D in {0.2, 0.3, 0.4} at rho = 0.5 (paper Fig. 8)
overrides: [executor=kinematic, planner.time_limit=60]
grid:
  planner: [mchs, split, greedy]
  instance:
    overlap: [0.5]
    density: [0.2, 0.3, 0.4]
    n: [10, 15, 20, 25, 30]
    seed: range(0, 20)
